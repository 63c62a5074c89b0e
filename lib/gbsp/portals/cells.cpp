// Leaf cells (lib/gbsp/portals/cells.h): each leaf's boundary portals, turned to face out of it.
#include "gbsp/portals/cells.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <tuple>

namespace gbsp {

LeafCells leafCells(const PortalGraph& graph) {
  assert(graph.hasWindings);
  LeafCells result;
  result.box = graph.box;
  result.cells.resize(graph.leafCount());
  for (size_t leaf = 0; leaf < graph.leafCount(); ++leaf) {
    LeafCell& cell = result.cells[leaf];
    for (uint32_t id : graph.leafPortals(leaf)) {
      const Portal& portal = graph.portals[id];
      if (portal.pointCount < 3) continue;
      // A winding runs counter-clockwise about its plane's normal; the leaf behind the plane
      // sees it from outside already, the leaf in front sees it reversed.
      const bool behind = portal.cells[0] == leaf;
      CellFace face;
      const std::span<const Vec3> winding = graph.winding(portal);
      face.polygon.assign(winding.begin(), winding.end());
      const Vec3& normal = graph.plane(portal).normal;
      const double normalLength = length(normal);
      face.outward = normal * ((behind ? 1.0 : -1.0) / (normalLength > 0.0 ? normalLength : 1.0));
      if (!behind) std::reverse(face.polygon.begin(), face.polygon.end());
      face.neighbour = behind ? portal.cells[1] : portal.cells[0];
      face.pointsBelongHere = !behind;
      cell.faces.push_back(std::move(face));
    }
    if (cell.faces.empty()) continue;
    cell.min = cell.max = cell.faces.front().polygon.front();
    for (const CellFace& face : cell.faces) {
      for (const Vec3& p : face.polygon) {
        cell.min = {std::min(cell.min.x, p.x), std::min(cell.min.y, p.y), std::min(cell.min.z, p.z)};
        cell.max = {std::max(cell.max.x, p.x), std::max(cell.max.y, p.y), std::max(cell.max.z, p.z)};
      }
    }
  }
  return result;
}

LeafCells leafCells(const Tree& tree) { return leafCells(buildPortals(tree)); }

double cellVolume(const LeafCell& cell) {
  if (cell.faces.empty()) return 0.0;
  Vec3 centre;
  size_t count = 0;
  for (const CellFace& face : cell.faces) {
    for (const Vec3& p : face.polygon) centre = centre + p;
    count += face.polygon.size();
  }
  centre = centre * (1.0 / double(count));
  // Each face is the base of a pyramid with its apex at the centre: height × area / 3.
  double volume = 0.0;
  for (const CellFace& face : cell.faces) {
    const std::vector<Vec3>& p = face.polygon;
    Vec3 areaVector;
    for (size_t i = 1; i + 1 < p.size(); ++i) areaVector = areaVector + cross(p[i] - p[0], p[i + 1] - p[0]);
    const double area = 0.5 * std::fabs(dot(areaVector, face.outward));
    volume += dot(p[0] - centre, face.outward) * area / 3.0;
  }
  return volume;
}

std::vector<double> leafVolumes(const PortalGraph& graph) {
  assert(graph.hasWindings);
  // cellVolume of each cell of leafCells(graph), the same operations in the same order,
  // without copying the windings into cells.
  std::vector<double> volumes(graph.leafCount(), 0.0);
  for (size_t leaf = 0; leaf < graph.leafCount(); ++leaf) {
    Vec3 centre;
    size_t count = 0;
    for (uint32_t id : graph.leafPortals(leaf)) {
      const std::span<const Vec3> w = graph.winding(id);
      if (w.size() < 3) continue;
      if (graph.portals[id].cells[0] == leaf) {
        for (const Vec3& p : w) centre = centre + p;
      } else {
        for (size_t i = w.size(); i-- > 0;) centre = centre + w[i];
      }
      count += w.size();
    }
    if (count == 0) continue;
    centre = centre * (1.0 / double(count));
    double volume = 0.0;
    for (uint32_t id : graph.leafPortals(leaf)) {
      const Portal& portal = graph.portals[id];
      const std::span<const Vec3> w = graph.winding(portal);
      if (w.size() < 3) continue;
      const bool behind = portal.cells[0] == leaf;
      const size_t n = w.size();
      auto at = [&](size_t i) -> const Vec3& { return behind ? w[i] : w[n - 1 - i]; };
      const Vec3& normal = graph.plane(portal).normal;
      const double normalLength = length(normal);
      const Vec3 outward = normal * ((behind ? 1.0 : -1.0) / (normalLength > 0.0 ? normalLength : 1.0));
      Vec3 areaVector;
      for (size_t i = 1; i + 1 < n; ++i) areaVector = areaVector + cross(at(i) - at(0), at(i + 1) - at(0));
      const double area = 0.5 * std::fabs(dot(areaVector, outward));
      volume += dot(at(0) - centre, outward) * area / 3.0;
    }
    volumes[leaf] = volume;
  }
  return volumes;
}

TreeStats statsWithVolumes(const Tree& tree, const PortalGraph* graph, const std::vector<double>* volumes,
                           size_t topBrushes, Box& volumeBox) {
  TreeStats stats = computeStats(tree, topBrushes);
  // What is given serves when it is the tree's own: the same leaves and the same box (the
  // windings are a function of the nodes and the box).
  const Box box = portalBox(tree);
  const bool own = graph && graph->box.min == box.min && graph->box.max == box.max;
  const std::vector<double>* given = nullptr;
  if (own && volumes && volumes->size() == tree.leaves.size()) given = volumes;
  if (own && !given && graph->volumes.size() == tree.leaves.size()) given = &graph->volumes;
  // Otherwise the volumes summed by a cut without windings (the same figures as the compile's).
  std::vector<double> computed;
  if (!given) {
    PortalOptions options;
    options.windings = false;
    options.leafVolumes = true;
    computed = buildPortals(tree, options).volumes;
  }
  const std::vector<double>* leaves = given ? given : &computed;
  // A tree without a node is one leaf, the whole box (the portal graph has no face for it).
  std::vector<double> whole;
  if (tree.nodes.empty() && leaves->size() == 1) {
    const Vec3 size = box.max - box.min;
    whole = {size.x * size.y * size.z};
    leaves = &whole;
  }
  addLeafVolumes(stats, tree, *leaves);
  volumeBox = box;
  return stats;
}

TreeStats statsWithVolumes(const Tree& tree, size_t topBrushes, Box& volumeBox) {
  return statsWithVolumes(tree, nullptr, nullptr, topBrushes, volumeBox);
}

double planArea(const std::vector<Vec3>& polygon) {
  double twice = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& a = polygon[i];
    const Vec3& b = polygon[(i + 1) % polygon.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * twice;
}

namespace {

double turn(const Vec3& o, const Vec3& a, const Vec3& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// The convex hull of points in the xy plane, counter-clockwise, without collinear points
// (Andrew's monotone chain).
std::vector<Vec3> planHull(std::vector<Vec3> points) {
  std::sort(points.begin(), points.end(),
            [](const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y) < std::tie(b.x, b.y); });
  points.erase(
      std::unique(points.begin(), points.end(), [](const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y; }),
      points.end());
  if (points.size() < 3) return {};
  std::vector<Vec3> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  if (hull.size() < 3) hull.clear();
  return hull;
}

}  // namespace

std::vector<Vec3> cellSection(const LeafCell& cell, double z, double epsilon) {
  if (cell.faces.empty() || cell.min.z > z + epsilon || cell.max.z < z - epsilon) return {};
  const bool crosses = cell.min.z < z - epsilon && cell.max.z > z + epsilon;
  if (!crosses) {
    // The plane touches the cell at its top or bottom: a horizontal face there is this cell's
    // only when the point query puts the face's points here.
    bool owns = false;
    for (const CellFace& face : cell.faces) {
      if (std::fabs(face.outward.z) < 1.0 - 1e-9) continue;
      const bool onPlane = std::all_of(face.polygon.begin(), face.polygon.end(),
                                       [&](const Vec3& p) { return std::fabs(p.z - z) <= epsilon; });
      if (onPlane && face.pointsBelongHere) owns = true;
    }
    if (!owns) return {};
  }
  std::vector<Vec3> points;
  for (const CellFace& face : cell.faces) {
    const std::vector<Vec3>& p = face.polygon;
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec3& a = p[i];
      const Vec3& b = p[(i + 1) % p.size()];
      const double da = a.z - z, db = b.z - z;
      if (std::fabs(da) <= epsilon) points.push_back({a.x, a.y, z});
      if ((da < -epsilon && db > epsilon) || (da > epsilon && db < -epsilon)) {
        // From the lower end, so the face on either side of the edge gives the same point.
        const Vec3& from = a.z < b.z ? a : b;
        const Vec3& to = a.z < b.z ? b : a;
        const double t = (z - from.z) / (to.z - from.z);
        points.push_back({from.x + (to.x - from.x) * t, from.y + (to.y - from.y) * t, z});
      }
    }
  }
  return planHull(std::move(points));
}

}  // namespace gbsp
