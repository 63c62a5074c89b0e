# The exact oracle: real and bundled maps verify clean, planted faults are caught, thousands
# of generated robustness scenes compile to trees with 0 violations, and the tools' --verify.
add_executable(gbsp_verify_tests verify_test.cpp faults_test.cpp scenes_test.cpp cli_verify_test.cpp)
target_link_libraries(gbsp_verify_tests PRIVATE gbsp_verify gbsp_formats GTest::gtest GTest::gtest_main)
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
