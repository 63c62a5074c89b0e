#!/usr/bin/env bash
# Relative names as a build system gives them, from a folder other than the project's:
# bspc and bspinfo read and write ../proj/build/... paths, the depfile names every file as it
# was given (so make, run from that folder, rebuilds when an input changes), and an output
# whose folder does not exist (-o build/out/x.gbsp, -MF, --svg) fails with exit 5 and a
# message naming that folder, leaving nothing behind.
source "$(dirname "$0")/common.sh"
proj="$work/proj" other="$work/other"
mkdir -p "$proj/build/maps" "$other"
cp "$source/maps/hall.obj" "$proj/"
cd "$other"

expect_code 0 "bspc ../proj/hall.obj -o ../proj/build/maps/x.gbsp -MD" -- \
  "$bspc" ../proj/hall.obj -o ../proj/build/maps/x.gbsp -MD -q
[[ -s ../proj/build/maps/x.gbsp ]] || fail "../proj/build/maps/x.gbsp was not written"
expect_code 0 "bspinfo ../proj/build/maps/x.gbsp" -- "$bspinfo" ../proj/build/maps/x.gbsp
grep -qE '^brushes +11$' "$work/out" || fail "bspinfo ../proj/build/maps/x.gbsp: no statistics of the 11 brushes"
depfile=../proj/build/maps/x.gbsp.d
if [[ -f $depfile ]]; then
  [[ $(head -1 "$depfile") == "../proj/build/maps/x.gbsp: \\" ]] || fail "the depfile's target is not the output as given: $(head -1 "$depfile")"
  grep -qxF '  ../proj/hall.obj' "$depfile" || fail "the depfile does not name the input as given: $(cat "$depfile")"
else
  fail "no depfile beside the output"
fi

# make from this folder: the rule names no input, the depfile alone makes it rebuild.
cat >Makefile <<EOF
../proj/build/maps/x.gbsp:
	"$bspc" ../proj/hall.obj -o \$@ -MD -q
-include ../proj/build/maps/x.gbsp.d
EOF
if command -v make >/dev/null; then
  make -q >/dev/null 2>&1 && pass "make: up to date after bspc -MD" || fail "make: out of date right after bspc -MD"
  touch -d '-10 seconds' ../proj/build/maps/x.gbsp  # the input is now newer than the map
  make -q >/dev/null 2>&1 && fail "make: up to date although ../proj/hall.obj changed (the depfile was not followed)" ||
    pass "make: the depfile's ../proj/hall.obj makes the map out of date"
  make >/dev/null 2>&1 && make -q >/dev/null 2>&1 && pass "make: rebuilt" || fail "make: rebuilding from another folder"
fi

# Outputs into folders that do not exist: exit 5, the folder named, nothing created.
cd "$proj"
expect_code 5 "bspc -o build/out/x.gbsp (no build/out)" -- "$bspc" hall.obj -o build/out/x.gbsp -q
grep -qF "bspc: error: build/out/x.gbsp: cannot create it: the folder 'build/out' does not exist" "$work/err" ||
  fail "bspc -o build/out/x.gbsp: the message does not name the missing folder: $(cat "$work/err")"
[[ -e build/out ]] && fail "build/out was created"
# The first part of the path that is missing is the one named.
expect_code 5 "bspc -o build/none/../maps/z.gbsp (no build/none)" -- "$bspc" hall.obj -o build/none/../maps/z.gbsp -q
grep -qF "the folder 'build/none' does not exist" "$work/err" || fail "bspc -o build/none/../maps/z.gbsp: $(cat "$work/err")"
expect_code 5 "bspc -MF build/deps/x.d (no build/deps)" -- "$bspc" hall.obj -o build/maps/y.gbsp -MF build/deps/y.d -q
grep -qF "the folder 'build/deps' does not exist" "$work/err" || fail "bspc -MF build/deps/y.d: $(cat "$work/err")"
[[ -e build/maps/y.gbsp ]] && fail "the map was written although its depfile could not be"
expect_code 5 "bspinfo --svg ../pics/x.svg (no ../pics)" -- "$bspinfo" build/maps/x.gbsp --svg ../pics/x.svg
grep -qF "the folder '../pics' does not exist" "$work/err" || fail "bspinfo --svg ../pics/x.svg: $(cat "$work/err")"
expect_code 5 "bspc -o hall.obj/x.gbsp (a file as a folder)" -- "$bspc" hall.obj -o hall.obj/x.gbsp -q
grep -qF "hall.obj/x.gbsp: cannot create it: 'hall.obj' is a regular file, not a folder" "$work/err" || fail "bspc -o hall.obj/x.gbsp: $(cat "$work/err")"
expect_code 5 "bspinfo ../build/maps/none.gbsp (missing input)" -- "$bspinfo" ../build/maps/none.gbsp
grep -qF "../build/maps/none.gbsp: cannot open: No such file or directory" "$work/err" ||
  fail "bspinfo ../build/maps/none.gbsp: $(cat "$work/err")"
finish
