# The input readers: OBJ here, glTF and Quake .map in their folders; map_input picks one by
# the file's extension.
add_library(gbsp_formats
  map_input.cpp
  obj/obj_reader.cpp
)
add_library(gbsp::formats ALIAS gbsp_formats)
target_link_libraries(gbsp_formats PUBLIC gbsp_core)

# Further readers (gltf/, ...) each bring their own CMakeLists.txt.
file(GLOB GBSP_FORMAT_PARTS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part ${GBSP_FORMAT_PARTS})
  if(IS_DIRECTORY ${part} AND EXISTS ${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
