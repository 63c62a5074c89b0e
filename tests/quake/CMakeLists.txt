# Quake .map input (docs/quake-map.md): the tokenizer, the parser, brushes from planes, the
# texture projection, contents, and the shared levels against their OBJ versions; then every
# .map compiled by bspc with --verify.
add_executable(gbsp_quake_tests quake_map_test.cpp)
target_link_libraries(gbsp_quake_tests PRIVATE gbsp_formats gbsp_quake GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_quake_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_quake_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS quake)

# The brush classes and keys as qbsp's users check them: small maps of tests/maps/ compiled
# in-process, asked for contents at a point, traces, drawn faces and visibility.
add_executable(gbsp_quake_feature_tests quake_features_test.cpp)
target_link_libraries(gbsp_quake_feature_tests PRIVATE gbsp_compile gbsp_formats gbsp_quake GTest::gtest GTest::gtest_main)
target_include_directories(gbsp_quake_feature_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(gbsp_quake_feature_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_quake_feature_tests TEST_PREFIX "quake." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS quake)

# bspc --verify on the sample map and on each shared .map that is present: exit 0.
set(quake_verify_maps ${CMAKE_SOURCE_DIR}/maps/hall.map)
foreach(level qbspfeatures q1_mountain retrojam1_ericw hl_basic q2_liquids)
  if(EXISTS ${GBSP_QUAKE_MAPS}/${level}.map)
    list(APPEND quake_verify_maps ${GBSP_QUAKE_MAPS}/${level}.map)
  endif()
endforeach()
foreach(map ${quake_verify_maps})
  get_filename_component(name ${map} NAME_WE)
  add_test(NAME quake.verify.${name}
           COMMAND $<TARGET_FILE:bspc> ${map} --verify -q -o ${CMAKE_CURRENT_BINARY_DIR}/${name}.gbsp)
  set_tests_properties(quake.verify.${name} PROPERTIES LABELS quake TIMEOUT 120)
endforeach()

# -MD names the .map in the depfile.
add_test(NAME quake.depfile_lists_map
         COMMAND bash -c "\"$1\" \"$2\" -q -MD -o \"$3.gbsp\" && grep -qF -- \"$2\" \"$3.gbsp.d\"" depfile
                 $<TARGET_FILE:bspc> ${CMAKE_SOURCE_DIR}/maps/hall.map ${CMAKE_CURRENT_BINARY_DIR}/hall-md)
set_tests_properties(quake.depfile_lists_map PROPERTIES LABELS quake TIMEOUT 60)
