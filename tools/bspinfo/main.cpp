// bspinfo: statistics, lump table and drawing orders of a .gbsp file.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <system_error>

#include "bspinfo/html_output.h"
#include "bspinfo/query_cli.h"
#include "common/outputs.h"
#include "common/pipeline.h"
#include "common/process.h"
#include "common/tool_common.h"
#include "gbsp/bsp/stats.h"
#include "gbsp/bsp/traverse.h"
#include "gbsp/entity/canonical.h"
#include "gbsp/entity/entity_lump.h"
#include "gbsp/format/gbsp_format.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/contents.h"
#include "gbsp/portals/cells.h"
#include "gbsp/verify/verify.h"
#include "gbsp/viz/viz.h"

namespace {

using namespace gbsp;
using namespace gbsp::tools;
using nlohmann::ordered_json;

// Every JSON document bspinfo prints carries this (docs/schemas/). Version 2: a brush is
// always `brush` (its index) with `brush_name`.
constexpr int kJsonSchemaVersion = 2;

struct Options {
  std::string input;
  bool json = false;
  std::string eye;
  bool frontToBack = false;
  size_t top = 10;
  bool canonical = false;                                    // print the SHA-256 of the canonical bytes
  std::string canonicalDump;                                 // write the canonical bytes there ("-": stdout)
  std::string svg;                                           // write the top-down SVG there
  double svgCut = std::numeric_limits<double>::quiet_NaN();  // --svg-cut Z (NaN: mid-height)
  std::string svgLeaves;  // --svg-leaves contents|visible: draw the leaves' cross-sections under the plan
  bool dot = false;       // print the top levels of the tree in DOT
  uint32_t dotLevels = 4;
  std::string gltf;         // write the fragments as glTF (.gltf or .glb) there
  bool gltfLeaves = false;  // add the leaves of other contents than empty and solid to the glTF export
  std::string pointfile;    // draw this leak path (a .pts file) in the SVG, the glTF export and the page
  std::string html;         // write the viewer page there (bspinfo/html_output.h)
  bool quiet = false;
  bool verbose = false;
  bool depfile = false;
  std::string depfileOut;
  bool entities = false;  // print the entity lump as the canonical manifest
  std::string fsm;        // print state machine NAME as DOT
  bool verify = false;    // run the exact oracle on the file (docs/verify.md)
  QueryOptions query;     // --query, --point, --trace (bspinfo/query_cli.h)

