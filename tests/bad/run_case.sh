#!/usr/bin/env bash
# Runs one case of tests/bad/cases.tsv (the line given by number) and checks what it must
# produce: the exit code, the stderr fragment, that every diagnostic names the case file, and
# for bspc that a failing run creates no output, leaves a pre-existing output byte for byte
# untouched and leaves no temporary file behind; a successful bspc run with warnings is run
# again with --werror and must then fail with exit 3 and write nothing. See tests/bad/README.md.
#
# Usage: run_case.sh BSPC BSPINFO CASES_TSV LINE_NUMBER
set -uo pipefail

bspc=$1 bspinfo=$2 cases=$3 number=$4
casedir=$(cd "$(dirname "$cases")" && pwd)
line=$(sed -n "${number}p" "$cases")
# Split on tabs keeping empty fields (a tab is whitespace to read, \x1f is not).
IFS=$'\x1f' read -r file tool extra expected fragment <<<"${line//$'\t'/$'\x1f'}"
[[ "$extra" == "-" ]] && extra=""
[[ "$fragment" == "-" ]] && fragment=""

failures=0
fail() { echo "FAIL [$file]: $*" >&2; failures=$((failures + 1)); }

[[ -f "$casedir/$file" ]] || { echo "FAIL: case file $casedir/$file does not exist" >&2; exit 1; }
case "$tool" in
  bspc) program=$bspc ;;
  bspinfo) program=$bspinfo ;;
  *) echo "FAIL: line $number: unknown tool '$tool'" >&2; exit 1 ;;
esac
[[ "$expected" =~ ^[0-9]+$ ]] || { echo "FAIL: line $number: expected exit code '$expected' is not a number" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out="$work/out/map.gbsp"
mkdir -p "$work/out"

# The arguments: the case file (relative to tests/bad, so messages name it as written here),
# then the extra arguments with {out} replaced; bspc gets "-o {out}" when they do not name it.
build_args() {
  args=("$file")
  local word
  read -r -a words <<<"$extra"
  for word in "${words[@]}"; do args+=("${word//\{out\}/$out}"); done
  if [[ "$tool" == bspc && "$extra" != *"{out}"* ]]; then args+=(-o "$out"); fi
}

# run EXTRA_FLAG...: runs the tool from tests/bad; sets code and fills $work/stderr.
run() {
  build_args
  (cd "$casedir" && "$program" "${args[@]}" "$@" >"$work/stdout" 2>"$work/stderr")
  code=$?
}

# Every warning line names the case file; a failure names it at least once.
check_names_file() {
  local label=$1
  if grep -E "^$tool: warning:" "$work/stderr" | grep -v -F -q "$file"; then
    fail "$label: a warning does not name the file: $(grep -E "^$tool: warning:" "$work/stderr" | grep -v -F "$file" | head -1)"
  fi
  if [[ $code -ne 0 ]] && ! grep -F -q "$file" "$work/stderr"; then
    fail "$label: the error message does not name the file"
  fi
}

# Only the expected files are left in the output folder (no temporary file).
check_no_leftovers() {
  local label=$1 allowed=$2 listing
  listing=$(cd "$work/out" && ls -A)
  if [[ "$listing" != "$allowed" ]]; then
    fail "$label: the output folder holds '$listing', expected '${allowed:-nothing}'"
  fi
}

show() {
  echo "--- stderr ($tool exit $code) ---" >&2
  head -20 "$work/stderr" >&2
}

# 1. Fresh run: exit code, message, file named, outputs.
run
[[ "$code" -eq "$expected" ]] || fail "exit code $code, expected $expected"
if [[ -n "$fragment" ]] && ! grep -F -q -- "$fragment" "$work/stderr"; then
  fail "stderr lacks the fragment '$fragment'"
fi
check_names_file "fresh run"
if [[ "$tool" == bspc ]]; then
  if [[ "$expected" -ne 0 ]]; then
    check_no_leftovers "fresh run" ""
  else
    [[ -s "$out" ]] || fail "a successful run wrote no output"
    check_no_leftovers "fresh run" "map.gbsp"
  fi
fi
[[ $failures -eq 0 ]] || { show; exit 1; }

if [[ "$tool" == bspc ]]; then
  # 2. A pre-existing output: left byte for byte untouched by a failing run.
  if [[ "$expected" -ne 0 ]]; then
    printf 'previous output: must survive a failed run\n' >"$out"
    cp "$out" "$work/before"
    run
    [[ "$code" -eq "$expected" ]] || fail "with an existing output: exit code $code, expected $expected"
    cmp -s "$out" "$work/before" || fail "a failed run changed the existing output file"
    check_no_leftovers "existing output" "map.gbsp"
  # 3. Warnings with --werror: exit 3, the existing output untouched, nothing else written.
  elif grep -q ": warning: " "$work/stderr"; then
    printf 'previous output: must survive --werror\n' >"$out"
    cp "$out" "$work/before"
    run --werror
    [[ "$code" -eq 3 ]] || fail "with --werror: exit code $code, expected 3"
    grep -q "treated as errors" "$work/stderr" || fail "with --werror: no message that warnings were treated as errors"
    cmp -s "$out" "$work/before" || fail "with --werror: the existing output file was changed"
    check_no_leftovers "--werror" "map.gbsp"
  fi
fi
[[ $failures -eq 0 ]] || { show; exit 1; }
echo "ok [$file] $tool exit $code"
