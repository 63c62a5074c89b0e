# The input readers: OBJ here, glTF and Quake .map in their folders; map_input picks one by
# the file's extension. They sit above the library (lib/), which never includes them
# (docs/architecture.md), and are included with the library's prefix, "gbsp/formats/...":
# in the build tree through include/gbsp/formats, a link to this folder; once installed from
# include/gbsp/formats (cmake/GbspInstall.cmake).
set(GBSP_FORMATS_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${GBSP_FORMATS_INCLUDE_DIR}/gbsp)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${GBSP_FORMATS_INCLUDE_DIR}/gbsp/formats SYMBOLIC)

add_library(gbsp_formats
  map_input.cpp
  obj/obj_reader.cpp
)
add_library(gbsp::formats ALIAS gbsp_formats)
target_include_directories(gbsp_formats PUBLIC $<BUILD_INTERFACE:${GBSP_FORMATS_INCLUDE_DIR}>)
# gbsp_entity: the OBJ reader parses its "# entity N {json}" comments with the entity
# compiler's JSON reader (entityKeysFromJson: the same limits and messages as a manifest's).
target_link_libraries(gbsp_formats PUBLIC gbsp_core PRIVATE gbsp_entity)

# Further readers (gltf/, ...) each bring their own CMakeLists.txt.
file(GLOB GBSP_FORMAT_PARTS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part ${GBSP_FORMAT_PARTS})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
