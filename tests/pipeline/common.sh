# Shared by the pipeline tests: sourced, not run. Each test gets BSPC BSPINFO SOURCE WORK.
set -euo pipefail
bspc=$1 bspinfo=$2 source=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }
# expect_code CODE DESCRIPTION -- COMMAND...: runs COMMAND (stdout, stderr to $work/out, $work/err)
expect_code() {
  local want=$1 what=$2
  shift 3
  local got=0
  "$@" >"$work/out" 2>"$work/err" || got=$?
  if [[ $got -eq $want ]]; then pass "$what: exit $got"; else fail "$what: exit $got, expected $want; stderr: $(head -c 400 "$work/err")"; fi
}
finish() {
  if [[ $failures -ne 0 ]]; then echo "$failures failure(s)"; exit 1; fi
  echo "all passed"
}
