#!/usr/bin/env bash
# bspinfo --query / --point / --trace (docs/queries.md): answers in order, one JSON object a
# line; a malformed line names the file and line with exit 2; a version 2 file is refused.
source "$(dirname "$0")/../pipeline/common.sh"

"$bspc" "$source/maps/hall.obj" -q -o "$work/hall.gbsp"
cat >"$work/queries.txt" <<'QUERIES'
# a comment, then a blank line

point 0 0 1
point 0 0 -0.5
trace 0 -4 1 0 40 1
box -1 -1 -1 1 1 1 0 -4 1 0 40 1
QUERIES
expect_code 0 "a query file" -- "$bspinfo" "$work/hall.gbsp" --query "$work/queries.txt"
[[ $(wc -l <"$work/out") -eq 4 ]] && pass "four answers" || fail "expected 4 answer lines: $(cat "$work/out")"
sed -n 1p "$work/out" | grep -q '^{"query":"point","contents":"empty","leaf":[0-9]*}$' && pass "point in the hall is empty" || fail "line 1: $(sed -n 1p "$work/out")"
sed -n 2p "$work/out" | grep -q '"contents":"solid"' && pass "point in the floor is solid" || fail "line 2: $(sed -n 2p "$work/out")"
sed -n 3p "$work/out" | grep -q '^{"query":"trace","fraction":0.2265625,"end":\[0.0,5.96875,1.0\],"hit":true,"normal":\[0.0,-1.0,0.0\],"dist":-6.0,"contents":"solid","leaf":[0-9]*,"start_solid":false,"all_solid":false}$' &&
  pass "trace hits the north wall" || fail "line 3: $(sed -n 3p "$work/out")"
sed -n 4p "$work/out" | grep -q '^{"query":"box",' && pass "box answered" || fail "line 4: $(sed -n 4p "$work/out")"

# Standard input, and the one-shot forms give the same answers.
expect_code 0 "queries on stdin" -- sh -c "\"$bspinfo\" \"$work/hall.gbsp\" --query - <\"$work/queries.txt\""
cp "$work/out" "$work/stdin.out"
"$bspinfo" "$work/hall.gbsp" --query "$work/queries.txt" >"$work/file.out"
cmp -s "$work/stdin.out" "$work/file.out" && pass "stdin and file agree" || fail "stdin and file answers differ"
expect_code 0 "--point and --trace" -- "$bspinfo" "$work/hall.gbsp" --point 0,0,1 --trace 0,-4,1 0,40,1
[[ "$(cat "$work/out")" == "$(sed -n '1p;3p' "$work/file.out")" ]] && pass "one-shot answers match" || fail "one-shot: $(cat "$work/out")"

# Malformed lines: the file and line number, exit 2; the answers before it are printed.
printf 'point 1 2 3\npoint 1 2\n' >"$work/short.txt"
expect_code 2 "a short point" -- "$bspinfo" "$work/hall.gbsp" --query "$work/short.txt"
grep -q "short.txt:2: 'point' takes 3 numbers, found 2" "$work/err" && pass "names file and line" || fail "message: $(cat "$work/err")"
[[ $(wc -l <"$work/out") -eq 1 ]] && pass "answers before the bad line" || fail "stdout: $(cat "$work/out")"
printf 'trace 0 0 0 1 1 nan\n' >"$work/nan.txt"
expect_code 2 "a nan" -- "$bspinfo" "$work/hall.gbsp" --query "$work/nan.txt"
grep -q "nan.txt:1: 'nan' is not a finite number" "$work/err" && pass "nan refused" || fail "message: $(cat "$work/err")"
printf 'sphere 1 2 3\n' >"$work/kind.txt"
expect_code 2 "an unknown query" -- "$bspinfo" "$work/hall.gbsp" --query "$work/kind.txt"
grep -q "kind.txt:1: unknown query 'sphere'" "$work/err" && pass "unknown query named" || fail "message: $(cat "$work/err")"
expect_code 2 "a bad --point" -- "$bspinfo" "$work/hall.gbsp" --point 1,2
expect_code 5 "a missing query file" -- "$bspinfo" "$work/hall.gbsp" --query "$work/absent.txt"

