#!/usr/bin/env bash
# The demo behind `./cranioface demo`: the whole method on a synthetic cohort with known truth, then the real CT.
#   demo.sh <build-dir> <output-dir> [--subjects N] [--keep]
#
# 1. N phantom subjects (default 30): CT at 1 mm with scanner noise → CraniofacialSurfaces → the three templates
#    fitted with landmarks (Testing/Studies/cfPhantomStudy, in parallel over subjects), compared with the truth.
# 2. Leave-one-out face prediction from the skull (least squares as in the paper, and the posterior), with the
#    oracle limit, Figures 6-8 and pictures (cfRenderStudyPictures, off screen; under xvfb-run without a display).
# 3. The real headsq CT when ../shared/data is present: the user path of Documentation/YourOwnCT.md
#    (Testing/Scripts/real_ct.sh) with a model built from the study's subjects, pictures in the report.
# Writes <output-dir>/report.md (with figures and pictures) and prints the headline figures.
# --keep reuses the fitted subjects of an earlier run (by default the study starts afresh).
set -euo pipefail
BUILD="$1"
OUT="$2"
shift 2
SUBJECTS=30
KEEP=0
while [ $# -gt 0 ]; do
  case "$1" in
    --subjects) SUBJECTS="$2"; shift 2 ;;
    --keep) KEEP=1; shift ;;
    *) echo "demo: unknown option $1 (options: --subjects N, --keep)" >&2; exit 2 ;;
  esac
done
if ! [[ "$SUBJECTS" =~ ^[0-9]+$ ]] || [ "$SUBJECTS" -lt 4 ]; then
  echo "demo: --subjects must be a number ≥ 4" >&2
  exit 2
