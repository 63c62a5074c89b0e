// The entity manifest compiler: reads a manifest (JSON, docs/schemas/entity-manifest.schema.json),
// joins the entities the map's geometry carries (glTF node extras, OBJ "# entity N {...}"
// comments) and the descriptors of plugins loaded from shared libraries, validates
// everything, and returns the lump in canonical order.
//
// Errors (thrown as gbsp::Error, kind BadInput) name the manifest file and the JSON path of
// the offending value, e.g. "knights.ents.json: /entities/2/fsm/transitions/3/condition:
// column 9: ...". Warnings (unreachable states, states with no way out) go to Diagnostics.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "gbsp/entity/entity_model.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp::entity {

// A plugin's descriptors as read from a shared library (plugin.h readPluginLibrary).
struct LoadedPlugin {
  std::string path;  // the library file as named on the command line
  PluginDescriptor descriptor;
};

struct ManifestOptions {
  // Accept entity classnames that no declared plugin class provides. The check applies only
  // when the map declares at least one plugin.
  bool allowUnknownClasses = false;
};

struct EntitySources {
  std::string manifestFile;  // as the user named it; empty when there is no manifest
  std::string manifestText;  // the manifest's content
  const Map* map = nullptr;  // entities from the geometry source; may be null
  std::vector<LoadedPlugin> plugins;
};

// Compiles and validates all sources into one lump. Entities keep this order: the manifest's,
// then the map's point entities (glTF), then the map's entity comments (OBJ).
EntityLump compileEntities(const EntitySources& sources, const ManifestOptions& options, Diagnostics& diagnostics);

// The manifest alone (no map, no loaded plugins).
EntityLump compileManifest(const std::string& file, std::string_view text, const ManifestOptions& options,
                           Diagnostics& diagnostics);

// "<map>.ents.json" beside `mapPath` (its extension replaced), the manifest found
// automatically when none is named.
std::string defaultManifestPath(const std::string& mapPath);

}  // namespace gbsp::entity
