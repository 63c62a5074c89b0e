# The potentially visible set (vis.h): portal flow over the inside leaves. The stored form
# (visibility.h, visibility.cpp) is part of gbsp_reader; the lump's codec is in gbsp/gbspfile/.
add_library(gbsp_vis vis.cpp clusters.cpp portal_file.cpp area_flood.cpp)
add_library(gbsp::vis ALIAS gbsp_vis)
target_link_libraries(gbsp_vis PUBLIC gbsp_core gbsp_portals)
