#!/usr/bin/env bash
# Regenerates the phantom pictures in Documentation/Images/ (CT slices of one subject).
#   Documentation/Scripts/phantom/make_pictures.sh [build-dir] [seed]
# The program is built with the project (target cfPhantomPictures, Testing/Regression/Phantom/).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD="${1:-$ROOT/build}"
SEED="${2:-1}"
mkdir -p "$ROOT/Documentation/Images"
cmake --build "$BUILD" --target cfPhantomPictures
"$BUILD/bin/cfPhantomPictures" "$ROOT/Documentation/Images" "$SEED"
