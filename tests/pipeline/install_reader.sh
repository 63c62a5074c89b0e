#!/usr/bin/env bash
# The reader component of the installed package: cmake --install into a temporary prefix,
# then
#   - libgbsp_reader.a links on its own (zlib and dl only) and holds no TBB, OpenMesh, CGAL,
#     draco or nlohmann-json symbols;
#   - tests/pipeline/consumer_reader, configured with find_package() of CGAL, TBB, OpenMesh,
#     draco and nlohmann_json disabled, builds against find_package(gbsp COMPONENTS reader)
#     and answers point queries and traces as bspinfo --query does;
#   - gbsp-reader.pc builds the same program; an unknown component is refused by name;
#   - docs/library.md shows those files as they are and its examples run (doc_blocks.py).
# usage: install_reader.sh BSPC BSPINFO SOURCE WORK BUILD_DIR GENERATOR CXX
source "$(dirname "$0")/common.sh"
build=$5 generator=$6 cxx=$7
prefix="$work/prefix"
disabled=(-DCMAKE_DISABLE_FIND_PACKAGE_CGAL=ON -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenMesh=ON
          -DCMAKE_DISABLE_FIND_PACKAGE_draco=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; finish; }
for f in lib/libgbsp_reader.a lib/cmake/gbsp/gbspReaderTargets.cmake lib/cmake/gbsp/gbspCompilerTargets.cmake \
         lib/pkgconfig/gbsp-reader.pc include/gbsp/gbspfile/gbsp_format.h include/gbsp/query/query.h \
         include/gbsp/vis/visibility.h include/gbsp/entity/runtime.h; do
  [[ -e "$prefix/$f" ]] || fail "not installed: $f"
done
archive="$prefix/lib/libgbsp_reader.a"
[[ -f "$archive" ]] || finish

# The archive: no symbol of the compiler's dependencies, defined or referenced.
nm -C "$archive" >"$work/nm.txt" || fail "nm -C libgbsp_reader.a"
if grep -E '(^|[^A-Za-z_])(tbb|OpenMesh|CGAL|draco|nlohmann)::' "$work/nm.txt" >"$work/foreign.txt"; then
  fail "libgbsp_reader.a has $(wc -l <"$work/foreign.txt") symbols of TBB, OpenMesh, CGAL, draco or nlohmann-json, e.g.:"
  head -5 "$work/foreign.txt" | cut -c1-200
else
  pass "libgbsp_reader.a: $(grep -c ' T ' "$work/nm.txt") functions, none of TBB, OpenMesh, CGAL, draco or nlohmann-json"
fi
# Every object of it links with zlib and dl alone: a shared object of the whole archive with
# no undefined symbol left (a reader file calling into the compiler's code fails here). The
# sanitizer runtimes are passed when the build uses them.
sanitize=()
grep -q '__asan_' "$work/nm.txt" && sanitize+=(-fsanitize=address)
grep -q '__ubsan_' "$work/nm.txt" && sanitize+=(-fsanitize=undefined)
if "$cxx" -shared -o "$work/reader_whole.so" "${sanitize[@]}" -Wl,--whole-archive "$archive" -Wl,--no-whole-archive \
     -Wl,--no-undefined -lz -ldl 2>"$work/whole.log"; then
  pass "libgbsp_reader.a links on its own (zlib, dl)"
else
  fail "libgbsp_reader.a needs more than zlib and dl:"
  grep -o "undefined reference to \`[^']*'" "$work/whole.log" | sort -u | head -10
fi
# The reader's part of the package names none of the compiler's packages.
if grep -nE 'TBB|OpenMesh|CGAL|draco|nlohmann' "$prefix/lib/cmake/gbsp/gbspReaderTargets.cmake" "$prefix/lib/pkgconfig/gbsp-reader.pc"; then
  fail "the reader's targets or gbsp-reader.pc name a package of the compiler"
fi

