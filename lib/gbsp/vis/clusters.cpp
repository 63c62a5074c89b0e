// Vis clusters and the portals between them (lib/gbsp/vis/clusters.h).
#include "gbsp/vis/clusters.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "gbsp/model/contents.h"

namespace gbsp {

namespace {

int fragmentTier(const Tree& tree, const Fragment& fragment) {
  if (fragment.sourcePolygon >= tree.sourcePolygons.size()) return 0;
  const uint32_t brush = tree.sourcePolygons[fragment.sourcePolygon].brush;
  if (brush >= tree.brushes.size()) return 0;
  return contentsSplitTier(static_cast<Contents>(tree.brushes[brush].contents));
}

// The convex hull of `points` (all on `plane`), counter-clockwise seen from the plane's front;
// fewer than three points when they span no area.
std::vector<Vec3> planarHull(std::vector<Vec3> points, const Plane& plane) {
  const Vec3 n = plane.normal;
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const Vec3 axis = (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  Vec3 u = cross(n, axis);
  u = u * (1.0 / length(u));
  const Vec3 v = cross(n, u);  // u, v, n right-handed: counter-clockwise in (u, v) is about n
  struct P {
    double x, y;
    Vec3 p;
  };
  std::vector<P> ps;
  ps.reserve(points.size());
  for (const Vec3& p : points) ps.push_back({dot(p, u), dot(p, v), p});
  std::sort(ps.begin(), ps.end(), [](const P& a, const P& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  ps.erase(std::unique(ps.begin(), ps.end(), [](const P& a, const P& b) { return a.x == b.x && a.y == b.y; }),
           ps.end());
  if (ps.size() < 3) return {};
  auto turn = [](const P& o, const P& a, const P& b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); };
  // Andrew's monotone chain: the lower hull left to right, then the upper hull back.
  std::vector<P> hull(2 * ps.size());
  size_t k = 0;
  for (size_t i = 0; i < ps.size(); ++i) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], ps[i]) <= 0.0) --k;
    hull[k++] = ps[i];
  }
  for (size_t i = ps.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], ps[i]) <= 0.0) --k;
    hull[k++] = ps[i];
  }
  hull.resize(k - 1);
  std::vector<Vec3> out;
  if (hull.size() < 3) return out;
  out.reserve(hull.size());
  for (const P& p : hull) out.push_back(p.p);
  return out;
}

}  // namespace

std::vector<uint8_t> structuralNodes(const Tree& tree) {
  std::vector<int> tier(tree.nodes.size(), 255);
  for (uint32_t node = 0; node < tree.nodes.size(); ++node) {
    const Node& n = tree.nodes[node];
    for (uint32_t f = n.firstFragment; f < n.firstFragment + n.fragmentCount() && f < tree.fragments.size(); ++f) {
      tier[node] = std::min(tier[node], fragmentTier(tree, tree.fragments[f]));
    }
  }
  for (const HiddenFragment& hidden : tree.hiddenFragments) {
    if (hidden.fragment.node < tier.size()) {
      tier[hidden.fragment.node] = std::min(tier[hidden.fragment.node], fragmentTier(tree, hidden.fragment));
    }
  }
  std::vector<uint8_t> structural(tree.nodes.size());
  for (size_t node = 0; node < structural.size(); ++node) structural[node] = tier[node] == 0 || tier[node] == 255;
  return structural;
}

