# The potentially visible set (vis.h): portal flow over the inside leaves. The stored form
# and the Visibility lump's codec (visibility.h, visibility.cpp) are part of gbsp_reader.
add_library(gbsp_vis vis.cpp clusters.cpp portal_file.cpp)
add_library(gbsp::vis ALIAS gbsp_vis)
target_link_libraries(gbsp_vis PUBLIC gbsp_core gbsp_portals)