# pvs and visible on a sealed level (the knights demo, whose entities seal it): the point's
# leaf is inside and sees itself; a point beyond the level has no row. The hall has no
# entity, so no PVS: the query says so, exit 2.
"$bspc" "$source/maps/knights/knights.obj" -q -o "$work/knights.gbsp"
printf 'pvs 3 1 0.5\nvisible 3 1 0.5 3 1 0.5\npvs 1e6 0 0\n' >"$work/vis.txt"
expect_code 0 "pvs and visible" -- "$bspinfo" "$work/knights.gbsp" --query "$work/vis.txt"
leaf=$(sed -n 1p "$work/out" | sed -n 's/^{"query":"pvs","leaf":\([0-9]*\),"inside":true,"cluster":[0-9]*,"mode":"full","count":[1-9][0-9]*,"leaves":\[.*\],"cluster_count":[1-9][0-9]*,"clusters":\[.*\]}$/\1/p')
cluster=$(sed -n 1p "$work/out" | sed -n 's/^.*"cluster":\([0-9]*\),.*$/\1/p')
[[ -n "$leaf" ]] && sed -n 1p "$work/out" | grep -qE "[[,]$leaf[],]" && pass "the knight's leaf sees itself" ||
  fail "line 1: $(sed -n 1p "$work/out")"
[[ "$(sed -n 2p "$work/out")" == "{\"query\":\"visible\",\"visible\":true,\"from_leaf\":$leaf,\"to_leaf\":$leaf,\"from_cluster\":$cluster,\"to_cluster\":$cluster}" ]] &&
  pass "visible from its own leaf" || fail "line 2: $(sed -n 2p "$work/out")"
sed -n 3p "$work/out" | grep -q '"inside":false,"cluster":null,"mode":"full","count":0,"leaves":\[\],"cluster_count":0,"clusters":\[\]}$' && pass "no row outside" ||
  fail "line 3: $(sed -n 3p "$work/out")"
expect_code 2 "pvs without a visibility lump" -- "$bspinfo" "$work/hall.gbsp" --query "$work/vis.txt"
grep -q "vis.txt:1: 'pvs' needs the potentially visible set, and the file has no visibility lump" "$work/err" &&
  pass "says the lump is missing" || fail "message: $(cat "$work/err")"

# A closed L-shaped OBJ object is a solid (docs/queries.md): the oracle verifies the tree with
# 0 violations, a point in the L is solid, one in its notch empty, and a trace from the notch
# stops at the L's inner wall (y = 1, pulled back 1/32).
expect_code 0 "an L-shaped closed mesh with --verify" -- \
  "$bspc" "$source/tests/space/data/l_block.obj" --verify -o "$work/l_block.gbsp"
grep -q "exact oracle, epsilon [^:]*: 0 violations" "$work/err" && grep -qE "leaf contents +[1-9][0-9]* tested +0 violations" "$work/err" &&
  pass "verified: 0 violations" || fail "verify: $(cat "$work/err")"
printf 'point 0.5 1.5 0.5\npoint 1.5 1.5 0.5\ntrace 1.5 1.5 0.5 1.5 -1 0.5\n' >"$work/l.txt"
expect_code 0 "queries on the L" -- "$bspinfo" "$work/l_block.gbsp" --query "$work/l.txt"
sed -n 1p "$work/out" | grep -q '"contents":"solid"' && pass "inside the L is solid" || fail "line 1: $(sed -n 1p "$work/out")"
sed -n 2p "$work/out" | grep -q '"contents":"empty"' && pass "the notch is empty" || fail "line 2: $(sed -n 2p "$work/out")"
sed -n 3p "$work/out" | grep -q '^{"query":"trace","fraction":0.1875,"end":\[1.5,1.03125,0.5\],"hit":true,"normal":\[0.0,1.0,0.0\],"dist":1.0,"contents":"solid",' &&
  pass "the trace stops at the L's inner wall" || fail "line 3: $(sed -n 3p "$work/out")"

# A version 2 file has no leaf contents: refused, not answered as empty.
expect_code 3 "a version 2 file" -- "$bspinfo" "$source/tests/bad/gbsp/valid_version_2.gbsp" --point 0,0,0
grep -q "version 2 file has no leaf contents" "$work/err" && pass "says why" || fail "message: $(cat "$work/err")"
finish
