# End-to-end tests of the tools as a user runs them: bspc writes a file, bspinfo reads it,
# and the JSON drawing order is checked by the raster check from its vertices alone.
add_executable(gbsp_cli_tests cli_test.cpp ${CMAKE_SOURCE_DIR}/tests/unit/raster.cpp)
target_include_directories(gbsp_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
target_link_libraries(gbsp_cli_tests PRIVATE gbsp_formats nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_cli_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}"
  BSPC_PATH="$<TARGET_FILE:bspc>" BSPINFO_PATH="$<TARGET_FILE:bspinfo>")
add_dependencies(gbsp_cli_tests bspc bspinfo)
gtest_discover_tests(gbsp_cli_tests DISCOVERY_TIMEOUT 60)
