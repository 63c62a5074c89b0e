// Submodels: the brush entities of a map (doors, lifts, buttons, triggers) as models of their
// own, as in Quake. The world is model 0: the brushes of worldspawn, func_group and every
// func_detail* class, and every brush whose reader names no entity (OBJ, glTF). Each other
// brush entity with brushes becomes model 1, 2, ... in the order of its entity number, with a
// tree of its own built by the same stages and options as the world's (prepare, build, leaf
// contents; the leak check and portals are the world's alone). docs/quake-map.md.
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
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/geom/vec.h"
#include "gbsp/model/map.h"
#include "gbsp/space/leaves.h"
#include "gbsp/space/tjunctions.h"
#include "gbsp/verify/verify.h"

namespace gbsp {

// The brushes of one brush entity, taken out of the world.
struct ModelSource {
  uint32_t sourceEntity = kNoEntity;  // Brush::entity: the entity's number in the source file
  std::string classname;
  Vec3 origin;  // the entity's "origin" key, or (0, 0, 0)
  Map map;      // its brushes (still in map coordinates) and the materials they use
};

// A compiled submodel.
struct Model {
  uint32_t index = 0;                 // 1, 2, ...: the world is model 0
  uint32_t sourceEntity = kNoEntity;  // the entity's number in the source file
  uint32_t entity = kNoModelEntity;   // the entity's index in the entity lump, when it is there
  std::string classname;
  Vec3 origin;
  Tree tree;  // coordinates relative to origin
  uint32_t inputFaces = 0;
  uint32_t droppedFaces = 0;
  uint32_t repairedFaces = 0;
  BuildReport build;
  LeafContentsReport leaves;
  TJunctionReport tjunctions;          // when CompileOptions::tjunctions
  std::optional<VerifyReport> verify;  // when CompileOptions::verify
};

// Moves the brushes of every brush entity that is not part of the world (mergesIntoWorld,
// lib/gbsp/model/contents.h) out of `world`, one ModelSource per entity in entity-number order.
// The world keeps its other brushes in their order and its materials. An entity's origin is
// read from its Map::entityComments entry (an entry that is not a JSON object is an Error) or
// its Map::entityKeys entry; an "origin" that is not three numbers is an Error naming the file
// and the entity.
std::vector<ModelSource> takeSubmodels(Map& world);

// Builds each source into a model: its brushes moved by -origin, prepared, built with
// `build` (its progress is not reported), its leaves given their contents. A model without
// faces (only brushes whose faces the reader drops, such as origin brushes) gets an empty
// tree of one empty leaf with its brush records and the epsilon of a map without
// coordinates (docs/epsilon-policy.md). Reports progress to `context` as Stage::Models.
std::vector<Model> buildModels(Context& context, std::vector<ModelSource> sources, const BuildOptions& build);

// The entity numbers of the map's entities that compileEntities puts last in the lump, in
// their order there: those of Map::entityComments, then those of Map::entityKeys.
std::vector<std::string> mapEntityNumbers(const Map& map);

// Names each model in the entity lump: the entity numbered as the model's source entity
// (mapEntityNumbers: the numbers of the last entityNumbers.size() entities of `lump`) gets
// "model" "*N" (replacing a "model" key it had) and Model::entity its index (nothing is named
// when the map's entities are not in the lump).
void nameModelsInEntityLump(std::vector<Model>& models, const std::vector<std::string>& entityNumbers,
                            entity::EntityLump& lump);

}  // namespace gbsp
