# The potentially visible set (lib/gbsp/vis): clusters, rows, modes, a corridor with turns, the Visibility
# lump, the portal file, and the oracle's conservative check on the bundled and shared levels.
add_executable(gbsp_vis_tests vis_test.cpp portal_file_test.cpp)
target_link_libraries(gbsp_vis_tests PRIVATE gbsp_vis gbsp_verify gbsp_compile gbsp_formats GTest::gtest GTest::gtest_main)
target_include_directories(gbsp_vis_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(gbsp_vis_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_vis_tests TEST_PREFIX "vis." DISCOVERY_TIMEOUT 60)
