#include "gbsp/bsp/stats.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace gbsp {

TreeStats computeStats(const Tree& tree, size_t topBrushes) {
  TreeStats stats;
  stats.inputPolygons = static_cast<uint32_t>(tree.sourcePolygons.size());
  stats.fragments = static_cast<uint32_t>(tree.fragments.size());
  stats.nodes = static_cast<uint32_t>(tree.nodes.size());
  stats.brushes = static_cast<uint32_t>(tree.brushes.size());
  stats.planes = static_cast<uint32_t>(tree.planes.size());

  std::vector<uint32_t> perSource(tree.sourcePolygons.size(), 0);
  for (const Fragment& fragment : tree.fragments) ++perSource[fragment.sourcePolygon];
  // What the build's splits made of each polygon: its fragments, drawn and hidden, counted
  // once per node (the pieces the fill cuts a fragment into stay at its node).
  std::vector<std::pair<uint32_t, uint32_t>> sourceNode;
  sourceNode.reserve(tree.fragments.size() + tree.hiddenFragments.size());
  for (const Fragment& fragment : tree.fragments) sourceNode.emplace_back(fragment.sourcePolygon, fragment.node);
  for (const HiddenFragment& hidden : tree.hiddenFragments) {
    if (hidden.fragment.sourcePolygon < perSource.size())
      sourceNode.emplace_back(hidden.fragment.sourcePolygon, hidden.fragment.node);
  }
  {
    // Drawn polygons per node beyond the splitter's own: pieces of one polygon count once.
    std::vector<std::pair<uint32_t, uint32_t>> drawn(sourceNode.begin(), sourceNode.begin() + tree.fragments.size());
    std::sort(drawn.begin(), drawn.end());
    const size_t distinct = static_cast<size_t>(std::unique(drawn.begin(), drawn.end()) - drawn.begin());
    stats.coincidentPolygons = distinct > stats.nodes ? static_cast<uint32_t>(distinct - stats.nodes) : 0;
  }
  std::sort(sourceNode.begin(), sourceNode.end());
  std::vector<uint32_t> pieces(tree.sourcePolygons.size(), 0);
  for (size_t k = 0; k < sourceNode.size(); ++k) {
    if (k > 0 && sourceNode[k] == sourceNode[k - 1]) {
      ++stats.fillPieces;
      continue;
    }
    ++pieces[sourceNode[k].first];
  }
  stats.hiddenFragments = static_cast<uint32_t>(tree.hiddenFragments.size());
  std::vector<Vec3> corners;
  for (const Fragment& fragment : tree.fragments) {
    if (fragment.vertexCount < 4 || uint64_t(fragment.firstVertex) + fragment.vertexCount > tree.vertices.size())
      continue;
    corners.clear();
    for (uint32_t k = 0; k < fragment.vertexCount; ++k) corners.push_back(tree.vertices[fragment.firstVertex + k]);
    const uint32_t onEdge = fragment.vertexCount - static_cast<uint32_t>(polygonCorners(corners, tree.epsilon).size());
    stats.edgeVertices += onEdge;
    stats.fragmentsWithEdgeVertices += onEdge > 0;
  }
  for (const Leaf& leaf : tree.leaves) stats.outsideLeaves += leaf.outside;

  std::vector<TreeStats::ContentsCount> byContents;
  auto countFor = [&](uint32_t contents) -> TreeStats::ContentsCount& {
    auto it = std::lower_bound(byContents.begin(), byContents.end(), contents,
                               [](const TreeStats::ContentsCount& c, uint32_t value) { return c.contents < value; });
    if (it == byContents.end() || it->contents != contents) it = byContents.insert(it, {contents, 0, 0, 0});
    return *it;
  };
  for (const BrushRecord& brush : tree.brushes) {
    TreeStats::ContentsCount& count = countFor(brush.contents);
    ++count.brushes;
    count.polygons += brush.sourcePolygonCount;
    for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
      if (s < perSource.size()) count.fragments += perSource[s];
    }
  }
  stats.byContents = std::move(byContents);
  stats.leaves = static_cast<uint32_t>(tree.leaves.size());
  for (const Leaf& leaf : tree.leaves) {
    auto& list = stats.leavesByContents;
    auto it =
        std::lower_bound(list.begin(), list.end(), leaf.contents,
                         [](const TreeStats::LeafContentsCount& c, uint32_t value) { return c.contents < value; });
    if (it == list.end() || it->contents != leaf.contents) it = list.insert(it, {leaf.contents, 0});
    ++it->leaves;
  }
  std::vector<BrushSplits> perBrush(tree.brushes.size());
  for (uint32_t b = 0; b < perBrush.size(); ++b) {
    perBrush[b].brush = b;
    perBrush[b].name = tree.brushes[b].name;
  }
  for (uint32_t s = 0; s < pieces.size(); ++s) {
    if (pieces[s] == 0) ++stats.polygonsLost;
    if (pieces[s] > 0 && perSource[s] == 0) ++stats.polygonsHidden;
    if (pieces[s] > 1) {
      ++stats.polygonsSplit;
      BrushSplits& brush = perBrush[tree.sourcePolygons[s].brush];
      ++brush.polygonsSplit;
      brush.extraFragments += pieces[s] - 1;
    }
  }
  std::erase_if(perBrush, [](const BrushSplits& b) { return b.extraFragments == 0; });
  std::stable_sort(perBrush.begin(), perBrush.end(),
                   [](const BrushSplits& a, const BrushSplits& b) { return a.extraFragments > b.extraFragments; });
  if (perBrush.size() > topBrushes) perBrush.resize(topBrushes);
  stats.mostSplitBrushes = std::move(perBrush);

  if (tree.nodes.empty()) return stats;

  // Pre-order: parents precede children, so depths go forward and sizes go backward.
  const size_t n = tree.nodes.size();
  std::vector<uint32_t> depth(n, 0), height(n, 1), subtreeFragments(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const Node& node = tree.nodes[i];
    for (uint32_t child : {node.back, node.front}) {
      if (!isLeaf(child)) depth[child] = depth[i] + 1;
    }
  }
  double imbalanceSum = 0.0;
  uint32_t imbalanceCount = 0;
  for (size_t i = n; i-- > 0;) {
    const Node& node = tree.nodes[i];
    const uint32_t backFragments = !isLeaf(node.back) ? subtreeFragments[node.back] : 0;
    const uint32_t frontFragments = !isLeaf(node.front) ? subtreeFragments[node.front] : 0;
    const uint32_t backHeight = !isLeaf(node.back) ? height[node.back] : 0;
    const uint32_t frontHeight = !isLeaf(node.front) ? height[node.front] : 0;
    height[i] = 1 + std::max(backHeight, frontHeight);
    subtreeFragments[i] = node.fragmentCount() + backFragments + frontFragments;
    if (backFragments + frontFragments > 0) {
      imbalanceSum += std::abs(double(backFragments) - double(frontFragments)) / double(backFragments + frontFragments);
      ++imbalanceCount;
    }
  }
  stats.rootBackHeight = !isLeaf(tree.nodes[0].back) ? height[tree.nodes[0].back] : 0;
  stats.rootFrontHeight = !isLeaf(tree.nodes[0].front) ? height[tree.nodes[0].front] : 0;
  stats.meanImbalance = imbalanceCount ? imbalanceSum / imbalanceCount : 0.0;

  double depthSum = 0.0, fragmentDepthSum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    stats.maxDepth = std::max(stats.maxDepth, depth[i]);
    depthSum += depth[i];
    fragmentDepthSum += double(depth[i]) * tree.nodes[i].fragmentCount();
  }
  stats.meanDepth = depthSum / double(n);
  stats.meanFragmentDepth = stats.fragments ? fragmentDepthSum / double(stats.fragments) : 0.0;
  stats.depthHistogram.assign(stats.maxDepth + 1, 0);
  for (size_t i = 0; i < n; ++i) ++stats.depthHistogram[depth[i]];
  return stats;
}

void addLeafVolumes(TreeStats& stats, const Tree& tree, std::span<const double> leafVolumes) {
  if (leafVolumes.size() != tree.leaves.size()) return;
  for (TreeStats::LeafContentsCount& count : stats.leavesByContents) count.volume = 0.0;
  stats.outsideVolume = 0.0;
  for (size_t leaf = 0; leaf < tree.leaves.size(); ++leaf) {
    auto it =
        std::find_if(stats.leavesByContents.begin(), stats.leavesByContents.end(),
                     [&](const TreeStats::LeafContentsCount& c) { return c.contents == tree.leaves[leaf].contents; });
    if (it != stats.leavesByContents.end()) it->volume += leafVolumes[leaf];
    if (tree.leaves[leaf].outside) stats.outsideVolume += leafVolumes[leaf];
  }
  stats.hasVolumes = true;
}

}  // namespace gbsp
