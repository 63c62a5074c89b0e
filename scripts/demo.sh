#!/usr/bin/env bash
# The main job on a bundled map: set up, build the two tools (not the test suite), compile
# maps/hall.obj, print its statistics and the back-to-front drawing order seen from an eye
# inside the hall.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target bspc bspinfo
mkdir -p out
build/tools/bspc maps/hall.obj -o out/hall.gbsp
build/tools/bspinfo out/hall.gbsp
echo "--- back-to-front drawing order from (0, -4, 2): fragment, brush, source polygon"
build/tools/bspinfo out/hall.gbsp --draw-order 0,-4,2
