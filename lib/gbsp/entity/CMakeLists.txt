# Entities, state machines and plugin descriptors: the manifest compiler, the binary entity
# lump, the canonical manifest printer, and the run-time side (map loading, state machine
# instances, the plugin manager). It never prints, never exits and keeps no global state.
add_library(gbsp_entity
  entity_model.cpp
  condition.cpp
  manifest.cpp
  entity_lump.cpp
  canonical.cpp
  plugin.cpp
  runtime.cpp
)
add_library(gbsp::entity ALIAS gbsp_entity)
# gbsp_formats: the .gbsp container and file reading for the run-time loader.
# nlohmann-json: manifest parsing and the canonical manifest.
# dl: dlopen/dlsym for plugin libraries.
target_link_libraries(gbsp_entity PUBLIC gbsp_core PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
