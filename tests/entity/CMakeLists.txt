# Entity manifests, the entity lump, state machines at run time and plugin loading.
add_executable(gbsp_entity_tests
  condition_test.cpp
  dump_and_limits_test.cpp
  manifest_test.cpp
  lump_test.cpp
  runtime_test.cpp
  plugin_test.cpp)
target_link_libraries(gbsp_entity_tests PRIVATE gbsp_entity GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_entity_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}"
  GBSP_KNIGHTS_PLUGIN="$<TARGET_FILE:knights_plugin>"
  GBSP_PLUGIN_DIR="$<TARGET_FILE_DIR:knights_plugin>")
add_dependencies(gbsp_entity_tests knights_plugin)
gtest_discover_tests(gbsp_entity_tests DISCOVERY_TIMEOUT 60)

# The tools end to end: compile the demo map, dump it, compile the dump, compare the bytes;
# run the demo and compare its transcript.
add_test(NAME entity.tools_round_trip
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/round_trip.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
          $<TARGET_FILE:knights_plugin> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/round_trip
          ${GBSP_QUAKE_MAPS})
add_test(NAME entity.knights_demo_transcript
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_transcript.sh $<TARGET_FILE:knights_demo>
          ${CMAKE_BINARY_DIR}/maps/knights.gbsp $<TARGET_FILE_DIR:knights_plugin>
          ${CMAKE_CURRENT_SOURCE_DIR}/knights_transcript.txt)

# The manifest JSON Schema against the demo manifest, the canonical dump of the demo map and
# the Quake levels' entity lists (skipped without python3-jsonschema).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME entity.manifest_schema
    COMMAND ${CMAKE_COMMAND} -E env bash -c
            "$<TARGET_FILE:bspinfo> ${CMAKE_BINARY_DIR}/maps/knights.gbsp --entities > ${CMAKE_CURRENT_BINARY_DIR}/knights.canonical.json && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_schema.py ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/knights.canonical.json ${GBSP_QUAKE_MAPS}")
  set_tests_properties(entity.manifest_schema PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The entity fuzz target (entity lump decoder and manifest compiler): replayed over the demo
# manifest, the bad-manifest corpus and a compiled lump in every build; a libFuzzer executable
# with GBSP_FUZZ=ON.
add_executable(fuzz_entities_replay fuzz_entities.cpp ${CMAKE_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
target_link_libraries(fuzz_entities_replay PRIVATE gbsp_entity)
add_test(NAME fuzz_replay.entities
  COMMAND fuzz_entities_replay ${CMAKE_SOURCE_DIR}/maps/knights/knights.ents.json
          ${CMAKE_SOURCE_DIR}/tests/bad/entities ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz_replay.entities PROPERTIES LABELS "fuzz")
# The geometry sources' JSON (OBJ entity comments, glTF node extras): fuzz_map_entities.
add_executable(fuzz_map_entities_replay fuzz_map_entities.cpp ${CMAKE_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
target_link_libraries(fuzz_map_entities_replay PRIVATE gbsp_entity gbsp_gltf gbsp_formats)
add_test(NAME fuzz_replay.map_entities
  COMMAND fuzz_map_entities_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus_map_entities)
set_tests_properties(fuzz_replay.map_entities PROPERTIES LABELS "fuzz")
if(GBSP_FUZZ)
  add_executable(fuzz_map_entities fuzz_map_entities.cpp)
  target_link_libraries(fuzz_map_entities PRIVATE gbsp_entity gbsp_gltf gbsp_formats)
  target_link_options(fuzz_map_entities PRIVATE -fsanitize=fuzzer)
  add_executable(fuzz_entities fuzz_entities.cpp)
  target_link_libraries(fuzz_entities PRIVATE gbsp_entity)
  target_link_options(fuzz_entities PRIVATE -fsanitize=fuzzer)
endif()
