#!/usr/bin/env bash
# Regenerates Documentation/Images/real-head.png (Documentation/RealHead.md): the real skull, the real head's bone
# templates, the templates fitted back onto the skull, and the skin over the real bone. Needs the real skull in
# CRANIOFACE_DATA_DIR/real-skull (default ../shared/data) and an X server or `xvfb-run` (Debian package xvfb).
#   Testing/Tools/RealHead/make_real_head_pictures.sh [build-dir]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
DATA="${CRANIOFACE_DATA_DIR:-$ROOT/../shared/data}"
cmake --build "$BUILD" --target cfRealHeadPictures
run=("$BUILD/tools/cfRealHeadPictures" "$ROOT/Documentation/Images" "$DATA/real-skull/skull.obj"
  "$ROOT/Modules/Phantom/data/RealHead")
if [[ -n "${DISPLAY:-}" ]]; then "${run[@]}"; else xvfb-run -a -s "-screen 0 1920x1080x24" "${run[@]}"; fi
