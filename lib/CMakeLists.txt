# The gbsp library: geometry, the BSP build, traversal and statistics.
# It never prints, never exits and keeps no global state.
add_library(gbsp_core
  gbsp/geom/polygon.cpp
  gbsp/geom/plane_table.cpp
  gbsp/bsp/chooser.cpp
  gbsp/bsp/prepare.cpp
  gbsp/bsp/convex_partition.cpp
  gbsp/bsp/brush_topology.cpp
  gbsp/bsp/tree.cpp
  gbsp/bsp/build.cpp
  gbsp/bsp/traverse.cpp
  gbsp/bsp/stats.cpp
  gbsp/compile/context.cpp
  gbsp/compile/options.cpp
  gbsp/model/diagnostics.cpp
  gbsp/model/contents.cpp
  gbsp/io/file_io.cpp
  gbsp/format/gbsp_format.cpp
  gbsp/format/crc32.cpp
  gbsp/space/leaves.cpp
  gbsp/space/fill.cpp
  gbsp/query/query.cpp
)
add_library(gbsp::core ALIAS gbsp_core)
# The headers use C++20 (defaulted comparisons, std::span): every consumer needs it too.
target_compile_features(gbsp_core PUBLIC cxx_std_20)
target_include_directories(gbsp_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gbsp_core PUBLIC TBB::tbb)
# zlib: its crc32 is the lump checksum of the .gbsp codec (gbsp/format/), several times faster than a
# byte-at-a-time table (a 1M-polygon map writes about 400 MB of lumps).
find_package(ZLIB REQUIRED)
target_link_libraries(gbsp_core PRIVATE ZLIB::ZLIB)
# OpenMesh: the half-edge mesh behind the brush closedness check of the input preparation
# (gbsp/bsp/brush_topology.cpp, the only file that includes it).
find_package(OpenMesh CONFIG REQUIRED)
target_link_libraries(gbsp_core PRIVATE OpenMeshCore)
set_source_files_properties(gbsp/bsp/brush_topology.cpp PROPERTIES COMPILE_DEFINITIONS _USE_MATH_DEFINES)

# Further library parts (gbsp/verify/, gbsp/entity/, the readers in gbsp/formats/, ...) each
# bring their own CMakeLists.txt.
file(GLOB GBSP_LIB_PARTS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/gbsp/*)
foreach(part ${GBSP_LIB_PARTS})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
