#include "gbsp/compile/models.h"

#include <map>

#include "gbsp/bsp/prepare.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp {

// Its epsilon is the one its own (absent) geometry gets, as a model with faces gets the one
// of its faces (the world's could exceed what the oracle allows a file without vertices).
Tree faceLessTree(const Map& map) {
  Tree tree;
  tree.epsilon = mapTolerance(map).distance;
  for (const Brush& brush : map.brushes) tree.brushes.push_back(BrushRecord{brush.name, 0, 0, brush.contents});
  attachLeaves(tree);
  return tree;
}

std::vector<ModelInput> takeSubmodels(Map& world) {
  std::map<uint32_t, const MapEntity*> entities;  // the first of a number given twice
  for (const MapEntity& entity : world.entities) entities.emplace(entity.number, &entity);
  // A brush's class: its entity's "classname" (an OBJ group may add words: "worldspawn
  // special_clip"), or its group when its entity is not in the map.
  auto classOf = [&](const Brush& brush) -> const std::string& {
    const auto it = entities.find(brush.entity);
    const std::string* classname = it == entities.end() ? nullptr : it->second->find("classname");
    return classname ? *classname : brush.group;
  };
  std::map<uint32_t, ModelInput> byEntity;
  std::vector<Brush> kept;
  kept.reserve(world.brushes.size());
  for (Brush& brush : world.brushes) {
    if (brush.entity == kNoEntity || mergesIntoWorld(classOf(brush))) {
      kept.push_back(std::move(brush));
      continue;
    }
    ModelInput& source = byEntity[brush.entity];
    if (source.map.brushes.empty()) {
      source.sourceEntity = brush.entity;
      source.classname = classOf(brush);
      source.map.sourceFile = world.sourceFile;
      source.map.float32Rounded = world.float32Rounded;
    }
    // The model's own material table: the materials its faces use, in first use.
    for (Face& face : brush.faces) {
      if (face.material < world.materials.size())
        face.material = source.map.internMaterial(world.materials[face.material]);
    }
    source.map.brushes.push_back(std::move(brush));
  }
  world.brushes = std::move(kept);
  if (byEntity.empty()) return {};

  std::vector<ModelInput> sources;
  sources.reserve(byEntity.size());
  for (auto& [number, source] : byEntity) {
    if (const auto it = entities.find(number); it != entities.end()) {
      const MapEntity& entity = *it->second;
      const std::string* origin = entity.find("origin");
      if (origin && !entity.origin) {
        const std::string& file = entity.location.file.empty() ? world.sourceFile : entity.location.file;
        throwInputError(file, entity.location.line, entity.place,
                        "the brush entity's \"origin\" \"" + printableExcerpt(*origin) +
                            "\" is not three numbers (its model is built around it)");
      }
      source.origin = entity.origin.value_or(Vec3{});
    }
    source.index = static_cast<uint32_t>(sources.size() + 1);
    sources.push_back(std::move(source));
  }
  return sources;
}

void nameModelsInEntityLump(std::vector<Model>& models, const entity::EntityNumbers& numbers,
                            entity::EntityLump& lump) {
  for (Model& model : models) {
    if (model.index == 0) continue;  // the world is the lump's worldspawn by its place, not named
    const std::string value = "*" + std::to_string(model.index);
    const auto it = numbers.find(model.sourceEntity);
    if (it == numbers.end() || it->second >= lump.entities.size()) {
      // Not in the lump by number (the map's entities left out): an entity that names the
      // model already (a dump of the same map compiled back) is its entity.
      for (size_t e = 0; e < lump.entities.size(); ++e) {
        for (const auto& [key, text] : lump.entities[e].keys) {
          if (key == "model" && text == value && model.entity == kNoModelEntity)
            model.entity = static_cast<uint32_t>(e);
        }
      }
      continue;
    }
    model.entity = static_cast<uint32_t>(it->second);
    entity::Entity& e = lump.entities[it->second];
    setKeyValue(e.keys, "model", value);
  }
}

}  // namespace gbsp
