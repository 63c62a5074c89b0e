#!/usr/bin/env bash
# Same input and options → same bytes: twice in a row, from another folder with another
# spelling of the path, and for different --threads values (when bspc has the option).
# Also: nothing of the run's environment (paths, folder, thread count) in the file.
# usage: determinism.sh BSPC BSPINFO SOURCE WORK [EXTRA_MAP...]
source "$(dirname "$0")/common.sh"
shift 4
maps=("$source"/maps/*.obj "$@")
threads_supported=0
"$bspc" --help | grep -q -- '--threads' && threads_supported=1
mkdir -p "$work/a" "$work/b" "$work/elsewhere/deeper"

for map in "${maps[@]}"; do
  [[ -f "$map" ]] || continue
  name=$(basename "${map%.*}")
  "$bspc" "$map" -o "$work/a/$name.gbsp" -q
  "$bspc" "$map" -o "$work/b/$name.gbsp" -q
  cmp "$work/a/$name.gbsp" "$work/b/$name.gbsp" && pass "$name: two runs, same bytes" || fail "$name: two runs differ"
  # Another current folder, a relative path with ../ in it.
  cp "$map" "$work/elsewhere/$name.obj"
  (cd "$work/elsewhere/deeper" && "$bspc" "../$name.obj" -o "../$name.gbsp" -q)
  cmp "$work/a/$name.gbsp" "$work/elsewhere/$name.gbsp" && pass "$name: other folder, same bytes" ||
    fail "$name: the folder or the path spelling changed the bytes"
  for needle in "$work" "$source" "$(dirname "$map")" "$name.obj"; do
    grep -qF -- "$needle" "$work/a/$name.gbsp" && fail "$name: the file contains the path '$needle'"
  done
  if [[ $threads_supported == 1 ]]; then
    for t in 1 2 3 8; do
      "$bspc" "$map" -o "$work/b/$name.t$t.gbsp" -q --threads "$t" 2> "$work/b/$name.t$t.err"
      cmp "$work/a/$name.gbsp" "$work/b/$name.t$t.gbsp" && pass "$name: --threads $t, same bytes" ||
        fail "$name: --threads $t changed the bytes"
      # -q prints only bspc's own diagnostics, also with more threads than cores (no line from
      # the thread pool).
      # (A diagnostic is "bspc: ..." or, for a place in a file, "FILE:LINE: warning: ...".)
      ! grep -qvE '^bspc: |^[^ ]+:[0-9]+(:[0-9]+)?: warning: ' "$work/b/$name.t$t.err" &&
        pass "$name: --threads $t -q, only diagnostics on stderr" ||
        fail "$name: --threads $t -q printed: $(grep -vE '^bspc: |^[^ ]+:[0-9]+(:[0-9]+)?: warning: ' "$work/b/$name.t$t.err" | head -c 300)"
    done
    grep -q "thread" "$work/a/$name.gbsp" && fail "$name: provenance mentions threads"
  fi
done
[[ $threads_supported == 1 ]] || echo "note: bspc has no --threads option yet; thread counts not compared"

# Provenance is there, says what it should, and the canonical hash skips it.
hall="$source/maps/hall.obj"
"$bspc" "$hall" -o "$work/p1.gbsp" -q
"$bspc" "$hall" -o "$work/p2.gbsp" -q --no-provenance
"$bspc" "$hall" -o "$work/p3.gbsp" -q --werror --split-weight 3
"$bspinfo" "$work/p1.gbsp" | grep -qE '^ +17  provenance ' || fail "the provenance lump is listed"
"$bspinfo" "$work/p2.gbsp" | grep -q provenance && fail "--no-provenance leaves it out"
version=$("$bspc" --version | awk '{print $3}')
strings "$work/p1.gbsp" | grep -qx "version=$version" || fail "provenance records the version"
chooser=$("$bspc" "$hall" -o "$work/p0.gbsp" -q -v 2>&1 | awk '$1 == "--chooser" {print $2}')
[[ -n "$chooser" ]] || fail "bspc -v names the chooser"
strings "$work/p1.gbsp" | grep -qx "chooser=$chooser" || fail "provenance records the chooser ($chooser)"
strings "$work/p1.gbsp" | grep -qx "tool=bspc" || fail "provenance records the tool"
strings "$work/p1.gbsp" | grep -qiE "thread|/work|/tmp|[0-9]{4}-[0-9]{2}-[0-9]{2}" && fail "provenance holds a thread count, a path or a date"
"$bspinfo" "$work/p1.gbsp" --canonical-dump "$work/canonical.gbsp" -q
cmp "$work/canonical.gbsp" "$work/p2.gbsp" && pass "canonical bytes = the file without provenance" ||
  fail "canonical bytes differ from the --no-provenance file"
h1=$("$bspinfo" "$work/p1.gbsp" --canonical | awk '{print $1}')
h2=$("$bspinfo" "$work/p2.gbsp" --canonical | awk '{print $1}')
h3=$("$bspinfo" "$work/p3.gbsp" --canonical | awk '{print $1}')
[[ "$h1" == "$h2" && "$h1" == "$h3" ]] || fail "canonical hashes differ: $h1 $h2 $h3"
[[ "$h1" == "$(sha256sum "$work/p2.gbsp" | awk '{print $1}')" ]] || fail "--canonical is the SHA-256 of the canonical bytes"
[[ "$("$bspinfo" "$work/p1.gbsp" --canonical-dump - | sha256sum | awk '{print $1}')" == "$h1" ]] || fail "--canonical-dump - | sha256sum"
"$bspc" "$hall" -o "$work/p4.gbsp" -q --chooser first
[[ "$("$bspinfo" "$work/p4.gbsp" --canonical | awk '{print $1}')" != "$h1" ]] || fail "another tree, same canonical hash"
finish
