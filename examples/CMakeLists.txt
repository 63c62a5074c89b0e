# Examples: the sample plugin and the knight and squire demo (docs/entities.md).
# Plugins land in <build>/plugins so a game can load them from one folder.
add_library(knights_plugin MODULE knights/knights_plugin.cpp)
set_target_properties(knights_plugin PROPERTIES
  OUTPUT_NAME knights PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/plugins
  CXX_VISIBILITY_PRESET hidden)
target_include_directories(knights_plugin PRIVATE ${CMAKE_SOURCE_DIR}/lib)

add_executable(knights_demo knights/knights_demo.cpp)
target_link_libraries(knights_demo PRIVATE gbsp_entity gbsp_toolcommon)

# The demo map, compiled with its manifest; bspc loads the plugin to check the manifest's
# descriptors against the real library.
set(KNIGHTS_MAP ${CMAKE_BINARY_DIR}/maps/knights.gbsp)
add_custom_command(OUTPUT ${KNIGHTS_MAP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/maps
  COMMAND bspc ${CMAKE_SOURCE_DIR}/maps/knights/knights.obj
          --entities ${CMAKE_SOURCE_DIR}/maps/knights/knights.ents.json
          --plugin $<TARGET_FILE:knights_plugin> -q -o ${KNIGHTS_MAP}
  DEPENDS bspc knights_plugin ${CMAKE_SOURCE_DIR}/maps/knights/knights.obj
          ${CMAKE_SOURCE_DIR}/maps/knights/knights.ents.json
  COMMENT "Compiling the knights demo map")
add_custom_target(knights_map ALL DEPENDS ${KNIGHTS_MAP})
add_dependencies(knights_demo knights_map)
