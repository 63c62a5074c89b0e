#!/usr/bin/env bash
# The growth table of docs/benchmarks.md ("Growth"): a convex brush of N faces (one chain of N
# nodes) through bspc's leaf contents and portals, bspinfo's statistics (the leaves' volumes:
# the portals again) and bspinfo --verify; CPU seconds (user + system) and peak memory from
# /usr/bin/time. The tree is built with --chooser first (the build of a chain is N² with it and
# worse with the sampled chooser; not what is measured here); the leaves and portals stage
# times (wall clock, so they count other load on the machine) come from --stats-json.
#
# Usage: bench/hostile_growth.sh BUILD_DIR [N...]   (default N: 2000 4000 8000 16000 32000)
#        BSPC=... BSPINFO=... override the tools (to measure another build on the same trees);
#        TIMEOUT=SECONDS stops each command after that long (its figure then reads "> SECONDS").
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
  local limit=()
  [[ -n "${TIMEOUT:-}" ]] && limit=(timeout "$TIMEOUT")
  local code=0
  /usr/bin/time -f "%U %S %M" -o "$work/time" "${limit[@]}" "$@" >"$work/stdout" 2>"$work/stderr" || code=$?
  read -r user system kib < <(tail -1 "$work/time")  # after "Command exited with non-zero status N"
  if [[ $code -eq 124 ]]; then
    printf '>%s ?\n' "$TIMEOUT" >"$out"
  else
    printf '%.2f %.0f\n' "$(echo "$user + $system" | bc)" "$(echo "$kib / 1024" | bc)" >"$out"
  fi
}
echo "| faces N | bspc CPU s | bspc MiB | leaves s | portals s | bspinfo statistics CPU s | bspinfo --verify CPU s | verify MiB | violations |"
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
  echo "| $n | $bspcCpu | $bspcMiB | $leaves | $portals | $statsCpu | $verifyCpu | $verifyMiB | ${violations:-?} |"
done
