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

# Every JSON output against its schema in docs/schemas/ (skipped without python3-jsonschema).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.json_schemas
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json_schemas.py $<TARGET_FILE:bspc>
                   $<TARGET_FILE:bspinfo> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/json_schemas ${GBSP_QUAKE_MAPS})
  set_tests_properties(cli.json_schemas PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# bspinfo's command line: conflicting and dependent options are usage errors, --help has no
# parser artefacts.
add_test(NAME cli.bspinfo_usage
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bspinfo_usage.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bspinfo_usage)
set_tests_properties(cli.bspinfo_usage PROPERTIES TIMEOUT 120)

# bspinfo --svg at level scale: the view box holds the level, no splitting line leaves it
# (the Quake levels when present, and the bundled maps).
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.svg_level_scale
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_svg.py $<TARGET_FILE:bspc>
                   $<TARGET_FILE:bspinfo> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/svg_level_scale ${GBSP_QUAKE_MAPS})
  set_tests_properties(cli.svg_level_scale PROPERTIES TIMEOUT 600)
endif()

# bspinfo --svg-leaves: the leaf polygons tile the plan, a point inside each is in its leaf
# (bspinfo --query), visible counts and fills follow the PVS rows (the sample .map files and
# the Quake levels when present).
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.svg_leaves
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_svg_leaves.py $<TARGET_FILE:bspc>
                   $<TARGET_FILE:bspinfo> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/svg_leaves ${GBSP_QUAKE_MAPS})
  set_tests_properties(cli.svg_leaves PROPERTIES TIMEOUT 600)
endif()

# bspinfo --export-gltf loaded back with tinygltf: a named node per brush, materials, fragments.
find_path(GBSP_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
add_executable(gbsp_gltf_export_tests gltf_export_test.cpp)
target_include_directories(gbsp_gltf_export_tests SYSTEM PRIVATE ${GBSP_TINYGLTF_INCLUDE_DIR})
target_link_libraries(gbsp_gltf_export_tests PRIVATE gbsp_gltf nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_gltf_export_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}"
  BSPC_PATH="$<TARGET_FILE:bspc>" BSPINFO_PATH="$<TARGET_FILE:bspinfo>")
add_dependencies(gbsp_gltf_export_tests bspc bspinfo)
gtest_discover_tests(gbsp_gltf_export_tests DISCOVERY_TIMEOUT 60)

# Every example command of the docs (README, docs/cli.md, docs/entities.md, docs/verify.md,
# docs/quake-map.md, the man pages' EXAMPLES) runs as written; unmarked command blocks fail.
if(Python3_Interpreter_FOUND)
  add_test(NAME cli.doc_examples
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/doc_examples.py $<TARGET_FILE_DIR:bspc>
                   $<TARGET_FILE_DIR:gbsp_mapgen> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/doc_examples
                   ${GBSP_QUAKE_MAPS})
  set_tests_properties(cli.doc_examples PROPERTIES TIMEOUT 900)
endif()

# mapgen's command line: --help for users, the man page and docs/cli.md in step, exit codes.
add_test(NAME cli.mapgen_usage
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mapgen_usage.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mapgen_usage $<TARGET_FILE:gbsp_mapgen>)
set_tests_properties(cli.mapgen_usage PROPERTIES TIMEOUT 120)

# bspc's heap on huge pages (GBSP_HUGE_PAGES, the run again with glibc.malloc.hugetlb=1): the
# line -v prints, the policy by size, a user's own tunable kept, the same bytes and errors.
add_test(NAME cli.huge_pages
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/huge_pages.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/huge_pages)
set_tests_properties(cli.huge_pages PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
