#!/usr/bin/env bash
# A model and its templates from HeadPhantom's ground truth, without fitting (for the real-CT scripts and tests):
#   phantom_model.sh <build-dir> <subjects> <output-dir>
# Writes <output-dir>/templates/ (HeadPhantom --templates), <output-dir>/cohort/ (the subjects' template-resolution
# truth) and <output-dir>/model.h5 (BuildCraniofacialModel --groundTruth).
set -euo pipefail
BIN="$1/bin"
mkdir -p "$3/cohort"
"$BIN/HeadPhantom" --templates "$3/templates" --quiet
"$BIN/HeadPhantom" --count "$2" --templateResolutionOnly --outputDirectory "$3/cohort" --quiet
"$BIN/BuildCraniofacialModel" "$3/cohort" "$3/model.h5" --groundTruth --quiet
