# Portals, the outside flood, leaks, PRT1 and pointfiles (lib/gbsp/portals).
add_executable(gbsp_portals_tests portals_test.cpp)
target_link_libraries(gbsp_portals_tests PRIVATE gbsp_vis gbsp_portals gbsp_compile gbsp_formats GTest::gtest GTest::gtest_main)
target_include_directories(gbsp_portals_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(gbsp_portals_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_portals_tests TEST_PREFIX "portals." DISCOVERY_TIMEOUT 60)
