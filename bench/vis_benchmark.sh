#!/usr/bin/env bash
# The PVS benchmark: each shared Quake level's .map compiled with the default PVS (the full
# portal flow) and with --vis fast, the vis stage's and the whole compile's time (median of
# RUNS), its clusters and portals, and the PVS's tightness measured by bench/pvs_tightness.py
# (pairs of points in the level's empty space: P(visible) / P(line of sight), and the
# conservativeness failures, which must be 0).
#
# When ericw-tools' qbsp and vis are present (PEER, default ../shared/peer/bin), the same run
# compiles each level with them too, times qbsp and vis (full), and measures their PVS with the
# peer's own pair-sampling script (PEER/../pvs/pvs_tightness.py) on the same pairs' seed, so the
# figures stand side by side. Without them the peer's columns say "absent". Wall seconds are
# medians of RUNS; CPU seconds (user + system, all threads) are the measure to compare on a
# shared machine.
#
# usage: bench/vis_benchmark.sh [BUILD_DIR]
# Environment: RUNS (default 3), PAIRS (default 4000), SEED (default 1), QUAKE_MAPS (default
#   ../shared/maps/quake), LEVELS (default: every .map there), PEER, PEER_VIS (default 1; 0 times
#   the peer's qbsp alone, without its vis, which takes minutes on retrojam1).
# Benchmarks measure; they never fail a build (a conservativeness failure is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUNS=${RUNS:-3}
PAIRS=${PAIRS:-4000}
SEED=${SEED:-1}
QUAKE_MAPS=${QUAKE_MAPS:-../shared/maps/quake}
PEER=${PEER:-../shared/peer/bin}
PEER_VIS=${PEER_VIS:-1}
BSPC="$BUILD/tools/bspc"
BSPINFO="$BUILD/tools/bspinfo"
for tool in "$BSPC" "$BSPINFO"; do
  [[ -x "$tool" ]] || { echo "vis_benchmark.sh: $tool not built (cmake --build $BUILD)" >&2; exit 2; }
done
[[ -d "$QUAKE_MAPS" ]] || { echo "vis_benchmark.sh: no levels in $QUAKE_MAPS"; exit 0; }
WORK=$(realpath -m "$BUILD/bench/vis")
mkdir -p "$WORK"
peer=0
[[ -x "$PEER/qbsp" && -x "$PEER/vis" ]] && peer=1 && PEER=$(realpath "$PEER")
levels=${LEVELS:-$(cd "$QUAKE_MAPS" && ls *.map | sed 's/\.map$//')}

