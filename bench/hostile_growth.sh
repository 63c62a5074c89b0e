#!/usr/bin/env bash
# The growth table of docs/benchmarks.md ("Growth"): a convex brush of N faces (one chain of N
# nodes) through bspc's leaf contents and portals, bspinfo's statistics (the leaves' volumes:
# the portals again) and bspinfo --verify; CPU seconds (user + system) and peak memory from
# /usr/bin/time. The tree is built with --chooser first (the build of a chain is N² with it and
# worse with the sampled chooser; not what is measured here); the stage times come from
# --stats-json.
#
# Usage: bench/hostile_growth.sh BUILD_DIR [N...]   (default N: 2000 4000 8000 16000 32000)
#        BSPC=... BSPINFO=... override the tools (to measure another build on the same trees).
set -euo pipefail
build=$1
shift
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(2000 4000 8000 16000 32000)
bspc=${BSPC:-$build/tools/bspc}
bspinfo=${BSPINFO:-$build/tools/bspinfo}
make_hostile=$build/tests/hostile/make_hostile
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cpu() {  # cpu OUT -- COMMAND...: CPU seconds and peak MiB of COMMAND into OUT
  local out=$1
  shift 2
  /usr/bin/time -f "%U %S %M" -o "$work/time" "$@" >"$work/stdout" 2>"$work/stderr" || true
  read -r user system kib <"$work/time"
  printf '%.2f %.0f' "$(echo "$user + $system" | bc)" "$(echo "$kib / 1024" | bc)" >"$out"
}
echo "| faces N | bspc leaves s | bspc portals s | bspc CPU s | bspc MiB | bspinfo statistics CPU s | bspinfo --verify CPU s | verify MiB | violations |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for n in "${sizes[@]}"; do
  "$make_hostile" convex "$n" "$work/c.obj"
  cpu "$work/bspc" -- "$bspc" "$work/c.obj" -o "$work/c.gbsp" --chooser first --threads 1 -q --stats-json "$work/c.json"
  read -r bspcCpu bspcMiB <"$work/bspc"
  leaves=$(python3 -c "import json; print('%.2f' % json.load(open('$work/c.json'))['seconds']['leaves'])")
  portals=$(python3 -c "import json; print('%.2f' % json.load(open('$work/c.json'))['seconds']['portals'])")
  cpu "$work/stats" -- "$bspinfo" "$work/c.gbsp" --json
  read -r statsCpu statsMiB <"$work/stats"
  cpu "$work/verify" -- "$bspinfo" "$work/c.gbsp" --verify
  read -r verifyCpu verifyMiB <"$work/verify"
  violations=$(cat "$work/stdout" "$work/stderr" | sed -n 's/^exact oracle, epsilon [^:]*: \([0-9]*\) violations.*/\1/p' | head -1)
  echo "| $n | $leaves | $portals | $bspcCpu | $bspcMiB | $statsCpu | $verifyCpu | $verifyMiB | ${violations:-?} |"
done
