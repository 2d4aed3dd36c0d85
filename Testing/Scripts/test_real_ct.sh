#!/usr/bin/env bash
# ctest RealCT.HeadsqUserPath: Testing/Scripts/real_ct.sh (the demo's real-CT step, the user path of
# Documentation/YourOwnCT.md) on headsq, with a small model built from phantom ground truth, must give the three
# surfaces, a landmark-free face fit that finds headsq's skin, and a predicted face on headsq's face.
#   test_real_ct.sh <build-dir> <work-dir> [data-dir]      (exit 77: no data dir, or headsq not in it: skipped)
set -euo pipefail
BUILD="$1"
W="$2"
HEADSQ="${3:-}/headsq/headsq.nhdr"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
if [ ! -f "$HEADSQ" ]; then
  echo "skipped: headsq not found (${3:-no data folder}; set CRANIOFACE_DATA_DIR)"
  exit 77
fi
rm -rf "$W"
bash "$ROOT/Testing/Scripts/phantom_model.sh" "$BUILD" 6 "$W"
bash "$ROOT/Testing/Scripts/real_ct.sh" "$BUILD" "$HEADSQ" "$W/templates" "$W/model.h5" "$W/headsq"
S="$W/headsq/summary.txt"
cat "$S"
ret() { sed -n "s/^$1 = //p" "$S"; }
fail=0
check() { # check <description> <awk condition on x> <value>
  if awk -v x="$3" "BEGIN { exit !($2) }"; then echo "ok: $1 ($3)"; else echo "FAILED: $1 ($3)"; fail=1; fi
}
check "cranium surface" "x > 10000" "$(ret craniumVertexCount)"
check "mandible separated (closed bite)" "x > 2000" "$(ret mandibleVertexCount)"
check "skin surface" "x > 10000" "$(ret skinVertexCount)"
[ "$(ret faceFitStartedFrom)" = "pose search" ] || { echo "FAILED: the face fit did not start from the pose search"; fail=1; }
# headsq covers the face from the eyebrows to the chin: about 4/5 of the face template (the hand-landmark fit of
# Documentation/HeadsqFaceFit.md: 0.13 mm mean).
check "face fit mean distance (mm)" "x < 0.2" "$(ret faceFitMeanDistance)"
check "face fit valid vertices" "x > 4000" "$(ret faceFitValidVertexCount)"
# A pose or a frame wrong by a few degrees or millimetres puts the predicted face centimetres off the skin.
check "predicted face to headsq's skin, mean (mm)" "x < 5" "$(ret predictedToSkinMean)"
check "predicted face vertices headsq covers" "x > 3000" "$(ret comparedVertices)"
exit $fail
