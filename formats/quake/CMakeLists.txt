# Quake .map input (docs/quake-map.md): the tokenizer, the parser, brushes from planes and
# the texture projection.
# CGAL: exact rationals for the side tests the float filter leaves in doubt; only
# exact_planes.cpp includes CGAL headers, because they are slow to compile.
find_package(CGAL REQUIRED)

add_library(gbsp_quake map_tokenizer.cpp quake_map_reader.cpp brush_builder.cpp texture_projection.cpp exact_planes.cpp)
add_library(gbsp::quake ALIAS gbsp_quake)
target_include_directories(gbsp_quake PUBLIC $<BUILD_INTERFACE:${GBSP_FORMATS_INCLUDE_DIR}>)
target_link_libraries(gbsp_quake PUBLIC gbsp_core PRIVATE CGAL::CGAL)
# gbsp_formats dispatches .map here (formats/map_input.cpp reads the file).
target_link_libraries(gbsp_formats PUBLIC gbsp_quake)
