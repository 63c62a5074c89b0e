// bspinfo: statistics, lump table and drawing orders of a .gbsp file.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

#include "bsp/stats.h"
#include "bsp/traverse.h"
#include "common/tool_common.h"
#include "gbsp/gbsp_format.h"
#include "io/file_io.h"

namespace {

using namespace gbsp;
using namespace gbsp::tools;
using nlohmann::ordered_json;

constexpr int kJsonSchemaVersion = 1;

struct Options {
  std::string input;
  bool json = false;
  std::string eye;
  bool frontToBack = false;
  size_t top = 10;
};

// Six decimals, -0 as 0: stable across platforms for golden files.
double round6(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;
}

Vec3 parseEye(const std::string& text) {
  Vec3 eye;
  double* parts[3] = {&eye.x, &eye.y, &eye.z};
  std::stringstream stream(text);
  std::string item;
  int count = 0;
  while (std::getline(stream, item, ',')) {
    if (count == 3) throw CLI::ValidationError("--draw-order", "expects X,Y,Z (three numbers)");
    try {
      size_t used = 0;
      *parts[count] = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(*parts[count])) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--draw-order", "'" + item + "' is not a finite number");
    }
    ++count;
  }
  if (count != 3) throw CLI::ValidationError("--draw-order", "expects X,Y,Z (three numbers)");
  return eye;
}

ordered_json statsJson(const GbspFile& file, const TreeStats& s) {
  ordered_json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["epsilon"] = file.tree.epsilon;
  j["brushes"] = s.brushes;
  j["input_polygons"] = s.inputPolygons;
  j["fragments"] = s.fragments;
  j["polygons_split"] = s.polygonsSplit;
  j["polygons_lost"] = s.polygonsLost;
  j["nodes"] = s.nodes;
  j["coincident_polygons"] = s.coincidentPolygons;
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
    brushes.push_back({{"brush", b.brush}, {"name", b.name}, {"polygons_split", b.polygonsSplit},
                       {"extra_fragments", b.extraFragments}});
  }
  j["most_split_brushes"] = brushes;
  ordered_json lumps = ordered_json::array();
  for (const LumpInfo& l : file.lumps) {
    lumps.push_back({{"type", l.type}, {"name", lumpName(l.type)}, {"count", l.size / l.elementSize}, {"bytes", l.size}});
  }
  j["lumps"] = lumps;
  return j;
}

void printStatsText(const GbspFile& file, const TreeStats& s) {
  fmt::print("brushes              {}\n", s.brushes);
  fmt::print("input polygons       {}\n", s.inputPolygons);
  fmt::print("output fragments     {}\n", s.fragments);
  fmt::print("polygons split       {}\n", s.polygonsSplit);
  if (s.polygonsLost) fmt::print("polygons lost        {}\n", s.polygonsLost);
  fmt::print("nodes                {}\n", s.nodes);
  fmt::print("coincident polygons  {}\n", s.coincidentPolygons);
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
                    {"brush", tree.brushes[source.brush].name},
                    {"source_polygon", fragment.sourcePolygon},
                    {"vertices", vertices}});
  }
  j["polygons"] = list;
  fmt::print("{}\n", j.dump(1));
}

int run(const Options& options) {
  const std::vector<uint8_t> bytes = readFileBytes(options.input);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  if (!status.ok) throwInputError(options.input, 0, "", status.message);
  if (!options.eye.empty()) {
    printDrawOrder(file, parseEye(options.eye), options.frontToBack, options.json);
    return kExitSuccess;
  }
  const TreeStats stats = computeStats(file.tree, options.top);
  if (options.json) fmt::print("{}\n", statsJson(file, stats).dump(1));
  else printStatsText(file, stats);
  return kExitSuccess;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"bspinfo: statistics and drawing orders of a .gbsp file", "bspinfo"};
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("bspinfo (gbsp) ") + GBSP_VERSION);
  app.add_option("file", options.input, "the .gbsp file")->required();
  app.add_flag("--json", options.json, "print JSON on stdout (with a schema_version)");
  app.add_option("--draw-order", options.eye, "print the back-to-front drawing order seen from X,Y,Z");
  app.add_flag("--front-to-back", options.frontToBack, "with --draw-order: nearest polygons first");
  app.add_option("--top", options.top, "how many of the most split brushes to list (default 10)");
  try {
    app.parse(argc, argv);
    if (!options.eye.empty()) parseEye(options.eye);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? kExitSuccess : kExitUsage;
  }
  return runGuarded("bspinfo", [&] { return run(options); });
}
