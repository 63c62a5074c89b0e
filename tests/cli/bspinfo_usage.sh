#!/usr/bin/env bash
# bspinfo's command line as docs/cli.md states it: two outputs for stdout at once, and an
# option that does nothing without another, are usage errors (exit 2, `bspinfo: error:`
# naming both options, nothing on stdout, no file written); the combinations that make
# sense still work; --help is written for users, with no parser artefacts.
source "$(dirname "$0")/../pipeline/common.sh"

"$bspc" "$source/maps/knights/knights.obj" -o "$work/k.gbsp" -q
map="$work/k.gbsp"

# usage_error "OPTION_A OPTION_B" ARGS...: exit 2, both options named on the error line.
usage_error() {
  local names=$1
  shift
  expect_code 2 "bspinfo $*" -- "$bspinfo" "$map" "$@"
  grep -q '^bspinfo: error: ' "$work/err" || fail "bspinfo $*: no 'bspinfo: error:' line: $(cat "$work/err")"
  for name in $names; do
    grep '^bspinfo: error: ' "$work/err" | grep -qF -- "$name" || fail "bspinfo $*: the error does not name $name: $(cat "$work/err")"
  done
  [[ ! -s "$work/out" ]] || fail "bspinfo $*: a usage error printed on stdout"
  compgen -G "$work/written*" >/dev/null && fail "bspinfo $*: a usage error wrote a file"
  return 0
}

# Two outputs on stdout.
usage_error "--entities --draw-order" --entities --draw-order 0,0,0
usage_error "--draw-order --verify" --verify --draw-order 0,0,0
usage_error "--verify --entities" --verify --entities
usage_error "--entities --fsm" --entities --fsm knight
usage_error "--entities --dot" --entities --dot
usage_error "--verify --canonical" --verify --canonical
usage_error "--dot --canonical" --dot --canonical
usage_error "--draw-order --canonical-dump" --draw-order 0,0,0 --canonical-dump -
usage_error "--fsm --canonical" --fsm knight --dot --canonical
# Options that do nothing without another.
usage_error "--svg-cut --svg" --svg-cut 3
usage_error "--svg-cut --svg" --svg-cut 3 --export-gltf "$work/written.glb"
usage_error "--front-to-back --draw-order" --front-to-back
usage_error "--dot-levels --dot" --dot-levels 2
usage_error "--dot-levels --dot" --fsm knight --dot --dot-levels 2
usage_error "--top --draw-order" --top 3 --draw-order 0,0,0
usage_error "--top --svg" --top 3 --svg "$work/written.svg"
usage_error "--json --dot" --dot --json
usage_error "--json --canonical" --canonical --json
usage_error "--json --canonical-dump" --canonical-dump - --json
usage_error "--json --entities" --entities --json
usage_error "--json --fsm" --fsm knight --json
usage_error "--json --svg" --svg "$work/written.svg" --json
usage_error "--svg-leaves --svg" --svg-leaves contents
usage_error "--svg-leaves --svg" --svg-leaves visible --export-gltf "$work/written.glb"
usage_error "--svg-leaves contents visible" --svg "$work/written.svg" --svg-leaves depth
usage_error "--gltf-leaves --export-gltf" --gltf-leaves
usage_error "--gltf-leaves --export-gltf" --gltf-leaves --svg "$work/written.svg"
# --svg-leaves visible draws the PVS rows: a file without a visibility lump is a usage error
# that says so, and nothing is written.
"$bspc" "$source/maps/knights/knights.obj" -o "$work/novis.gbsp" --vis none -q
expect_code 2 "bspinfo novis.gbsp --svg-leaves visible" -- "$bspinfo" "$work/novis.gbsp" --svg "$work/written.svg" --svg-leaves visible
grep -q '^bspinfo: error: --svg-leaves visible needs the file.s visibility lump' "$work/err" ||
  fail "--svg-leaves visible without a visibility lump: $(cat "$work/err")"
compgen -G "$work/written*" >/dev/null && fail "--svg-leaves visible without a visibility lump wrote a file"
expect_code 0 "bspinfo novis.gbsp --svg-leaves contents" -- "$bspinfo" "$work/novis.gbsp" --svg "$work/novis.svg" --svg-leaves contents -q
grep -q 'data-leaf="' "$work/novis.svg" || fail "--svg-leaves contents draws leaves without a visibility lump"

# What goes together still works.
ok() {
  expect_code 0 "bspinfo $*" -- "$bspinfo" "$map" "$@"
}
ok --json
ok --top 3 --json
ok --draw-order 0,0,0 --front-to-back --json
ok --verify --json
ok --dot --dot-levels 2
ok --fsm knight
ok --fsm knight --dot
grep -q '^digraph' "$work/out" || fail "--fsm knight --dot prints the state machine's DOT"
grep -q 'BSP tree' "$work/out" && fail "--fsm knight --dot printed the tree's DOT as well"
ok --entities --svg "$work/ok.svg" -q
[[ -s "$work/ok.svg" ]] || fail "--entities --svg FILE writes the picture too"
grep -q '"schema_version"' "$work/out" || fail "--entities --svg FILE prints the entities"
ok --svg "$work/ok2.svg" --svg-cut 1 --draw-order 0,0,0
ok --canonical-dump "$work/ok.gbsp" --canonical
ok --svg "$work/leaves.svg" --svg-leaves visible -q
grep -q 'data-visible="' "$work/leaves.svg" || fail "--svg-leaves visible gives leaves their visible count"
ok --export-gltf "$work/leaves.gltf" --gltf-leaves -q
grep -q '"name": "sky"' "$work/leaves.gltf" || fail "--gltf-leaves: the knights' sky leaves are a node named sky"

# --help: every option's value placeholder is a word for users, no parser artefacts.
"$bspinfo" --help >"$work/help"
for artefact in '{' '}' '=' ':NONNEGATIVE' ':POSITIVE' 'TEXT' 'INT' 'UINT' 'FLOAT' ' ...' 'REQUIRED' 'Excludes' 'Needs'; do
  if grep -E '^ +-' "$work/help" | grep -qF -- "$artefact"; then
    fail "--help shows the parser artefact '$artefact': $(grep -E '^ +-' "$work/help" | grep -F -- "$artefact" | head -1)"
  fi
done
grep -qE '^ +--svg FILE ' "$work/help" || fail "--help names --svg's value FILE"
grep -qE '^ +--draw-order X,Y,Z ' "$work/help" || fail "--help names --draw-order's value X,Y,Z"
finish
