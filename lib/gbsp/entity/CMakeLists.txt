# Entities, state machines and plugin descriptors: the manifest compiler and the canonical
# manifest printer. The entity model, the binary entity lump and the run-time side (map
# loading, state machine instances, the plugin manager) need no JSON and are part of
# gbsp_reader (lib/CMakeLists.txt). It never prints, never exits and keeps no global state.
add_library(gbsp_entity
  manifest.cpp
  canonical.cpp
)
add_library(gbsp::entity ALIAS gbsp_entity)
# gbsp_core: the map model the manifest compiler joins entities from; the reader through it.
# nlohmann-json: manifest parsing and the canonical manifest.
target_link_libraries(gbsp_entity PUBLIC gbsp_core PRIVATE nlohmann_json::nlohmann_json)
