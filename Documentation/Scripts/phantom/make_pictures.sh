#!/usr/bin/env bash
# Regenerates the phantom pictures in Documentation/Images/: CT slices of one subject (cfPhantomPictures) and
# 3D renderings of the ground-truth skull and skin of several subjects side by side (cfPhantomRender3D).
#   Documentation/Scripts/phantom/make_pictures.sh [build-dir] [seed] [subjects]
# Both programs are built with the project (Testing/Regression/Phantom/). The 3D pictures use VTK's OpenGL
# rendering, which on Debian needs an X server: without $DISPLAY the script runs the renderer under
# `xvfb-run -a` (Debian package xvfb; this script installs nothing).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
SEED="${2:-1}"
SUBJECTS="${3:-4}"
OUT="$ROOT/Documentation/Images"
mkdir -p "$OUT"
# The canonical meshes are built once (~20 s) and cached.
export CRANIOFACE_PHANTOM_CACHE_DIR="${CRANIOFACE_PHANTOM_CACHE_DIR:-$BUILD/Testing/Temporary/phantom-cache}"
cmake --build "$BUILD" --target cfPhantomPictures cfPhantomRender3D
"$BUILD/tools/cfPhantomPictures" "$OUT" "$SEED"
# The 3D subjects on both heads (phantom-3d-subjects.png, phantom-3d-subjects-real.png).
render3d() {
  if [[ -n "${DISPLAY:-}" ]]; then
    "$BUILD/tools/cfPhantomRender3D" "$OUT" "$SEED" "$SUBJECTS"
  else
    xvfb-run -a -s "-screen 0 1920x1080x24" "$BUILD/tools/cfPhantomRender3D" "$OUT" "$SEED" "$SUBJECTS"
  fi
}
if [[ -n "${DISPLAY:-}" ]] || command -v xvfb-run > /dev/null; then
  CRANIOFACE_PHANTOM_ANATOMY=schematic render3d
  CRANIOFACE_PHANTOM_ANATOMY=real render3d
else
  echo "make_pictures.sh: no X display and no xvfb-run (Debian package xvfb): 3D pictures not made" >&2
  exit 1
fi
