#include "bspinfo/pictures.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "bspinfo/entities.h"
#include "bspinfo/html_output.h"
#include "bspinfo/pointfile.h"
#include "bspinfo/query_cli.h"
#include "common/canonical.h"
#include "gbsp/viz/viz.h"

namespace gbsp::tools {

namespace {

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The floor plan's default cut (docs/cli.md): kCutAbovePlayerStart above the first
// info_player_start, so the plan shows the floor the player starts on; without one, NaN
// (halfway up the map).
constexpr double kCutAbovePlayerStart = 16.0;

double defaultSvgCut(const GbspFile& file) {
  if (!file.entities) return std::numeric_limits<double>::quiet_NaN();
  for (const entity::Entity& e : file.entities->entities) {
    if (e.classname == "info_player_start") return e.origin[2] + kCutAbovePlayerStart;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

bool runPictures(const BspinfoOptions& options, const GbspFile& file, OutputSet& outputs) {
  const std::vector<Vec3> leak = options.pointfile.empty() ? std::vector<Vec3>{} : readPointfile(options.pointfile);
  if (!options.svg.empty()) {
    SvgOptions svgOptions;
    svgOptions.cutHeight = std::isfinite(options.svgCut) ? options.svgCut : defaultSvgCut(file);
    svgOptions.leakPath = leak;
    // With the leaves, their edges show the partition: no splitting lines over them.
    if (!options.svgLeaves.empty()) svgOptions.planes = false;
    if (options.svgLeaves == "contents") svgOptions.leaves = SvgLeaves::Contents;
    if (options.svgLeaves == "visible") {
      svgOptions.leaves = SvgLeaves::Visible;
      const Visibility& vis = file.visibility;  // run() made sure the file has one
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

}  // namespace gbsp::tools
