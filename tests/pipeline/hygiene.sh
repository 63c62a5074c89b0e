#!/usr/bin/env bash
# Output hygiene: requested data on stdout, diagnostics on stderr; --quiet; no escape codes
# unless stderr is a terminal; a progress line on a terminal; NO_COLOR; -v and its sources.
source "$(dirname "$0")/common.sh"
hall="$source/maps/hall.obj"
esc=$'\x1b'

"$bspc" "$hall" -o "$work/h.gbsp" >"$work/out" 2>"$work/err"
[[ ! -s "$work/out" ]] || fail "bspc printed on stdout: $(cat "$work/out")"
grep -q "h.gbsp" "$work/err" || fail "bspc's summary goes to stderr"
"$bspc" "$hall" -o "$work/h.gbsp" -q >"$work/out" 2>"$work/err"
[[ ! -s "$work/out" && ! -s "$work/err" ]] || fail "--quiet: nothing printed on success"
"$bspinfo" "$work/h.gbsp" >"$work/out" 2>"$work/err"
grep -q "^output fragments" "$work/out" || fail "bspinfo statistics go to stdout"
[[ ! -s "$work/err" ]] || fail "bspinfo printed on stderr: $(cat "$work/err")"
"$bspinfo" "$work/h.gbsp" --svg "$work/h.svg" >"$work/out" 2>"$work/err"
[[ ! -s "$work/out" ]] || fail "bspinfo --svg alone prints nothing on stdout"
grep -q "wrote .*h.svg" "$work/err" || fail "bspinfo reports the written file on stderr"

# Not a terminal: no escape codes even with the progress delay at zero, even with warnings.
printf 'o box\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 1 1 2\n' >"$work/warn.obj"
GBSP_PROGRESS_DELAY=0 "$bspc" "$work/warn.obj" -o "$work/w.gbsp" 2>"$work/err" || true
grep -q "warning" "$work/err" || fail "warn.obj gives a warning (test premise)"
grep -q "$esc" "$work/err" && fail "escape codes on stderr when it is not a terminal"
grep -q $'\r' "$work/err" && fail "carriage returns on stderr when it is not a terminal"

# A terminal (script(1) gives the tool a pseudo-terminal).
if command -v script >/dev/null && script -qec true /dev/null >/dev/null 2>&1; then
  on_tty() { script -qec "$1" /dev/null </dev/null >"$work/tty" 2>&1 || true; }
  on_tty "env GBSP_PROGRESS_DELAY=0 '$bspc' '$hall' -o '$work/t.gbsp'"
  # A spinner while a stage's fraction is unknown, a bar with a percentage once it is known.
  progress=$'\r'"$esc\\[Kbspc: ([-|/\\] (reading|merging|preparing|building)|[a-z ]+ \\[[#-]+\\] +[0-9]+%)"
  grep -qE "$progress" "$work/tty" || fail "no progress line on a terminal: $(cat -v "$work/tty" | head -3)"
  on_tty "env GBSP_PROGRESS_DELAY=0 '$bspc' '$hall' -o '$work/t.gbsp' -q"
  grep -qE "$progress" "$work/tty" && fail "--quiet: no progress line"
  on_tty "'$bspc' '$hall' -o '$work/t.gbsp'"
  grep -qE "$progress" "$work/tty" && fail "progress line for work shorter than a second"
  on_tty "env -u NO_COLOR '$bspc' '$work/warn.obj' -o '$work/t2.gbsp'"
  grep -q "$esc\[1;35mwarning" "$work/tty" || fail "warnings are coloured on a terminal: $(cat -v "$work/tty" | head -3)"
  on_tty "env NO_COLOR=1 '$bspc' '$work/warn.obj' -o '$work/t2.gbsp'"
  grep -q "warning" "$work/tty" || fail "the warning is printed with NO_COLOR"
  grep -q "$esc\[1;3" "$work/tty" && fail "NO_COLOR=1: no colour"
  pass "terminal behaviour"
else
  echo "note: script(1) unavailable; terminal cases skipped"
fi

# -v: effective options and their sources.
GBSP_CHOOSER=first "$bspc" "$hall" -o "$work/v.gbsp" -q -v --split-weight 2 2>"$work/err"
grep -qE '^  --chooser +first +environment \(GBSP_CHOOSER\)$' "$work/err" || fail "-v: chooser from the environment: $(cat "$work/err")"
grep -qE '^  --split-weight +2 +command line$' "$work/err" || fail "-v: split weight from the command line"
grep -qE '^  --balance-weight +1 +default$' "$work/err" || fail "-v: balance weight default"
grep -qE '^  input +.*hall.obj +command line$' "$work/err" || fail "-v: input"
GBSP_CHOOSER=first "$bspc" "$hall" -o "$work/v2.gbsp" -q -v --chooser exhaustive 2>"$work/err"
grep -qE '^  --chooser +exhaustive +command line$' "$work/err" || fail "-v: the command line wins over the environment"
"$bspc" "$hall" -o "$work/v3.gbsp" -q --chooser first
cmp -s "$work/v.gbsp" "$work/v3.gbsp" || true  # split weights differ; compare the chooser alone:
GBSP_CHOOSER=first "$bspc" "$hall" -o "$work/v4.gbsp" -q
cmp -s "$work/v4.gbsp" "$work/v3.gbsp" || fail "GBSP_CHOOSER=first acts like --chooser first"
GBSP_CHOOSER=bogus "$bspc" "$hall" -o "$work/v5.gbsp" -q 2>/dev/null && fail "a bad environment value is an error"
finish
