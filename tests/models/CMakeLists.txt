# Submodels (lib/gbsp/compile/models.h): brush entities as models of their own, the models lump,
# the shared levels' models verified; bspinfo's per-model statistics, --verify and queries.
add_executable(gbsp_models_tests models_test.cpp)
target_link_libraries(gbsp_models_tests PRIVATE gbsp_compile gbsp_formats GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_models_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_models_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS models)

add_test(NAME models.cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/models_cli.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/models_cli)
set_tests_properties(models.cli PROPERTIES LABELS models TIMEOUT 120)