# Queries: bspinfo --query's answers are the reference.
"$prefix/bin/bspc" "$source/maps/hall.obj" -o "$work/hall.gbsp" -q
queries=(
  "0 -4 2 0 10 2"       # from the hall's floor level into its far wall
  "0 -4 2 0 -4 -10"     # down through the floor
  "0 -4 2 0.5 -4.25 2"  # a short segment that hits nothing
  "0 0 -100 0 0 100"    # from below the map up through everything
  "3 -1 0.5 -7 6 3.5"   # a diagonal
)
: >"$work/queries.txt"
for q in "${queries[@]}"; do
  read -r x y z x2 y2 z2 <<<"$q"
  printf 'point %s %s %s\ntrace %s %s %s %s %s %s\n' "$x" "$y" "$z" "$x" "$y" "$z" "$x2" "$y2" "$z2" >>"$work/queries.txt"
done
"$prefix/bin/bspinfo" "$work/hall.gbsp" --query "$work/queries.txt" >"$work/expected.jsonl" ||
  { fail "bspinfo --query"; finish; }

# compare.py ANSWERS: the consumer's key=value lines against bspinfo's JSON lines, value for
# value (numbers exactly: the consumer prints 17 significant digits).
cat >"$work/compare.py" <<'EOF'
import json, sys
expected = [json.loads(line) for line in open(sys.argv[1])]
got = [line.split() for line in open(sys.argv[2]) if line.strip()]
if len(got) != len(expected):
    sys.exit(f"{len(got)} answers, bspinfo gave {len(expected)}")
hits = 0
for number, (want, words) in enumerate(zip(expected, got), 1):
    if words[0] != want["query"]:
        sys.exit(f"answer {number}: '{words[0]}', bspinfo answered '{want['query']}'")
    fields = dict(word.split("=", 1) for word in words[1:])
    for key, value in want.items():
        if key in ("query", "outside"):
            continue
        mine = fields.get(key)
        if mine is None:
            sys.exit(f"answer {number}: no {key}")
        if isinstance(value, bool):
            same = mine == ("1" if value else "0")
        elif isinstance(value, list):
            same = [float(v) for v in mine.split(",")] == [float(v) for v in value]
        elif isinstance(value, (int, float)):
            same = float(mine) == float(value)
        else:
            same = mine == value
        if not same:
            sys.exit(f"answer {number} ({want['query']}): {key}={mine}, bspinfo says {value}")
    hits += want.get("hit", False) is True
print(f"{len(got)} answers ({hits} traces hitting)")
EOF
run_consumer() {  # run_consumer PROGRAM OUTPUT
  : >"$2"
  for q in "${queries[@]}"; do
    # shellcheck disable=SC2086
    "$1" "$work/hall.gbsp" $q >>"$2" || return 1
  done
}

# CMake consumer, with the compiler's packages made unfindable.
cmake -S "$source/tests/pipeline/consumer_reader" -B "$work/consumer" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" "${disabled[@]}" >"$work/consumer-configure.log" 2>&1 ||
  { tail -30 "$work/consumer-configure.log"; fail "reader consumer: configure with find_package(gbsp COMPONENTS reader) and the compiler's packages disabled"; finish; }
cmake --build "$work/consumer" >"$work/consumer-build.log" 2>&1 ||
  { tail -30 "$work/consumer-build.log"; fail "reader consumer: build"; finish; }
if run_consumer "$work/consumer/query_map" "$work/consumer.txt" &&
   result=$(python3 "$work/compare.py" "$work/expected.jsonl" "$work/consumer.txt" 2>&1); then
  pass "CMake reader consumer: the same answers as bspinfo --query: $result"
else
  fail "CMake reader consumer: ${result:-query_map failed}"
fi
# What the reader brings to a link: zlib and dl, nothing of the compiler.
link=$(cd "$work/consumer" && cat $(find . -name link.txt -o -name build.ninja) 2>/dev/null)
grep -qE 'tbb|OpenMesh|CGAL|gmp|draco' <<<"$link" && fail "the reader consumer's link line names a compiler dependency"

