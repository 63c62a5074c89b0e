#include "bspinfo/html_output.h"

#include <algorithm>
#include <filesystem>

#include "bspinfo/query_cli.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/viz/html_viewer.h"

namespace gbsp::tools {

namespace {

// The file's PVS rows for the page: a row per vis cluster (its leaves share it), the leaves of
// the clusters it sees (none without a visibility lump). Every use of the Visibility type is
// here.
ViewerVisibility pvsRowsForPage(const GbspFile& file) {
  ViewerVisibility out;
  const Visibility& vis = file.visibility;
  if (vis.empty()) return out;
  out.mode = std::string(visModeName(vis.mode));
  out.rowOfLeaf.assign(vis.leafCount, kNoViewerRow);
  std::vector<std::vector<uint32_t>> leavesOf(vis.clusterCount);
  for (uint32_t leaf = 0; leaf < vis.leafCount; ++leaf) {
    if (!vis.hasRow(leaf)) continue;
    out.rowOfLeaf[leaf] = vis.cluster(leaf);
    leavesOf[vis.cluster(leaf)].push_back(leaf);
  }
  out.rows.resize(vis.clusterCount);
  for (uint32_t c = 0; c < vis.clusterCount; ++c) {
    for (uint32_t seen : vis.visibleClusters(c)) {
      out.rows[c].insert(out.rows[c].end(), leavesOf[seen].begin(), leavesOf[seen].end());
    }
    std::sort(out.rows[c].begin(), out.rows[c].end());
  }
  return out;
}

}  // namespace

std::string viewerPage(const std::string& input, const GbspFile& file, const std::vector<Vec3>& leakPath,
                       const std::string& leakSource) {
  ViewerInput page;
  page.title = std::filesystem::path(input).filename().string();
  if (file.entities) {
    for (const entity::Entity& e : file.entities->entities) {
      page.entities.push_back(
          {e.classname, e.name, Vec3{e.origin[0], e.origin[1], e.origin[2]}, e.angles[1], kNoViewerModel});
    }
  }
  for (const ModelView& model : fileModels(file)) {
    if (model.index == 0) {
      page.world = model.tree;
      continue;
    }
    page.submodels.push_back({model.tree, model.origin, model.entity});
    if (model.entity < page.entities.size()) page.entities[model.entity].model = model.index;
  }
  page.visibility = pvsRowsForPage(file);
  page.leakPath = leakPath;
  page.leakSource = leakPath.empty() ? std::string() : std::filesystem::path(leakSource).filename().string();
  return viewerHtml(page);
}

std::string pointfileBeside(const std::string& input, const GbspFile& file) {
  for (const Leaf& leaf : file.tree.leaves) {
    if (leaf.outside) return "";
  }
  if (!file.visibility.empty()) return "";
  const std::string path = besidePointfilePath(input);
  std::error_code error;
  return std::filesystem::is_regular_file(path, error) ? path : std::string();
}

std::string besidePointfilePath(const std::string& input) {
  return std::filesystem::path(input).replace_extension(".pts").string();
}

}  // namespace gbsp::tools
