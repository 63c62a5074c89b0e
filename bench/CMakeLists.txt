# Benchmarks: they measure, never decide pass or fail (docs/benchmarks.md).
# Google Benchmark (Debian's libbenchmark-dev): repetitions, statistics and counters for the
# microbenchmarks without a harness of our own.
find_package(benchmark REQUIRED)

add_executable(gbsp_microbench micro.cpp)
target_link_libraries(gbsp_microbench PRIVATE gbsp_levelgen gbsp_formats benchmark::benchmark)

# Times draw orders of a compiled .gbsp (used by run_benchmarks.sh).
add_executable(gbsp_drawbench drawbench.cpp)
target_link_libraries(gbsp_drawbench PRIVATE gbsp_levelgen gbsp_formats fmt::fmt)

# Point contents, line and box traces on the largest shared level (docs/benchmarks.md).
if(NOT GBSP_QUAKE_MAPS)
  set(GBSP_QUAKE_MAPS "${CMAKE_SOURCE_DIR}/../shared/maps/quake")
endif()
add_executable(gbsp_querybench querybench.cpp)
target_link_libraries(gbsp_querybench PRIVATE gbsp_compile gbsp_levelgen gbsp_formats benchmark::benchmark)
target_compile_definitions(gbsp_querybench PRIVATE GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")

if(GBSP_BUILD_TESTS)
  add_test(NAME bench.querybenchRunsOnce COMMAND gbsp_querybench --benchmark_min_time=0.001)
  # CI runs every microbenchmark once on its smallest size, so that they keep building and
  # running; the numbers are not checked.
  add_test(NAME bench.microbenchmarksRunOnce
           COMMAND gbsp_microbench --benchmark_filter=/1000$|/1000/|split --benchmark_min_time=0.001)
  add_test(NAME bench.drawbenchRunsOnce
           COMMAND sh -c "$<TARGET_FILE:bspc> ${CMAKE_SOURCE_DIR}/maps/hall.obj -q -o ${CMAKE_CURRENT_BINARY_DIR}/hall.gbsp && $<TARGET_FILE:gbsp_drawbench> ${CMAKE_CURRENT_BINARY_DIR}/hall.gbsp 1")
endif()

# The end-to-end script once on a small generated level (it needs python3 for its table).
find_program(GBSP_PYTHON3 python3)
if(GBSP_BUILD_TESTS AND GBSP_PYTHON3)
  add_test(NAME bench.endToEndScriptRunsOnce
           COMMAND env RUNS=1 QUAKE_MAPS=/nonexistent EXHAUSTIVE_MAX=3000 FIRST_MAX=3000 SCALE=0
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/run_benchmarks.sh ${CMAKE_BINARY_DIR} 2000)
  # The PVS table's script once on a small sealed map, without the peer.
  add_test(NAME bench.visScriptRunsOnce
           COMMAND env RUNS=1 PAIRS=200 PEER=/nonexistent QUAKE_MAPS=${CMAKE_SOURCE_DIR}/tests/maps LEVELS=two_rooms
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/vis_benchmark.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(bench.visScriptRunsOnce PROPERTIES PASS_REGULAR_EXPRESSION "two_rooms +\\| full +\\| +[1-9][0-9]* +\\| +[1-9]")
  # The scale table's script once on two small generated levels: a row of stage figures each.
  add_test(NAME bench.scaleScriptRunsOnce
           COMMAND env RUNS=1 bash ${CMAKE_CURRENT_SOURCE_DIR}/scale_benchmark.sh ${CMAKE_BINARY_DIR} 1000 2000)
  set_tests_properties(bench.scaleScriptRunsOnce PROPERTIES PASS_REGULAR_EXPRESSION
                       "\\| 2,0[0-9][0-9] \\| [0-9.]+ / [1-9][0-9]* \\|.*\\| 2,0[0-9][0-9] \\| [0-9]")
  # The T-junction table's script once on a bundled map.
  add_test(NAME bench.tjunctionScriptRunsOnce
           COMMAND env RUNS=1 ${GBSP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tjunctions.py ${CMAKE_BINARY_DIR}
                   ${CMAKE_SOURCE_DIR}/maps/hall.map)
endif()
