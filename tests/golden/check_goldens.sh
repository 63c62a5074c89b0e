#!/usr/bin/env bash
# Builds maps/ with its Makefile (bspc, bspinfo, depfiles) and compares the results with the
# golden files in this folder:
#   NAME.stats.txt, NAME.stats.json   bspinfo statistics, for every map in maps/
#   NAME.gbsp                         byte-exact canonical .gbsp, for the maps listed in BYTE_EXACT
# With GBSP_REGENERATE_GOLDENS=1 it writes the goldens instead (then review `git diff`).
#
# usage: check_goldens.sh BSPC BSPINFO SOURCE_DIR WORK_DIR
set -euo pipefail
bspc=$1 bspinfo=$2 source=$3 work=$4
golden="$source/tests/golden"
# The few maps whose compiled bytes are goldens of the .gbsp format itself.
BYTE_EXACT=(hall seed_example)

rm -rf "$work"
mkdir -p "$work"
make --no-print-directory -s -C "$source/maps" BSPC="$bspc" BSPINFO="$bspinfo" OUT="$work" all

regenerate=${GBSP_REGENERATE_GOLDENS:-0}
failures=0
checked=0
compare() {  # compare GOLDEN ACTUAL
  local expected=$1 actual=$2
  if [[ "$regenerate" == 1 ]]; then
    cp "$actual" "$expected"
    echo "golden: wrote ${expected#"$source/"}"
    return
  fi
  checked=$((checked + 1))
  if [[ ! -f "$expected" ]]; then
    echo "golden: MISSING ${expected#"$source/"} (regenerate: GBSP_REGENERATE_GOLDENS=1 ctest -R golden)"
    failures=$((failures + 1))
  elif ! cmp -s "$expected" "$actual"; then
    echo "golden: DIFFERS ${expected#"$source/"} (regenerate: GBSP_REGENERATE_GOLDENS=1 ctest -R golden)"
    if [[ "$expected" == *.gbsp ]]; then
      cmp "$expected" "$actual" | head -3 || true
    else
      diff -u "$expected" "$actual" | head -40 || true
    fi
    failures=$((failures + 1))
  fi
}

shopt -s nullglob
maps=("$source"/maps/*.obj "$source"/maps/*.gltf "$source"/maps/*.glb)
[[ ${#maps[@]} -gt 0 ]] || { echo "golden: no maps in $source/maps"; exit 1; }
for map in "${maps[@]}"; do
  name=$(basename "${map%.*}")
  compare "$golden/$name.stats.txt" "$work/$name.stats.txt"
  compare "$golden/$name.stats.json" "$work/$name.stats.json"
done
for name in "${BYTE_EXACT[@]}"; do
  compare "$golden/$name.gbsp" "$work/$name.canonical.gbsp"
done

# Goldens whose map is gone are stale.
if [[ "$regenerate" != 1 ]]; then
  for file in "$golden"/*.stats.txt; do
    name=$(basename "$file" .stats.txt)
    if ! compgen -G "$source/maps/$name.*" >/dev/null; then
      echo "golden: STALE ${file#"$source/"} (its map is gone)"
      failures=$((failures + 1))
    fi
  done
fi

[[ "$regenerate" == 1 ]] && exit 0
echo "golden: $checked files compared, $failures failed"
[[ $failures -eq 0 ]]
