# Fuzzing (docs/fuzzing.md). Two parts:
#  - replay drivers, built in every test build: each fuzz target's entry point run over its
#    seed corpus and the inputs that once crashed it (tests/fuzz/crashes/), as ctest tests;
#  - libFuzzer executables, built only with GBSP_FUZZ=ON and clang (the root CMakeLists.txt
#    then instruments everything with -fsanitize=fuzzer-no-link,address,undefined).
set(GBSP_FUZZ_TARGETS obj gbsp map map_values query)
# What each target links: the readers; the query target also compiles its level and answers
# through bspinfo's own query code (tools/bspinfo/query_cli.cpp).
set(GBSP_FUZZ_LIBS_obj gbsp_formats)
set(GBSP_FUZZ_LIBS_gbsp gbsp_formats)
set(GBSP_FUZZ_LIBS_map gbsp_formats)
set(GBSP_FUZZ_LIBS_map_values gbsp_formats gbsp_entity)
set(GBSP_FUZZ_LIBS_query gbsp_compile gbsp_toolcommon)
set(GBSP_FUZZ_SOURCES_query ${CMAKE_SOURCE_DIR}/tools/bspinfo/query_cli.cpp)

foreach(target ${GBSP_FUZZ_TARGETS})
  add_executable(fuzz_${target}_replay fuzz_${target}.cpp replay_main.cpp ${GBSP_FUZZ_SOURCES_${target}})
  target_link_libraries(fuzz_${target}_replay PRIVATE ${GBSP_FUZZ_LIBS_${target}})
  target_include_directories(fuzz_${target}_replay PRIVATE ${CMAKE_SOURCE_DIR}/tools)
  set(replay_inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
    list(APPEND replay_inputs ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${target})
  endif()
  add_test(NAME fuzz_replay.${target} COMMAND fuzz_${target}_replay ${replay_inputs})
  set_tests_properties(fuzz_replay.${target} PROPERTIES LABELS "fuzz")
endforeach()

if(GBSP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GBSP_FUZZ=ON needs clang (libFuzzer): configure with CXX=clang++ CC=clang")
  endif()
  foreach(target ${GBSP_FUZZ_TARGETS})
    add_executable(fuzz_${target} fuzz_${target}.cpp ${GBSP_FUZZ_SOURCES_${target}})
    target_link_libraries(fuzz_${target} PRIVATE ${GBSP_FUZZ_LIBS_${target}})
    target_include_directories(fuzz_${target} PRIVATE ${CMAKE_SOURCE_DIR}/tools)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
