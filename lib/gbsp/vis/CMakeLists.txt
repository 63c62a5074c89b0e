# The potentially visible set (vis.h): portal flow over the inside leaves, and the
# Visibility lump's codec (zero-run compressed rows).
add_library(gbsp_vis vis.cpp vis_lump.cpp)
add_library(gbsp::vis ALIAS gbsp_vis)
target_link_libraries(gbsp_vis PUBLIC gbsp_core gbsp_portals)
