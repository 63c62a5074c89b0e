# Hostile and careless input (docs/exit-codes.md, "Limits" and "Growth"): the inputs that once
# made a stage grow much faster than the input, built by hostile_maps.h at the size a test
# needs; make_hostile writes them for the benchmarks (docs/benchmarks.md, "Growth").
add_executable(make_hostile make_hostile.cpp)

add_executable(gbsp_hostile_tests growth_test.cpp hostile_input_test.cpp)
target_link_libraries(gbsp_hostile_tests PRIVATE gbsp_compile gbsp_verify gbsp_formats GTest::gtest GTest::gtest_main)
target_include_directories(gbsp_hostile_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
target_compile_definitions(gbsp_hostile_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_hostile_tests TEST_PREFIX "hostile." DISCOVERY_TIMEOUT 60)

add_test(NAME hostile.cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_cli.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile_cli $<TARGET_FILE:make_hostile>)
set_tests_properties(hostile.cli PROPERTIES TIMEOUT 300)
