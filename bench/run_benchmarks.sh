#!/usr/bin/env bash
# End-to-end benchmark: compiles the Quake levels and generated levels with each chooser and
# prints one table row per (map, chooser):
#   N (input polygons), fragments, splits, max depth, build seconds (wall, median of the
#   runs), total seconds (the whole bspc run, same run), CPU seconds of prepare + build (all
#   threads, same run), peak MB (whole bspc process, getrusage), ns per node of a full
#   back-to-front order on the compact node array (wall) and full orders per second, and ns
#   per node of the walk on the tree as decoded.
#
# usage: bench/run_benchmarks.sh [BUILD_DIR] [SIZE...]
#   BUILD_DIR  a configured and built tree (default: build)
#   SIZE       generated level sizes in polygons (default: 7500 10000 22000 30000 100000 300000 1000000)
# Then the scale table of bench/scale_benchmark.sh (seconds and peak memory per stage, 10k to 1M
# polygons; SCALE=0 leaves it out, SCALE_SIZES sets the sizes) and the PVS table of
# bench/vis_benchmark.sh on the same build (VIS=0 leaves it out).
# Environment: RUNS (default 3) runs per row; THREADS (default: all cores);
#   EXHAUSTIVE_MAX (default 30000) largest N compiled with the exhaustive chooser;
#   FIRST_MAX (default 30000) the same for the first-polygon chooser;
#   QUAKE_MAPS (default ../shared/maps/quake beside the source tree).
# Needs python3 (for the JSON and the medians). Benchmarks measure; they never fail a build.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift || true
SIZES=${*:-"7500 10000 22000 30000 100000 300000 1000000"}
RUNS=${RUNS:-3}
THREADS=${THREADS:-0}
EXHAUSTIVE_MAX=${EXHAUSTIVE_MAX:-30000}
FIRST_MAX=${FIRST_MAX:-30000}
QUAKE_MAPS=${QUAKE_MAPS:-../shared/maps/quake}

BSPC="$BUILD/tools/bspc"
MAPGEN="$BUILD/tools/mapgen/mapgen"
DRAWBENCH="$BUILD/bench/gbsp_drawbench"
for tool in "$BSPC" "$MAPGEN" "$DRAWBENCH"; do
  [[ -x "$tool" ]] || { echo "run_benchmarks.sh: $tool not built (cmake --build $BUILD)" >&2; exit 2; }
done
WORK="$BUILD/bench/e2e"
mkdir -p "$WORK"

maps=()
if [[ -d "$QUAKE_MAPS" ]]; then
  for m in "$QUAKE_MAPS"/*.obj; do maps+=("$m"); done
fi
for n in $SIZES; do
  level="$WORK/level_$n.obj"
  [[ -f "$level" ]] || "$MAPGEN" --polygons "$n" --seed 1 -q -o "$level"
  maps+=("$level")
done

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "runs per row: $RUNS (median build time), threads: ${THREADS/#0/all}"
printf '| %-22s | %-10s | %8s | %9s | %8s | %5s | %8s | %8s | %8s | %7s | %7s | %9s | %7s |\n' map chooser N fragments splits depth "build s" "total s" "cpu s" "peak MB" "ns/node" "orders/s" "walk ns"
printf '|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|\n' "------------------------" "------------" "---------:" "----------:" "---------:" "------:" "---------:" "---------:" "---------:" "--------:" "--------:" "----------:" "--------:"
for map in "${maps[@]}"; do
  faces=$(grep -c '^f ' "$map" || true)
  for chooser in sampled exhaustive first; do
    [[ $chooser == exhaustive && $faces -gt $EXHAUSTIVE_MAX ]] && continue
    [[ $chooser == first && $faces -gt $FIRST_MAX ]] && continue
    out="$WORK/$(basename "$map" .obj).$chooser.gbsp"
    stats=()
    for ((r = 0; r < RUNS; ++r)); do
      "$BSPC" "$map" -q --no-provenance --chooser "$chooser" --threads "$THREADS" -o "$out" --stats-json "$WORK/stats.$r.json"
      stats+=("$WORK/stats.$r.json")
    done
    draw=$("$DRAWBENCH" "$out" 5)
    python3 - "$map" "$chooser" "$draw" "${stats[@]}" <<'EOF'
import json, os, sys
name, chooser, draw = os.path.basename(sys.argv[1]), sys.argv[2], json.loads(sys.argv[3])
runs = [json.load(open(p)) for p in sys.argv[4:]]
runs.sort(key=lambda s: s["seconds"]["build"])
median = runs[len(runs) // 2]
c = median["counts"]
print(f'| {name:<22} | {chooser:<10} | {c["input_polygons"]:>8} | {c["fragments"]:>9} | {c["split_operations"]:>8} | {c["max_depth"]:>5} '
      f'| {median["seconds"]["build"]:>8.3f} | {median["seconds"]["total"]:>8.3f} | {median["cpu_seconds"]["compile"]:>8.3f} '
      f'| {max(r["peak_memory_mib"] for r in runs):>7.0f} | {draw["nsPerNode"]:>7.2f} | {draw["sortsPerSecond"]:>9.0f} | {draw["walkNsPerNode"]:>7.2f} |')
EOF
  done
done

# The PVS: the default full flow and --vis fast on each shared level, beside ericw's qbsp and
# vis when the peer is present (bench/vis_benchmark.sh says how it measures).
if [[ ${SCALE:-1} != 0 ]]; then
  echo
  # shellcheck disable=SC2086
  RUNS=$RUNS bash bench/scale_benchmark.sh "$BUILD" ${SCALE_SIZES:-10000 30000 100000 300000 1000000}
fi
if [[ ${VIS:-1} != 0 ]]; then
  echo
  RUNS=$RUNS QUAKE_MAPS=$QUAKE_MAPS bash bench/vis_benchmark.sh "$BUILD"
fi
