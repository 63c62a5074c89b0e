# The exact oracle: real and bundled maps verify clean, planted faults are caught, thousands
# of generated robustness scenes compile to trees with 0 violations, and the tools' --verify.
add_executable(gbsp_verify_tests verify_test.cpp faults_test.cpp scenes_test.cpp cli_verify_test.cpp float32_test.cpp)
target_link_libraries(gbsp_verify_tests PRIVATE gbsp_compile gbsp_verify gbsp_formats gbsp_mesh gbsp_levelgen GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_verify_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}"
  BSPC_PATH="$<TARGET_FILE:bspc>" BSPINFO_PATH="$<TARGET_FILE:bspinfo>")
add_dependencies(gbsp_verify_tests bspc bspinfo)
# Under the sanitizers (about 20 times slower) the generated-scene suites run a tenth of
# their seeds; every seed still runs in the normal build.
if(GBSP_SANITIZE)
  target_compile_definitions(gbsp_verify_tests PRIVATE GBSP_SCENE_SEED_DIVISOR=10)
endif()
gtest_discover_tests(gbsp_verify_tests DISCOVERY_TIMEOUT 60)

# The reduced float32 failure from ../shared/maps/regress, through the tool as a user runs it.
set(GBSP_REGRESS_MAPS "${GBSP_QUAKE_MAPS}/../regress")
if(EXISTS ${GBSP_REGRESS_MAPS}/near-parallel-splitter.obj)
  add_test(NAME verify.regress.nearParallelSplitter
           COMMAND bspc ${GBSP_REGRESS_MAPS}/near-parallel-splitter.obj -o ${CMAKE_CURRENT_BINARY_DIR}/near-parallel-splitter.gbsp --verify -q)
  add_test(NAME verify.regress.nearParallelSplitterFromFile
           COMMAND bspinfo --verify ${CMAKE_CURRENT_BINARY_DIR}/near-parallel-splitter.gbsp)
  set_tests_properties(verify.regress.nearParallelSplitterFromFile PROPERTIES DEPENDS verify.regress.nearParallelSplitter
                       PASS_REGULAR_EXPRESSION "epsilon [^:]*: 0 violations[^@]*area coverage +[0-9]+ tested +0 violations")
endif()