# pkg-config consumer.
if command -v pkg-config >/dev/null; then
  flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs gbsp-reader) || fail "pkg-config gbsp-reader"
  grep -qE 'tbb|OpenMesh|gmp|draco' <<<"$flags" && fail "gbsp-reader.pc brings a compiler dependency: $flags"
  # shellcheck disable=SC2086
  if "$cxx" -O1 "$source/tests/pipeline/consumer_reader/query_map.cpp" -o "$work/query_map_pc" $flags 2>"$work/pc.log"; then
    run_consumer "$work/query_map_pc" "$work/pc.txt" && cmp -s "$work/pc.txt" "$work/consumer.txt" &&
      pass "pkg-config reader consumer: the same answers" || fail "pkg-config reader consumer: answers differ"
  else
    head -20 "$work/pc.log"
    fail "pkg-config reader consumer: build"
  fi
else
  echo "note: pkg-config not installed; the pkg-config consumer is skipped"
fi

# find_package's component handling: the reader alone defines no compiler target; an unknown
# component fails naming it.
mkdir -p "$work/probe"
cat >"$work/probe/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.20)
project(probe LANGUAGES CXX)
find_package(gbsp REQUIRED COMPONENTS ${PROBE_COMPONENTS})
if(NOT TARGET gbsp::reader)
  message(FATAL_ERROR "gbsp::reader is not defined")
endif()
if(PROBE_COMPONENTS STREQUAL "reader")
  foreach(target gbsp::core gbsp::formats gbsp::gbsp)
    if(TARGET ${target})
      message(FATAL_ERROR "${target} is defined")
    endif()
  endforeach()
endif()
EOF
cmake -S "$work/probe" -B "$work/probe/reader" -DCMAKE_PREFIX_PATH="$prefix" "${disabled[@]}" -DPROBE_COMPONENTS=reader \
      >"$work/probe-reader.log" 2>&1 && pass "COMPONENTS reader: no compiler target" ||
  { tail -5 "$work/probe-reader.log"; fail "COMPONENTS reader defines a compiler target or fails"; }
if cmake -S "$work/probe" -B "$work/probe/unknown" -DCMAKE_PREFIX_PATH="$prefix" "-DPROBE_COMPONENTS=reader;viewer" \
      >"$work/probe-unknown.log" 2>&1; then
  fail "COMPONENTS reader viewer: configured"
elif grep -q "unknown component 'viewer'" "$work/probe-unknown.log"; then
  pass "COMPONENTS viewer: refused by name"
else
  tail -8 "$work/probe-unknown.log"
  fail "COMPONENTS viewer: refused without naming it"
fi
# The compiler component is found with its packages, and not without them (the package asks
# for them when they are needed, not never).
cmake -S "$work/probe" -B "$work/probe/compiler" -DCMAKE_PREFIX_PATH="$prefix" -DPROBE_COMPONENTS=compiler \
      >"$work/probe-compiler.log" 2>&1 && pass "COMPONENTS compiler: found (with the reader)" ||
  { tail -5 "$work/probe-compiler.log"; fail "COMPONENTS compiler: not found"; }
cmake -S "$work/probe" -B "$work/probe/compiler-disabled" -DCMAKE_PREFIX_PATH="$prefix" "${disabled[@]}" -DPROBE_COMPONENTS=compiler \
      >"$work/probe-compiler-disabled.log" 2>&1 && fail "COMPONENTS compiler: found with TBB, CGAL, ... disabled" ||
  pass "COMPONENTS compiler: needs the compiler's packages"

# docs/library.md: its file blocks are these files, and its examples run against the prefix,
# in a folder holding the files it shows and the map it compiles.
mkdir -p "$work/doc"
cp "$source/maps/hall.obj" "$work/doc/"
PATH="$prefix/bin:$PATH" GBSP_PREFIX="$prefix" CXX="$cxx" CMAKE_GENERATOR="$generator" \
  python3 "$source/tests/pipeline/doc_blocks.py" "$source" docs/library.md "$work/doc" && pass "docs/library.md" ||
  fail "docs/library.md"
finish
