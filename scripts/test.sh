#!/usr/bin/env bash
# Set up, build, and run the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"

# The test suite again under AddressSanitizer and UndefinedBehaviorSanitizer (tests labelled
# "slow" are left out there). GBSP_SKIP_SANITIZE=1 skips this stage.
if [[ "${GBSP_SKIP_SANITIZE:-0}" != 1 ]]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGBSP_SANITIZE=ON -DGBSP_BUILD_BENCHMARKS=OFF
  cmake --build build-asan -j"$(nproc)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE slow
fi

# The libFuzzer targets (clang), each run briefly from its seeds (docs/fuzzing.md).
# GBSP_FUZZ_SECONDS sets the time per target; GBSP_SKIP_FUZZ=1 skips this stage.
if [[ "${GBSP_SKIP_FUZZ:-0}" != 1 ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGBSP_FUZZ=ON \
    -DGBSP_BUILD_BENCHMARKS=OFF
  cmake --build build-fuzz -j"$(nproc)" --target fuzz_obj fuzz_gbsp
  bash tests/fuzz/run_fuzzers.sh build-fuzz "${GBSP_FUZZ_SECONDS:-30}"
fi
