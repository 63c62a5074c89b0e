#!/usr/bin/env bash
# Hostile and careless use of the tools (docs/exit-codes.md, "Files" and "Limits"): query lines
# of form feeds and carriage returns, "model N" alone, a FIFO or a device as the query file, a
# line without end; a leak along 39 million units; the point file committed with the other
# outputs or not at all; output folders checked before any work; high-bit entity values.
# Usage: hostile_cli.sh BSPC BSPINFO SOURCE WORK MAKE_HOSTILE
source "$(dirname "$0")/../pipeline/common.sh"
make_hostile=$5
cd "$work"

# --- queries -------------------------------------------------------------------------------
"$bspc" "$source/maps/hall.obj" -q -o hall.gbsp
# Blank lines of form feeds, vertical tabs and carriage returns (a CR CR LF line end among them)
# once read a token that was not there (exit 139).
printf 'point 0 0 1\r\r\n\f\n\v\r\n \f \t\r\npoint 0 0 -0.5\n' >blank.txt
expect_code 0 "blank lines of any blank" -- "$bspinfo" hall.gbsp --query blank.txt
[[ $(wc -l <"$work/out") -eq 2 ]] && pass "two answers" || fail "answers: $(cat "$work/out")"
# "model 0" alone once read the query's name from the words it had just dropped.
printf 'point 0 0 1\nmodel 0\n' >model.txt
expect_code 2 "'model 0' alone" -- "$bspinfo" hall.gbsp --query model.txt
grep -q "model.txt:2: 'model N' names the model a query asks; it follows a query" "$work/err" &&
  pass "says what 'model N' is for" || fail "message: $(cat "$work/err")"
[[ $(wc -l <"$work/out") -eq 1 ]] && pass "the answer before it is printed" || fail "stdout: $(cat "$work/out")"
# A FIFO without a writer once blocked for ever; /dev/zero grew a line to gigabytes.
mkfifo queries.fifo
expect_code 5 "a FIFO as the query file" -- timeout 20 "$bspinfo" hall.gbsp --query queries.fifo
grep -q "queries.fifo: the query file is a FIFO (named pipe), not a regular file" "$work/err" &&
  pass "names what it is" || fail "message: $(cat "$work/err")"
expect_code 5 "/dev/zero as the query file" -- timeout 20 "$bspinfo" hall.gbsp --query /dev/zero
grep -q "is a character device, not a regular file" "$work/err" && pass "a device refused" || fail "message: $(cat "$work/err")"
# A line longer than 64 KiB (from a pipe, which --query - reads): refused at that line.
expect_code 2 "a line of 100,000 spaces on standard input" -- \
  sh -c "{ echo 'point 0 0 1'; head -c 100000 /dev/zero | tr '\\0' ' '; } | timeout 20 \"$bspinfo\" hall.gbsp --query -"
grep -q "standard input:2: the line is longer than 65536 bytes (the limit for a query line)" "$work/err" &&
  pass "the limit named" || fail "message: $(cat "$work/err")"
# Coordinates out to ±1e308: numbers, a clear start, the walls hit (once "fraction":null).
printf 'trace -1e308 0 1 1e308 0 1\nbox -1 -1 -1 1 1 1 0 -1e308 1 0 1e308 1\n' >huge.txt
expect_code 0 "traces out to 1e308" -- "$bspinfo" hall.gbsp --query huge.txt
if grep -q null "$work/out"; then fail "a null in: $(cat "$work/out")"; else pass "no null"; fi
[[ $(grep -c '"hit":true,.*"start_solid":false' "$work/out") -eq 2 ]] && pass "both hit a wall from a clear start" ||
  fail "answers: $(cat "$work/out")"

# A point file (--pointfile) beyond the coordinate limit: refused, so no infinity reaches glTF.
printf '0 0 0\n1e300 0 0\n' >far.pts
expect_code 3 "a point file out to 1e300" -- "$bspinfo" hall.gbsp --export-gltf far.glb --pointfile far.pts
grep -q "far.pts:2: the point \"1e300 0 0\" lies beyond ±1e+30 (the coordinate limit)" "$work/err" &&
  pass "names the point" || fail "message: $(cat "$work/err")"

# --- leaks and the point file --------------------------------------------------------------
"$make_hostile" corridor 40 1000000 corridor.map
expect_code 6 "a corridor of 40 legs of a million units leaks" -- "$bspc" corridor.map -o corridor.gbsp
lines=$(wc -l <corridor.pts)
[[ $lines -le 4096 && $lines -gt 1000 ]] && pass "the point file has $lines points" || fail "$lines points"
grep -q "the path, 3[0-9]\{7\}\.[0-9] units long, is in corridor.pts" "$work/err" && pass "the message states the length" ||
  fail "message: $(cat "$work/err")"
[[ "$(head -1 corridor.pts)" == "32 32 32" ]] && pass "from the player start" || fail "first point $(head -1 corridor.pts)"
[[ $(stat -c %s corridor.pts) -lt 300000 ]] && pass "$(stat -c %s corridor.pts) bytes" || fail "$(stat -c %s corridor.pts) bytes"

