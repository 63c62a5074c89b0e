# Correctness of the scalable build: choosers, early exit, parallel determinism, the level
# generator. No timings here (speed is measured by bench/, see docs/benchmarks.md).
add_executable(gbsp_perf_tests perf_test.cpp)
target_link_libraries(gbsp_perf_tests PRIVATE gbsp_levelgen gbsp_formats GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_perf_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_perf_tests DISCOVERY_TIMEOUT 60)
