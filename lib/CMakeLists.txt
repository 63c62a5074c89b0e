# The gbsp library, in two layers.
#
# gbsp_reader: what a program that reads a compiled .gbsp needs at run time: the codec
# (gbspfile/: the container and every lump's codec), the tree and its traversal (bsp/tree, bsp/traverse), the queries (query/), the
# geometry they use (geom/), contents and diagnostics (model/), file reading (io/), the
# stored PVS (vis/visibility) and the entity lump with its run-time side (entity/: no
# manifest compiler). Its link interface is zlib and dl only, so find_package(gbsp
# COMPONENTS reader) looks for nothing else; tests/pipeline/install_reader.sh checks it.
add_library(gbsp_reader
  gbsp/gbspfile/gbsp_encode.cpp
  gbsp/gbspfile/gbsp_decode.cpp
  gbsp/gbspfile/gbsp_validate.cpp
  gbsp/gbspfile/entity_lump_encode.cpp
  gbsp/gbspfile/entity_lump_decode.cpp
  gbsp/gbspfile/visibility_lump_encode.cpp
  gbsp/gbspfile/visibility_lump_decode.cpp
  gbsp/gbspfile/areas_lump.cpp
  gbsp/gbspfile/crc32.cpp
  gbsp/bsp/tree.cpp
  gbsp/bsp/traverse.cpp
  gbsp/query/query.cpp
  gbsp/geom/polygon.cpp
  gbsp/geom/convex_cell.cpp
  gbsp/geom/plane_table.cpp
  gbsp/geom/polyline.cpp
  gbsp/geom/plane_index.cpp
  gbsp/model/diagnostics.cpp
  gbsp/model/contents.cpp
  gbsp/io/file_io.cpp
  gbsp/vis/visibility.cpp
  gbsp/vis/areas.cpp
  gbsp/entity/entity_model.cpp
  gbsp/entity/condition.cpp
  gbsp/entity/plugin.cpp
  gbsp/entity/runtime.cpp
)
add_library(gbsp::reader ALIAS gbsp_reader)
# The headers use C++20 (defaulted comparisons, std::span): every consumer needs it too.
target_compile_features(gbsp_reader PUBLIC cxx_std_20)
target_include_directories(gbsp_reader PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# zlib: its crc32 is the lump checksum of the .gbsp codec (gbsp/gbspfile/), several times faster than a
# byte-at-a-time table (a 1M-polygon map writes about 400 MB of lumps).
find_package(ZLIB REQUIRED)
# dl: dlopen/dlsym for plugin libraries (gbsp/entity/plugin.cpp).
target_link_libraries(gbsp_reader PRIVATE ZLIB::ZLIB ${CMAKE_DL_LIBS})

# gbsp_core: the compiler's core on top of the reader: the BSP build, input preparation,
# statistics, leaves and the outside fill, the compile context and options.
add_library(gbsp_core
  gbsp/bsp/chooser.cpp
  gbsp/bsp/prepare.cpp
  gbsp/bsp/convex_partition.cpp
  gbsp/bsp/brush_topology.cpp
  gbsp/bsp/build.cpp
  gbsp/bsp/stats.cpp
  gbsp/compile/context.cpp
  gbsp/compile/options.cpp
  gbsp/space/leaves.cpp
  gbsp/space/fill.cpp
  gbsp/space/piece_merge.cpp
  gbsp/space/tjunctions.cpp
)
add_library(gbsp::core ALIAS gbsp_core)
# Everything that linked gbsp_core before the reader was split off still gets the reader.
target_link_libraries(gbsp_core PUBLIC gbsp_reader)
# TBB: task parallelism for building independent subtrees and the fill (gbsp/bsp/build.cpp,
# gbsp/space/fill.cpp).
target_link_libraries(gbsp_core PUBLIC TBB::tbb)
# OpenMesh: the half-edge mesh behind the brush closedness check of the input preparation
# (gbsp/bsp/brush_topology.cpp, the only file that includes it).
find_package(OpenMesh CONFIG REQUIRED)
target_link_libraries(gbsp_core PRIVATE OpenMeshCore)
set_source_files_properties(gbsp/bsp/brush_topology.cpp PROPERTIES COMPILE_DEFINITIONS _USE_MATH_DEFINES)

# Further library parts (gbsp/verify/, gbsp/entity/, ...) each bring their own CMakeLists.txt.
# The input readers are not among them: they sit above the library, in formats/.
file(GLOB GBSP_LIB_PARTS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/gbsp/*)
foreach(part ${GBSP_LIB_PARTS})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
