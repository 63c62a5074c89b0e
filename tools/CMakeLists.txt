add_library(gbsp_toolcommon STATIC
  common/tool_common.cpp
  common/command_line.cpp
  common/depfile.cpp
  common/terminal.cpp
  common/progress.cpp
  common/canonical.cpp
  common/process.cpp
  common/outputs.cpp
  common/plugin_probe.cpp)
target_compile_definitions(gbsp_toolcommon PUBLIC GBSP_VERSION="${PROJECT_VERSION}")
target_include_directories(gbsp_toolcommon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# OpenSSL's libcrypto (Debian's libssl-dev): the SHA-256 of `bspinfo --canonical`, from a
# well-kept, FIPS 180-4 tested implementation rather than one of our own.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(gbsp_toolcommon PUBLIC gbsp_formats gbsp_entity fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(gbsp_toolcommon PRIVATE OpenSSL::Crypto)

add_executable(bspc bspc/main.cpp bspc/bspc_options.cpp bspc/bspc_report.cpp)
# gbsp_compile: the compile driver (lib/gbsp/compile), which brings every stage's library.
target_link_libraries(bspc PRIVATE gbsp_toolcommon gbsp_compile)

# One file per output (bspinfo/main.cpp reads the file and picks them).
add_executable(bspinfo
  bspinfo/main.cpp
  bspinfo/bspinfo_options.cpp
  bspinfo/pointfile.cpp
  bspinfo/pictures.cpp
  bspinfo/statistics.cpp
  bspinfo/draw_order.cpp
  bspinfo/entities.cpp
  bspinfo/verify_report.cpp
  bspinfo/query_cli.cpp
  bspinfo/html_output.cpp)
target_link_libraries(bspinfo PRIVATE gbsp_toolcommon gbsp_viz gbsp_entity)
target_link_libraries(bspinfo PRIVATE gbsp_verify)

install(TARGETS bspc bspinfo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# mapgen: procedural levels for benchmarks and tests.
add_subdirectory(mapgen)
