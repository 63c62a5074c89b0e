// The entity manifest compiler: reads a manifest (JSON, docs/schemas/entity-manifest.schema.json),
// joins the entities the map carries (Map::entities: Quake .map entities, glTF node extras,
// OBJ "# entity N {...}" comments) and the descriptors of plugins loaded from shared libraries, validates
// everything, and returns the lump in canonical order.
//
// Errors (thrown as gbsp::Error, kind BadInput) name the manifest file and the JSON path of
// the offending value, e.g. "knights.ents.json: /entities/2/fsm/transitions/3/condition:
// column 9: ...". Warnings (unreachable states, states with no way out) go to Diagnostics.
#pragma once

#include <cstdint>
#include <map>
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

// Where each numbered entity of the map (MapEntity::number) is in the lump: number → index.
using EntityNumbers = std::map<uint32_t, uint32_t>;

// Compiles and validates all sources into one lump. Entities keep this order: the manifest's,
// then the map's (Map::entities, in their order). When `numbers` is given it receives the
// lump index of each map entity with a number (the first, when a number comes twice).
EntityLump compileEntities(const EntitySources& sources, const ManifestOptions& options, Diagnostics& diagnostics,
                           EntityNumbers* numbers = nullptr);

// An entity's key/values from the JSON object `text` (an OBJ "# entity N {json}" comment), in
// document order; string values as they are, other values as JSON text. Text that is not a
// JSON object (too deep, a number beyond a double, a syntax error, a member given twice) is
// an Error naming `file`, `line` and `place`.
std::vector<std::pair<std::string, std::string>> entityKeysFromJson(std::string_view text, const std::string& file,
                                                                    uint32_t line, const std::string& place);

// The manifest alone (no map, no loaded plugins).
EntityLump compileManifest(const std::string& file, std::string_view text, const ManifestOptions& options,
                           Diagnostics& diagnostics);

// "<map>.ents.json" beside `mapPath` (its extension replaced), the manifest found
// automatically when none is named.
std::string defaultManifestPath(const std::string& mapPath);

}  // namespace gbsp::entity
