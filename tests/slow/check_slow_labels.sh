#!/usr/bin/env bash
# Every name in slow_tests.cmake is a test of this build and carries the `slow` label (a
# misspelt name would leave a slow test in the fast loop without a word). Names of optional
# parts (bench/ off, no Python for the browser, the shared Quake levels absent) may be missing
# when that part has no test at all in this build.
# usage: check_slow_labels.sh CTEST BUILD_DIR SLOW_TESTS_CMAKE QUAKE_MAPS
set -euo pipefail
ctest=$1 build=$2 list=$3 quake=$4

listed=$(sed -n '/^set(GBSP_SLOW_TESTS/,/)/p' "$list" | sed -e 's/#.*//' -e 's/set(GBSP_SLOW_TESTS//' -e 's/)//' |
  tr -s ' \t' '\n' | sed '/^$/d' | sort -u)
all=$("$ctest" --test-dir "$build" -N | sed -n 's/^ *Test *#[0-9]*: //p' | sort -u)
slow=$("$ctest" --test-dir "$build" -N -L '^slow$' | sed -n 's/^ *Test *#[0-9]*: //p' | sort -u)

failures=0
while read -r name; do
  grep -qxF "$name" <<<"$slow" && continue
  if grep -qxF "$name" <<<"$all"; then
    echo "slow_labels: FAIL: $name is a test but has no slow label"
    failures=$((failures + 1))
    continue
  fi
  case $name in
    bench.*) optional=bench. ;;
    browser.viewer_*) optional=browser.viewer_ ;;
    quake.verify.*) [[ -d $quake ]] || continue; optional=quake.verify. ;;
    *) optional= ;;
  esac
  if [[ -n $optional ]] && ! grep -q "^${optional//./\\.}" <<<"$all"; then continue; fi
  echo "slow_labels: FAIL: $name is listed in $list but is no test of this build"
  failures=$((failures + 1))
done <<<"$listed"

echo "slow_labels: $(wc -l <<<"$listed") listed, $(grep -c . <<<"$slow" || true) labelled slow, $failures failure(s)"
[[ $failures -eq 0 ]]
