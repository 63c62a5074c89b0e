// Leaf contents (lib/gbsp/space/leaves.h): one top-down walk of the tree carrying each node's cell
// (a convex polytope as a list of faces) and the solid brushes whose bounds meet it.
#include "gbsp/space/leaves.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "gbsp/model/contents.h"

namespace gbsp {

namespace {

struct Bounds {
  Vec3 min{HUGE_VAL, HUGE_VAL, HUGE_VAL};
  Vec3 max{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  void add(const Vec3& p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
  }
  bool meets(const Bounds& o, double margin) const {
    return min.x <= o.max.x + margin && o.min.x <= max.x + margin && min.y <= o.max.y + margin &&
           o.min.y <= max.y + margin && min.z <= o.max.z + margin && o.min.z <= max.z + margin;
  }
};

struct SolidBrush {
  uint32_t brush = 0;
  uint32_t contents = 0;
  Bounds bounds;
};

using Polygon3 = std::vector<Vec3>;

// A convex cell: its faces (each a convex polygon, in no particular orientation).
struct Cell {
  std::vector<Polygon3> faces;
  bool empty() const { return faces.empty(); }
};

// Splits a convex cell by a plane into the parts behind and in front of it. Vertices within
// `epsilon` of the plane count as on it. A side with no vertex beyond epsilon gets an empty cell.
void splitCell(const Cell& cell, const Plane& plane, double epsilon, Cell& back, Cell& front) {
  back.faces.clear();
  front.faces.clear();
  bool anyBack = false, anyFront = false;
  for (const Polygon3& face : cell.faces) {
    for (const Vec3& p : face) {
      const double d = plane.signedDistance(p);
      anyBack |= d < -epsilon;
      anyFront |= d > epsilon;
    }
  }
  if (!anyFront) {
    back = cell;
    return;
  }
  if (!anyBack) {
    front = cell;
    return;
  }
  std::vector<Vec3> cut;  // the points on the plane: the cap's corners
  Polygon3 backPart, frontPart;
  for (const Polygon3& face : cell.faces) {
    switch (splitConvexPoints(face, plane, epsilon, backPart, frontPart, &cut)) {
      case Classification::Coincident:  // on the plane: the cap replaces it
        break;
      case Classification::Back:
        back.faces.push_back(std::move(backPart));
        break;
      case Classification::Front:
        front.faces.push_back(std::move(frontPart));
        break;
      case Classification::Spanning:
        if (!backPart.empty()) back.faces.push_back(std::move(backPart));
        if (!frontPart.empty()) front.faces.push_back(std::move(frontPart));
        break;
    }
  }
  // The cap: the cut points in angular order around their mean, on the plane.
  if (cut.size() >= 3) {
    Vec3 center;
    for (const Vec3& p : cut) center = center + p;
    center = center * (1.0 / double(cut.size()));
    const Vec3& n = plane.normal;
    const Vec3 helper = std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : (std::abs(n.y) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    Vec3 u = cross(n, helper);
    u = u * (1.0 / length(u));
    const Vec3 v = cross(n, u);
    std::vector<std::pair<double, Vec3>> ordered;
    ordered.reserve(cut.size());
    for (const Vec3& p : cut) ordered.push_back({std::atan2(dot(p - center, v), dot(p - center, u)), p});
    std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) {
      if (a.first != b.first) return a.first < b.first;
      return std::tie(a.second.x, a.second.y, a.second.z) < std::tie(b.second.x, b.second.y, b.second.z);
    });
    Polygon3 cap;
    for (const auto& [angle, p] : ordered) {
      if (!cap.empty() && length(p - cap.back()) <= epsilon) continue;
      cap.push_back(p);
    }
    while (cap.size() > 1 && length(cap.front() - cap.back()) <= epsilon) cap.pop_back();
    if (cap.size() >= 3) {
      back.faces.push_back(cap);
      front.faces.push_back(std::move(cap));
    }
  }
}

Vec3 meanPoint(const Cell& cell) {
  Vec3 sum;
  size_t count = 0;
  for (const Polygon3& face : cell.faces) {
    for (const Vec3& p : face) sum = sum + p;
    count += face.size();
  }
  return count ? sum * (1.0 / double(count)) : sum;
}

Bounds boundsOf(const Cell& cell) {
  Bounds b;
  for (const Polygon3& face : cell.faces) {
    for (const Vec3& p : face) b.add(p);
  }
  return b;
}

// Calls visit(positions) for each polygon of brush b: the source outlines when the tree has
// them, else the fragments (which tile the same outlines).
template <typename Visit>
void forEachBrushPolygon(const Tree& tree, const std::vector<std::vector<uint32_t>>& fragmentsBySource, uint32_t b,
                         Visit&& visit) {
  const BrushRecord& brush = tree.brushes[b];
  const bool outlines = tree.outlines.size() == tree.sourcePolygons.size();
  std::vector<Vec3> points;
  for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
    if (outlines) {
      const Outline& o = tree.outlines[s];
      points.assign(tree.outlineVertices.begin() + o.firstVertex,
                    tree.outlineVertices.begin() + o.firstVertex + o.vertexCount);
      visit(s, points);
    } else {
      for (uint32_t f : fragmentsBySource[s]) {
        const Fragment& fragment = tree.fragments[f];
        points.clear();
        for (uint32_t k = 0; k < fragment.vertexCount; ++k)
          points.push_back(tree.vertices[fragment.firstVertex + k].position);
        visit(s, points);
      }
    }
  }
}

}  // namespace

