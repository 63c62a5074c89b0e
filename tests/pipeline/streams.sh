#!/usr/bin/env bash
# Standard streams and names: bspc - --format reads standard input, -o - writes standard
# output, --format for a name without an extension, -MT names the depfile's target, and a
# warning about a place in a file reads FILE:LINE: warning: (the form problem matchers link).
source "$(dirname "$0")/common.sh"
hall="$source/maps/hall.obj"
cd "$work"

"$bspc" "$hall" -o file.gbsp -q
"$bspc" - --format obj -o stdin.gbsp -q <"$hall" || fail "- --format obj: exit $?"
cmp -s file.gbsp stdin.gbsp && pass "standard input gives the file's bytes" || fail "standard input gives other bytes"
"$bspc" "$hall" -o - -q >stdout.gbsp || fail "-o -: exit $?"
cmp -s file.gbsp stdout.gbsp && pass "-o - writes the file's bytes" || fail "-o - writes other bytes"
[[ ! -e ./- ]] || fail "-o - wrote a file named -"
"$bspc" - --format obj -o - -q <"$hall" >pipe.gbsp && cmp -s file.gbsp pipe.gbsp && pass "stdin to stdout" || fail "stdin to stdout"

expect_code 2 "- without --format" -- "$bspc" - -o x.gbsp <"$hall"
grep -q "^bspc: error: reading standard input (-) needs --format" "$work/err" || fail "the message names --format"
expect_code 2 "- without -o" -- "$bspc" - --format obj <"$hall"
grep -q "needs -o FILE" "$work/err" || fail "the message names -o"
expect_code 2 "an unknown --format" -- "$bspc" "$hall" --format stl -o x.gbsp
expect_code 2 "-o - with -MD and no -MF" -- "$bspc" "$hall" -o - -MD
grep -q "needs -MF FILE" "$work/err" || fail "the message names -MF"
expect_code 2 "-o - with -MF and no -MT" -- "$bspc" "$hall" -o - -MF d.d
grep -q "needs -MT TARGET" "$work/err" || fail "the message names -MT"

cp "$hall" noext
expect_code 3 "a name without an extension" -- "$bspc" noext -o x.gbsp
grep -q "noext: the name has no extension.*--format" "$work/err" || fail "the message suggests --format"
"$bspc" noext --format obj -o noext.gbsp -q && cmp -s noext.gbsp file.gbsp && pass "--format obj reads it" ||
  fail "--format obj"

"$bspc" "$hall" -o t.gbsp -MT "all levels" -q
head -1 t.gbsp.d | grep -q '^all\\ levels:' && pass "-MT names the target" || fail "-MT: $(head -1 t.gbsp.d)"
"$bspc" "$hall" -o - -MF s.d -MTstream.gbsp -q >s.gbsp
head -1 s.d | grep -q '^stream.gbsp:' && pass "-MTTARGET with -o -" || fail "-MT with -o -: $(head -1 s.d)"

printf 'o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >open.obj
"$bspc" open.obj -o open.gbsp 2>err || true
grep -q '^open.obj:5: warning: brush "a": brush is not closed' err && pass "FILE:LINE: warning:" ||
  fail "warning form: $(head -1 err)"
printf 'o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' | "$bspc" - --format obj -o open2.gbsp 2>err || true
grep -q '^<stdin>:5: warning:' err && pass "standard input is <stdin> in messages" || fail "stdin name: $(head -1 err)"

# bspinfo --pointfile reads a file no output of the run may replace.
printf '1 2 3\n4 5 6\n' >leak.pts
expect_code 2 "--svg onto the --pointfile" -- "$bspinfo" file.gbsp --svg leak.pts --pointfile leak.pts
grep -q "point file (--pointfile)" "$work/err" || fail "the message names the point file: $(head -1 "$work/err")"
[[ "$(cat leak.pts)" == $'1 2 3\n4 5 6' ]] && pass "the point file is untouched" || fail "the point file was changed"
finish
