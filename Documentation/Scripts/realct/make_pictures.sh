#!/usr/bin/env bash
# Regenerates the pictures and figures of Documentation/YourOwnCT.md: headsq through Testing/Scripts/real_ct.sh (the
# default commands, no landmarks) with a model of 30 phantom subjects' ground truth.
#   Documentation/Scripts/realct/make_pictures.sh [build-dir] [data-dir]
# Writes Documentation/Images/realct-{surfaces,fits,prediction}.png and prints the summary the guide quotes. The
# pictures use VTK's OpenGL rendering (xvfb-run without a display; Debian package xvfb).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
DATA="${2:-${CRANIOFACE_DATA_DIR:-$ROOT/../shared/data}}"
W="$BUILD/Documentation/realct"
cmake --build "$BUILD" --target HeadPhantom BuildCraniofacialModel CraniofacialSurfaces TemplateMeshRegistration \
  ReconstructFace cfRealCTPictures
rm -rf "$W"
bash "$ROOT/Testing/Scripts/phantom_model.sh" "$BUILD" 30 "$W"
bash "$ROOT/Testing/Scripts/real_ct.sh" "$BUILD" "$DATA/headsq/headsq.nhdr" "$W/templates" "$W/model.h5" "$W/headsq"
for p in surfaces fits prediction; do
  cp "$W/headsq/pictures/$p.png" "$ROOT/Documentation/Images/realct-$p.png"
done
cat "$W/headsq/summary.txt"