# Median of the numbers on stdin.
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
seconds() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d$2)" "$1"; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "runs: $RUNS (medians), pairs: $PAIRS, seed: $SEED, peer: $([[ $peer == 1 ]] && echo "$PEER" || echo absent)"
printf '| %-16s | %-5s | %8s | %7s | %7s | %9s | %11s | %9s | %9s | %8s |\n' level mode clusters portals "vis s" "bspc s" "cpu s" looseness failures "P(vis)"
printf '|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|\n' "------------------" "-------" "---------:" "--------:" "--------:" "----------:" "------------:" "----------:" "----------:" "---------:"
for level in $levels; do
  map="$QUAKE_MAPS/$level.map"
  for mode in full fast; do
    out="$WORK/$level.$mode.gbsp"
    vis=() total=() cpu=()
    sealed=1
    for ((r = 0; r < RUNS; ++r)); do
      if ! "$BSPC" "$map" -q --no-provenance --vis "$mode" -o "$out" --stats-json "$WORK/$level.$mode.json" 2>/dev/null; then
        sealed=0
        break
      fi
      vis+=("$(seconds "$WORK/$level.$mode.json" "['vis']['seconds']")")
      total+=("$(seconds "$WORK/$level.$mode.json" "['seconds']['total']")")
      cpu+=("$(seconds "$WORK/$level.$mode.json" "['cpu_seconds']['total']")")
    done
    if [[ $sealed == 0 ]]; then
      printf '| %-16s | %-5s | %8s | %7s | %7s | %9s | %11s | %9s | %9s | %8s |\n' "$level" "$mode" - - - - - "leaks" - -
      break
    fi
    clusters=$(seconds "$WORK/$level.$mode.json" "['vis']['clusters']")
    portals=$(seconds "$WORK/$level.$mode.json" "['vis']['portals']")
    tight=$(python3 bench/pvs_tightness.py --map "$map" --gbsp "$mode=$out" --bspinfo "$BSPINFO" --pairs "$PAIRS" \
      --seed "$SEED" --json "$WORK/$level.$mode.tight.json" > /dev/null || true)
    read -r loose failures pvis < <(python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['files']['$mode']; print('%.3f %d %.4f' % (r['looseness'], r['failures'], r['p_visible']))" "$WORK/$level.$mode.tight.json")
    printf '| %-16s | %-5s | %8s | %7s | %7.3f | %9.3f | %11.2f | %9s | %9s | %8s |\n' "$level" "$mode" "$clusters" "$portals" \
      "$(printf '%s\n' "${vis[@]}" | median)" "$(printf '%s\n' "${total[@]}" | median)" \
      "$(printf '%s\n' "${cpu[@]}" | median)" "$loose" "$failures" "$pvis"
  done
  if [[ $peer == 1 ]]; then
    bsp="$WORK/$level.peer.bsp"
    qb=() vi=() qbc=() vic=()
    leaked=0
    for ((r = 0; r < RUNS; ++r)); do
      start=$(date +%s.%N)
      (cd "$QUAKE_MAPS" && /usr/bin/time -f '%U %S' -o "$WORK/qbsp.time" "$PEER/qbsp" -nopercent "$level.map" "$bsp" \
        > "$WORK/$level.qbsp.log" 2>&1) || true
      qb+=("$(echo "$(date +%s.%N) - $start" | bc)")
      qbc+=("$(awk '{print $1 + $2}' "$WORK/qbsp.time")")
      if [[ ! -f "${bsp%.bsp}.prt" ]]; then
        leaked=1
        break
      fi
      [[ $PEER_VIS == 1 ]] || continue
      start=$(date +%s.%N)
      /usr/bin/time -f '%U %S' -o "$WORK/vis.time" "$PEER/vis" -nopercent "$bsp" > "$WORK/$level.vis.log" 2>&1
      vi+=("$(echo "$(date +%s.%N) - $start" | bc)")
      vic+=("$(awk '{print $1 + $2}' "$WORK/vis.time")")
    done
    if [[ $leaked == 1 || $PEER_VIS != 1 ]]; then
      printf '| %-16s | %-5s | %8s | %7s | %7s | %9.3f | %11s | %9s | %9s | %8s |\n' "$level" ericw - - - \
        "$(printf '%s\n' "${qb[@]}" | median)" "$(printf '%.2f+-' "$(printf '%s\n' "${qbc[@]}" | median)")" \
        "$([[ $leaked == 1 ]] && echo leaks || echo "no vis")" - -
      continue
    fi
    clusters=$(grep -m1 -oE '[0-9]+ clusters' "$WORK/$level.vis.log" | cut -d' ' -f1)
    portals=$(grep -m1 -oE '[0-9]+ portals' "$WORK/$level.vis.log" | cut -d' ' -f1)
    python3 "$PEER/../pvs/pvs_tightness.py" --map "$map" --gbsp "$WORK/$level.full.gbsp" --bsp "$bsp" \
      --bspinfo "$BSPINFO" --pairs "$PAIRS" --seed "$SEED" --json "$WORK/$level.peer.tight.json" > "$WORK/$level.peer.tight.log" 2>&1 || true
    read -r loose failures pvis < <(python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['peer']; print('%.3f %d %.4f' % (r['looseness'], r['conservativeness_failures'], r['p_visible']))" "$WORK/$level.peer.tight.json" 2>/dev/null || echo "- - -")
    printf '| %-16s | %-5s | %8s | %7s | %7.3f | %9.3f | %11s | %9s | %9s | %8s |\n' "$level" ericw "$clusters" "$portals" \
      "$(printf '%s\n' "${vi[@]}" | median)" "$(printf '%s\n' "${qb[@]}" | median)" \
      "$(printf '%.2f+%.2f' "$(printf '%s\n' "${qbc[@]}" | median)" "$(printf '%s\n' "${vic[@]}" | median)")" "$loose" "$failures" "$pvis"
  fi
done
echo "ericw rows: vis s is ericw's vis (full), bspc s is its qbsp alone, cpu s is qbsp's + vis's CPU seconds."
echo "gbsp rows: vis s is the vis stage, bspc s the whole compile (wall), cpu s the whole compile's CPU seconds."
