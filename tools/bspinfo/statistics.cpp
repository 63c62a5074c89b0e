#include "bspinfo/statistics.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "bspinfo/entities.h"
#include "bspinfo/query_cli.h"
#include "gbsp/bsp/stats.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/portals/cells.h"

namespace gbsp::tools {

namespace {

using nlohmann::ordered_json;

// Six decimals, -0 as 0: stable across platforms for golden files.
double round6(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;
}

// Per contents value some brush has: its brushes, their polygons and their fragments.
ordered_json contentsJson(const TreeStats& s) {
  ordered_json contents = ordered_json::array();
  for (const TreeStats::ContentsCount& c : s.byContents) {
    contents.push_back({{"contents", std::string(contentsName(c.contents))},
                        {"brushes", c.brushes},
                        {"polygons", c.polygons},
                        {"fragments", c.fragments}});
  }
  return contents;
}

// The classname of a model's entity ("" when the lump does not name it).
std::string modelClassname(const entity::EntityLump& lump, uint32_t entity) {
  return entity < lump.entities.size() ? lump.entities[entity].classname : std::string();
}

// One model's figures for the statistics: model 0 is the world, model k + 1 is file.models[k].
struct ModelFigures {
  uint32_t index = 0;
  std::string classname;
  const Tree* tree = nullptr;
  Vec3 origin;
  uint32_t entity = kNoModelEntity;
  TreeStats stats;               // with the volumes when volumeBox is set
  std::optional<Box> volumeBox;  // the model's own portal box its cells are clipped to
};

// Every model of the file: the world with `world` (its statistics as computed for the whole
// file), then each submodel's statistics, with its leaves' volumes in its own box when the
// world has them.
std::vector<ModelFigures> modelFigures(const GbspFile& file, const entity::EntityLump& lump, const TreeStats& world,
                                       const std::optional<Box>& worldBox) {
  std::vector<ModelFigures> list;
  for (const ModelView& model : fileModels(file)) {
    ModelFigures figures{model.index,
                         model.index == 0 ? std::string("worldspawn") : modelClassname(lump, model.entity),
                         model.tree,
                         model.origin,
                         model.entity,
                         {},
                         {}};
    if (model.index == 0) {
      figures.stats = world;
      figures.volumeBox = worldBox;
    } else if (worldBox) {
      Box box;
      figures.stats = statsWithVolumes(*model.tree, 0, box);
      figures.volumeBox = box;
    } else {
      figures.stats = computeStats(*model.tree, 0);
    }
    list.push_back(std::move(figures));
  }
  return list;
}

// The per-model lines: model 0 (the world) and each submodel, for a file that has submodels.
ordered_json modelsJson(const std::vector<ModelFigures>& models) {
  ordered_json list = ordered_json::array();
  for (const ModelFigures& m : models) {
    const TreeStats& s = m.stats;
    const bool volumes = s.hasVolumes && m.volumeBox;
    ordered_json j{{"index", m.index}, {"classname", m.classname}};
    if (m.entity != kNoModelEntity) j["entity"] = m.entity;
    j["origin"] = {m.origin.x, m.origin.y, m.origin.z};
    j["brushes"] = s.brushes;
    j["input_polygons"] = s.inputPolygons;
    j["fragments"] = s.fragments;
    j["hidden_fragments"] = s.hiddenFragments;
    j["polygons_hidden"] = s.polygonsHidden;
    j["nodes"] = s.nodes;
    j["leaves"] = m.tree->leaves.size();
    j["outside_leaves"] = s.outsideLeaves;
    j["by_contents"] = contentsJson(s);
    ordered_json leaves = ordered_json::array();
    for (const TreeStats::LeafContentsCount& c : s.leavesByContents) {
      ordered_json item{{"contents", std::string(contentsName(c.contents))}, {"leaves", c.leaves}};
      if (volumes) item["volume"] = roundVolume(c.volume);
      leaves.push_back(std::move(item));
    }
    j["leaves_by_contents"] = leaves;
    if (volumes) {
      j["outside_volume"] = roundVolume(s.outsideVolume);
      j["volume_box"] = {{"min", {m.volumeBox->min.x, m.volumeBox->min.y, m.volumeBox->min.z}},
                         {"max", {m.volumeBox->max.x, m.volumeBox->max.y, m.volumeBox->max.z}}};
    }
    list.push_back(std::move(j));
  }
  return list;
}

void printModelsText(const std::vector<ModelFigures>& models) {
  fmt::print(
      "models (index, classname, brushes, fragments drawn, hidden, polygons wholly hidden, leaves; leaves by "
      "contents)\n");
  for (const ModelFigures& m : models) {
    const TreeStats& s = m.stats;
    std::string contents;
    for (const TreeStats::LeafContentsCount& c : s.leavesByContents) {
      contents += fmt::format("{}{} {}", contents.empty() ? "" : ", ", contentsName(c.contents), c.leaves);
    }
    fmt::print("  {:>4}  {:<20} {:>6} {:>8} {:>7} {:>6} {:>7}  {}\n", m.index, m.classname.empty() ? "-" : m.classname,
               s.brushes, s.fragments, s.hiddenFragments, s.polygonsHidden, m.tree->leaves.size(), contents);
  }
  if (models.empty() || !models.front().volumeBox || !models.front().stats.hasVolumes) return;
  fmt::print("model volumes (each model's leaf cells clipped to its own bounds with a margin: leaves, volume)\n");
  for (const ModelFigures& m : models) {
    const TreeStats& s = m.stats;
    const Vec3 &lo = m.volumeBox->min, &hi = m.volumeBox->max;
    fmt::print("  {:>4}  {:<20} box ({:.3f} {:.3f} {:.3f}) to ({:.3f} {:.3f} {:.3f})\n", m.index,
               m.classname.empty() ? "-" : m.classname, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    if (s.outsideLeaves) {
      fmt::print("        outside  {:>9}  {:>16.1f}\n", s.outsideLeaves, roundVolume(s.outsideVolume));
    }
    for (const TreeStats::LeafContentsCount& c : s.leavesByContents) {
      fmt::print("        {:<8} {:>9}  {:>16.1f}\n", contentsName(c.contents), c.leaves, roundVolume(c.volume));
    }
  }
}

// The world's Quake 2 areas (the areas lump): how many, the leaves of each, each areaportal's
// two areas (0 where it touches fewer).
ordered_json areasJson(const Areas& areas) {
  std::vector<uint64_t> leaves(size_t(areas.count) + 1, 0);
  for (uint32_t area : areas.leafAreas) ++leaves[area];
  ordered_json portals = ordered_json::array();
  for (size_t k = 0; k < areas.portals.size(); ++k) {
    portals.push_back({{"portal", k + 1}, {"areas", {areas.portals[k][0], areas.portals[k][1]}}});
  }
  return {{"count", areas.count},
          {"leaves_by_area", std::vector<uint64_t>(leaves.begin() + 1, leaves.end())},
          {"leaves_in_no_area", leaves[0]},
          {"portals", portals}};
}

void printAreasText(const Areas& areas) {
  std::vector<uint64_t> leaves(size_t(areas.count) + 1, 0);
  for (uint32_t area : areas.leafAreas) ++leaves[area];
  fmt::print("areas                {} ({} leaves in none)\n", areas.count, leaves[0]);
  for (uint32_t a = 1; a <= areas.count; ++a) fmt::print("  area {:>4}  {:>7} leaves\n", a, leaves[a]);
  for (size_t k = 0; k < areas.portals.size(); ++k) {
    fmt::print("  areaportal {:>4}  joins areas {} and {}\n", k + 1, areas.portals[k][0], areas.portals[k][1]);
  }
}

ordered_json statsJson(const GbspFile& file, const entity::EntityLump& lump, const TreeStats& s,
                       const std::optional<Box>& volumeBox) {
  ordered_json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["epsilon"] = file.tree.epsilon;
  j["brushes"] = s.brushes;
  j["input_polygons"] = s.inputPolygons;
  j["fragments"] = s.fragments;
  j["polygons_split"] = s.polygonsSplit;
  j["polygons_lost"] = s.polygonsLost;
  j["hidden_fragments"] = s.hiddenFragments;
  j["polygons_hidden"] = s.polygonsHidden;
  j["nodes"] = s.nodes;
  j["coincident_polygons"] = s.coincidentPolygons;
  j["edge_vertices"] = s.edgeVertices;
  j["fragments_with_edge_vertices"] = s.fragmentsWithEdgeVertices;
  j["planes"] = s.planes;
  j["depth"] = {{"max", s.maxDepth},
                {"mean", round6(s.meanDepth)},
                {"mean_per_fragment", round6(s.meanFragmentDepth)},
                {"histogram", s.depthHistogram}};
  j["balance"] = {{"root_back_height", s.rootBackHeight},
                  {"root_front_height", s.rootFrontHeight},
                  {"mean_imbalance", round6(s.meanImbalance)}};
  ordered_json brushes = ordered_json::array();
  for (const BrushSplits& b : s.mostSplitBrushes) {
    brushes.push_back({{"brush", b.brush},
                       {"brush_name", b.name},
                       {"polygons_split", b.polygonsSplit},
                       {"extra_fragments", b.extraFragments}});
  }
  j["most_split_brushes"] = brushes;
  if (file.version >= 2) {  // a version 1 file does not record contents
    j["by_contents"] = contentsJson(s);
  }
  addLeafStatsJson(j, file, s, volumeBox);
  if (!file.models.empty()) j["models"] = modelsJson(modelFigures(file, lump, s, volumeBox));
  addVisStatsJson(j, file);
  if (!file.areas.empty()) j["areas"] = areasJson(file.areas);
  ordered_json lumps = ordered_json::array();
  for (const LumpInfo& l : file.lumps) {
    lumps.push_back(
        {{"type", l.type}, {"name", lumpName(l.type)}, {"count", l.size / l.elementSize}, {"bytes", l.size}});
  }
  j["lumps"] = lumps;
  return j;
}

void printStatsText(const GbspFile& file, const entity::EntityLump& lump, const TreeStats& s,
                    const std::optional<Box>& volumeBox) {
  fmt::print("brushes              {}\n", s.brushes);
  fmt::print("input polygons       {}\n", s.inputPolygons);
  fmt::print("output fragments     {}\n", s.fragments);
  fmt::print("polygons split       {}\n", s.polygonsSplit);
  fmt::print("polygons lost        {}\n", s.polygonsLost);
  if (s.hiddenFragments) {
    fmt::print("hidden fragments     {} (out of the draw order; {} polygons wholly hidden)\n", s.hiddenFragments,
               s.polygonsHidden);
  }
  fmt::print("nodes                {}\n", s.nodes);
  fmt::print("coincident polygons  {}\n", s.coincidentPolygons);
  if (s.edgeVertices) {
    fmt::print("vertices on edges    {} in {} fragments (neighbours' corners: T-junctions repaired)\n", s.edgeVertices,
               s.fragmentsWithEdgeVertices);
  }
  fmt::print("planes               {}\n", s.planes);
  fmt::print("epsilon              {}\n", formatNumber(file.tree.epsilon));
  fmt::print("depth                max {}, mean {:.3f} (per fragment {:.3f})\n", s.maxDepth, s.meanDepth,
             s.meanFragmentDepth);
  fmt::print("balance              root back height {}, front height {}; mean |back-front| share {:.3f}\n",
             s.rootBackHeight, s.rootFrontHeight, s.meanImbalance);
  if (!s.depthHistogram.empty()) {
    fmt::print("depth histogram (nodes per depth)\n");
    const size_t bins = 16;
    const size_t width = (s.depthHistogram.size() + bins - 1) / bins;
    for (size_t start = 0; start < s.depthHistogram.size(); start += width) {
      const size_t end = std::min(s.depthHistogram.size(), start + width);
      uint64_t count = 0;
      for (size_t d = start; d < end; ++d) count += s.depthHistogram[d];
      const std::string label = width == 1 ? fmt::format("{}", start) : fmt::format("{}-{}", start, end - 1);
      fmt::print("  {:>11}  {}\n", label, count);
    }
  }
  if (!s.mostSplitBrushes.empty()) {
    fmt::print("most split brushes (extra fragments, polygons split)\n");
    for (const BrushSplits& b : s.mostSplitBrushes) {
      fmt::print("  {:>6}  {:>6}  {}\n", b.extraFragments, b.polygonsSplit, b.name);
    }
  }
  if (file.version >= 2 && !s.byContents.empty()) {
    fmt::print("by contents (brushes, polygons, fragments)\n");
    for (const TreeStats::ContentsCount& c : s.byContents) {
      fmt::print("  {:<8} {:>6}  {:>7}  {:>9}\n", contentsName(c.contents), c.brushes, c.polygons, c.fragments);
    }
  }
  printLeafStatsText(file, s, volumeBox);
  if (!file.models.empty()) printModelsText(modelFigures(file, lump, s, volumeBox));
  printVisStatsText(file);
  if (!file.areas.empty()) printAreasText(file.areas);
  fmt::print("lumps (type, name, count, bytes)\n");
  for (const LumpInfo& l : file.lumps) {
    fmt::print("  {:>3}  {:<16} {:>9} {:>11}\n", l.type, lumpName(l.type), l.size / l.elementSize, l.size);
  }
}

}  // namespace

void runStatistics(const BspinfoOptions& options, const GbspFile& file) {
  TreeStats stats;
  std::optional<Box> volumeBox;
  if (file.version >= 3) {  // leaves with contents: their cells' volumes (lib/gbsp/portals/cells.h)
    Box box;
    stats = statsWithVolumes(file.tree, options.top, box);
    volumeBox = box;
  } else {
    stats = computeStats(file.tree, options.top);
  }
  const entity::EntityLump lump =
      file.models.empty() ? entity::EntityLump{} : file.entities.value_or(entity::EntityLump{});
  if (options.json)
    fmt::print("{}\n", statsJson(file, lump, stats, volumeBox).dump(1));
  else
    printStatsText(file, lump, stats, volumeBox);
}

}  // namespace gbsp::tools
