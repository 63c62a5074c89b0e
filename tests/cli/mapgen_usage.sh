#!/usr/bin/env bash
# mapgen as documented: --help has no parser artefacts and lists only the exit codes mapgen can
# give; man/mapgen.1 and docs/cli.md document every option of --help and no other; the exit
# codes happen as listed; the output is deterministic.
# usage: mapgen_usage.sh BSPC BSPINFO SOURCE WORK MAPGEN
source "$(dirname "$0")/../pipeline/common.sh"
mapgen=$5

"$mapgen" --help >"$work/help"
options() { grep -E '^ +-' "$1" | grep -oE '(^|[ ,])--?[A-Za-z][A-Za-z0-9-]*' | tr -d ' ,' | sort -u; }
options "$work/help" >"$work/help-options"
[[ $(wc -l <"$work/help-options") -ge 5 ]] || fail "found only $(wc -l <"$work/help-options") options in mapgen --help"
for artefact in '{' '}' '=' 'TEXT' 'UINT' 'INT' 'REQUIRED' ' in [' '--werror'; do
  if grep -E '^ +-' "$work/help" | grep -qF -- "$artefact"; then
    fail "mapgen --help shows '$artefact': $(grep -E '^ +-' "$work/help" | grep -F -- "$artefact" | head -1)"
  fi
done
grep -qE '^ +-o,--output FILE ' "$work/help" || fail "--help names --output's value FILE"

# The man page: every --help option on a .TP tag line, no other; the same exit codes.
sed -e 's/\\f[BIRP]//g' -e 's/\\-/-/g' -e 's/\\(em/-/g' "$source/man/mapgen.1" >"$work/man.txt"
awk '/^\.SH OPTIONS/{on=1; next} /^\.SH/{on=0} on && tag {print; tag=0} on && /^\.TP/{tag=1}' "$work/man.txt" |
  grep -oE '(^|[ ,(])--?[A-Za-z][A-Za-z0-9-]*' | tr -d ' ,(' | sort -u >"$work/man-options"
diff "$work/help-options" "$work/man-options" >"$work/diff" || fail "mapgen --help and man/mapgen.1 list different options: $(cat "$work/diff")"
codes_help=$(sed -n '/^Exit codes:/,$p' "$work/help" | grep -E '^  [0-9]  ' | sed -E 's/^  ([0-9])  /\1 /')
codes_man=$(awk '/^\.SH EXIT STATUS/{on=1; next} /^\.SH/{on=0} on && /^\.B [0-9]/{code=$2; getline; print code " " $0}' "$work/man.txt")
[[ "$codes_help" == "$codes_man" ]] || fail "exit codes differ: --help:
$codes_help
man page:
$codes_man"
grep -q '  4  ' "$work/help" && fail "mapgen --help lists exit code 4, which mapgen never gives"
grep -q '  3  ' "$work/help" && fail "mapgen --help lists exit code 3, which mapgen never gives"
grep -qF "$("$mapgen" --version | awk '{print $3}')" <(head -1 "$source/man/mapgen.1") || fail "man/mapgen.1 does not carry the version"

# docs/cli.md has a mapgen section documenting every option.
awk '/^## mapgen/{on=1; next} /^## /{on=0} on' "$source/docs/cli.md" >"$work/cli-section"
[[ -s "$work/cli-section" ]] || fail "docs/cli.md has no '## mapgen' section"
while read -r option; do
  grep -qE -- "(^|[^A-Za-z0-9-])$option([^A-Za-z0-9-]|\$)" "$work/cli-section" || fail "docs/cli.md's mapgen section lacks $option"
done <"$work/help-options"

# The exit codes as listed.
expect_code 0 "mapgen writes a level" -- "$mapgen" -o "$work/a.obj" --polygons 500 --seed 3 -q
expect_code 0 "mapgen again" -- "$mapgen" -o "$work/b.obj" --polygons 500 --seed 3 -q
cmp -s "$work/a.obj" "$work/b.obj" || fail "the same seed gave different bytes"
expect_code 0 "bspc compiles it" -- "$bspc" "$work/a.obj" -o "$work/a.gbsp" -q
expect_code 2 "mapgen without -o" -- "$mapgen" --polygons 10
grep -q '^mapgen: error: ' "$work/err" || fail "a usage error starts with 'mapgen: error:'"
expect_code 2 "mapgen --polygons 0" -- "$mapgen" -o "$work/c.obj" --polygons 0
expect_code 5 "mapgen into a missing folder" -- "$mapgen" -o "$work/no/such/folder/c.obj" --polygons 10
finish
