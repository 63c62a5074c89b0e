#!/usr/bin/env bash
# Every exit code of docs/exit-codes.md from a real command, with the message on stderr,
# nothing on stdout for errors, and no output file left behind on failure.
source "$(dirname "$0")/common.sh"
hall="$source/maps/hall.obj"

expect_code 0 "bspc --version" -- "$bspc" --version
grep -q '^bspc (gbsp) [0-9]' "$work/out" || fail "--version prints 'bspc (gbsp) VERSION' on stdout"
expect_code 0 "bspinfo --version" -- "$bspinfo" --version
grep -q '^bspinfo (gbsp) [0-9]' "$work/out" || fail "bspinfo --version"
expect_code 0 "bspc --help" -- "$bspc" --help
grep -q '3  bad input' "$work/out" || fail "--help lists the exit codes"

expect_code 2 "unknown option" -- "$bspc" "$hall" --no-such-option -o "$work/a.gbsp"
grep -q 'no-such-option' "$work/err" || fail "the unknown option is named on stderr"
[[ ! -s "$work/out" ]] || fail "usage error prints nothing on stdout"
[[ ! -e "$work/a.gbsp" ]] || fail "usage error writes no output"
grep -q '^bspc: error: ' "$work/err" || fail "a usage error starts with 'bspc: error:'"
expect_code 2 "unknown short option" -- "$bspc" "$hall" -Z
expect_code 2 "bad chooser value" -- "$bspc" "$hall" --chooser nonsense
expect_code 2 "negative weight" -- "$bspc" "$hall" --split-weight -1
expect_code 2 "missing input" -- "$bspc"
expect_code 2 "bspinfo unknown option" -- "$bspinfo" x.gbsp --bogus
grep -q '^bspinfo: error: ' "$work/err" || fail "a usage error starts with 'bspinfo: error:'"
expect_code 2 "bspinfo bad eye" -- "$bspinfo" x.gbsp --draw-order 1,2
expect_code 2 "bspinfo two stdout modes" -- "$bspinfo" x.gbsp --dot --canonical
expect_code 2 "bspinfo -MD without a file output" -- "$bspinfo" x.gbsp -MD

printf 'o broken\nv 0 0 0\nv 1 0 0\nf 1 2 7\n' >"$work/broken.obj"
expect_code 3 "bad input (index out of range)" -- "$bspc" "$work/broken.obj" -o "$work/broken.gbsp"
grep -q "broken.obj:4" "$work/err" || fail "bad input names the file and line: $(cat "$work/err")"
[[ ! -e "$work/broken.gbsp" ]] || fail "bad input writes no output"

expect_code 5 "missing input file" -- "$bspc" "$work/missing.obj" -o "$work/m.gbsp"
grep -q "missing.obj" "$work/err" || fail "I/O error names the file"
expect_code 5 "unwritable output" -- "$bspc" "$hall" -o "$work/no/such/folder/out.gbsp"
ls "$work"/no 2>/dev/null && fail "nothing created for an unwritable output"

# A failed compile keeps the previous output and its depfile.
"$bspc" "$hall" -o "$work/keep.gbsp" -MD -q
cp "$work/keep.gbsp" "$work/keep.before"
cp "$work/keep.gbsp.d" "$work/keep.d.before"
cp "$work/broken.obj" "$work/keep.obj"
expect_code 3 "failed recompile" -- "$bspc" "$work/keep.obj" -o "$work/keep.gbsp" -MD
cmp -s "$work/keep.gbsp" "$work/keep.before" || fail "a failed compile changed the existing output"
cmp -s "$work/keep.gbsp.d" "$work/keep.d.before" || fail "a failed compile changed the existing depfile"
compgen -G "$work/keep.gbsp.tmp*" >/dev/null && fail "a temporary file was left behind"

printf 'not a gbsp file' >"$work/junk.gbsp"
expect_code 3 "bspinfo on a non-.gbsp file" -- "$bspinfo" "$work/junk.gbsp"
grep -q "junk.gbsp" "$work/err" || fail "bspinfo names the file"
expect_code 5 "bspinfo on a missing file" -- "$bspinfo" "$work/none.gbsp"

# --werror turns warnings into exit 3 (a degenerate face is a warning).
printf 'o box\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 1 1 2\n' >"$work/warn.obj"
if "$bspc" "$work/warn.obj" -o "$work/warn.gbsp" -q 2>"$work/err" && grep -q warning "$work/err"; then
  expect_code 3 "--werror with a warning" -- "$bspc" "$work/warn.obj" -o "$work/werror.gbsp" --werror
  [[ ! -e "$work/werror.gbsp" ]] || fail "--werror writes nothing"
