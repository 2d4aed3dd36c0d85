#!/usr/bin/env bash
# Regenerates Documentation/Images/explore-phantom-modes.png, explore-phantom-skull-modes.png and
# explore-phantom-variance.svg (Documentation/ExploreShapeModel.md, and explore-statismo-hand-modes.png): the first three modes of a 10-subject HeadPhantom
# skull-face model (Testing/Scripts/phantom_model.sh: the subjects' ground truth at template resolution,
# BuildCraniofacialModel --groundTruth), the skull's first three modes with the face predicted for each, and
# ExploreShapeModel's explained-variance plot of the model. Needs an X server or `xvfb-run` (Debian package xvfb).
#   Testing/Tools/ExploreShapeModel/make_mode_pictures.sh [build-dir] [work-dir]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
WORK="${2:-$BUILD/Testing/Temporary/ExploreShapeModelPictures}"
cmake --build "$BUILD" --target HeadPhantom BuildCraniofacialModel ExploreShapeModel cfShapeModelModesPictures
rm -rf "$WORK"
"$ROOT/Testing/Scripts/phantom_model.sh" "$BUILD" 10 "$WORK"
"$BUILD/bin/ExploreShapeModel" "$WORK/model.h5" --variancePlot "$ROOT/Documentation/Images/explore-phantom-variance.svg" \
  --varianceTable "$WORK/variance.csv" --skullVarianceTable "$WORK/skull_variance.csv" --quiet
run=("$BUILD/tools/cfShapeModelModesPictures" "$WORK/model.h5" "$ROOT/Documentation/Images/explore-phantom-modes.png"
  "$ROOT/Documentation/Images/explore-phantom-skull-modes.png")
if [[ -n "${DISPLAY:-}" ]]; then "${run[@]}"; else xvfb-run -a -s "-screen 0 1920x1080x24" "${run[@]}"; fi
# statismo's own hand model (a line mesh of 2-D contours), when ../shared/data is present.
HAND="$ROOT/../shared/data/statismo/statismo-hand-model.h5"
if [[ -f "$HAND" ]]; then
  run=("$BUILD/tools/cfShapeModelModesPictures" "$HAND" "$ROOT/Documentation/Images/explore-statismo-hand-modes.png")
  if [[ -n "${DISPLAY:-}" ]]; then "${run[@]}"; else xvfb-run -a -s "-screen 0 1920x1080x24" "${run[@]}"; fi
fi
