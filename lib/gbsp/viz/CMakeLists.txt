# Pictures of a compiled tree: SVG (top-down partition), Graphviz DOT (top levels), glTF
# (fragments coloured by node). Text and bytes only; the tools write the files.
add_library(gbsp_viz viz.cpp)
add_library(gbsp::viz ALIAS gbsp_viz)
# nlohmann-json: the glTF document is JSON.
target_link_libraries(gbsp_viz PUBLIC gbsp_core gbsp_portals PRIVATE nlohmann_json::nlohmann_json)
