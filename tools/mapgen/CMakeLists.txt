# The procedural level generator: a library (used by mapgen, the benchmarks and the tests)
# and the mapgen tool.
add_library(gbsp_levelgen STATIC level_generator.cpp)
target_include_directories(gbsp_levelgen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gbsp_levelgen PUBLIC gbsp_core)

add_executable(gbsp_mapgen main.cpp)
set_target_properties(gbsp_mapgen PROPERTIES OUTPUT_NAME mapgen)
target_link_libraries(gbsp_mapgen PRIVATE gbsp_levelgen gbsp_toolcommon)
install(TARGETS gbsp_mapgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/man/mapgen.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
