# Pipeline tests: deterministic bytes, depfiles with Make and Ninja, exit codes, output
# hygiene, man pages in step with --help, pictures, install + consumer project, the glTF
# validator, Debug-vs-Release bytes. Shell scripts run the real tools as a build would.
set(GBSP_PIPELINE_ARGS $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo> ${CMAKE_SOURCE_DIR})
set(GBSP_PIPELINE_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)

add_executable(gbsp_pipeline_tests pictures_test.cpp driver_test.cpp)
target_link_libraries(gbsp_pipeline_tests PRIVATE gbsp_viz gbsp_toolcommon gbsp_compile nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_pipeline_tests PRIVATE GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_BSPC="$<TARGET_FILE:bspc>"
                           GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
add_dependencies(gbsp_pipeline_tests bspc)
gtest_discover_tests(gbsp_pipeline_tests TEST_PREFIX "pipeline." DISCOVERY_TIMEOUT 60)

function(gbsp_pipeline_test name script)
  add_test(NAME pipeline.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${GBSP_PIPELINE_ARGS} ${GBSP_PIPELINE_WORK}/${name} ${ARGN})
  set_tests_properties(pipeline.${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endfunction()

# Quake levels for the determinism test, when present (the smallest two: seconds, not minutes).
set(GBSP_DETERMINISM_EXTRA "")
foreach(level qbspfeatures q1_mountain)
  if(EXISTS ${GBSP_QUAKE_MAPS}/${level}.obj)
    list(APPEND GBSP_DETERMINISM_EXTRA ${GBSP_QUAKE_MAPS}/${level}.obj)
  endif()
endforeach()
# The layering rules: no folder cycles, the library includes no reader or tool, and never
# prints, exits or touches process-wide state (tests/pipeline/layering.py).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME pipeline.layering COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering.py ${CMAKE_SOURCE_DIR})
# No function of lib/ or formats/ over 150 lines (tests/pipeline/function_length.py), measured
# by Universal Ctags (scripts/setup.sh installs it); without it the test fails and says so.
find_program(GBSP_CTAGS NAMES ctags-universal universal-ctags ctags)
add_test(NAME pipeline.function_length COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/function_length.py
                                               ${CMAKE_SOURCE_DIR} ${GBSP_CTAGS})
# Every C++ source formatted with the root .clang-format.
add_test(NAME pipeline.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clang_format.sh ${CMAKE_SOURCE_DIR})
gbsp_pipeline_test(determinism determinism.sh ${GBSP_DETERMINISM_EXTRA})
gbsp_pipeline_test(exit_codes exit_codes.sh)
gbsp_pipeline_test(hygiene hygiene.sh)
gbsp_pipeline_test(streams streams.sh)
# Plugins that misbehave (a data symbol for the entry point, a crash, a hang, invalid UTF-8),
# for the hardening test: bspc probes plugins in a child process.
set(GBSP_HOSTILE_PLUGINS "")
foreach(kind data_symbol=1 crash=2 hang=3 bad_utf8=4)
  string(REPLACE "=" ";" kind_parts ${kind})
  list(GET kind_parts 0 kind_name)
  list(GET kind_parts 1 kind_number)
  add_library(hostile_${kind_name} MODULE hostile_plugins/hostile_plugin.cpp)
  target_include_directories(hostile_${kind_name} PRIVATE ${CMAKE_SOURCE_DIR}/lib)
  target_compile_definitions(hostile_${kind_name} PRIVATE HOSTILE_KIND=${kind_number})
  set_target_properties(hostile_${kind_name} PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/hostile_plugins)
  list(APPEND GBSP_HOSTILE_PLUGINS hostile_${kind_name})
endforeach()
gbsp_pipeline_test(hardening hardening.sh ${CMAKE_CURRENT_BINARY_DIR}/hostile_plugins)
add_custom_target(hostile_plugins ALL DEPENDS ${GBSP_HOSTILE_PLUGINS})
gbsp_pipeline_test(man_help man_help.sh)
# Relative names from another folder (../proj/build/maps/x.gbsp), depfiles followed from
# there, outputs into folders that do not exist.
gbsp_pipeline_test(relative_paths relative_paths.sh)
# The format version the documents state is the one bspc writes.
gbsp_pipeline_test(format_version format_version.sh)
find_program(GBSP_MAKE_PROGRAM NAMES make gmake)
if(GBSP_MAKE_PROGRAM)
  gbsp_pipeline_test(depfile depfile.sh)
endif()

# Install into a temporary prefix and build tests/pipeline/consumer against it. Needs the
# build finished (ctest runs after it), so it only reads this build tree.
gbsp_pipeline_test(install_consumer install_consumer.sh ${CMAKE_BINARY_DIR} ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER})
# The reader component alone (gbsp::reader, gbsp-reader.pc): tests/pipeline/consumer_reader
# built with the compiler's packages made unfindable, the archive's symbols, and the examples
# of docs/library.md.
gbsp_pipeline_test(install_reader install_reader.sh ${CMAKE_BINARY_DIR} ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER})

# The Khronos glTF validator (npm package gltf-validator) on bspinfo --export-gltf output;
# skipped when node is missing or the package cannot be installed.
set(GBSP_GLTF_EXTRA "")
if(EXISTS ${GBSP_QUAKE_MAPS}/qbspfeatures.obj)
  set(GBSP_GLTF_EXTRA ${GBSP_QUAKE_MAPS}/qbspfeatures.obj)
endif()
gbsp_pipeline_test(gltf_validator gltf_validator.sh ${GBSP_GLTF_EXTRA})

# Debug and Release builds give the same bytes: a second, minimal build of bspc in the other
# configuration (reused between runs), compiling the sample maps.
option(GBSP_TEST_DEBUG_RELEASE "Test that Debug and Release builds of bspc write the same bytes (builds bspc twice)" ON)
if(GBSP_TEST_DEBUG_RELEASE AND CMAKE_BUILD_TYPE)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    set(GBSP_OTHER_BUILD_TYPE Release)
  else()
    set(GBSP_OTHER_BUILD_TYPE Debug)
  endif()
  gbsp_pipeline_test(debug_release debug_release.sh ${CMAKE_CURRENT_BINARY_DIR}/other-build ${GBSP_OTHER_BUILD_TYPE}
                     ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER} ${GBSP_DETERMINISM_EXTRA})
  set_tests_properties(pipeline.debug_release PROPERTIES TIMEOUT 900)
endif()
