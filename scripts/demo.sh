#!/usr/bin/env bash
# The main job on a bundled map: set up, build, compile maps/hall.obj, print its statistics
# and the back-to-front drawing order seen from an eye inside the hall.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out
build/tools/bspc maps/hall.obj -o out/hall.gbsp
build/tools/bspinfo out/hall.gbsp
echo "--- back-to-front drawing order from (0, -4, 2): fragment, brush, source polygon"
build/tools/bspinfo out/hall.gbsp --draw-order 0,-4,2
