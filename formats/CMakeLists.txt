# Input readers and the .gbsp format.
add_library(gbsp_formats
  map_input.cpp
  obj/obj_reader.cpp
  gbsp/gbsp_format.cpp
  gbsp/crc32.cpp
)
add_library(gbsp::formats ALIAS gbsp_formats)
target_include_directories(gbsp_formats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/gbsp>)
target_link_libraries(gbsp_formats PUBLIC gbsp_core)
# zlib: its crc32 is the lump checksum, several times faster than a byte-at-a-time table
# (a 1M-polygon map writes about 400 MB of lumps).
find_package(ZLIB REQUIRED)
target_link_libraries(gbsp_formats PRIVATE ZLIB::ZLIB)

# Further readers (gltf/, ...) each bring their own CMakeLists.txt.
file(GLOB GBSP_FORMAT_PARTS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part ${GBSP_FORMAT_PARTS})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
