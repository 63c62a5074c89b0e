#include "gbsp/compile/models.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <map>

#include "gbsp/bsp/prepare.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/model/json_check.h"

namespace gbsp {

namespace {

// An entity's "origin" value as three numbers (its model is built around it).
Vec3 parseOrigin(const Map& map, const std::string& place, const std::string& value) {
  double xyz[3];
  int consumed = 0;
  if (std::sscanf(value.c_str(), "%lf %lf %lf%n", &xyz[0], &xyz[1], &xyz[2], &consumed) != 3 ||
      static_cast<size_t>(consumed) != value.size() || !std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) ||
      !std::isfinite(xyz[2])) {
    throwInputError(map.sourceFile, 0, place,
                    "the brush entity's \"origin\" \"" + printableExcerpt(value) +
                        "\" is not three numbers (its model is built around it)");
  }
  auto clean = [](double v) { return v == 0.0 ? 0.0 : v; };
  return {clean(xyz[0]), clean(xyz[1]), clean(xyz[2])};
}

// The "origin" of the entity whose comment is `text`: (0, 0, 0) without one.
Vec3 commentOrigin(const Map& map, const std::string& entity, const std::string& text) {
  const std::string place = "entity " + entity;
  if (auto problem = checkJsonText(text)) {
    throwInputError(map.sourceFile, 0, place, "the entity's key/values are not valid JSON: " + problem->format());
  }
  const nlohmann::json keys = nlohmann::json::parse(text, nullptr, false);
  if (!keys.is_object()) throwInputError(map.sourceFile, 0, place, "the entity's key/values are not a JSON object");
  const auto it = keys.find("origin");
  if (it == keys.end()) return {};
  return parseOrigin(map, place, it->is_string() ? it->get<std::string>() : it->dump());
}

// A tree without faces: the brush records and one leaf, all of space, empty. Its epsilon is
// the one its own (absent) geometry gets, as a model with faces gets the one of its faces
// (the world's could exceed what the oracle allows a file without vertices).
Tree faceLessTree(const Map& map) {
  Tree tree;
  tree.epsilon = mapTolerance(map).distance;
  for (const Brush& brush : map.brushes) tree.brushes.push_back(BrushRecord{brush.name, 0, 0, brush.contents});
  attachLeaves(tree);
  return tree;
}

}  // namespace

std::vector<ModelSource> takeSubmodels(Map& world) {
  std::map<uint32_t, ModelSource> byEntity;
  std::vector<Brush> kept;
  kept.reserve(world.brushes.size());
  for (Brush& brush : world.brushes) {
    if (brush.entity == kNoEntity || mergesIntoWorld(brush.group)) {
      kept.push_back(std::move(brush));
      continue;
    }
    ModelSource& source = byEntity[brush.entity];
    if (source.map.brushes.empty()) {
      source.sourceEntity = brush.entity;
      source.classname = brush.group;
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

  std::map<std::string, const std::string*> comments;
  for (const auto& [entity, text] : world.entityComments) comments.emplace(entity, &text);
  std::map<std::string, const Map::EntityKeys*> keyed;
  for (const Map::EntityKeys& keys : world.entityKeys) keyed.emplace(keys.entity, &keys);
  std::vector<ModelSource> sources;
  sources.reserve(byEntity.size());
  for (auto& [entity, source] : byEntity) {
    const std::string key = std::to_string(entity);
    if (const auto it = comments.find(key); it != comments.end()) {
      source.origin = commentOrigin(world, key, *it->second);
    } else if (const auto found = keyed.find(key); found != keyed.end()) {
      for (const auto& [name, value] : found->second->keyValues) {
        if (name == "origin") source.origin = parseOrigin(world, "entity " + key, value);
      }
    }
    sources.push_back(std::move(source));
  }
  return sources;
}

std::vector<Model> buildModels(Context& context, std::vector<ModelSource> sources, const BuildOptions& build) {
  BuildOptions quiet = build;
  quiet.progress = nullptr;
  std::vector<Model> models;
  models.reserve(sources.size());
  for (size_t k = 0; k < sources.size(); ++k) {
    ModelSource& source = sources[k];
    Model model;
    model.index = static_cast<uint32_t>(k + 1);
    model.sourceEntity = source.sourceEntity;
    model.classname = source.classname;
    model.origin = source.origin;
    const Vec3 shift = Vec3{} - source.origin;
    for (Brush& brush : source.map.brushes) {
      for (Face& face : brush.faces) {
        for (Vertex& v : face.vertices) v.position = v.position + shift;
      }
    }
    if (source.map.faceCount() == 0) {
      model.tree = faceLessTree(source.map);
    } else {
      PreparedInput prepared = prepareInput(source.map, context.diagnostics());
      model.inputFaces = prepared.inputFaces;
      model.droppedFaces = prepared.droppedFaces;
      model.repairedFaces = prepared.repairedFaces;
      model.tree = buildTree(std::move(prepared), quiet, &model.build);
    }
    model.leaves = assignLeafContents(model.tree);
    std::vector<Brush>().swap(source.map.brushes);
    models.push_back(std::move(model));
    context.progress(Stage::Models, k + 1, sources.size());
  }
  return models;
}

std::vector<std::string> mapEntityNumbers(const Map& map) {
  std::vector<std::string> numbers;
  numbers.reserve(map.entityComments.size() + map.entityKeys.size());
  for (const auto& [entity, text] : map.entityComments) numbers.push_back(entity);
  for (const Map::EntityKeys& keys : map.entityKeys) numbers.push_back(keys.entity);
  return numbers;
}

void nameModelsInEntityLump(std::vector<Model>& models, const std::vector<std::string>& entityNumbers,
                            entity::EntityLump& lump) {
  if (lump.entities.size() < entityNumbers.size()) return;
  const size_t first = lump.entities.size() - entityNumbers.size();
  std::map<std::string, size_t> byNumber;
  for (size_t k = 0; k < entityNumbers.size(); ++k) byNumber.emplace(entityNumbers[k], first + k);
  for (Model& model : models) {
    const auto it = byNumber.find(std::to_string(model.sourceEntity));
    if (it == byNumber.end()) continue;
    model.entity = static_cast<uint32_t>(it->second);
    entity::Entity& e = lump.entities[it->second];
    const std::string value = "*" + std::to_string(model.index);
    bool replaced = false;
    for (auto& [key, text] : e.keys) {
      if (key != "model") continue;
      text = value;
      replaced = true;
    }
    if (!replaced) e.keys.emplace_back("model", value);
  }
}

}  // namespace gbsp