LeafClusters clusterLeaves(const Tree& tree, const std::vector<uint8_t>& inside) {
  LeafClusters out;
  out.leafCluster.assign(tree.leaves.size(), kNoCluster);
  // Pre-order walk: a child of a structural node starts a group (a node that is not
  // structural: its whole subtree; a leaf: itself); groups are numbered as clusters when they
  // hold an inside leaf, in the order their first leaf comes.
  const std::vector<uint8_t> structural = structuralNodes(tree);
  constexpr uint32_t kNoGroup = 0xFFFFFFFFu;
  std::vector<uint32_t> groupCluster;  // per group: its cluster number, or kNoCluster so far
  struct Item {
    uint32_t child;
    uint32_t group;
  };
  std::vector<Item> stack{{tree.rootChild(), kNoGroup}};
  while (!stack.empty()) {
    Item item = stack.back();
    stack.pop_back();
    const bool leaf = isLeaf(item.child);
    if (item.group == kNoGroup && (leaf || !structural[item.child])) {
      item.group = static_cast<uint32_t>(groupCluster.size());
      groupCluster.push_back(kNoCluster);
    }
    if (leaf) {
      const uint32_t index = leafIndex(item.child);
      if (index >= tree.leaves.size() || index >= inside.size() || !inside[index]) continue;
      uint32_t& cluster = groupCluster[item.group];
      if (cluster == kNoCluster) cluster = out.count++;
      out.leafCluster[index] = cluster;
      ++out.leavesInClusters;
      continue;
    }
    const Node& node = tree.nodes[item.child];
    stack.push_back({node.front, item.group});  // the back subtree first (pre-order)
    stack.push_back({node.back, item.group});
  }
  return out;
}

bool seeThroughLeaf(const Tree& tree, uint32_t leaf) {
  return leaf < tree.leaves.size() && !contentsBlocksVis(static_cast<Contents>(tree.leaves[leaf].contents));
}

PortalGraph clusterPortals(const Tree& tree, const PortalGraph& leafPortals, const LeafClusters& clusters,
                           const std::vector<uint8_t>& inside) {
  PortalGraph graph;
  graph.box = leafPortals.box;
  graph.planes = leafPortals.planes;  // a cluster portal lies in its leaf portals' plane
  auto open = [&](uint32_t leaf) {
    return leaf != kOutsideCell && leaf < inside.size() && inside[leaf] && seeThroughLeaf(tree, leaf);
  };
  // Groups by (node, back cluster, front cluster), in the order of their first leaf portal.
  struct Key {
    uint32_t node, back, front;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return (size_t(k.node) * 0x9E3779B97F4A7C15ull) ^ (size_t(k.back) * 0xC2B2AE3D27D4EB4Full) ^ k.front;
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> groupOf;
  std::vector<std::vector<Vec3>> points;
  for (const Portal& portal : leafPortals.portals) {
    if (!open(portal.cells[0]) || !open(portal.cells[1])) continue;
    const uint32_t back = clusters.leafCluster[portal.cells[0]], front = clusters.leafCluster[portal.cells[1]];
    if (back == front || back == kNoCluster || front == kNoCluster) continue;
    const Key key{portal.node, back, front};
    auto [it, added] = groupOf.try_emplace(key, static_cast<uint32_t>(graph.portals.size()));
    if (added) {
      graph.portals.push_back(Portal{portal.node, portal.plane, {back, front}});
      points.emplace_back();
    }
    std::vector<Vec3>& group = points[it->second];
    const std::span<const Vec3> winding = leafPortals.winding(portal);
    group.insert(group.end(), winding.begin(), winding.end());
  }
  // Each group's hull; a group whose pieces span no area (slivers thinner than rounding) makes
  // no portal, as a leaf portal of fewer than three points makes none.
  std::vector<Portal> kept;
  kept.reserve(graph.portals.size());
  std::vector<std::vector<uint32_t>> lists(clusters.count);  // per cluster
  for (size_t g = 0; g < graph.portals.size(); ++g) {
    Portal& portal = graph.portals[g];
    const std::vector<Vec3> hull = planarHull(points[g], graph.plane(portal));
    if (hull.size() < 3) continue;
    const uint32_t id = static_cast<uint32_t>(kept.size());
    graph.setWinding(portal, hull);
    lists[portal.cells[0]].push_back(id);
    lists[portal.cells[1]].push_back(id);
    kept.push_back(portal);
  }
  graph.portals = std::move(kept);
  graph.leafPortalStart.reserve(size_t(clusters.count) + 1);
  graph.leafPortalStart.push_back(0);
  for (const std::vector<uint32_t>& list : lists) graph.addLeafPortals(list);
  return graph;
}

}  // namespace gbsp
