#!/usr/bin/env bash
# Regenerates Modules/Phantom/data/RealHead/ (the real head the phantom and its templates are built on) from the
# real skull in CRANIOFACE_DATA_DIR/real-skull (default ../shared/data). Documentation/RealHead.md says what the
# steps do; the data's README gives the licence (CC BY 3.0) that travels with it.
#   Testing/Tools/RealHead/make_real_head_data.sh [build-dir]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
DATA="${CRANIOFACE_DATA_DIR:-$ROOT/../shared/data}"
SKULL="$DATA/real-skull/skull.obj"
OUT="$ROOT/Modules/Phantom/data/RealHead"
[ -f "$SKULL" ] || { echo "make_real_head_data.sh: $SKULL not found (set CRANIOFACE_DATA_DIR)" >&2; exit 1; }
cmake --build "$BUILD" --target HeadPhantom cfMakeRealHeadData
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
# The schematic mean's templates carry the landmarks onto the real skull (step 2 of the generator).
"$BUILD/bin/HeadPhantom" --quiet --anatomy schematic --template "$WORK/schematic-templates"
mkdir -p "$WORK/work"
"$BUILD/tools/cfMakeRealHeadData" "$SKULL" "$WORK/schematic-templates" "$OUT" "$WORK/work"
ls -l "$OUT"
