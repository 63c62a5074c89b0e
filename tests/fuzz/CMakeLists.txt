# Fuzzing (docs/fuzzing.md). Two parts:
#  - replay drivers, built in every test build: each fuzz target's entry point run over its
#    seed corpus and the inputs that once crashed it (tests/fuzz/crashes/), as ctest tests;
#  - libFuzzer executables, built only with GBSP_FUZZ=ON and clang (the root CMakeLists.txt
#    then instruments everything with -fsanitize=fuzzer-no-link,address,undefined).
set(GBSP_FUZZ_TARGETS obj gbsp map)

foreach(target ${GBSP_FUZZ_TARGETS})
  add_executable(fuzz_${target}_replay fuzz_${target}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${target}_replay PRIVATE gbsp_formats)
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
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE gbsp_formats)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
