# Solid space: leaf contents, point and trace queries against brute force, the .gbsp leaves
# lump, and the oracle's space checks catching planted faults.
add_executable(gbsp_space_tests space_test.cpp cells_test.cpp box_trace_test.cpp mesh_solids_test.cpp)
target_link_libraries(gbsp_space_tests PRIVATE gbsp_compile gbsp_verify gbsp_formats gbsp_viz GTest::gtest GTest::gtest_main)
target_include_directories(gbsp_space_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/verify ${CMAKE_SOURCE_DIR}/tests/unit)
target_compile_definitions(gbsp_space_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_space_tests DISCOVERY_TIMEOUT 60)

add_executable(gbsp_fill_tests fill_test.cpp piece_merge_test.cpp tjunction_test.cpp ${CMAKE_SOURCE_DIR}/tests/unit/raster.cpp
                               ${CMAKE_SOURCE_DIR}/tests/unit/coverage_raster.cpp)
target_link_libraries(gbsp_fill_tests PRIVATE gbsp_compile gbsp_verify gbsp_formats GTest::gtest GTest::gtest_main)
target_include_directories(gbsp_fill_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
target_compile_definitions(gbsp_fill_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_fill_tests TEST_PREFIX "space." DISCOVERY_TIMEOUT 60)

add_test(NAME space.bspinfoQueries
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/query_cli.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/query_cli)