fi
BIN="$BUILD/bin"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$OUT"
# Share the canonical-mesh cache with the test suite (building it takes about 25 s the first time).
export CRANIOFACE_PHANTOM_CACHE_DIR="${CRANIOFACE_PHANTOM_CACHE_DIR:-$BUILD/Testing/Temporary/phantom-cache}"

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.0f", b - a }'; }
ret() { sed -n "s/^$2 = //p" "$1"; }
# Value of column $2 in the row of CSV $1 whose first columns match $3 (a regex on the whole line).
csv() { awk -F, -v col="$2" -v pat="$3" 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
  $0 ~ pat { printf "%.2f", $(c[col]); exit }' "$1"; }

T0=$(now)
STUDY="$OUT/study"
[ "$KEEP" = 1 ] || rm -rf "$STUDY"
echo "[demo] 1/3 fitting the templates onto $SUBJECTS phantom CTs (1 mm, 20 HU noise), $(nproc) at a time"
"$BUILD/studies/cfPhantomStudy" "$STUDY" --subjects "$SUBJECTS" --sizes "$SUBJECTS" --threads "$(nproc)" \
  --stages fit,predict --compareLandmarks 0 > "$OUT/study.log" 2> "$OUT/study.err" &
STUDY_PID=$!
# Progress: the study prints one line per subject (count, elapsed, ETA) and one per prediction run.
shown=0
while kill -0 "$STUDY_PID" 2> /dev/null; do
  sleep 1
  lines=$(grep -c '^\[' "$OUT/study.log" || true)
  if [ "$lines" -gt "$shown" ]; then
    sed -n "$((shown + 1)),${lines}p" "$OUT/study.log" | sed 's/^/[demo]     /'
    shown=$lines
  fi
done
if ! wait "$STUDY_PID"; then
  echo "[demo] the study failed:" >&2
  cat "$OUT/study.err" >&2
  exit 1
fi
lines=$(grep -c '^\[' "$OUT/study.log" || true)
[ "$lines" -le "$shown" ] || sed -n "$((shown + 1)),${lines}p" "$OUT/study.log" | sed 's/^/[demo]     /'
echo "[demo]     study done in $(elapsed "$T0") s"

echo "[demo] 2/3 pictures"
PICTURES="$OUT/pictures"
render() { "$BUILD/studies/cfRenderStudyPictures" "$STUDY" "$PICTURES" 3; }
if [ ! -x "$BUILD/studies/cfRenderStudyPictures" ]; then
  echo "[demo]     cfRenderStudyPictures is not built (VTK rendering missing): no pictures"
elif [ -n "${DISPLAY:-}" ]; then
  render > "$OUT/pictures.log" 2>&1 || echo "[demo]     rendering failed (see $OUT/pictures.log)"
elif command -v xvfb-run > /dev/null; then
  xvfb-run -a -s "-screen 0 1920x1080x24" "$BUILD/studies/cfRenderStudyPictures" "$STUDY" "$PICTURES" 3 \
    > "$OUT/pictures.log" 2>&1 || echo "[demo]     rendering failed (see $OUT/pictures.log)"
else
  echo "[demo]     no display and no xvfb-run (Debian package xvfb; ./cranioface setup installs it): no pictures"
fi
[ -f "$PICTURES/loo_subjects.png" ] && echo "[demo]     $PICTURES/loo_subjects.png, mean_loo_error.png"

echo "[demo] 3/3 the real CT: headsq with the default commands (no landmarks, no manual cut)"
HEADSQ="${CRANIOFACE_DATA_DIR:-$ROOT/../shared/data}/headsq/headsq.nhdr"
H="$OUT/headsq"
HEADSQ_OK=0
if [ -f "$HEADSQ" ]; then
  rm -rf "$H"
  mkdir -p "$H"
  t0=$(now)
  # The demo's model: the study's subjects as fitted, built as a user builds one.
  if ! "$BIN/BuildCraniofacialModel" "$STUDY/fits-landmarks" "$OUT/model.h5" --quiet > "$H/model.log" 2>&1; then
    echo "[demo]     BuildCraniofacialModel failed:" >&2
    sed 's/^/    /' "$H/model.log" >&2
  elif bash "$ROOT/Testing/Scripts/real_ct.sh" "$BUILD" "$HEADSQ" "$STUDY/templates" "$OUT/model.h5" "$H"; then
    HEADSQ_OK=1
    S="$H/summary.txt"
    echo "[demo]     surfaces: cranium $(ret "$S" craniumVertexCount), mandible $(ret "$S" mandibleVertexCount), skin $(ret "$S" skinVertexCount) vertices ($(ret "$S" mandibleSeparation))"
    echo "[demo]     face template on the skin: mean $(ret "$S" faceFitMeanDistance | cut -c1-5) mm, $(ret "$S" faceFitValidVertexCount) vertices valid"
    echo "[demo]     face predicted from the skull: $(ret "$S" predictedToSkinMean) mm mean from headsq's skin ($(ret "$S" comparedVertices) covered vertices), in $(elapsed "$t0") s"
  fi
else
  echo "[demo]     $HEADSQ not found: skipped"
fi

# The report: headline, the study's tables and figures, the pictures.
R="$STUDY/registration_table.csv"
P="$STUDY/prediction_table.csv"
face_corr=$(csv "$R" corr_mean '^yes,face')
cranium_corr=$(csv "$R" corr_mean '^yes,cranium')
mandible_corr=$(csv "$R" corr_mean '^yes,mandible')
face_dist=$(csv "$R" dist_mean '^yes,face')
post=$(csv "$P" mean_error_mm ',posterior,')
ls_err=$(csv "$P" mean_error_mm ',least squares,')
oracle=$(csv "$P" oracle_mm ',posterior,')
within=$(csv "$P" within_2sd ',posterior,')
C="$STUDY/covariate_table.csv"
given=""
[ -f "$C" ] && given=$(csv "$C" mean_error_mm ',sex age and BMI,')
TOTAL=$(elapsed "$T0")
REPORT="$OUT/report.md"
{
  echo "# CranioFace demo report"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'); machine: $(nproc) cores, $(awk '/MemTotal/ { printf "%.0f GiB", $2 / 1048576 }' /proc/meminfo); whole demo $TOTAL s."
  echo
  echo "## Headline ($SUBJECTS phantom subjects)"
  echo
  echo "| figure | ours | paper (Berar et al. 2005) |"
  echo "|---|---|---|"
  echo "| face template → skin surface, mean distance | $face_dist mm | 1 mm |"
  echo "| correspondence error (fitted vertex → true anatomical point): cranium / mandible / face | $cranium_corr / $mandible_corr / $face_corr mm | not measurable on real data |"
  echo "| leave-one-out face prediction, posterior | $post mm | — |"
  echo "| leave-one-out face prediction, least squares (the paper's method) | $ls_err mm | ≈ 7 mm (9 subjects) |"
  [ -n "$given" ] && echo "| leave-one-out face prediction, posterior given sex, age and BMI | $given mm | — |"
  echo "| oracle: the best any skull-based prediction can do on this cohort | $oracle mm | — |"
  echo "| face vertices within 2 predicted σ | $within | — |"
  echo
  if [ -f "$PICTURES/loo_subjects.png" ]; then
    echo "![Left-out subjects: fitted skull, true face, predicted face coloured by error](pictures/loo_subjects.png)"
    echo
    echo "![Mean leave-one-out error per vertex (paper Fig. 8)](pictures/mean_loo_error.png)"
    echo
  fi
  echo "Figures: [Fig. 6 error vs modes](study/fig6_error_vs_modes.svg), [Fig. 7 leave-one-out per subject](study/fig7_loo_per_subject.svg)."
  echo
  sed '1,/^## /{/^## /!d}' "$STUDY/results.md"
  if [ "$HEADSQ_OK" = 1 ]; then
    S="$H/summary.txt"
    short() { ret "$S" "$1" | awk '{ printf "%.2f", $1 }'; }
    echo "## Real CT: headsq, from the scanner's volume to a predicted face"
    echo
    echo "VTK's headsq (3.2 × 3.2 × 1.5 mm, eyebrows to chin, teeth in occlusion, a tube out of the mouth) with the"
    echo "default commands of Documentation/YourOwnCT.md (Testing/Scripts/real_ct.sh): no landmarks, no manual cut. The"
    echo "model is this demo's, built from its $SUBJECTS phantom subjects: a real face predicted from a phantom population."
    echo
    echo "| step | result |"
    echo "|---|---|"
    echo "| CraniofacialSurfaces | cranium $(ret "$S" craniumVertexCount), mandible $(ret "$S" mandibleVertexCount), skin $(ret "$S" skinVertexCount) vertices; mandible: $(ret "$S" mandibleSeparation); $(ret "$S" surfacesSeconds) s |"
    echo "| face template → skin (TemplateMeshRegistration, $(ret "$S" faceFitStartedFrom)) | mean $(short faceFitMeanDistance) mm, $(ret "$S" faceFitValidVertexCount) vertices valid; $(ret "$S" faceFitSeconds) s |"
    echo "| ReconstructFace --inputVolume | Mahalanobis distance $(short mahalanobisDistance), skull residual $(short skullResidualRMS) mm RMS, outside the model: $(ret "$S" outsideModel); $(ret "$S" reconstructSeconds) s |"
    echo "| predicted face → headsq's skin, where headsq covers the face | mean $(ret "$S" predictedToSkinMean), median $(ret "$S" predictedToSkinMedian), p90 $(ret "$S" predictedToSkinP90) mm over $(ret "$S" comparedVertices) of $(ret "$S" faceVertices) vertices |"
    echo
    if [ -f "$H/pictures/prediction.png" ]; then
      echo "![headsq: the surfaces](headsq/pictures/surfaces.png)"
      echo
      echo "![headsq: the templates fitted without landmarks, coloured by distance](headsq/pictures/fits.png)"
      echo
      echo "![headsq: its skin, the face predicted from its skull, their distance](headsq/pictures/prediction.png)"
      echo
    fi
  fi
} > "$REPORT.partial"
mv "$REPORT.partial" "$REPORT"

echo
echo "[demo] done in $TOTAL s"
echo "[demo]   correspondence error cranium / mandible / face: $cranium_corr / $mandible_corr / $face_corr mm"
echo "[demo]   face from skull, leave-one-out: posterior $post mm, least squares $ls_err mm (paper ≈ 7 mm), oracle $oracle mm"
[ -n "$given" ] && echo "[demo]   face from skull given sex, age and BMI, leave-one-out: $given mm"
[ "$HEADSQ_OK" = 1 ] && echo "[demo]   headsq (real CT): face predicted from its skull $(ret "$H/summary.txt" predictedToSkinMean) mm mean from its skin"
echo "[demo]   report: $REPORT"