else
  echo "note: warn.obj gave no warning; --werror case not exercised"
fi
# A leak is exit 6: the point file is written, an existing output stays as it was; with
# --allow-leak the output is written. (The knights meadow without its sky ceiling.)
knights="$source/maps/knights"
awk '/^o /{skip = ($2 == "sky_ceiling")} !skip' "$knights/knights.obj" >"$work/open.obj"
printf 'old' >"$work/open.gbsp"
expect_code 6 "a leaking level" -- "$bspc" "$work/open.obj" --entities "$knights/knights.ents.json" -o "$work/open.gbsp"
grep -q 'error: .*leaks.*Knight "knight" at (3 1 0)' "$work/err" || fail "the leak names the entity: $(cat "$work/err")"
[[ "$(cat "$work/open.gbsp")" == old ]] || fail "a leak leaves the output untouched"
[[ "$(head -1 "$work/open.pts")" == "3 1 0" ]] || fail "the point file starts at the entity"
expect_code 0 "--allow-leak" -- "$bspc" "$work/open.obj" --entities "$knights/knights.ents.json" -o "$work/open.gbsp" --allow-leak
grep -q 'warning: .*leaks' "$work/err" || fail "--allow-leak warns"
[[ "$(head -c 4 "$work/open.gbsp")" != old ]] || fail "--allow-leak writes the output"
expect_code 0 "the sealed knights level" -- "$bspc" "$knights/knights.obj" -o "$work/knights.gbsp" -q

# A closed box (walls 16 thick around 0..128) with a light inside and one on the outer face
# plane of its east wall (x = 144): sealed, exit 0; the same light 8 units further out leaks.
# Skip walls seal like solid ones, and a map of skip brushes only compiles, nothing drawn.
box() {  # x0 y0 z0 x1 y1 z1 texture
  echo "{"
  echo "( $1 0 0 ) ( $1 1 0 ) ( $1 0 1 ) $7 0 0 0 1 1"
  echo "( $4 0 0 ) ( $4 0 1 ) ( $4 1 0 ) $7 0 0 0 1 1"
  echo "( 0 $2 0 ) ( 0 $2 1 ) ( 1 $2 0 ) $7 0 0 0 1 1"
  echo "( 0 $5 0 ) ( 1 $5 0 ) ( 0 $5 1 ) $7 0 0 0 1 1"
  echo "( 0 0 $3 ) ( 1 0 $3 ) ( 0 1 $3 ) $7 0 0 0 1 1"
  echo "( 0 0 $6 ) ( 0 1 $6 ) ( 1 0 $6 ) $7 0 0 0 1 1"
  echo "}"
}
closedBox() {  # texture, then the entities' origins
  local texture=$1
  shift
  echo '{ "classname" "worldspawn"'
  box -16 -16 -16 144 144 0 "$texture"
  box -16 -16 128 144 144 144 "$texture"
  box -16 -16 0 0 144 128 "$texture"
  box 128 -16 0 144 144 128 "$texture"
  box 0 -16 0 128 0 128 "$texture"
  box 0 128 0 128 144 128 "$texture"
  echo '}'
  for origin in "$@"; do printf '{ "classname" "light" "origin" "%s" }\n' "$origin"; done
}
closedBox wall "64 64 64" "144 64 64" >"$work/onwall.map"
expect_code 0 "an entity on a wall's outer face plane" -- "$bspc" "$work/onwall.map" -o "$work/onwall.gbsp" -q
closedBox wall "64 64 64" "152 64 64" "400 64 64" >"$work/beyond.map"
expect_code 6 "an entity beside the wall" -- "$bspc" "$work/beyond.map" -o "$work/beyond.gbsp" -q
grep -q 'reaches light at (152 64 64)' "$work/err" || fail "the leak names the light beside the wall: $(cat "$work/err")"
closedBox skip "64 64 64" >"$work/skipbox.map"
expect_code 0 "a room of skip walls" -- "$bspc" "$work/skipbox.map" -o "$work/skipbox.gbsp" --stats-json "$work/skipbox.json" -q
grep -q '"leaked": false' "$work/skipbox.json" && grep -q '"fragments": 0,' "$work/skipbox.json" ||
  fail "a room of skip walls seals and draws nothing: $(head -c 300 "$work/skipbox.json")"
closedBox skip >"$work/skiponly.map"
expect_code 0 "a map of skip brushes only" -- "$bspc" "$work/skiponly.map" -o "$work/skiponly.gbsp" -q
finish
