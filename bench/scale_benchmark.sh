#!/usr/bin/env bash
# Scale benchmark: compiles generated levels (mapgen --seed 1) from 10k to 1M polygons with the
# default options (every stage on) and prints, per size, each stage's seconds (median of the
# runs) and peak resident memory (MiB, the largest of the runs), from bspc --stats-json
# (seconds.*, peak_memory_mib_by_stage.*), the run's CPU seconds and whole peak; then the growth
# table: each stage's nanoseconds per N·log2 N, and per stage the verdict: its cost per N·log2 N
# at the largest size against the smallest size of at least 100k (below that, fixed costs
# dominate), "faster than N log N" when it is more than 1.5 times as much (a stage under 0.05 s
# at the largest size is too small to tell).
#
# usage: bench/scale_benchmark.sh [BUILD_DIR] [SIZE...]
#   BUILD_DIR  a configured and built tree (default: build)
#   SIZE       level sizes in polygons (default: 10000 30000 100000 300000 1000000)
# Environment: RUNS (default 3) runs per size; BSPC, another bspc to measure (a kept copy of an
# earlier build, say); MAPGEN, another mapgen; WORK, the folder of the levels and statistics
# (default BUILD_DIR/bench/scale); REUSE=1 keeps a size's statistics already there. Needs python3. Benchmarks measure; they never
# fail a build.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift || true
SIZES=${*:-"10000 30000 100000 300000 1000000"}
RUNS=${RUNS:-3}
BSPC=${BSPC:-"$BUILD/tools/bspc"}
MAPGEN=${MAPGEN:-"$BUILD/tools/mapgen/mapgen"}
for tool in "$BSPC" "$MAPGEN"; do
  [[ -x "$tool" ]] || { echo "scale_benchmark.sh: $tool not built (cmake --build $BUILD)" >&2; exit 2; }
done
WORK=${WORK:-"$BUILD/bench/scale"}
mkdir -p "$WORK"
echo "bspc: $BSPC; machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); runs per size: $RUNS"
stats=()
for n in $SIZES; do
  level="$WORK/level_$n.obj"
  [[ -f "$level" ]] || "$MAPGEN" --polygons "$n" --seed 1 -q -o "$level"
  for ((r = 0; r < RUNS; ++r)); do
    if [[ -z ${REUSE:-} || ! -f "$WORK/stats_$n.$r.json" ]]; then
      "$BSPC" "$level" -q --no-provenance -o "$WORK/level_$n.gbsp" --stats-json "$WORK/stats_$n.$r.json"
    fi
    stats+=("$WORK/stats_$n.$r.json")
  done
done
python3 - "$RUNS" "${stats[@]}" <<'EOF'
import json, math, statistics, sys
runs = int(sys.argv[1])
docs = [json.load(open(p)) for p in sys.argv[2:]]
sizes = {}
for d in docs:
    sizes.setdefault(d["counts"]["input_polygons"], []).append(d)
stages = [k for k in docs[0]["seconds"] if k not in ("total",)]
ran = [k for k in stages if any(d["seconds"][k] > 0.0005 for d in docs)]
print("\nseconds per stage (median) / peak MiB (largest):\n")
print("| N | " + " | ".join(ran) + " | total s | cpu s | peak MiB |")
print("|---:|" + "---:|" * (len(ran) + 3))
for n, ds in sorted(sizes.items()):
    cells = []
    for k in ran:
        s = statistics.median(d["seconds"][k] for d in ds)
        m = max(d.get("peak_memory_mib_by_stage", {}).get(k, 0.0) for d in ds)
        cells.append(f"{s:.2f} / {m:.0f}" if k != "other" else f"{s:.2f}")
    total = statistics.median(d["seconds"]["total"] for d in ds)
    cpu = statistics.median(d["cpu_seconds"]["total"] for d in ds)
    peak = max(d["peak_memory_mib"] for d in ds)
    print(f"| {n:,} | " + " | ".join(cells) + f" | {total:.2f} | {cpu:.2f} | {peak:.0f} |")
print("\nnanoseconds per N·log2 N (median seconds):\n")
grow = [k for k in ran if k != "other"]
print("| N | " + " | ".join(grow) + " | total |")
print("|---:|" + "---:|" * (len(grow) + 1))
for n, ds in sorted(sizes.items()):
    scale = n * math.log2(n) / 1e9
    cells = [f"{statistics.median(d['seconds'][k] for d in ds) / scale:.1f}" for k in grow]
    total = statistics.median(d["seconds"]["total"] for d in ds) / scale
    print(f"| {n:,} | " + " | ".join(cells) + f" | {total:.1f} |")
ordered = sorted(sizes)
large = [n for n in ordered if n >= 100000]
if len(large) >= 2:
    lo, hi = large[0], large[-1]
    def per(n, k):
        return statistics.median(d["seconds"][k] for d in sizes[n]) / (n * math.log2(n))
    print(f"\ngrowth from {lo:,} to {hi:,}: cost per N·log2 N at {hi:,} over that at {lo:,}\n")
    print("| stage | ratio | verdict |")
    print("|---|---:|---|")
    for k in grow + ["total"]:
        a = per(lo, k)
        b = per(hi, k)
        if a <= 0.0 or statistics.median(d["seconds"][k] for d in sizes[hi]) < 0.05:
            print(f"| {k} | — | too small to measure |")
            continue
        r = b / a
        print(f"| {k} | {r:.2f} | {'faster than N log N' if r > 1.5 else 'within N log N'} |")
EOF
