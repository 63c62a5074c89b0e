# Portals, the outside flood and the leak check (portals.h), and the PRT1 and pointfile text.
add_library(gbsp_portals portals.cpp cells.cpp)
add_library(gbsp::portals ALIAS gbsp_portals)
target_link_libraries(gbsp_portals PUBLIC gbsp_core)
