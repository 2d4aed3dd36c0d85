#!/usr/bin/env bash
# Regenerates Modules/Phantom/data/RealHead/ (the real head the phantom and its templates are built on) from the
# real skull in CRANIOFACE_DATA_DIR/real-skull and the face of CRANIOFACE_DATA_DIR/headsq (default ../shared/data).
# Documentation/RealHead.md says what the steps do; the data's README gives the licences (CC BY 3.0 for the skull,
# BSD for headsq) that travel with it.
#   Testing/Tools/RealHead/make_real_head_data.sh [build-dir]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
DATA="${CRANIOFACE_DATA_DIR:-$ROOT/../shared/data}"
SKULL="$DATA/real-skull/skull.obj"
OUT="$ROOT/Modules/Phantom/data/RealHead"
HEADSQ="$DATA/headsq/headsq.nhdr"
for f in "$SKULL" "$HEADSQ"; do
  [ -f "$f" ] || { echo "make_real_head_data.sh: $f not found (set CRANIOFACE_DATA_DIR)" >&2; exit 1; }
done
cmake --build "$BUILD" --target HeadPhantom cfMakeRealHeadData cfMakeRealHeadFace
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
# The schematic mean's templates carry the landmarks onto the real skull (step 2 of the generator).
"$BUILD/bin/HeadPhantom" --quiet --anatomy schematic --templates "$WORK/schematic-templates"
mkdir -p "$WORK/work"
"$BUILD/tools/cfMakeRealHeadData" "$SKULL" "$WORK/schematic-templates" "$OUT" "$WORK/work"
# The face: headsq's skin carried onto the real skull (it needs the real head's bone templates, made from the grids
# just written; the phantom's canonical-mesh cache is keyed by the data, so they are rebuilt).
"$BUILD/bin/HeadPhantom" --quiet --anatomy real --templates "$WORK/real-templates"
"$BUILD/tools/cfMakeRealHeadFace" "$HEADSQ" "$ROOT/Testing/Data/headsq/headsq-face.mrk.json" \
  "$WORK/schematic-templates" "$WORK/real-templates" "$OUT" "$WORK/work"
ls -l "$OUT"
