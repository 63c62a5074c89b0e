#!/usr/bin/env bash
# Debug and Release builds write the same bytes. Builds bspc alone in the other configuration
# (in OTHER_BUILD, kept between runs so later runs are incremental) and compiles the sample
# maps (and the extra maps given) with both.
# usage: debug_release.sh BSPC BSPINFO SOURCE WORK OTHER_BUILD BUILD_TYPE GENERATOR CXX [MAP...]
source "$(dirname "$0")/common.sh"
other=$5 type=$6 generator=$7 cxx=$8
shift 8
cmake -S "$source" -B "$other" -G "$generator" -DCMAKE_BUILD_TYPE="$type" -DCMAKE_CXX_COMPILER="$cxx" \
      -DGBSP_BUILD_TESTS=OFF -DGBSP_BUILD_BENCHMARKS=OFF >"$work/configure.log" 2>&1 ||
  { tail -20 "$work/configure.log"; fail "configure the $type build"; finish; }
cmake --build "$other" --target bspc -j"$(nproc)" >"$work/build.log" 2>&1 ||
  { tail -20 "$work/build.log"; fail "build bspc ($type)"; finish; }
other_bspc="$other/tools/bspc"
for map in "$source"/maps/*.obj "$@"; do
  name=$(basename "${map%.*}")
  "$bspc" "$map" -o "$work/$name.this.gbsp" -q
  "$other_bspc" "$map" -o "$work/$name.other.gbsp" -q
  if cmp "$work/$name.this.gbsp" "$work/$name.other.gbsp"; then
    pass "$name: $type build writes the same bytes"
  else
    fail "$name: the $type build writes other bytes"
    # Say where: the tree (canonical bytes) or only the provenance (two builds of different sources).
    for which in this other; do
      echo "  $which: $("$bspinfo" "$work/$name.$which.gbsp" --canonical)"
      strings "$work/$name.$which.gbsp" | grep '=' | sed "s/^/    $which provenance: /"
    done
  fi
done
finish