LeafContentsReport assignLeafContents(Tree& tree) {
  LeafContentsReport report;
  report.leaves = static_cast<uint32_t>(tree.leaves.size());
  for (Leaf& leaf : tree.leaves) leaf.contents = uint32_t(Contents::Empty);
  if (tree.leaves.empty()) return report;

  // The map's extent, and the solid brushes.
  std::vector<std::vector<uint32_t>> fragmentsBySource;
  if (tree.outlines.size() != tree.sourcePolygons.size()) {
    fragmentsBySource.resize(tree.sourcePolygons.size());
    for (uint32_t f = 0; f < tree.fragments.size(); ++f)
      fragmentsBySource[tree.fragments[f].sourcePolygon].push_back(f);
  }
  Bounds world;
  for (const Vertex& v : tree.vertices) world.add(v.position);
  for (const Vec3& p : tree.outlineVertices) world.add(p);
  if (!(world.min.x <= world.max.x)) world.add(Vec3{}), world.add(Vec3{1, 1, 1});
  const double extent =
      std::max({world.max.x - world.min.x, world.max.y - world.min.y, world.max.z - world.min.z, 1.0});
  const double scale = std::max({std::abs(world.min.x), std::abs(world.min.y), std::abs(world.min.z),
                                 std::abs(world.max.x), std::abs(world.max.y), std::abs(world.max.z), extent});
  const double cellEpsilon = scale * 1e-12;
  const double convexTolerance = 4.0 * tree.epsilon + scale * 1e-12;

  std::vector<SolidBrush> solids;
  for (uint32_t b = 0; b < tree.brushes.size(); ++b) {
    const BrushRecord& brush = tree.brushes[b];
    SolidBrush solid{b, brush.contents, {}};
    std::vector<uint32_t> planes;
    Vec3 areaSum;
    double areaTotal = 0.0;
    std::vector<Vec3> points;
    forEachBrushPolygon(tree, fragmentsBySource, b, [&](uint32_t s, const std::vector<Vec3>& polygon) {
      planes.push_back(tree.sourcePolygons[s].plane);
      Vec3 area;
      for (size_t i = 0; i < polygon.size(); ++i) {
        area = area + cross(polygon[i] - polygon[0], polygon[(i + 1) % polygon.size()] - polygon[0]);
        solid.bounds.add(polygon[i]);
        points.push_back(polygon[i]);
      }
      areaSum = areaSum + area;
      areaTotal += length(area);
    });
    std::sort(planes.begin(), planes.end());
    planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
    bool closedConvex =
        brush.sourcePolygonCount >= 4 && planes.size() >= 4 && areaTotal > 0.0 && length(areaSum) <= 1e-6 * areaTotal;
    for (size_t k = 0; closedConvex && k < planes.size(); ++k) {
      const Plane& plane = tree.planes[planes[k]];
      for (const Vec3& p : points) {
        if (plane.signedDistance(p) > convexTolerance) {
          closedConvex = false;
          break;
        }
      }
    }
    if (!closedConvex) {
      ++report.surfaceBrushes;
      continue;
    }
    if (brush.contents == uint32_t(Contents::Empty)) continue;
    ++report.solidBrushes;
    solids.push_back(solid);
  }
  // Each solid brush's face planes, for the inside test.
  std::vector<std::vector<uint32_t>> facePlanes(solids.size());
  for (size_t k = 0; k < solids.size(); ++k) {
    const BrushRecord& brush = tree.brushes[solids[k].brush];
    for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
      facePlanes[k].push_back(tree.sourcePolygons[s].plane);
    }
    std::sort(facePlanes[k].begin(), facePlanes[k].end());
    facePlanes[k].erase(std::unique(facePlanes[k].begin(), facePlanes[k].end()), facePlanes[k].end());
  }

  // The root cell: the map's box, 1% (and at least one unit) larger on every side.
  const double margin = std::max(extent * 0.01, 1.0);
  const Vec3 lo = world.min - Vec3{margin, margin, margin}, hi = world.max + Vec3{margin, margin, margin};
  Cell root;
  root.faces = {{{lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, lo.y, lo.z}},
                {{lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}},
                {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}},
                {{lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z}},
                {{lo.x, lo.y, lo.z}, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {lo.x, hi.y, lo.z}},
                {{hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}}};

  // The path: pathPlane[k], pathFront[k] for the ancestors at depth k; pairDepth[plane pair]
  // is where that pair was last entered (valid when the path still holds it there).
  std::vector<uint32_t> pathPlane;
  std::vector<uint8_t> pathFront;
  std::vector<uint32_t> pairDepth((tree.planes.size() + 1) / 2, kNoNode);

  auto classify = [&](uint32_t leaf, const Vec3& point, const std::vector<uint32_t>& candidates, size_t depth) {
    int best = contentsStrength(Contents::Empty);
    uint32_t contents = uint32_t(Contents::Empty);
    for (uint32_t k : candidates) {
      const int strength = contentsStrength(static_cast<Contents>(solids[k].contents));
      if (strength <= best) continue;
      bool inside = true;
      for (uint32_t q : facePlanes[k]) {
        const uint32_t at = pairDepth[q >> 1];
        bool behind;
        if (at != kNoNode && at < depth && (pathPlane[at] >> 1) == (q >> 1)) {
          behind = (pathPlane[at] == q) != (pathFront[at] != 0);
        } else {
          behind = tree.planes[q].signedDistance(point) < 0.0;
        }
        if (!behind) {
          inside = false;
          break;
        }
      }
      if (inside) {
        best = strength;
        contents = solids[k].contents;
      }
    }
    tree.leaves[leaf].contents = contents;
  };

  struct Entry {
    uint32_t child;
    uint32_t depth;
    bool front;  // which slot of its parent (depth > 0)
    Cell cell;
    std::vector<uint32_t> candidates;
    bool degenerate;
  };
  std::vector<uint32_t> all(solids.size());
  for (uint32_t k = 0; k < all.size(); ++k) all[k] = k;
  std::vector<Entry> stack;
  stack.push_back(Entry{tree.rootChild(), 0, false, std::move(root), std::move(all), false});
  while (!stack.empty()) {
    Entry entry = std::move(stack.back());
    stack.pop_back();
    if (entry.depth > 0) pathFront[entry.depth - 1] = entry.front ? 1 : 0;
    if (isLeaf(entry.child)) {
      const uint32_t leaf = leafIndex(entry.child);
      if (leaf >= tree.leaves.size()) continue;
      if (entry.degenerate) ++report.degenerateLeaves;
      classify(leaf, meanPoint(entry.cell), entry.candidates, entry.depth);
      continue;
    }
    if (entry.child >= tree.nodes.size()) continue;
    const Node& node = tree.nodes[entry.child];
    if (node.plane >= tree.planes.size()) continue;
    pathPlane.resize(entry.depth + 1);
    pathFront.resize(entry.depth + 1);
    pathPlane[entry.depth] = node.plane;
    pairDepth[node.plane >> 1] = entry.depth;
    Cell back, front;
    splitCell(entry.cell, tree.planes[node.plane], cellEpsilon, back, front);
    // A leaf child is decided at once (the stack then holds only nodes: a chain as deep as
    // the polygon count keeps no cells for its leaves); a node child waits on the stack.
    auto child = [&](Cell& part, bool isFront) {
      bool degenerate = entry.degenerate;
      if (part.empty()) {
        part = entry.cell;  // vanished: the parent's cell stands in
        degenerate = true;
      }
      const Bounds bounds = boundsOf(part);
      std::vector<uint32_t> candidates;
      for (uint32_t k : entry.candidates) {
        if (solids[k].bounds.meets(bounds, convexTolerance)) candidates.push_back(k);
      }
      const uint32_t slot = isFront ? node.front : node.back;
      if (isLeaf(slot)) {
        const uint32_t leaf = leafIndex(slot);
        if (leaf >= tree.leaves.size()) return;
        pathFront[entry.depth] = isFront ? 1 : 0;
        if (degenerate) ++report.degenerateLeaves;
        classify(leaf, meanPoint(part), candidates, entry.depth + 1);
        return;
      }
      stack.push_back(Entry{slot, entry.depth + 1, isFront, std::move(part), std::move(candidates), degenerate});
    };
    child(front, true);
    child(back, false);
  }
  return report;
}

}  // namespace gbsp
