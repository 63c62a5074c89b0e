// Models: the world and the brush entities of a map (doors, lifts, buttons, triggers) as
// models of their own, as in Quake. The world is model 0: the brushes of worldspawn,
// func_group and every func_detail* class, and every brush whose reader names no entity
// (Brush::entity: an OBJ object not named after an "# entity N" comment, a glTF mesh node
// outside every node with a "classname"). Each other brush entity with brushes becomes model 1, 2, ... in the order of
// its entity number. Every model runs through the same stages (compileModel, compile.h): prepare, build, leaf contents,
// the fill (a submodel's faces buried in its own brushes are hidden), T-junctions, the oracle; the world adds portals,
// the leak check, the outside fill and vis. docs/quake-map.md.
//
// A model's coordinates are relative to its entity's "origin" (the centre of its origin brush
// when it has one; the .map reader writes that key): its brushes are moved by -origin before
// they are built. Origin brushes give no fragment and no solid (they have no faces).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gbsp/bsp/build.h"
#include "gbsp/bsp/chooser.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/compile/context.h"
#include "gbsp/compile/options.h"
#include "gbsp/entity/entity_model.h"
#include "gbsp/entity/manifest.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/geom/vec.h"
#include "gbsp/model/map.h"
#include "gbsp/portals/portals.h"
#include "gbsp/space/fill.h"
#include "gbsp/space/leaves.h"
#include "gbsp/space/tjunctions.h"
#include "gbsp/verify/verify.h"
#include "gbsp/vis/vis.h"

namespace gbsp {

// What compileModel compiles: the world or one brush entity's brushes.
struct ModelInput {
  uint32_t index = 0;                   // 0: the world; 1, 2, ...: the submodels
  uint32_t sourceEntity = kNoEntity;    // Brush::entity: the entity's number in the source file
  std::string classname;                // the entity's ("worldspawn" for the world)
  Vec3 origin;                          // the entity's origin, or (0, 0, 0); the world's is (0, 0, 0)
  Map map;                              // its brushes (in map coordinates) and the materials they use
  std::vector<LeakSource> leakSources;  // the world's: the entities the leak check floods from
};

// One compiled model, the world's or a submodel's: the one report of every stage that ran on
// it. The world-only stages (portals, seal, vis) leave their fields empty on a submodel.
struct Model {
  uint32_t index = 0;                 // 0: the world; 1, 2, ...: the submodels
  uint32_t sourceEntity = kNoEntity;  // the entity's number in the source file
  uint32_t entity = kNoModelEntity;   // the entity's index in the entity lump, when it is there
  std::string classname;
  Vec3 origin;
  Tree tree;                   // coordinates relative to origin
  uint32_t inputFaces = 0;     // faces after merging, before preparation
  uint32_t droppedFaces = 0;   // degenerate faces removed
  uint32_t repairedFaces = 0;  // faces split into several polygons
  BuildReport build;
  LeafContentsReport leaves;
  // The world's; without CompileOptions::keepPortals only its box once read, and cut without
  // windings when the world has no leak source (PortalGraph::hasWindings).
  PortalGraph portals;
  uint64_t portalCount = 0;  // the world's: portals.portals.size() when it was cut
  std::vector<double>
      leafVolumes;        // the world's, summed by the cut (PortalGraph::volumes) with CompileOptions::leafVolumes
  SealCheck seal;         // the world's; seal.leak.leaked: the level is open to the void (the caller decides)
  FillReport fill;        // hidden fragments (CompileOptions::fill); the world's outside leaves too
  VisInput visInput;      // the world's clusters and their portals: computed for a sealed level (even with vis none)
  Visibility visibility;  // the world's PVS: empty unless the level is sealed and CompileOptions::vis is not none
  VisReport vis;
  Areas areas;  // the world's Quake 2 areas (lib/gbsp/vis/area_flood.h): a sealed Quake 2 level or one with areaportals
  TJunctionReport tjunctions;          // when CompileOptions::tjunctions
  std::optional<VerifyReport> verify;  // when CompileOptions::verify
};

// Moves the brushes of every brush entity that is not part of the world (mergesIntoWorld of
// the entity's "classname", lib/gbsp/model/contents.h; of Brush::group when the entity is not
// in Map::entities) out of `world`, one ModelInput per entity in entity-number order (indexed
// 1, 2, ...).
// The world keeps its other brushes in their order and its materials. An entity's origin is
// its MapEntity's (Map::entities, found by Brush::entity); an "origin" key that is not three
// numbers is an Error naming the file, the entity's line and the entity.
std::vector<ModelInput> takeSubmodels(Map& world);

// A tree without faces, for a model whose brushes have none (only brushes whose faces the
// reader drops, such as origin brushes): its brush records and one leaf, all of space, empty,
// with the epsilon of a map without coordinates (docs/epsilon-policy.md).
Tree faceLessTree(const Map& map);

// Names each model in the entity lump: the entity whose number (MapEntity::number) is the
// model's source entity, at its index in `numbers` (compileEntities), gets "model" "*N"
// (replacing a "model" key it had) and Model::entity its index. A model whose entity is not in
// the lump by number (the map's entities left out) takes as Model::entity the first entity whose
// "model" key is already "*N" (a dump of the same map compiled back), and nothing is renamed.
void nameModelsInEntityLump(std::vector<Model>& models, const entity::EntityNumbers& numbers, entity::EntityLump& lump);

}  // namespace gbsp
