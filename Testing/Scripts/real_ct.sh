#!/usr/bin/env bash
# A real head CT to a predicted face with the default commands, no landmarks, no manual cut (the user path of
# Documentation/YourOwnCT.md; `./cranioface demo` runs it on headsq):
#   real_ct.sh <build-dir> <ct (file or DICOM folder)> <templates folder> <model.h5> <output-dir>
# 1. CraniofacialSurfaces: cranium, mandible, skin.
# 2. TemplateMeshRegistration: the face template onto the skin (its pose found by itself; where the scan covers the
#    face: the vertices it flags valid).
# 3. ReconstructFace --inputVolume: the skull's templates fitted inside, the face predicted from them with the model.
# 4. cfRealCTPictures: pictures of each step and the prediction's distance to the CT's own skin where it covers the
#    face (off screen; under xvfb-run without a display).
# Writes <output-dir>/summary.txt (key = value) and <output-dir>/pictures/; stops at the first failing step with its
# message.
set -euo pipefail
BUILD="$1"
CT="$2"
T="$3"
MODEL="$4"
OUT="$5"
BIN="$BUILD/bin"
mkdir -p "$OUT"
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
ret() { sed -n "s/^$2 = //p" "$1"; }
step() { # step <name> <log> <command...>: runs it, on failure prints its log and stops
  local name="$1" log="$2"
  shift 2
  if ! "$@" > "$log" 2>&1; then
    echo "real_ct: $name failed:" >&2
    sed 's/^/    /' "$log" >&2
    exit 1
  fi
}
SUMMARY="$OUT/summary.txt.partial"
: > "$SUMMARY"

t0=$(now)
step CraniofacialSurfaces "$OUT/surfaces.log" "$BIN/CraniofacialSurfaces" "$CT" --cranium "$OUT/cranium.vtk" \
  --mandible "$OUT/mandible.vtk" --skin "$OUT/skin.vtk" --templates "$T" --returnparameterfile "$OUT/surfaces.txt" \
  --quiet
{
  echo "surfacesSeconds = $(elapsed "$t0")"
  for k in craniumVertexCount mandibleVertexCount skinVertexCount mandibleSeparation boneThresholdUsed \
    skinThresholdUsed; do
    echo "$k = $(ret "$OUT/surfaces.txt" "$k")"
  done
} >> "$SUMMARY"

t0=$(now)
step "the face fit" "$OUT/face_fit.log" "$BIN/TemplateMeshRegistration" "$T/face_template.vtk" "$OUT/skin.vtk" \
  --fittedMesh "$OUT/fitted_face.vtk" --returnparameterfile "$OUT/face_fit.txt" --quiet
{
  echo "faceFitSeconds = $(elapsed "$t0")"
  echo "faceFitMeanDistance = $(ret "$OUT/face_fit.txt" meanDistance)"
  echo "faceFitValidVertexCount = $(ret "$OUT/face_fit.txt" validVertexCount)"
  echo "faceFitStartedFrom = $(ret "$OUT/face_fit.txt" startedFrom)"
} >> "$SUMMARY"

t0=$(now)
step ReconstructFace "$OUT/reconstruct.log" "$BIN/ReconstructFace" "$MODEL" "$OUT/predicted_face.vtk" \
  --inputVolume "$CT" --templates "$T" --outputCranium "$OUT/fitted_cranium.vtk" \
  --outputMandible "$OUT/fitted_mandible.vtk" --returnparameterfile "$OUT/reconstruct.txt" --quiet
{
  echo "reconstructSeconds = $(elapsed "$t0")"
  for k in meanPredictedStd mahalanobisDistance skullResidualRMS outsideModel; do
    echo "$k = $(ret "$OUT/reconstruct.txt" "$k")"
  done
  # ReconstructFace's warnings (e.g. the skull outside the model), one line each.
  grep -i "warning" "$OUT/reconstruct.log" | sed 's/^/reconstructWarning = /' || true
} >> "$SUMMARY"

# Under ./cranioface sanitize, leak checking is off for this step only. The OpenGL driver that VTK renders with is
# loaded at run time and unloaded before LeakSanitizer looks at exit, so its allocations are reported from an
# unknown module that no suppression can name (Documentation/Fuzzing.md). Every CLI above keeps leak checking.
render=(env "ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=0" "$BUILD/tools/cfRealCTPictures" "$T" "$OUT" "$OUT/pictures")
if [ ! -x "$BUILD/tools/cfRealCTPictures" ]; then
  echo "pictures = not built (VTK rendering missing)" >> "$SUMMARY"
elif [ -n "${DISPLAY:-}" ] || ! command -v xvfb-run > /dev/null; then
  "${render[@]}" > "$OUT/pictures.log" 2>&1 || echo "pictures = failed (see $OUT/pictures.log)" >> "$SUMMARY"
else
  xvfb-run -a -s "-screen 0 1920x1080x24" "${render[@]}" > "$OUT/pictures.log" 2>&1 ||
    echo "pictures = failed (see $OUT/pictures.log)" >> "$SUMMARY"
fi
grep " = " "$OUT/pictures.log" >> "$SUMMARY" 2> /dev/null || true
mv "$SUMMARY" "$OUT/summary.txt"
