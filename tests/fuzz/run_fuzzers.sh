#!/usr/bin/env bash
# Runs each libFuzzer target for a while from its seed corpus and the bad-input files of its
# format (docs/fuzzing.md). New inputs
# go to a temporary corpus, never into the source tree; a crash leaves its input in
# CRASH_DIR (default: a temporary folder, printed) and fails the run.
#
# Usage: run_fuzzers.sh BUILD_DIR SECONDS [CRASH_DIR]
set -uo pipefail
build=$1 seconds=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
crashes=${3:-$work/crashes}
mkdir -p "$crashes"
status=0
for target in obj gbsp map map_values query; do
  corpus="$work/corpus_$target"
  mkdir -p "$corpus"
  cp "$here/corpus/$target"/* "$corpus"/
  [[ -d "$here/crashes/$target" ]] && cp "$here/crashes/$target"/* "$corpus"/ 2>/dev/null
  # The bad-input corpus of the same format is a good start too.
  [[ -d "$here/../bad/$target" ]] && cp "$here/../bad/$target"/* "$corpus"/ 2>/dev/null
  dict=()
  [[ -f "$here/$target.dict" ]] && dict=(-dict="$here/$target.dict")
  echo "fuzz_$target: ${seconds}s from $(ls "$corpus" | wc -l) seeds"
  if ! "$build/tests/fuzz/fuzz_$target" "${dict[@]}" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$crashes/${target}-" "$corpus" \
      >"$work/fuzz_$target.log" 2>&1; then
    echo "fuzz_$target FAILED; the input is in $crashes:" >&2
    grep -E "ERROR|SUMMARY|==[0-9]+==|Test unit written" "$work/fuzz_$target.log" | head -20 >&2
    status=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE" "$work/fuzz_$target.log" | sed "s/^/  /"
  echo "  corpus grew to $(ls "$corpus" | wc -l) inputs"
done
if [[ $status -eq 0 ]]; then rm -rf "$work"; fi
exit $status
