#!/usr/bin/env bash
# Set up, build, and run the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" 2>&1 | tee build/ctest-summary.log

# The core library, the readers and the .gbsp decoder again under AddressSanitizer and
# UndefinedBehaviorSanitizer: the unit tests, the input-repair tests and the fuzz targets'
# replay over their seeds and past crashes. (The oracle, glTF and pipeline suites are left to
# the Release run: building CGAL and tinygltf twice would double CI time.)
# GBSP_SKIP_SANITIZE=1 skips this stage.
if [[ "${GBSP_SKIP_SANITIZE:-0}" != 1 ]]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGBSP_SANITIZE=ON -DGBSP_BUILD_BENCHMARKS=OFF
  cmake --build build-asan -j"$(nproc)" --target gbsp_unit_tests gbsp_robust_input_tests fuzz_obj_replay fuzz_gbsp_replay fuzz_map_replay fuzz_map_values_replay fuzz_query_replay
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  build-asan/tests/gbsp_unit_tests --gtest_brief=1
  build-asan/tests/robust_input/gbsp_robust_input_tests --gtest_brief=1
  build-asan/tests/fuzz/fuzz_obj_replay tests/fuzz/corpus/obj $(ls -d tests/fuzz/crashes/obj 2>/dev/null)
  build-asan/tests/fuzz/fuzz_gbsp_replay tests/fuzz/corpus/gbsp $(ls -d tests/fuzz/crashes/gbsp 2>/dev/null)
  build-asan/tests/fuzz/fuzz_map_replay tests/fuzz/corpus/map tests/bad/map
  build-asan/tests/fuzz/fuzz_map_values_replay tests/fuzz/corpus/map_values
  build-asan/tests/fuzz/fuzz_query_replay tests/fuzz/corpus/query $(ls -d tests/fuzz/crashes/query 2>/dev/null)
  unset ASAN_OPTIONS UBSAN_OPTIONS
fi

# The libFuzzer targets (clang), each run briefly from its seeds (docs/fuzzing.md).
# GBSP_FUZZ_SECONDS sets the time per target; GBSP_SKIP_FUZZ=1 skips this stage.
if [[ "${GBSP_SKIP_FUZZ:-0}" != 1 ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGBSP_FUZZ=ON \
    -DGBSP_BUILD_BENCHMARKS=OFF
  cmake --build build-fuzz -j"$(nproc)" --target fuzz_obj fuzz_gbsp fuzz_map fuzz_map_values fuzz_query
  bash tests/fuzz/run_fuzzers.sh build-fuzz "${GBSP_FUZZ_SECONDS:-30}"
fi

# The suite's totals once more, last, for whoever reads only the end of the log.
if summary=$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' build/ctest-summary.log | tail -n 1); then
  total=$(sed -E 's/.* out of ([0-9]+).*/\1/' <<<"$summary")
  failed=$(sed -E 's/.*passed, ([0-9]+) tests? failed.*/\1/' <<<"$summary")
  echo "ctest: $((total - failed)) passed, $failed failed"
fi
