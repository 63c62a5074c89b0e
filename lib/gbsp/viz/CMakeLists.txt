# Pictures of a compiled tree: SVG (top-down partition), Graphviz DOT (top levels), glTF
# (fragments coloured by node), and the 3D viewer page (HTML + WebGL, docs/viewer.md). Text and
# bytes only; the tools write the files.
set(GBSP_VIEWER_ASSETS ${CMAKE_CURRENT_SOURCE_DIR}/html/viewer.html ${CMAKE_CURRENT_SOURCE_DIR}/html/viewer.css
                       ${CMAKE_CURRENT_SOURCE_DIR}/html/viewer.js)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.h
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.h
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/html/viewer.html -DSTYLE=${CMAKE_CURRENT_SOURCE_DIR}/html/viewer.css
          -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/html/viewer.js -P ${CMAKE_CURRENT_SOURCE_DIR}/html/embed.cmake
  DEPENDS ${GBSP_VIEWER_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/html/embed.cmake
  COMMENT "Embedding the viewer page's template, style and script")
add_library(gbsp_viz viz_common.cpp partition_svg.cpp tree_dot.cpp fragments_gltf.cpp html_scene.cpp html_page.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.h)
add_library(gbsp::viz ALIAS gbsp_viz)
# The generated viewer_assets.h: private to the library, never installed.
target_include_directories(gbsp_viz PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# nlohmann-json: the glTF document and the viewer page's tables are JSON.
target_link_libraries(gbsp_viz PUBLIC gbsp_core gbsp_portals PRIVATE nlohmann_json::nlohmann_json)
# zlib: the viewer page's tables are deflated (a sixth of their size), the browser inflates them.
find_package(ZLIB REQUIRED)
target_link_libraries(gbsp_viz PRIVATE ZLIB::ZLIB)