"$make_hostile" corridor 2 256 leak.map
# -o -: the point file is named after the input without its extension (once leak.map.pts).
expect_code 6 "-o - on a leak" -- sh -c "\"$bspc\" leak.map -o - >stream.gbsp"
[[ -f leak.pts && ! -e leak.map.pts ]] && pass "leak.pts beside the input" || fail "$(ls)"
# -o - where the point file cannot be written: the leak is still reported, then the I/O error.
rm leak.pts && mkdir leak.pts
expect_code 5 "-o - with the point file's path a folder" -- sh -c "\"$bspc\" leak.map -o - >stream.gbsp"
grep -q "error: leak.map: the level leaks" "$work/err" && pass "the leak reported first" || fail "message: $(cat "$work/err")"
grep -q "leak.pts: the output is a folder" "$work/err" && pass "then the point file" || fail "message: $(cat "$work/err")"
[[ ! -s stream.gbsp ]] && pass "nothing on standard output" || fail "standard output has $(stat -c %s stream.gbsp) bytes"
rmdir leak.pts
# --allow-leak: the point file commits with the other outputs, or not at all.
echo OLD >leak.pts
expect_code 5 "--allow-leak, -MF into a missing folder" -- "$bspc" leak.map --allow-leak -o leak.gbsp --MF no/such/leak.d
[[ "$(cat leak.pts)" == OLD ]] && pass "the point file left as it was" || fail "the point file was replaced"
grep -q "no/such/leak.d: cannot create it: the folder 'no' does not exist" "$work/err" && pass "names the folder" ||
  fail "message: $(cat "$work/err")"
expect_code 5 "--allow-leak, --prt /dev/full" -- "$bspc" leak.map --allow-leak -o leak.gbsp --prt /dev/full
[[ "$(cat leak.pts)" == OLD && ! -e leak.gbsp ]] && pass "nothing replaced" || fail "an output was replaced"
expect_code 5 "--allow-leak, the .gbsp beyond ulimit -f" -- sh -c "ulimit -f 1; exec \"$bspc\" leak.map --allow-leak -o leak.gbsp"
grep -q "warning: leak.map: the level leaks" "$work/err" && pass "the leak reported" || fail "message: $(cat "$work/err")"
[[ "$(cat leak.pts)" == OLD && ! -e leak.gbsp ]] && pass "nothing replaced" || fail "an output was replaced"
# A failure after the point file's temporary is written: the depfile (a target of 64 KB) is
# beyond the file size limit (40 KiB), the .gbsp (29 KB) and the point file are not.
target=$(head -c 65536 /dev/zero | tr '\0' t)
expect_code 5 "--allow-leak, the depfile beyond ulimit -f" -- \
  bash -c "ulimit -f 40; exec \"$bspc\" leak.map --allow-leak -o leak.gbsp --MT $target --MF leak.d"
grep -q "leak.d: cannot write: File too large" "$work/err" && pass "the depfile failed" || fail "message: $(head -c 300 "$work/err")"
[[ "$(cat leak.pts)" == OLD && ! -e leak.gbsp && ! -e leak.d ]] && pass "nothing replaced" || fail "an output was replaced"
if ls -a | grep -q gbsp-tmp; then fail "temporaries left: $(ls -a)"; else pass "no temporary left"; fi
expect_code 0 "--allow-leak" -- "$bspc" leak.map --allow-leak -o leak.gbsp --prt leak.prt -q
[[ "$(cat leak.pts)" != OLD && -s leak.gbsp && -s leak.prt ]] && pass "every output written" || fail "$(ls -l)"

# --- output folders checked before any work ------------------------------------------------
# The input does not exist either: the output's folder is what is reported, so it was checked
# before the map was read.
expect_code 5 "-o into a missing folder" -- "$bspc" missing.map -o no/such/x.gbsp
grep -q "no/such/x.gbsp: cannot create it: the folder 'no' does not exist" "$work/err" && pass "before reading" ||
  fail "message: $(cat "$work/err")"
expect_code 5 "--prt into a missing folder" -- "$bspc" missing.map -o x.gbsp --prt no/such/x.prt
grep -q "no/such/x.prt: cannot create it" "$work/err" && pass "--prt checked first" || fail "message: $(cat "$work/err")"
expect_code 5 "--stats-json a folder" -- "$bspc" missing.map -o x.gbsp --stats-json .
grep -q "the statistics file (--stats-json) is a folder" "$work/err" && pass "a folder refused" || fail "message: $(cat "$work/err")"
expect_code 5 "bspinfo --svg into a missing folder, before --verify" -- "$bspinfo" hall.gbsp --verify --svg no/x.svg
grep -q "no/x.svg: cannot create it: the folder 'no' does not exist" "$work/err" && ! grep -q "violations" "$work/out" &&
  pass "before the oracle" || fail "message: $(cat "$work/err")"

# --- entity values -------------------------------------------------------------------------
# A worldspawn value with high-bit bytes and a repeated key once failed as "not valid JSON".
"$make_hostile" keys 1 closed.map
printf '"message" "\310\345\354\354\357"\n"message" "last \201"\n' >keys.txt
sed '/^"classname" "worldspawn"$/r keys.txt' closed.map >coloured.map
expect_code 0 "high-bit bytes and a repeated key in worldspawn" -- "$bspc" coloured.map -o coloured.gbsp -q
if grep -q "not valid JSON" "$work/err"; then fail "message: $(cat "$work/err")"; else pass "accepted"; fi
expect_code 0 "its entities" -- "$bspinfo" coloured.gbsp --entities
grep -q '"message": "last' "$work/out" && [[ $(grep -c '"message"' "$work/out") -eq 1 ]] && pass "the last message kept, once" ||
  fail "entities: $(head -c 600 "$work/out")"
finish
