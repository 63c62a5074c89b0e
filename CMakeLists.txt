cmake_minimum_required(VERSION 3.20)
project(gbsp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Autopartitioned BSP map compiler with an exact oracle")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GBSP_BUILD_TESTS "Build the test suite" ON)
option(GBSP_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(GBSP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GBSP_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# Determinism: the same source gives the same bits in Debug and Release. No fused
# multiply-add contraction, never fast-math (see docs/epsilon-policy.md).
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
if(GBSP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GBSP_FUZZ)
  # libFuzzer (tests/fuzz, docs/fuzzing.md): coverage instrumentation and ASan+UBSan in
  # every target, so the fuzzers see and check the library code they call.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

# fmt: type-safe formatting for the tools' text output (the library never prints).
find_package(fmt REQUIRED)
# CLI11: command-line parsing with typed options, unknown-option errors and --help text.
find_package(CLI11 CONFIG REQUIRED)
# nlohmann-json: JSON for bspinfo --json, stats and entity manifests; tinygltf needs it too.
find_package(nlohmann_json 3 REQUIRED)
# TBB: task parallelism for building independent subtrees (deterministic by construction).
find_package(TBB REQUIRED)

add_subdirectory(lib)
# The input readers (OBJ, glTF, Quake .map), above the library: formats/.
add_subdirectory(formats)
add_subdirectory(tools)
# Install rules, the CMake package and the pkg-config file (cmake/GbspInstall.cmake).
include(cmake/GbspInstall.cmake)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()

if(GBSP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GBSP_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# Last, so that ctest knows every test when it reads the `slow` labels (tests/slow/).
if(GBSP_BUILD_TESTS)
  add_subdirectory(tests/slow)
endif()
