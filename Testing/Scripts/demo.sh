#!/usr/bin/env bash
# The demo behind `./cranioface demo`: the longest pipeline that exists, on built-in data.
#   demo.sh <build-dir> <output-dir>
# Today: a synthetic CT head from the phantom → cranium, mandible and skin surfaces; and the same surfaces
# from the real headsq CT when ../shared/data is present.
set -euo pipefail
BUILD="$1"
OUT="$2"
BIN="$BUILD/bin"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mkdir -p "$OUT"
# Share the canonical-mesh cache with the test suite (building it takes about a minute the first time).
export CRANIOFACE_PHANTOM_CACHE_DIR="${CRANIOFACE_PHANTOM_CACHE_DIR:-$BUILD/Testing/Temporary/phantom-cache}"

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
# Value of `name = value` in a Slicer return-parameter file.
ret() { sed -n "s/^$2 = //p" "$1"; }
stage() { printf '[demo] %-44s' "$1"; }

SUMMARY="$OUT/summary.md"
{
  echo "# CranioFace demo"
  echo
  echo "Machine: $(nproc) cores, $(awk '/MemTotal/ { printf "%.0f GiB", $2 / 1048576 }' /proc/meminfo); $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo
  echo "| input | cranium vertices | mandible vertices | skin vertices | bone / skin threshold | mandible | time (s) |"
  echo "| --- | --- | --- | --- | --- | --- | --- |"
} > "$SUMMARY"

# Runs CraniofacialSurfaces on $1 (a CT) into folder $2 with a label $3; extra CLI options follow.
surfaces() {
  local ct="$1" dir="$2" label="$3"
  shift 3
  mkdir -p "$dir"
  local t0
  t0=$(now)
  stage "surfaces of $label"
  "$BIN/CraniofacialSurfaces" "$ct" --cranium "$dir/cranium.vtk" --skin "$dir/skin.vtk" "$@" \
    --returnparameterfile "$dir/surfaces.txt" --quiet > "$dir/surfaces.log" 2>&1 || {
    echo "failed"
    sed 's/^/    /' "$dir/surfaces.log" >&2
    return 1
  }
  local dt
  dt=$(elapsed "$t0")
  local r="$dir/surfaces.txt"
  printf 'cranium %s, mandible %s, skin %s vertices (%s s)\n' "$(ret "$r" craniumVertexCount)" \
    "$(ret "$r" mandibleVertexCount)" "$(ret "$r" skinVertexCount)" "$dt"
  printf '| %s | %s | %s | %s | %s / %s | %s | %s |\n' "$label" "$(ret "$r" craniumVertexCount)" \
    "$(ret "$r" mandibleVertexCount)" "$(ret "$r" skinVertexCount)" "$(ret "$r" boneThresholdUsed)" \
    "$(ret "$r" skinThresholdUsed)" "$(ret "$r" mandibleSeparation)" "$dt" >> "$SUMMARY"
}

# 1. A synthetic CT head with known anatomy.
if [ -x "$BIN/HeadPhantom" ]; then
  P="$OUT/phantom"
  mkdir -p "$P"
  stage "phantom CT (subject 0, 1 mm)"
  t0=$(now)
  "$BIN/HeadPhantom" --seed 1 --index 0 --spacing 1 --outputVolume "$P/ct.nrrd" \
    --returnparameterfile "$P/phantom.txt" --quiet > "$P/phantom.log" 2>&1 || {
    echo "failed"
    cat "$P/phantom.log" >&2
    exit 1
  }
  echo "$P/ct.nrrd ($(elapsed "$t0") s)"
  # -400 HU is the skin iso-value the phantom's ground truth is defined at (Modules/Phantom/README.md).
  surfaces "$P/ct.nrrd" "$P" "phantom subject 0 (1 mm)" --mandible "$P/mandible.vtk" --skinThreshold -400
else
  echo "[demo] HeadPhantom is not built yet: skipping the synthetic head"
fi

# 2. The real head CT shipped beside the project, when present.
HEADSQ="${CRANIOFACE_DATA_DIR:-$ROOT/../shared/data}/headsq/headsq.nhdr"
if [ -f "$HEADSQ" ]; then
  surfaces "$HEADSQ" "$OUT/headsq" "headsq (real CT, 3.2×3.2×1.5 mm)"
else
  echo "[demo] $HEADSQ not found: skipping the real CT"
fi

echo
cat "$SUMMARY"
echo
echo "[demo] meshes, logs and summary.md are in $OUT"
