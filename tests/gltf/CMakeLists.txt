# glTF input and coplanar merging: unit tests, the map generator, and the check that the
# committed glTF maps are what the generator writes.
# Draco: the encoder for the Draco versions of the test maps.
find_package(draco CONFIG REQUIRED)
add_executable(gltf_mapgen gltf_mapgen.cpp)
target_link_libraries(gltf_mapgen PRIVATE gbsp_compile gbsp_formats draco::draco nlohmann_json::nlohmann_json)

add_executable(gbsp_gltf_tests gltf_reader_test.cpp merge_test.cpp gltf_maps_test.cpp)
target_link_libraries(gbsp_gltf_tests PRIVATE gbsp_compile gbsp_formats gbsp_gltf gbsp_mesh nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_gltf_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_gltf_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gltf)

# The files in maps/gltf/ and tests/bad/gltf/ are generated; regenerate them and compare.
add_test(NAME gltf.generated_files_up_to_date
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:gltf_mapgen> -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/regenerated -P ${CMAKE_CURRENT_SOURCE_DIR}/check_generated.cmake)
set_tests_properties(gltf.generated_files_up_to_date PROPERTIES LABELS gltf TIMEOUT 60)

# The glTF fuzz target (docs/fuzzing.md): replayed over the glTF maps and the bad-glTF
# corpus in every build; a libFuzzer executable with GBSP_FUZZ=ON.
add_executable(fuzz_gltf_replay fuzz_gltf.cpp ${CMAKE_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
target_link_libraries(fuzz_gltf_replay PRIVATE gbsp_gltf gbsp_mesh)
add_test(NAME fuzz_replay.gltf COMMAND fuzz_gltf_replay ${CMAKE_SOURCE_DIR}/maps/gltf ${CMAKE_SOURCE_DIR}/tests/bad/gltf)
set_tests_properties(fuzz_replay.gltf PROPERTIES LABELS "fuzz;gltf")
if(GBSP_FUZZ)
  add_executable(fuzz_gltf fuzz_gltf.cpp)
  target_link_libraries(fuzz_gltf PRIVATE gbsp_gltf gbsp_mesh)
  target_link_options(fuzz_gltf PRIVATE -fsanitize=fuzzer)
endif()

# The shared Quake levels as glTF (gltf_mapgen --round), compiled with --verify.
add_test(NAME gltf.shared_levels
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shared_levels.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/shared_levels $<TARGET_FILE:gltf_mapgen> ${GBSP_QUAKE_MAPS})
# Six compiles of retrojam1 with --verify, three of them sealed (the PVS and its check): about
# 140 s each on a loaded 2-core machine, so the limit leaves room (a hang still ends).
set_tests_properties(gltf.shared_levels PROPERTIES LABELS gltf TIMEOUT 900)
