# Pictures of a compiled tree: SVG (top-down partition), Graphviz DOT (top levels), glTF
# (fragments coloured by node). Text and bytes only; the tools write the files.
add_library(gbsp_viz viz.cpp)
add_library(gbsp::viz ALIAS gbsp_viz)
target_include_directories(gbsp_viz PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/gbsp>)
# nlohmann-json: the glTF document is JSON.
target_link_libraries(gbsp_viz PUBLIC gbsp_core PRIVATE nlohmann_json::nlohmann_json)
