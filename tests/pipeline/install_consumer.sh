#!/usr/bin/env bash
# cmake --install into a temporary prefix, then: the layout is as documented, a consumer
# project builds against the installed CMake package and against pkg-config, and its
# drawing order equals bspinfo --draw-order's.
# usage: install_consumer.sh BSPC BSPINFO SOURCE WORK BUILD_DIR GENERATOR CXX
source "$(dirname "$0")/common.sh"
build=$5 generator=$6 cxx=$7
prefix="$work/prefix"

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; finish; }
for f in bin/bspc bin/bspinfo include/gbsp/bsp/tree.h include/gbsp/bsp/traverse.h include/gbsp/gbspfile/gbsp_format.h include/gbsp/formats/map_input.h \
         include/gbsp/geom/vec.h include/gbsp/model/diagnostics.h lib/cmake/gbsp/gbspConfig.cmake \
         lib/cmake/gbsp/gbspConfigVersion.cmake lib/cmake/gbsp/gbspReaderTargets.cmake lib/cmake/gbsp/gbspCompilerTargets.cmake \
         lib/pkgconfig/gbsp.pc lib/pkgconfig/gbsp-reader.pc lib/libgbsp_reader.a \
         lib/libgbsp_core.a lib/libgbsp_formats.a share/man/man1/bspc.1 share/man/man1/bspinfo.1 share/doc/gbsp/gbsp-format.md share/doc/gbsp/cli.md; do
  [[ -e "$prefix/$f" ]] || fail "not installed: $f"
done
find "$prefix/include" -name '*.cpp' | grep -q . && fail "sources installed among the headers"
# One prefix: a consumer's include path gets include/, whose only entry is gbsp/.
[[ $(ls "$prefix/include") == gbsp ]] || fail "headers installed outside include/gbsp/: $(ls "$prefix/include" | tr '\n' ' ')"
# The installed package must not point back into the source or build tree.
grep -rlF -e "$source/" -e "$build" "$prefix/lib/cmake" "$prefix/lib/pkgconfig" && fail "the installed package refers to the build or source tree"
"$prefix/bin/bspc" --version | grep -q '^bspc (gbsp)' || fail "installed bspc runs"

"$prefix/bin/bspc" "$source/maps/hall.obj" -o "$work/hall.gbsp" -q
eye=(0 -4 2)
"$prefix/bin/bspinfo" "$work/hall.gbsp" --draw-order "${eye[0]},${eye[1]},${eye[2]}" >"$work/expected.txt"
[[ $(wc -l <"$work/expected.txt") -gt 10 ]] || fail "bspinfo --draw-order printed a draw order"

# CMake consumer. Only the prefix is given: nothing from this build tree.
cmake -S "$source/tests/pipeline/consumer" -B "$work/consumer" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" >"$work/consumer-configure.log" 2>&1 ||
  { cat "$work/consumer-configure.log"; fail "consumer: configure with find_package(gbsp)"; finish; }
cmake --build "$work/consumer" >"$work/consumer-build.log" 2>&1 ||
  { tail -30 "$work/consumer-build.log"; fail "consumer: build"; finish; }
"$work/consumer/draw_order" "$work/hall.gbsp" "${eye[@]}" >"$work/consumer.txt"
cmp -s "$work/expected.txt" "$work/consumer.txt" && pass "CMake consumer: same draw order as bspinfo ($(wc -l <"$work/expected.txt") fragments)" ||
  { diff "$work/expected.txt" "$work/consumer.txt" | head; fail "CMake consumer: draw order differs"; }

# pkg-config consumer.
if command -v pkg-config >/dev/null; then
  flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs gbsp) || fail "pkg-config gbsp"
  "$cxx" -O1 "$source/tests/pipeline/consumer/draw_order.cpp" -o "$work/draw_order_pc" $flags 2>"$work/pc.log" ||
    { head -20 "$work/pc.log"; fail "pkg-config consumer: build"; }
  if [[ -x "$work/draw_order_pc" ]]; then
    "$work/draw_order_pc" "$work/hall.gbsp" "${eye[@]}" | cmp -s - "$work/expected.txt" && pass "pkg-config consumer: same draw order" ||
      fail "pkg-config consumer: draw order differs"
  fi
else
  echo "note: pkg-config not installed; the pkg-config consumer is skipped"
fi
finish
