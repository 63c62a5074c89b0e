#!/usr/bin/env bash
# Output is written atomically (lib/io/file_io.h): whatever makes a bspc run fail or stop,
# an existing output file is either left byte for byte as it was or replaced whole by the
# complete new file, and no temporary file is left beside it.
#
# Usage: atomic_output_test.sh BSPC SOURCE_DIR [QUAKE_MAPS_DIR]
set -uo pipefail
bspc=$1 source=$2 quake=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
good="$source/maps/hall.obj"

# Only the listed names are in the folder (no map.gbsp.tmp.* and the like).
expect_listing() {
  local dir=$1 expected=$2 label=$3 listing
  listing=$(cd "$dir" && ls -A | tr '\n' ' ' | sed 's/ $//')
  [[ "$listing" == "$expected" ]] || fail "$label: folder holds '$listing', expected '$expected'"
}

# 1. Bad input: an existing map.gbsp survives, nothing else appears.
mkdir -p "$work/a"
printf 'v 0 0 0\nf 1 2 3\n' >"$work/a/bad.obj"
printf 'the old map\n' >"$work/a/map.gbsp"
cp "$work/a/map.gbsp" "$work/old"
"$bspc" "$work/a/bad.obj" -o "$work/a/map.gbsp" 2>"$work/err"
code=$?
[[ $code -eq 3 ]] || fail "bad input: exit $code, expected 3"
cmp -s "$work/a/map.gbsp" "$work/old" || fail "bad input: the existing map.gbsp was changed"
expect_listing "$work/a" "bad.obj map.gbsp" "bad input"

# 2. The output's folder does not exist: I/O error (exit 5), nothing created anywhere.
"$bspc" "$good" -o "$work/a/missing/map.gbsp" 2>"$work/err"
code=$?
[[ $code -eq 5 ]] || fail "missing folder: exit $code, expected 5"
grep -q "$work/a/missing/map.gbsp" "$work/err" || fail "missing folder: the message does not name the output"
expect_listing "$work/a" "bad.obj map.gbsp" "missing folder"

# 3. The output path is a folder: rename fails (exit 5); the folder and its content stay,
#    and the temporary file is removed again.
mkdir -p "$work/b/map.gbsp"
printf 'keep me\n' >"$work/b/map.gbsp/inside"
"$bspc" "$good" -o "$work/b/map.gbsp" 2>"$work/err"
code=$?
[[ $code -eq 5 ]] || fail "output is a folder: exit $code, expected 5"
expect_listing "$work/b" "map.gbsp" "output is a folder"
expect_listing "$work/b/map.gbsp" "inside" "output is a folder (content)"

# 4. Success replaces the old file whole, with nothing left beside it; the same run twice
#    gives the same bytes.
mkdir -p "$work/c"
printf 'the old map\n' >"$work/c/map.gbsp"
"$bspc" "$good" -o "$work/c/map.gbsp" -q 2>"$work/err" || fail "good input: exit $?"
cmp -s "$work/c/map.gbsp" "$work/old" && fail "good input: the old file was not replaced"
cp "$work/c/map.gbsp" "$work/new"
expect_listing "$work/c" "map.gbsp" "good input"
"$bspc" "$good" -o "$work/c/map.gbsp" -q 2>"$work/err" || fail "good input (again): exit $?"
cmp -s "$work/c/map.gbsp" "$work/new" || fail "good input: two runs gave different bytes"

# 5. Interrupted by SIGTERM or SIGINT at several moments of a longer compile: the old file
#    is intact or the new one complete, never anything else, and no temporary file remains.
#    All threads: writeFileAtomically defers the signals process-wide while the temporary
#    file exists, whichever thread they reach.
big="$good"
for candidate in "$quake/qbspfeatures.obj" "$quake/q1_mountain.obj"; do
  [[ -f "$candidate" ]] && big=$candidate
done
mkdir -p "$work/d"
"$bspc" "$big" -o "$work/complete.gbsp" -q 2>/dev/null
for delay in 0.01 0.05 0.1 0.2 0.4; do
  for signal in TERM INT; do
    printf 'the old map\n' >"$work/d/map.gbsp"
    "$bspc" "$big" -o "$work/d/map.gbsp" -q 2>/dev/null &
    pid=$!
    sleep "$delay"
    kill -s "$signal" "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    if ! cmp -s "$work/d/map.gbsp" "$work/old" && ! cmp -s "$work/d/map.gbsp" "$work/complete.gbsp"; then
      fail "SIG$signal after ${delay}s: map.gbsp is neither the old file nor the complete new one"
    fi
    expect_listing "$work/d" "map.gbsp" "SIG$signal after ${delay}s"
    rm -f "$work/d"/map.gbsp.tmp.*
  done
done

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "atomic output: all checks passed (interrupted runs compiled $(basename "$big"))"
