add_library(gbsp_toolcommon STATIC common/tool_common.cpp)
target_compile_definitions(gbsp_toolcommon PUBLIC GBSP_VERSION="${PROJECT_VERSION}")
target_include_directories(gbsp_toolcommon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gbsp_toolcommon PUBLIC gbsp_formats fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(bspc bspc/main.cpp)
target_link_libraries(bspc PRIVATE gbsp_toolcommon)

add_executable(bspinfo bspinfo/main.cpp)
target_link_libraries(bspinfo PRIVATE gbsp_toolcommon)

install(TARGETS bspc bspinfo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
