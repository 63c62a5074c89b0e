#!/usr/bin/env bash
# The man pages (and docs/cli.md) are kept in step with --help: every option --help lists is
# documented, every option the man page documents exists, and the exit codes read the same.
source "$(dirname "$0")/common.sh"

# roff to plain text: font escapes out, \- to -.
plain() { sed -e 's/\\f[BIRP]//g' -e 's/\\-/-/g' -e 's/\\(em/-/g' "$1"; }
# Option names on the option lines of --help ("  -o,--output TEXT  ..."); --MD is spelled -MD.
help_options() { "$1" --help | grep -E '^ +-' | grep -oE '(^|[ ,])--?[A-Za-z][A-Za-z0-9-]*' | tr -d ' ,' | sed -e 's/^--MD$/-MD/' -e 's/^--MF$/-MF/' -e 's/^--MT$/-MT/' | sort -u; }
# Option names on the .TP tag lines of the man page's OPTIONS section.
man_options() {
  plain "$1" | awk '/^\.SH OPTIONS/{on=1; next} /^\.SH/{on=0} on && tag {print; tag=0} on && /^\.TP/{tag=1}' |
    grep -oE '(^|[ ,(])--?[A-Za-z][A-Za-z0-9-]*' | tr -d ' ,(' | sed -e 's/^--MD$/-MD/' -e 's/^--MF$/-MF/' -e 's/^--MT$/-MT/' | sort -u
}
has_word() { grep -qE -- "(^|[^A-Za-z0-9-])$2([^A-Za-z0-9-]|\$)" "$1"; }

for tool in bspc bspinfo; do
  exe=$bspc
  [[ $tool == bspinfo ]] && exe=$bspinfo
  page="$source/man/$tool.1"
  [[ -f "$page" ]] || { fail "$page is missing"; continue; }
  plain "$page" >"$work/$tool.txt"
  count=0
  before=$failures
  while read -r option; do
    count=$((count + 1))
    has_word "$work/$tool.txt" "$option" || fail "$tool --help has $option; man/$tool.1 does not document it"
    has_word "$source/docs/cli.md" "$option" || fail "$tool --help has $option; docs/cli.md does not document it"
  done < <(help_options "$exe")
  [[ $count -ge 5 ]] || fail "$tool: found only $count options in --help (parse broken?)"
  help_options "$exe" >"$work/$tool.help-options"
  while read -r option; do
    grep -qxF -- "$option" "$work/$tool.help-options" || fail "man/$tool.1 documents $option, which $tool --help does not list"
  done < <(man_options "$page")
  # Exit codes: each "  N  meaning" line of the --help footer is in the man page's EXIT STATUS.
  while read -r code meaning; do
    awk -v c="$code" -v m="$meaning" '/^\.SH EXIT STATUS/{on=1} on && prev==".B " c && $0==m {found=1} {prev=$0} END{exit !found}' \
      "$work/$tool.txt" || fail "$tool: exit code $code ('$meaning') differs in the man page"
  done < <("$exe" --help | sed -n '/^Exit codes:/,$p' | grep -E '^  [0-9]  ' | sed -E 's/^  ([0-9])  /\1 /')
  grep -q "^.TH $(echo $tool | tr a-z A-Z) 1 .*gbsp $("$exe" --version | awk '{print $3}')" "$page" ||
    fail "man/$tool.1's header does not carry the version $("$exe" --version)"
  [[ $failures == "$before" ]] && pass "$tool: $count options in --help, all documented"
done
finish