  // The files this run writes, in order; the first is the depfile's target.
  std::vector<std::string> outputs() const {
    std::vector<std::string> out;
    for (const std::string* path : {&svg, &gltf, &html, &canonicalDump}) {
      if (!path->empty() && *path != "-") out.push_back(*path);
    }
    return out;
  }
};

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The file's entity lump (empty when it has none); a damaged lump is bad input.
entity::EntityLump decodeEntities(const Options& options, const GbspFile& file) {
  entity::EntityLump lump;
  for (const ExtraLump& extra : file.extra) {
    if (extra.type != static_cast<uint32_t>(LumpType::Entities)) continue;
    const entity::EntityDecodeStatus status = entity::decodeEntityLump(extra.bytes, lump);
    if (!status.ok) throwInputError(options.input, 0, "", status.message);
  }
  return lump;
}

// The floor plan's default cut (docs/cli.md): kCutAbovePlayerStart above the first
// info_player_start, so the plan shows the floor the player starts on; without one, NaN
// (halfway up the map).
constexpr double kCutAbovePlayerStart = 16.0;

double defaultSvgCut(const Options& options, const GbspFile& file) {
  for (const entity::Entity& e : decodeEntities(options, file).entities) {
    if (e.classname == "info_player_start") return e.origin[2] + kCutAbovePlayerStart;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// A pointfile (bspc's NAME.pts): one "x y z" point a line; blank lines are skipped.
std::vector<Vec3> readPointfile(const std::string& path) {
  std::vector<Vec3> points;
  std::istringstream in(readFileText(path));
  std::string line;
  for (uint32_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    Vec3 p;
    std::string rest;
    if (!(fields >> p.x >> p.y >> p.z) || (fields >> rest) || !isFinite(p)) {
      throwInputError(path, number, "",
                      "expected a point \"x y z\" (three finite numbers), found \"" + printableExcerpt(line) + "\"");
    }
    if (std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > kMaxCoordinateMagnitude) {
      throwInputError(path, number, "",
                      "the point \"" + printableExcerpt(line) + "\" lies beyond ±" +
                          formatNumber(kMaxCoordinateMagnitude) + " (the coordinate limit)");
    }
    points.push_back(p);
  }
  if (points.empty()) throwInputError(path, 0, "", "the point file holds no point");
  return points;
}

// The picture and canonical outputs; returns true when one of them owns stdout.
bool writeRequestedOutputs(const Options& options, const GbspFile& file, OutputSet& outputs) {
  const std::vector<Vec3> leak = options.pointfile.empty() ? std::vector<Vec3>{} : readPointfile(options.pointfile);
  if (!options.svg.empty()) {
    SvgOptions svgOptions;
    svgOptions.cutHeight = std::isfinite(options.svgCut) ? options.svgCut : defaultSvgCut(options, file);
    svgOptions.leakPath = leak;
    // With the leaves, their edges show the partition: no splitting lines over them.
    if (!options.svgLeaves.empty()) svgOptions.planes = false;
    if (options.svgLeaves == "contents") svgOptions.leaves = SvgLeaves::Contents;
    if (options.svgLeaves == "visible") {
      svgOptions.leaves = SvgLeaves::Visible;
      Visibility vis;
      readVisibility(options.input, file, vis);  // run() made sure the file has the lump
      const std::vector<uint32_t> counts = vis.visibleCounts();
      svgOptions.visibleCounts.assign(file.tree.leaves.size(), kNoVisibleCount);
      for (uint32_t leaf = 0; leaf < file.tree.leaves.size() && leaf < counts.size(); ++leaf) {
        if (vis.hasRow(leaf)) svgOptions.visibleCounts[leaf] = counts[leaf];
      }
    }
    outputs.add(options.svg, partitionSvg(file.tree, svgOptions));
  }
  if (!options.gltf.empty()) {
    const GltfContainer container = endsWith(options.gltf, ".glb") ? GltfContainer::Binary : GltfContainer::Text;
    outputs.add(options.gltf, fragmentsGltf(file.tree, container, std::string("gbsp bspinfo ") + GBSP_VERSION, leak,
                                            options.gltfLeaves));
  }
  if (!options.html.empty()) {
    const std::string pts = options.pointfile.empty() ? pointfileBeside(options.input, file) : options.pointfile;
    outputs.add(options.html,
                viewerPage(options.input, file, pts.empty() ? std::vector<Vec3>{} : readPointfile(pts), pts));
  }
  bool ownsStdout = false;
  if (!options.canonicalDump.empty()) {
    const std::vector<uint8_t> bytes = canonicalBytes(file);
    if (options.canonicalDump == "-") {
      std::fwrite(bytes.data(), 1, bytes.size(), stdout);
      ownsStdout = true;
    } else {
      outputs.add(options.canonicalDump, bytes);
    }
  }
  if (options.canonical) {
    fmt::print("{}  {}\n", sha256Hex(canonicalBytes(file)), options.input);
    ownsStdout = true;
  }
  if (options.dot && options.fsm.empty()) {
    fmt::print("{}", treeDot(file.tree, options.dotLevels));
    ownsStdout = true;
  }
  return ownsStdout;
}

// Six decimals, -0 as 0: stable across platforms for golden files.
double round6(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;
}

Vec3 parseEye(const std::string& text) {
  // Exactly three comma-separated finite numbers: "1,2,3," and "" are errors.
  Vec3 eye;
  if (!parseTriple(text, eye)) {
    throw CLI::ValidationError("--draw-order", "expects X,Y,Z (three finite numbers), found '" + text + "'");
  }
  return eye;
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

// The classname of model `model`'s entity ("" when the lump does not name it).
std::string modelClassname(const entity::EntityLump& lump, const Submodel& model) {
  return model.entity < lump.entities.size() ? lump.entities[model.entity].classname : std::string();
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
  list.push_back({0, "worldspawn", &file.tree, Vec3{}, kNoModelEntity, world, worldBox});
  for (size_t k = 0; k < file.models.size(); ++k) {
    const Submodel& model = file.models[k];
    ModelFigures figures{uint32_t(k + 1), modelClassname(lump, model), &model.tree, model.origin, model.entity, {}, {}};
    if (worldBox) {
      Box box;
      figures.stats = statsWithVolumes(model.tree, 0, box);
      figures.volumeBox = box;
    } else {
      figures.stats = computeStats(model.tree, 0);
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

ordered_json statsJson(const std::string& input, const GbspFile& file, const entity::EntityLump& lump,
                       const TreeStats& s, const std::optional<Box>& volumeBox) {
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
  addVisStatsJson(j, input, file);
  ordered_json lumps = ordered_json::array();
  for (const LumpInfo& l : file.lumps) {
    lumps.push_back(
        {{"type", l.type}, {"name", lumpName(l.type)}, {"count", l.size / l.elementSize}, {"bytes", l.size}});
  }
  j["lumps"] = lumps;
  return j;
}

void printStatsText(const std::string& input, const GbspFile& file, const entity::EntityLump& lump, const TreeStats& s,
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
  printVisStatsText(input, file);
  fmt::print("lumps (type, name, count, bytes)\n");
  for (const LumpInfo& l : file.lumps) {
    fmt::print("  {:>3}  {:<16} {:>9} {:>11}\n", l.type, lumpName(l.type), l.size / l.elementSize, l.size);
  }
}

void printDrawOrder(const GbspFile& file, const Vec3& eye, bool frontToBack, bool json) {
  const Tree& tree = file.tree;
  const std::vector<uint32_t> order =
      drawOrder(tree, eye, frontToBack ? DrawOrder::FrontToBack : DrawOrder::BackToFront);
  if (!json) {
    for (uint32_t f : order) {
      const Fragment& fragment = tree.fragments[f];
      const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
      fmt::print("{} {} {}\n", f, tree.brushes[source.brush].name, fragment.sourcePolygon);
    }
    return;
  }
  ordered_json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["eye"] = {eye.x, eye.y, eye.z};
  j["order"] = frontToBack ? "front_to_back" : "back_to_front";
  ordered_json list = ordered_json::array();
  for (uint32_t f : order) {
    const Fragment& fragment = tree.fragments[f];
    const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    ordered_json vertices = ordered_json::array();
    for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
      const Vec3& p = tree.vertices[fragment.firstVertex + v].position;
      vertices.push_back({p.x, p.y, p.z});
    }
    list.push_back({{"fragment", f},
                    {"brush", source.brush},
                    {"brush_name", tree.brushes[source.brush].name},
                    {"source_polygon", fragment.sourcePolygon},
                    {"vertices", vertices}});
  }
  j["polygons"] = list;
  fmt::print("{}\n", j.dump(1));
}

// --entities and --fsm NAME [--dot]: the entity lump as the canonical manifest JSON, or one
// of its state machines as Graphviz DOT (docs/entities.md).
std::string entitiesText(const Options& options, const GbspFile& file) {
  const entity::EntityLump lump = decodeEntities(options, file);
  if (options.fsm.empty()) return entity::canonicalManifest(lump);
  const uint32_t index = lump.findStateMachine(options.fsm);
  if (index == entity::kNone) {
    std::string names;
    for (const entity::StateMachine& m : lump.stateMachines) names += (names.empty() ? "" : ", ") + m.name;
    throwInputError(options.input, 0, "",
                    "no state machine named '" + options.fsm +
                        "' (the map has: " + (names.empty() ? std::string("none") : names) + ")");
  }
  return entity::stateMachineDot(lump, lump.stateMachines[index]);
}

// --verify: the exact oracle on the file's tree; exit 4 on any violation. The area check
// needs the original polygons, which a .gbsp file does not hold (docs/verify.md). Returns the
// report's text (or JSON) for stdout and sets `code`.
std::string verifyText(const Options& options, const GbspFile& file, int& code) {
  Visibility visibility;
  VerifyOptions verifyOptions;
  if (readVisibility(options.input, file, visibility)) verifyOptions.visibility = &visibility;
  const VerifyReport report = verifyTree(file.tree, verifyOptions);
  // Each submodel's tree too (the world's report is the document's; the models' are listed).
  std::vector<VerifyReport> models;
  uint64_t violations = report.totalViolations;
  for (const Submodel& model : file.models) {
    models.push_back(verifyTree(model.tree));
    violations += models.back().totalViolations;
  }
  if (violations > 0) {
    // Every non-zero exit says why on stderr (docs/exit-codes.md); the report is on stdout.
    printStderr("bspinfo: error: {}: the exact oracle found {} violation(s)\n", options.input, violations);
  }
  code = violations == 0 ? kExitSuccess : kExitVerifyFailed;
  if (!options.json) {
    std::string text = formatVerifyReport(report);
    for (size_t k = 0; k < models.size(); ++k) {
      const std::string prefix = fmt::format("model {}: ", k + 1);
      text += models[k].ok() ? prefix + "0 violations\n" : formatVerifyReport(models[k], prefix);
    }
    return text;
  }
  auto check = [](const CheckCount& c) { return ordered_json{{"tested", c.tested}, {"violations", c.violations}}; };
  ordered_json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["epsilon"] = report.epsilon;
  j["ok"] = violations == 0;  // every model's tree
  j["checks"] = {{"structure", check(report.structure)}, {"splitter", check(report.splitter)},
                 {"facing", check(report.facing)},       {"on_plane", check(report.onPlane)},
                 {"sides", check(report.sides)},         {"overlap", check(report.overlap)},
                 {"winding", check(report.winding)}};
  if (report.coverageChecked) j["checks"]["area"] = check(report.area);
  if (report.spaceChecked) {
    j["checks"]["leaf_table"] = check(report.leaves);
    j["checks"]["leaf_contents"] = check(report.leafContents);
    j["checks"]["traces"] = check(report.traces);
    if (report.boxTraces.tested) j["checks"]["box_traces"] = check(report.boxTraces);
  }
  if (report.hidden.tested) j["checks"]["hidden_fragments"] = check(report.hidden);
  if (report.coplanar.tested) j["checks"]["coplanar"] = check(report.coplanar);
  if (report.visibilityChecked) j["checks"]["visibility"] = check(report.visibility);
  j["classifications"] = report.classifications;
  j["float_exact_disagreements"] = report.classificationDisagreements;
  j["sign_disagreements"] = report.signDisagreements;
  j["expansion_evaluations"] = report.expansionEvaluations;
  j["rational_evaluations"] = report.exactEvaluations;
  j["source_polygons_without_fragments"] = report.sourcesWithoutFragments;
  j["total_violations"] = report.totalViolations;
  // An array, not an object keyed by kind: keys are snake_case names of the format, and a
  // kind is a value (the same as each violation's "kind").
  ordered_json kinds = ordered_json::array();
  for (size_t k = 0; k < kViolationKindCount; ++k) {
    if (report.violationsByKind[k]) {
      kinds.push_back(
          {{"kind", violationKindName(static_cast<ViolationKind>(k))}, {"violations", report.violationsByKind[k]}});
    }
  }
  j["violations_by_kind"] = kinds;
  ordered_json list = ordered_json::array();
  for (const Violation& v : report.violations) {
    ordered_json item{{"kind", violationKindName(v.kind)}, {"detail", v.detail}};
    if (v.node != kNoIndex) item["node"] = v.node;
    if (v.fragment != kNoIndex) item["fragment"] = v.fragment;
    if (v.otherFragment != kNoIndex) item["other_fragment"] = v.otherFragment;
    if (v.vertex != kNoIndex) item["vertex"] = v.vertex;
    if (v.sourcePolygon != kNoIndex) item["source_polygon"] = v.sourcePolygon;
    if (v.sourcePolygon != kNoIndex && v.sourcePolygon < file.tree.sourcePolygons.size()) {
      item["brush"] = file.tree.sourcePolygons[v.sourcePolygon].brush;
    }
    if (!v.brush.empty()) item["brush_name"] = v.brush;
    if (v.hasSides) {
      const char* names[] = {"front", "back", "on"};
      item["signed_distance"] = v.value;
      item["epsilon"] = v.limit;
      item["float_side"] = names[static_cast<int>(v.floatSide)];
      item["exact_side"] = names[static_cast<int>(v.exactSide)];
    }
    list.push_back(item);
  }
  j["violations"] = list;
  if (!models.empty()) {
    ordered_json modelList = ordered_json::array();
    for (size_t k = 0; k < models.size(); ++k) {
      modelList.push_back({{"index", k + 1}, {"ok", models[k].ok()}, {"total_violations", models[k].totalViolations}});
    }
    j["models"] = modelList;
  }
  return j.dump(1) + "\n";
}

int run(const Options& options) {
  GbspFile file;
  const DecodeStatus status = decodeGbsp(readFileBytes(options.input), file);
  if (!status.ok) throwInputError(options.input, 0, "", status.message);
  // Queries are answered alone (checkCombinations refuses another stdout output with them).
  if (options.query.requested()) return runQueries(options.query, options.input, file);
  if (options.svgLeaves == "visible") {
    Visibility vis;
    if (!readVisibility(options.input, file, vis) || vis.empty()) {
      printStderr(
          "bspinfo: error: --svg-leaves visible needs the file's visibility lump, and {} has none (a sealed level "
          "compiled with --vis fast or full has one; --svg-leaves contents needs none)\nRun with --help for more "
          "information.\n",
          options.input);
      return kExitUsage;
    }
  }
  // --verify and --entities / --fsm run before any file is written: a violation or a bad
  // entity lump writes nothing.
  int code = kExitSuccess;
  std::string text;
  if (options.verify) text = verifyText(options, file, code);
  if (options.entities || !options.fsm.empty()) text = entitiesText(options, file);
  // The files are written together: all committed, or none (tools/common/outputs.h).
  OutputSet outputs;
  const bool ownsStdout = writeRequestedOutputs(options, file, outputs);
  if (options.depfile) {
    // The point file read: --pointfile's, or the one --html found beside the input.
    const std::string pts = !options.pointfile.empty() ? options.pointfile
                            : options.html.empty()     ? std::string()
                                                       : pointfileBeside(options.input, file);
    outputs.add(depfilePath(options.outputs().front(), options.depfileOut),
                formatDepfile(options.outputs().front(), pts.empty() ? std::vector<std::string>{options.input}
                                                                     : std::vector<std::string>{options.input, pts}));
  }
  if (code == kExitSuccess) {
    outputs.commit();
    for (const std::string& path : options.outputs()) {
      if (!options.quiet) printStderr("bspinfo: wrote {}\n", path);
    }
  }
  if (!text.empty()) {
    fmt::print("{}", text);
    return code;
  }
  if (!options.eye.empty()) {
    printDrawOrder(file, parseEye(options.eye), options.frontToBack, options.json);
    return kExitSuccess;
  }
  if (ownsStdout || !options.outputs().empty()) return kExitSuccess;
  TreeStats stats;
  std::optional<Box> volumeBox;
  if (file.version >= 3) {  // leaves with contents: their cells' volumes (lib/gbsp/portals/cells.h)
    Box box;
    stats = statsWithVolumes(file.tree, options.top, box);
    volumeBox = box;
  } else {
    stats = computeStats(file.tree, options.top);
  }
  const entity::EntityLump lump = file.models.empty() ? entity::EntityLump{} : decodeEntities(options, file);
  if (options.json)
    fmt::print("{}\n", statsJson(options.input, file, lump, stats, volumeBox).dump(1));
  else
    printStatsText(options.input, file, lump, stats, volumeBox);
  return kExitSuccess;
}

[[noreturn]] void stdoutError(int error) {
  throw Error(ErrorKind::Io, Diagnostic{Severity::Error, "standard output", 0, "",
                                        std::string("cannot write: ") + std::strerror(error)});
}

// run(), then stdout flushed and checked: a write to stdout that failed (`>/dev/full`, a
// closed stdout) is an I/O error (exit 5), never a silent success.
int runChecked(const Options& options) {
  int code = kExitSuccess;
  try {
    code = run(options);
  } catch (const std::filesystem::filesystem_error&) {
    throw;
  } catch (const std::system_error& error) {  // fmt::print on stdout
    if (!std::ferror(stdout)) throw;          // not a failed write to stdout
    stdoutError(error.code().value());
  }
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) stdoutError(errno != 0 ? errno : EIO);
  return code;
}

// Options that cannot go together, or that do nothing without another, are usage errors
// (docs/cli.md): stdout carries one output, and an option for another output is not silently
// ignored.
void checkCombinations(const CLI::App& app, const Options& options) {
  const auto given = [&](const char* name) { return app.count(name) > 0; };
  // What prints on stdout, in the order the error names them. --fsm NAME --dot is one output
  // (the state machine's DOT), so --dot counts as the tree's DOT only without --fsm.
  std::vector<std::string> stdoutOutputs;
  if (given("--draw-order")) stdoutOutputs.push_back("--draw-order");
  if (given("--verify")) stdoutOutputs.push_back("--verify");
  if (given("--entities")) stdoutOutputs.push_back("--entities");
  if (given("--fsm")) stdoutOutputs.push_back("--fsm");
  if (given("--dot") && !given("--fsm")) stdoutOutputs.push_back("--dot");
  if (given("--canonical")) stdoutOutputs.push_back("--canonical");
  if (options.canonicalDump == "-") stdoutOutputs.push_back("--canonical-dump -");
  for (const char* query : {"--query", "--point", "--trace"}) {  // answered together: one output
    if (given(query)) {
      stdoutOutputs.push_back(query);
      break;
    }
  }
  if (stdoutOutputs.size() > 1) {
    throw CLI::ValidationError(stdoutOutputs[0] + " and " + stdoutOutputs[1] +
                               " both print on standard output; ask for one at a time");
  }
  const std::string output = stdoutOutputs.empty() ? "" : stdoutOutputs[0];
  const bool statistics = output.empty() && options.outputs().empty();
  // An option that shapes one output needs that output.
  const auto needs = [&](const char* option, bool present, const std::string& what) {
    if (given(option) && !present) throw CLI::ValidationError(std::string(option) + " needs " + what);
  };
  needs("--svg-cut", given("--svg"), "--svg (it sets the picture's cut height)");
  needs("--svg-leaves", given("--svg"), "--svg (it draws the leaves in the picture)");
  needs("--gltf-leaves", given("--export-gltf"), "--export-gltf (it adds the leaves to the export)");
  needs("--pointfile", given("--svg") || given("--export-gltf") || given("--html"),
        "--svg, --export-gltf or --html (it draws the leak there)");
  needs("--front-to-back", given("--draw-order"), "--draw-order");
  needs("--dot-levels", output == "--dot", "--dot (the tree; --fsm draws a whole state machine)");
  needs("--model", given("--point") || given("--trace"), "--point or --trace (a --query line names its model itself)");
  // The output asked for instead of the statistics.
  const std::string other = !output.empty()          ? output
                            : given("--svg")         ? "--svg"
                            : given("--export-gltf") ? "--export-gltf"
                            : given("--html")        ? "--html"
                                                     : "--canonical-dump";
  if (given("--top") && !statistics) {
    throw CLI::ValidationError("--top and " + other +
                               " cannot go together: --top applies to the statistics, which are printed only when "
                               "no other output is asked for");
  }
  if (given("--json") && !statistics && output != "--draw-order" && output != "--verify") {
    throw CLI::ValidationError("--json and " + other +
                               " cannot go together: --json applies to the statistics, --draw-order and --verify" +
                               (output == "--entities" ? " (--entities prints JSON already)" : ""));
  }
}

// --help for users: an option's value is shown by its placeholder alone (FILE, N, X,Y,Z), never
// with the parser's type, validator or captured default (`INT:NONNEGATIVE=-1`, `{false}`);
// the descriptions say what the defaults are.
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* option) const override {
    if (option->get_type_size() == 0 || option->get_type_name().empty()) return "";
    return " " + option->get_type_name();
  }
};

}  // namespace

int main(int argc, char** argv) {
  prepareProcess();
  Options options;
  CLI::App app{"bspinfo: statistics, drawing orders, pictures, checks and the entity lump of a .gbsp file", "bspinfo"};
  app.option_defaults()->always_capture_default();
  app.formatter(std::make_shared<HelpFormatter>());
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("bspinfo (gbsp) ") + GBSP_VERSION);
  app.add_option("file", options.input, "the .gbsp file to read")->required()->type_name("");
  app.add_flag("--json", options.json, "print JSON on stdout (with a schema_version)");
  app.add_flag("--verify", options.verify,
               "check the tree with the exact oracle (docs/verify.md); exit 4 on any violation");
  app.add_option("--draw-order", options.eye, "print the back-to-front drawing order seen from the point X,Y,Z")
      ->type_name("X,Y,Z");
  app.add_flag("--front-to-back", options.frontToBack, "with --draw-order: nearest polygons first");
  app.add_option("--top", options.top, "how many of the most split brushes to list (default 10)")->type_name("N");
  app.add_flag("--canonical", options.canonical,
               "print the SHA-256 of the canonical bytes (the file without its provenance lump)");
  app.add_option("--canonical-dump", options.canonicalDump, "write the canonical bytes to FILE (- for stdout)")
      ->type_name("FILE");
  app.add_option("--svg", options.svg, "write a top-down SVG of the partition to FILE")->type_name("FILE");
  app.add_option("--svg-cut", options.svgCut,
                 "with --svg: leave out fragments wholly above height Z (default: 16 above the player start, else "
                 "halfway up the map)")
      ->default_str("16 above the player start, else halfway up")
      ->type_name("Z");
  app.add_option("--svg-leaves", options.svgLeaves,
                 "with --svg: draw each leaf's cross-section at the cut under the plan, filled by its contents or by "
                 "how many leaves it sees (visible: needs a visibility lump)")
      ->type_name("contents|visible");
  app.add_flag("--dot", options.dot, "print the top levels of the tree as Graphviz DOT");
  app.add_option("--dot-levels", options.dotLevels, "with --dot: how many levels below the root to draw (default 4)")
      ->type_name("N");
  app.add_option("--export-gltf", options.gltf, "write the fragments coloured by node to FILE (.gltf or .glb)")
      ->type_name("FILE");
  app.add_flag("--gltf-leaves", options.gltfLeaves,
               "with --export-gltf: add the cells of the leaves neither empty nor solid (water, slime, lava, sky, "
               "clip and the other kinds) as translucent meshes, one node per contents");
  app.add_option("--html", options.html,
                 "write the level viewer to FILE: one self-contained page drawing the level in 3D (WebGL; "
                 "docs/viewer.md)")
      ->type_name("FILE");
  app.add_option("--pointfile", options.pointfile,
                 "with --svg, --export-gltf or --html: draw the leak path of FILE (the .pts file bspc writes for a "
                 "leak; --html finds one beside a level written with --allow-leak)")
      ->type_name("FILE");
  app.add_flag("--entities", options.entities, "print the entity lump as JSON (the canonical form of its manifest)");
  app.add_option("--fsm", options.fsm,
                 "print state machine NAME of the entity lump as Graphviz DOT (with or without --dot)")
      ->type_name("NAME");
  addQueryOptions(app, options.query);
  app.add_flag("-q,--quiet", options.quiet, "print nothing but diagnostics and the requested data");
  app.add_flag("-v,--verbose", options.verbose, "print the effective options and where each came from");
  app.add_flag(
      "--MD", options.depfile,
      "-MD: write a depfile for the first file written (--svg, --export-gltf, --html or --canonical-dump FILE)");
  app.add_option("--MF", options.depfileOut,
                 "-MF FILE: the depfile's path (default: that file's name + .d); implies -MD")
      ->type_name("FILE");
  const std::vector<std::string> arguments = makeStyleArguments(argc, argv);
  std::vector<const char*> argumentPointers;
  for (const std::string& a : arguments) argumentPointers.push_back(a.c_str());
  try {
    app.parse(int(argumentPointers.size()), argumentPointers.data());
    if (app.count("--draw-order") > 0) parseEye(options.eye);
    if (app.count("--svg-leaves") > 0 && options.svgLeaves != "contents" && options.svgLeaves != "visible") {
      throw CLI::ValidationError("--svg-leaves", "expects contents or visible, found '" + options.svgLeaves + "'");
    }
    for (const char* name : {"--svg", "--export-gltf", "--html", "--canonical-dump", "--MF"}) {
      for (const std::string& value : app.get_option(name)->results()) {
        if (value.empty()) throw CLI::ValidationError(name, "the path is empty");
      }
    }
    if (!options.depfileOut.empty()) options.depfile = true;
    if (options.depfile && options.outputs().empty()) {
      throw CLI::ValidationError("-MD",
                                 "needs a file to write (--svg, --export-gltf, --html or --canonical-dump FILE)");
    }
    checkCombinations(app, options);
  } catch (const CLI::ParseError& error) {
    return reportParseError("bspinfo", app, error) == 0 ? kExitSuccess : kExitUsage;
  }
  if (options.verbose) printEffectiveOptions("bspinfo", app, int(argumentPointers.size()), argumentPointers.data());
  // An output that is the input or another output: a usage error, before any work; one that
  // cannot be written (a missing folder): an I/O error, before any work too.
  std::vector<RolePath> outputs;
  {
    if (!options.svg.empty()) outputs.push_back({"picture (--svg)", options.svg});
    if (!options.gltf.empty()) outputs.push_back({"glTF export (--export-gltf)", options.gltf});
    if (!options.html.empty()) outputs.push_back({"viewer page (--html)", options.html});
    if (!options.canonicalDump.empty() && options.canonicalDump != "-") {
      outputs.push_back({"canonical dump (--canonical-dump)", options.canonicalDump});
    }
    if (options.depfile) {
      outputs.push_back({"depfile (-MD/-MF)", depfilePath(options.outputs().front(), options.depfileOut)});
    }
    std::vector<RolePath> inputs{{"input", options.input}};
    if (!options.pointfile.empty()) inputs.push_back({"point file (--pointfile)", options.pointfile});
    if (!options.html.empty() && options.pointfile.empty()) {
      inputs.push_back({"point file beside the input (--html)", besidePointfilePath(options.input)});
    }
    if (const auto collision = findPathCollision(inputs, outputs)) {
      printStderr("bspinfo: error: {}\nRun with --help for more information.\n", *collision);
      return kExitUsage;
    }
  }
  return runGuarded("bspinfo", [&] {
    checkOutputDestinations(outputs);
    return runChecked(options);
  });
}
