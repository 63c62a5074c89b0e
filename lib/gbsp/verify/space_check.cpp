// The oracle's space checks (lib/gbsp/verify/space_check.h).
//
// Leaf contents: for each leaf, a box far larger than the map is clipped by the planes of its
// root path, one leaf at a time (no state shared between leaves), and the mean of the clipped
// cell's vertices is the candidate point. It is certified with exact signs: strictly on the
// required side of every plane on the path. The point is then classified exactly against every
// solid brush (the rule of docs/queries.md): a convex one is inside when strictly behind all its
// face planes, outside when strictly in front of one; a closed non-convex mesh (welded and
// checked here, on its own) by a ray's crossings with its fan triangles, every sign exact: the
// signed crossings sum to the winding number; a ray through an edge or a vertex is replaced by
// the next fixed direction. The strongest contents (contentsStrength) of the brushes holding it
// must be the leaf's.
//
// Traces: segments between pseudo-random points of the map's box. Each convex solid brush
// clips the segment to an interval (half-space intersection, in doubles), each mesh solid to
// the runs where its winding number is at least 1 (its crossings along the segment); between
// consecutive interval ends the strongest contents decides whether the segment is in solid
// (the trace mask). The trace must agree on start-solid, all-solid, whether it hits, and where
// (within the tolerance: 8·epsilon + 1e-9·extent along the segment). Segments with a solid or
// open run shorter than the tolerance, or through an edge of a mesh solid, are ambiguous and
// not compared.
#include "gbsp/verify/space_check.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "gbsp/geom/convex_cell.h"
#include "gbsp/geom/plane_index.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/exact.h"
#include "gbsp/verify/splitmix.h"

namespace gbsp::verify_space {

namespace {

// The exact sign of n·p − d: doubles with a proven error bound, rationals when undecided.
int exactSign(const Plane& plane, const Vec3& p) {
  const Vec3& n = plane.normal;
  const double a = n.x * p.x, b = n.y * p.y, c = n.z * p.z;
  const double s = a + b + c - plane.distance;
  const double magnitude = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(plane.distance);
  const double bound = magnitude * 0x1p-49 + 0x1p-1068;  // as in verify.cpp's filter
  if (std::isfinite(s) && std::isfinite(magnitude)) {
    if (s > bound) return 1;
    if (s < -bound) return -1;
  }
  return exact::classify(n, plane.distance, p, 0.0).sign;
}

struct Box {
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  void add(const Vec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  bool contains(const Vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
};

// --- closed non-convex brushes: an exact ray-crossing count ---------------------------------

using Triangle = std::array<Vec3, 3>;

// det(u, v, w) in doubles, with its sign when the float filter decides it (else 2).
int filteredDeterminantSign(const Vec3& u, const Vec3& v, const Vec3& w) {
  const double m1 = v.y * w.z - v.z * w.y, m2 = v.x * w.z - v.z * w.x, m3 = v.x * w.y - v.y * w.x;
  const double det = u.x * m1 - u.y * m2 + u.z * m3;
  const double permanent = std::abs(u.x) * (std::abs(v.y * w.z) + std::abs(v.z * w.y)) +
                           std::abs(u.y) * (std::abs(v.x * w.z) + std::abs(v.z * w.x)) +
                           std::abs(u.z) * (std::abs(v.x * w.y) + std::abs(v.y * w.x));
  // Shewchuk's orient3d bound is (7 + 56ε)ε of the permanent (differences rounded included).
  if (!std::isfinite(det) || !std::isfinite(permanent) || !(permanent > 0x1p-900)) return 2;
  const double bound = permanent * 0x1p-48;
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return 2;
}

int orientationSign(const Triangle& t, const Vec3& p) {
  const int s = filteredDeterminantSign(t[0] - p, t[1] - p, t[2] - p);
  return s != 2 ? s : exact::orientation(t[0], t[1], t[2], p);
}

int rayOrientationSign(const Vec3& r, const Vec3& p, const Vec3& a, const Vec3& b) {
  const int s = filteredDeterminantSign(r, a - p, b - p);
  return s != 2 ? s : exact::rayOrientation(r, p, a, b);
}

enum class RayOutcome { Ok, Degenerate, OnSurface };

struct RayHit {
  double t;  // along the ray p + t·r (in doubles, for ordering)
  int sign;  // +1 leaving the outward surface, −1 entering
};

// The triangles the ray p + t·r (t > 0) crosses, with exact signs: a crossing through an edge
// or a vertex (the ray's line coplanar with an edge it touches) is Degenerate, p on a triangle
// is OnSurface. The winding number at p is the sum of the hits' signs.
RayOutcome castRay(const std::vector<Triangle>& triangles, const uint32_t* candidates, size_t candidateCount,
                   const Vec3& p, const Vec3& r, std::vector<RayHit>& hits) {
  hits.clear();
  const size_t count = candidates ? candidateCount : triangles.size();
  for (size_t k = 0; k < count; ++k) {
    const Triangle& t = triangles[candidates ? candidates[k] : k];
    const int s0 = rayOrientationSign(r, p, t[0], t[1]);
    const int s1 = rayOrientationSign(r, p, t[1], t[2]);
    if (s0 != 0 && s1 != 0 && s0 != s1) continue;
    const int s2 = rayOrientationSign(r, p, t[2], t[0]);
    const int any = s0 != 0 ? s0 : (s1 != 0 ? s1 : s2);
    if ((s2 != 0 && s2 != any) || (s0 != 0 && s0 != any) || (s1 != 0 && s1 != any)) continue;  // a miss
    if (s0 == 0 || s1 == 0 || s2 == 0) return RayOutcome::Degenerate;                          // through an edge's line
    // The line meets the triangle's interior; the sum of the three is r·n, of sign `any`.
    const int behind = orientationSign(t, p);
    if (behind == 0) return RayOutcome::OnSurface;
    if (behind != any) continue;  // the crossing lies behind p
    const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
    hits.push_back({dot(t[0] - p, n) / dot(r, n), any});
  }
  return RayOutcome::Ok;
}

// Ray directions for the point test, tried in turn when one meets an edge: none is parallel to
// a coordinate plane, none is a small-integer direction.
constexpr std::array<Vec3, 6> kRayDirections{{{1.0, 0x1.3p-2, 0x1.7p-3},
                                              {-0x1.1p-1, 1.0, 0x1.9p-2},
                                              {0x1.5p-3, -0x1.dp-2, 1.0},
                                              {-1.0, -0x1.bp-3, 0x1.3p-1},
                                              {0x1.7p-1, -1.0, -0x1.1p-2},
                                              {-0x1.3p-2, 0x1.5p-1, -1.0}}};

// The triangles a ray along one fixed direction can cross, by a grid over their projection on
// the plane across it: a filter only (every sign is still decided exactly), so the triangles'
// boxes are grown by far more than the projection's rounding.
class RayGrid {
 public:
  RayGrid(const std::vector<Triangle>& triangles, const Vec3& direction) {
    const Vec3 helper = std::abs(direction.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    u_ = cross(direction, helper);
    v_ = cross(direction, u_);
    double extent = 0.0;
    std::vector<std::array<double, 4>> boxes;  // u0, u1, v0, v1
    for (const Triangle& t : triangles) {
      std::array<double, 4> box{HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
      for (const Vec3& q : t) {
        const double a = dot(q, u_), b = dot(q, v_);
        box = {std::min(box[0], a), std::max(box[1], a), std::min(box[2], b), std::max(box[3], b)};
        extent = std::max({extent, std::abs(a), std::abs(b)});
      }
      boxes.push_back(box);
      lo_[0] = std::min(lo_[0], box[0]), hi_[0] = std::max(hi_[0], box[1]);
      lo_[1] = std::min(lo_[1], box[2]), hi_[1] = std::max(hi_[1], box[3]);
    }
    const double margin = extent * 1e-9 + 1e-300;
    size_ = std::clamp(static_cast<int>(std::sqrt(double(triangles.size()) / 2.0)), 1, 256);
    std::vector<uint32_t> counts(size_t(size_) * size_ + 1, 0);
    auto forCells = [&](const std::array<double, 4>& box, auto&& visit) {
      for (int a = cell(box[0] - margin, 0); a <= cell(box[1] + margin, 0); ++a) {
        for (int b = cell(box[2] - margin, 1); b <= cell(box[3] + margin, 1); ++b) visit(size_t(a) * size_ + size_t(b));
      }
    };
    for (const auto& box : boxes) forCells(box, [&](size_t c) { ++counts[c + 1]; });
    for (size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
    start_ = counts;
    items_.resize(counts.back());
    for (uint32_t k = 0; k < boxes.size(); ++k) forCells(boxes[k], [&](size_t c) { items_[counts[c]++] = k; });
  }
  // The candidates for a ray from p: a range of triangle indices.
  std::pair<const uint32_t*, size_t> candidates(const Vec3& p) const {
    const size_t c = size_t(cell(dot(p, u_), 0)) * size_ + size_t(cell(dot(p, v_), 1));
    return {items_.data() + start_[c], start_[c + 1] - start_[c]};
  }

 private:
  int cell(double value, int axis) const {
    const double t = hi_[axis] > lo_[axis] ? (value - lo_[axis]) / (hi_[axis] - lo_[axis]) * size_ : 0.0;
    if (!(t > 0.0)) return 0;
    return t >= size_ - 1 ? size_ - 1 : static_cast<int>(t);
  }
  Vec3 u_, v_;
  double lo_[2] = {HUGE_VAL, HUGE_VAL}, hi_[2] = {-HUGE_VAL, -HUGE_VAL};
  int size_ = 1;
  std::vector<uint32_t> start_, items_;
};

// Welds the brush's polygon vertices (union of pairs within `tolerance`, each class named by its
// lowest vertex in coordinate order), splits edges without a partner at the ends of other such
// edges lying on them within `tolerance`, and returns the fan triangles when every directed
// edge then has exactly one partner run the other way and the volume is positive beyond
// tolerance × half the area (docs/queries.md); else no triangles.
std::vector<Triangle> closedOutwardMesh(const std::vector<std::vector<Vec3>>& polygons, double tolerance) {
  std::vector<Vec3> points;
  for (const std::vector<Vec3>& polygon : polygons) points.insert(points.end(), polygon.begin(), polygon.end());
  auto less = [](const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  std::vector<Vec3> sorted = points;
  std::sort(sorted.begin(), sorted.end(), less);
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  // Union-find over the distinct points; the pairs within the tolerance are found in an ordered
  // map of cells two tolerances wide (a pair lies in the same or neighbouring cells).
  std::vector<uint32_t> parent(sorted.size());
  for (uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  {
    const double width = std::max(2.0 * tolerance, 1e-300);
    auto cellOf = [&](double v) { return static_cast<int64_t>(std::clamp(std::floor(v / width), -0x1p62, 0x1p62)); };
    std::map<std::tuple<int64_t, int64_t, int64_t>, std::vector<uint32_t>> cells;
    for (uint32_t i = 0; i < sorted.size(); ++i) {
      const Vec3& a = sorted[i];
      const int64_t x = cellOf(a.x), y = cellOf(a.y), z = cellOf(a.z);
      for (int64_t dx = -1; dx <= 1; ++dx) {
        for (int64_t dy = -1; dy <= 1; ++dy) {
          for (int64_t dz = -1; dz <= 1; ++dz) {
            const auto found = cells.find({x + dx, y + dy, z + dz});
            if (found == cells.end()) continue;
            for (uint32_t j : found->second) {
              if (length(sorted[j] - a) > tolerance) continue;
              const uint32_t ra = find(i), rb = find(j);
              if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
            }
          }
        }
      }
      cells[{x, y, z}].push_back(i);
    }
  }
  auto vertexOf = [&](const Vec3& p) {
    return find(static_cast<uint32_t>(std::lower_bound(sorted.begin(), sorted.end(), p, less) - sorted.begin()));
  };
  std::vector<std::vector<uint32_t>> loops;
  for (const std::vector<Vec3>& polygon : polygons) {
    std::vector<uint32_t> loop;
    for (const Vec3& p : polygon) {
      const uint32_t v = vertexOf(p);
      if (!loop.empty() && loop.back() == v) continue;
      loop.push_back(v);
    }
    if (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  if (loops.size() < 4) return {};
  using Edge = std::pair<uint32_t, uint32_t>;
  auto openEdges = [&] {
    std::map<Edge, int> count;
    for (const std::vector<uint32_t>& loop : loops) {
      for (size_t i = 0; i < loop.size(); ++i) ++count[{loop[i], loop[(i + 1) % loop.size()]}];
    }
    std::vector<Edge> open;
    for (const auto& [edge, n] : count) {
      const auto reverse = count.find({edge.second, edge.first});
      if (n != 1 || reverse == count.end() || reverse->second != 1) open.push_back(edge);
    }
    return open;
  };
  std::vector<Edge> open = openEdges();
  if (!open.empty()) {
    if (open.size() > 4096) return {};
    std::vector<uint32_t> ends;
    for (const Edge& e : open) ends.push_back(e.first), ends.push_back(e.second);
    std::sort(ends.begin(), ends.end());
    ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
    for (std::vector<uint32_t>& loop : loops) {
      std::vector<uint32_t> out;
      for (size_t i = 0; i < loop.size(); ++i) {
        const Edge e{loop[i], loop[(i + 1) % loop.size()]};
        out.push_back(e.first);
        if (!std::binary_search(open.begin(), open.end(), e)) continue;
        const Vec3 from = sorted[e.first], along = sorted[e.second] - from;
        std::vector<std::pair<double, uint32_t>> between;
        for (uint32_t w : ends) {
          if (w == e.first || w == e.second) continue;
          const Vec3 q = sorted[w] - from;
          const double t = dot(q, along) / dot(along, along);
          if (t > 0.0 && t < 1.0 && length(q - along * t) <= tolerance) between.push_back({t, w});
        }
        std::sort(between.begin(), between.end());
        for (const auto& [t, w] : between) out.push_back(w);
      }
      loop = std::move(out);
    }
    if (!openEdges().empty()) return {};
  }
  std::vector<Triangle> triangles;
  const Vec3 origin = sorted[loops[0][0]];
  double volume = 0.0, area = 0.0;
  for (const std::vector<uint32_t>& loop : loops) {
    for (size_t i = 1; i + 1 < loop.size(); ++i) {
      const Triangle t{sorted[loop[0]], sorted[loop[i]], sorted[loop[i + 1]]};
      const Vec3 a = t[0] - origin, b = t[1] - origin, c = t[2] - origin;
      volume += dot(a, cross(b, c)) / 6.0;
      area += 0.5 * length(cross(b - a, c - a));
      triangles.push_back(t);
    }
  }
  if (!(volume > tolerance * 0.5 * area)) return {};
  return triangles;
}

struct BrushSolid {
  uint32_t brush;
  uint32_t contents;
  Box box;  // of its vertices: a point outside it is outside the brush (exact comparisons)
  std::vector<uint32_t> planes;
  std::vector<std::array<Vec3, 3>> triangles;  // a closed non-convex brush's surface; else empty
  std::vector<RayGrid> grids;                  // one per kRayDirections, for the point test
};

}  // namespace

bool closedConvexBrush(const Tree& tree, const BrushRecord& record, const std::vector<std::vector<Vec3>>& polygons,
                       double tolerance, std::vector<uint32_t>& planes) {
  planes.clear();
  for (uint32_t s = record.firstSourcePolygon; s < record.firstSourcePolygon + record.sourcePolygonCount; ++s) {
    planes.push_back(tree.sourcePolygons[s].plane);
  }
  std::sort(planes.begin(), planes.end());
  planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
  Vec3 area;
  double total = 0.0;
  for (const std::vector<Vec3>& polygon : polygons) {
    Vec3 polygonArea;
    for (size_t i = 0; i + 2 < polygon.size(); ++i) {
      polygonArea = polygonArea + cross(polygon[i + 1] - polygon[0], polygon[i + 2] - polygon[0]);
    }
    area = area + polygonArea;
    total += length(polygonArea);
  }
  bool ok = record.sourcePolygonCount >= 4 && planes.size() >= 4 && total > 0.0 && length(area) <= 1e-6 * total;
  if (!ok) return false;
  // Every vertex behind every face plane, through an index of the vertices (geom/plane_index.h:
  // a convex brush of N faces costs N log N, not N²).
  std::vector<Plane> facePlanes;
  facePlanes.reserve(planes.size());
  for (uint32_t q : planes) facePlanes.push_back(tree.planes[q]);
  std::vector<Vec3> points;
  for (const std::vector<Vec3>& polygon : polygons) points.insert(points.end(), polygon.begin(), polygon.end());
  return allBehind(facePlanes, points, tolerance);
}

namespace {

class SpaceChecker {
 public:
  SpaceChecker(const Tree& tree, double epsilon, const VerifyOptions& options, Output& out)
      : tree_(tree), epsilon_(epsilon), options_(options), out_(out) {}

  void run() {
    if (!walkShape()) return;
    out_.ran = true;
    findBrushes();
    checkLeafContents();
    checkTraces();
  }

 private:
  void violation(ViolationKind kind, std::string detail, uint32_t node = kNoIndex) {
    Violation v;
    v.kind = kind;
    v.node = node;
    v.detail = std::move(detail);
    out_.violations.push_back(std::move(v));
  }

  // The leaf table against the tree's shape. False (no geometric checks) when the node links
  // or planes are unsound: the structural checks report those.
  bool walkShape() {
    const size_t n = tree_.nodes.size();
    for (const Plane& plane : tree_.planes) {
      if (!isFinite(plane.normal) || !std::isfinite(plane.distance) ||
          !(std::abs(dot(plane.normal, plane.normal) - 1.0) <= 1e-12)) {
        return false;
      }
    }
    parent_.assign(n, kNoIndex);
    parentFront_.assign(n, 0);
    depth_.assign(n, 0);
    std::vector<uint8_t> reached(n, 0), leafSeen(tree_.leaves.size(), 0);
    uint32_t next = 0;  // the pre-order number the next leaf slot must carry
    bool sound = true;
    auto leafSlot = [&](uint32_t child, uint32_t node, bool front) {
      ++out_.leaves.tested;
      const uint32_t leaf = leafIndex(child);
      const std::string slot = node == kNoIndex
                                   ? std::string("the root")
                                   : std::string(front ? "front" : "back") + " slot of node " + std::to_string(node);
      if (leaf >= tree_.leaves.size()) {
        violation(ViolationKind::LeafIndex,
                  slot + " names leaf " + std::to_string(leaf) + " of " + std::to_string(tree_.leaves.size()), node);
        sound = false;
      } else if (leafSeen[leaf]) {
        violation(ViolationKind::LeafIndex,
                  "leaf " + std::to_string(leaf) + " is reached twice (again from " + slot + ")", node);
        sound = false;
      } else {
        leafSeen[leaf] = 1;
        const Leaf& record = tree_.leaves[leaf];
        if (leaf != next) {
          violation(ViolationKind::LeafIndex,
                    slot + " holds leaf " + std::to_string(leaf) + ", pre-order expects leaf " + std::to_string(next),
                    node);
        }
        if (record.node != node || (node != kNoIndex && record.front != front)) {
          violation(ViolationKind::LeafIndex,
                    "leaf " + std::to_string(leaf) + " says it is the " + (record.front ? "front" : "back") +
                        " slot of node " +
                        (record.node == kNoIndex ? std::string("none") : std::to_string(record.node)) +
                        ", but it is the " + slot,
                    node);
        }
      }
      ++next;
    };
    if (n == 0) {
      leafSlot(leafChild(0), kNoIndex, false);
    } else {
      struct Visit {
        uint32_t node;
        bool frontSlot;
      };
      std::vector<Visit> visits{{0, false}};
      reached[0] = 1;
      auto enter = [&](uint32_t child, uint32_t parent, bool front) {
        if (child >= n || reached[child]) {
          sound = false;
          return;
        }
        reached[child] = 1;
        parent_[child] = parent;
        parentFront_[child] = front ? 1 : 0;
        depth_[child] = depth_[parent] + 1;
        visits.push_back({child, false});
      };
      while (!visits.empty()) {
        const Visit visit = visits.back();
        visits.pop_back();
        const Node& node = tree_.nodes[visit.node];
        if (node.plane >= tree_.planes.size()) sound = false;
        if (visit.frontSlot) {
          if (isLeaf(node.front))
            leafSlot(node.front, visit.node, true);
          else
            enter(node.front, visit.node, true);
          continue;
        }
        visits.push_back({visit.node, true});
        if (isLeaf(node.back))
          leafSlot(node.back, visit.node, false);
        else
          enter(node.back, visit.node, false);
      }
    }
    for (uint32_t leaf = 0; leaf < tree_.leaves.size(); ++leaf) {
      if (!leafSeen[leaf]) {
        ++out_.leaves.tested;
        violation(ViolationKind::LeafIndex, "leaf " + std::to_string(leaf) + " is in no child slot");
        sound = false;
      }
      if (tree_.leaves[leaf].contents >= kContentsCount) {
        violation(ViolationKind::LeafIndex, "leaf " + std::to_string(leaf) + " has unknown contents " +
                                                std::to_string(tree_.leaves[leaf].contents));
        sound = false;
      }
    }
    for (const SourcePolygon& s : tree_.sourcePolygons) {
      if (s.plane >= tree_.planes.size() || s.brush >= tree_.brushes.size()) sound = false;
    }
    for (const BrushRecord& b : tree_.brushes) {
      if (uint64_t(b.firstSourcePolygon) + b.sourcePolygonCount > tree_.sourcePolygons.size()) sound = false;
    }
    for (const Fragment& f : tree_.fragments) {
      if (f.sourcePolygon >= tree_.sourcePolygons.size() ||
          uint64_t(f.firstVertex) + f.vertexCount > tree_.vertices.size()) {
        sound = false;
      }
    }
    if (tree_.outlines.size() == tree_.sourcePolygons.size()) {
      for (const Outline& o : tree_.outlines) {
        if (uint64_t(o.firstVertex) + o.vertexCount > tree_.outlineVertices.size()) sound = false;
      }
    }
    return sound;
  }

  // The solid brushes (docs/queries.md): closed convex ones by their planes, closed non-convex
  // meshes by their triangles; with their vertices' box.
  void findBrushes() {
    const bool outlines = tree_.outlines.size() == tree_.sourcePolygons.size();
    std::vector<std::vector<std::vector<Vec3>>> polygons(tree_.brushes.size());
    if (outlines) {
      for (uint32_t s = 0; s < tree_.sourcePolygons.size(); ++s) {
        const Outline& o = tree_.outlines[s];
        polygons[tree_.sourcePolygons[s].brush].push_back(
            std::vector<Vec3>(tree_.outlineVertices.begin() + o.firstVertex,
                              tree_.outlineVertices.begin() + o.firstVertex + o.vertexCount));
      }
    } else {
      for (const Fragment& f : tree_.fragments) {
        std::vector<Vec3> points;
        for (uint32_t k = 0; k < f.vertexCount; ++k) points.push_back(tree_.vertices[f.firstVertex + k]);
        polygons[tree_.sourcePolygons[f.sourcePolygon].brush].push_back(std::move(points));
      }
    }
    for (const Vec3& p : tree_.vertices) world_.add(p);
    for (const Vec3& p : tree_.outlineVertices) world_.add(p);
    if (!(world_.lo.x <= world_.hi.x)) world_.add(Vec3{}), world_.add(Vec3{1, 1, 1});
    extent_ = std::max({world_.hi.x - world_.lo.x, world_.hi.y - world_.lo.y, world_.hi.z - world_.lo.z, 1.0});
    const double scale = std::max({std::abs(world_.lo.x), std::abs(world_.lo.y), std::abs(world_.lo.z),
                                   std::abs(world_.hi.x), std::abs(world_.hi.y), std::abs(world_.hi.z), extent_});
    const double tolerance = 4.0 * epsilon_ + scale * 1e-12;
    for (uint32_t b = 0; b < tree_.brushes.size(); ++b) {
      const BrushRecord& record = tree_.brushes[b];
      if (record.contents >= kContentsCount || !contentsFillsSpace(static_cast<Contents>(record.contents))) continue;
      BrushSolid solid{b, filledContents(record.contents), {}, {}, {}, {}};
      for (const std::vector<Vec3>& polygon : polygons[b]) {
        for (const Vec3& p : polygon) solid.box.add(p);
      }
      bool ok = closedConvexBrush(tree_, record, polygons[b], tolerance, solid.planes);
      if (!ok) {
        // Not convex: a solid when it is a closed outward mesh (its own inside test).
        solid.triangles = closedOutwardMesh(polygons[b], tolerance);
        ok = !solid.triangles.empty();
        for (size_t k = 0; ok && k < kRayDirections.size(); ++k)
          solid.grids.emplace_back(solid.triangles, kRayDirections[k]);
      }
      if (ok) brushes_.push_back(std::move(solid));
    }
    buildGrid();
  }

  // A uniform grid over the map's box: each brush is listed in every cell its vertex box
  // meets. Cell indices are monotone in the coordinate (clamped), so a point inside a brush's
  // box always finds the brush in its cell: the filter never drops a brush that holds it.
  int cellOf(double value, int axis) const {
    const double lo = world_.lo[axis], hi = world_.hi[axis];
    const double t = hi > lo ? (value - lo) / (hi - lo) * gridSize_ : 0.0;
    if (!(t > 0.0)) return 0;
    return t >= gridSize_ - 1 ? gridSize_ - 1 : static_cast<int>(t);
  }
  size_t gridIndex(int x, int y, int z) const { return (size_t(x) * gridSize_ + size_t(y)) * gridSize_ + size_t(z); }
  void buildGrid() {
    gridSize_ = std::clamp(static_cast<int>(2.0 * std::cbrt(double(brushes_.size()))), 1, 48);
    grid_.assign(size_t(gridSize_) * gridSize_ * gridSize_, {});
    for (uint32_t k = 0; k < brushes_.size(); ++k) {
      const Box& box = brushes_[k].box;
      for (int x = cellOf(box.lo.x, 0); x <= cellOf(box.hi.x, 0); ++x) {
        for (int y = cellOf(box.lo.y, 1); y <= cellOf(box.hi.y, 1); ++y) {
          for (int z = cellOf(box.lo.z, 2); z <= cellOf(box.hi.z, 2); ++z) grid_[gridIndex(x, y, z)].push_back(k);
        }
      }
    }
  }

  // Contents at p, exactly: false when p lies on the boundary of some brush. `hint`: a plane
  // (or kNoIndex) tried first against each convex brush having it or its opposite as a face
  // plane: p strictly in front of it is outside that brush, decided as the full test would
  // (a point just outside one face of a convex brush of N faces needs one test, not N).
  bool contentsAt(const Vec3& p, uint32_t& contents, uint32_t hint = kNoIndex) const {
    int best = contentsStrength(Contents::Empty);
    contents = uint32_t(Contents::Empty);
    const std::vector<uint32_t> noPlanes;  // a mesh brush's test is its ray's
    for (uint32_t k : grid_[gridIndex(cellOf(p.x, 0), cellOf(p.y, 1), cellOf(p.z, 2))]) {
      const BrushSolid& brush = brushes_[k];
      if (!brush.box.contains(p)) continue;
      bool outside = false, onBoundary = false;
      if (!brush.triangles.empty()) {
        bool decided = false;
        std::vector<RayHit> hits;
        for (size_t d = 0; d < kRayDirections.size(); ++d) {
          const auto [candidates, count] = brush.grids[d].candidates(p);
          const RayOutcome outcome = castRay(brush.triangles, candidates, count, p, kRayDirections[d], hits);
          if (outcome == RayOutcome::OnSurface) return false;
          if (outcome == RayOutcome::Degenerate) continue;
          int winding = 0;
          for (const RayHit& hit : hits) winding += hit.sign;
          outside = winding < 1;
          decided = true;
          break;
        }
        if (!decided) return false;  // every ray met an edge: uncertified
      }
      if (brush.triangles.empty() && hint != kNoIndex) {
        for (const uint32_t q : {hint & ~1u, hint | 1u}) {
          if (q < tree_.planes.size() && std::binary_search(brush.planes.begin(), brush.planes.end(), q) &&
              exactSign(tree_.planes[q], p) > 0) {
            outside = true;
          }
        }
        if (outside) continue;
      }
      for (uint32_t q : brush.triangles.empty() ? brush.planes : noPlanes) {
        const int sign = exactSign(tree_.planes[q], p);
        if (sign > 0) {
          outside = true;
          break;
        }
        if (sign == 0) onBoundary = true;
      }
      if (outside) continue;
      if (onBoundary) return false;
      const int strength = contentsStrength(static_cast<Contents>(brush.contents));
      if (strength > best) {
        best = strength;
        contents = brush.contents;
      }
    }
    return true;
  }

  void checkLeafContents() {
    // The work first: one clip per plane on each leaf's path.
    uint64_t work = 0;
    for (const Leaf& leaf : tree_.leaves) work += leaf.node == kNoNode ? 0 : depth_[leaf.node] + 1;
    if (work > options_.maxLeafClips) {
      violation(ViolationKind::WorkLimit, "the leaf-contents check would need " + std::to_string(work) +
                                              " cell clips, more than the limit of " +
                                              std::to_string(options_.maxLeafClips) + "; not run");
      return;
    }
    const double margin = 2.0 * extent_;
    const Vec3 lo = world_.lo - Vec3{margin, margin, margin}, hi = world_.hi + Vec3{margin, margin, margin};
    const double tiny = extent_ * 1e-13;
    const double sliver =
        1e-12 * std::max({std::abs(world_.lo.x), std::abs(world_.lo.y), std::abs(world_.lo.z), std::abs(world_.hi.x),
                          std::abs(world_.hi.y), std::abs(world_.hi.z), extent_});
    struct Step {
      uint32_t plane;
      bool front;
    };
    struct Result {
      Vec3 point;
      uint32_t expected = 0;
      bool hasPoint = false;  // its cell did not vanish when cut
      bool certified = false;
    };
    std::vector<Result> results(tree_.leaves.size());
    // Each leaf's point: the mean of its cell's vertices, the cells cut top-down from a box
    // twice the map's extent beyond it, along each node's heavier child (geom/convex_cell.h:
    // a chain of N nodes costs N log N). A cell that vanishes leaves its leaves without a point.
    {
      const size_t n = tree_.nodes.size();
      std::vector<uint32_t> weight(n, 1);
      for (size_t i = n; i-- > 0;) {
        for (const uint32_t c : {tree_.nodes[i].back, tree_.nodes[i].front}) {
          if (!isLeaf(c) && c > i && c < n) weight[i] += weight[c];
        }
      }
      auto childWeight = [&](uint32_t c) { return isLeaf(c) || c >= n ? 0u : weight[c]; };
      auto atLeaf = [&](uint32_t child, const ConvexCell& cell) {
        const uint32_t leaf = leafIndex(child);
        if (leaf >= results.size() || cell.empty()) return;
        results[leaf].point = meanPoint(cell);
        results[leaf].hasPoint = true;
      };
      std::vector<std::pair<uint32_t, ConvexCell>> stack;
      stack.push_back({tree_.rootChild(), boxCell(lo, hi)});
      while (!stack.empty()) {
        auto [child, cell] = std::move(stack.back());
        stack.pop_back();
        if (isLeaf(child)) {
          atLeaf(child, cell);
          continue;
        }
        if (cell.empty()) continue;  // vanished: no point for the leaves below
        CellCutter cutter(std::move(cell));
        while (!isLeaf(child) && child < n) {
          const Node& node = tree_.nodes[child];
          const bool heavyFront = childWeight(node.front) > childWeight(node.back);
          bool keptEmpty = false;
          ConvexCell light = cutter.cut(tree_.planes[node.plane], tiny, heavyFront, keptEmpty);
          const uint32_t lightChild = heavyFront ? node.back : node.front;
          if (isLeaf(lightChild))
            atLeaf(lightChild, light);
          else if (!light.empty())
            stack.push_back({lightChild, std::move(light)});
          child = heavyFront ? node.front : node.back;
          if (keptEmpty) break;  // the heavier side vanished
        }
        if (isLeaf(child) && !cutter.empty()) atLeaf(child, cutter.cell());
      }
    }
    // Each leaf certified on its own (in parallel: nothing is shared), the results reported in
    // order: its point strictly on its side of every plane on its path (exactly), then the
    // brushes' contents there.
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tree_.leaves.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
          std::vector<Step> path;
          for (size_t leaf = range.begin(); leaf != range.end(); ++leaf) {
            const Leaf& record = tree_.leaves[leaf];
            Result& result = results[leaf];
            if (!result.hasPoint) continue;
            path.clear();
            if (record.node != kNoNode) {
              path.push_back({tree_.nodes[record.node].plane, record.front});
              for (uint32_t x = record.node; parent_[x] != kNoIndex; x = parent_[x]) {
                path.push_back({tree_.nodes[parent_[x]].plane, parentFront_[x] != 0});
              }
            }
            bool certified = true;
            for (const Step& step : path) {
              if (!certified) break;
              const int sign = exactSign(tree_.planes[step.plane], result.point);
              certified = step.front ? sign > 0 : sign < 0;
              // A cell thinner than the build's rounding there (its point within
              // 1e-12 of the map's scale of a path plane) is one the leaf walk
              // cannot clip: its parent decides it (docs/queries.md). Not checked.
              certified = certified && std::abs(tree_.planes[step.plane].signedDistance(result.point)) > sliver;
            }
            const uint32_t hint = record.node != kNoNode ? tree_.nodes[record.node].plane : kNoIndex;
            result.certified = certified && contentsAt(result.point, result.expected, hint);
          }
        });
    for (uint32_t leaf = 0; leaf < tree_.leaves.size(); ++leaf) {
      const Leaf& record = tree_.leaves[leaf];
      const Result& result = results[leaf];
      if (!result.certified) {
        ++out_.leavesUncertified;
        continue;
      }
      ++out_.leafContents.tested;
      if (result.expected != record.contents) {
        const Vec3& point = result.point;
        violation(ViolationKind::LeafContents,
                  "leaf " + std::to_string(leaf) + " has contents " + std::string(contentsName(record.contents)) +
                      ", but its interior point (" + formatNumber(point.x) + ", " + formatNumber(point.y) + ", " +
                      formatNumber(point.z) + ") is " + std::string(contentsName(result.expected)),
                  record.node);
      }
    }
  }

  void checkTraces() {
    if (options_.traceSegments == 0) return;
    uint64_t state = 0x9E3779B97F4A7C15ull;  // splitmix64: the same segments on every run
    auto next = [&state] { return verify_random::unit(state); };
    auto randomPoint = [&] {
      return Vec3{lerp(world_.lo.x, world_.hi.x, next()), lerp(world_.lo.y, world_.hi.y, next()),
                  lerp(world_.lo.z, world_.hi.z, next())};
    };
    const double scale = std::max({std::abs(world_.lo.x), std::abs(world_.lo.y), std::abs(world_.lo.z),
                                   std::abs(world_.hi.x), std::abs(world_.hi.y), std::abs(world_.hi.z), extent_});
    const double tolerance = 8.0 * epsilon_ + 1e-9 * scale;
    for (uint32_t k = 0; k < options_.traceSegments; ++k) {
      const Vec3 a = randomPoint(), b = randomPoint();
      const double length = gbsp::length(b - a);
      if (!(length > 0.0)) continue;
      const double slack = tolerance / length;
      // Every brush's interval along the segment.
      struct Interval {
        double from, to;
        uint32_t contents;
      };
      std::vector<Interval> intervals;
      std::vector<double> breaks{0.0, 1.0};
      bool degenerate = false;
      Box segmentBox;
      segmentBox.add(a);
      segmentBox.add(b);
      for (const BrushSolid& brush : brushes_) {
        if (!brush.triangles.empty()) {
          // Its crossings along the segment; the winding number between them is what is inside.
          if (segmentBox.hi.x < brush.box.lo.x || segmentBox.lo.x > brush.box.hi.x ||
              segmentBox.hi.y < brush.box.lo.y || segmentBox.lo.y > brush.box.hi.y ||
              segmentBox.hi.z < brush.box.lo.z || segmentBox.lo.z > brush.box.hi.z)
            continue;
          std::vector<RayHit> hits;
          if (castRay(brush.triangles, nullptr, 0, a, b - a, hits) != RayOutcome::Ok) {
            degenerate = true;
            break;
          }
          std::sort(hits.begin(), hits.end(), [](const RayHit& x, const RayHit& y) { return x.t < y.t; });
          int winding = 0;
          for (const RayHit& hit : hits) winding += hit.sign;
          double from = winding >= 1 ? 0.0 : 2.0;
          for (const RayHit& hit : hits) {
            if (hit.t >= 1.0) break;
            const bool wasInside = winding >= 1;
            winding -= hit.sign;
            if (wasInside && winding < 1) {
              intervals.push_back({from, hit.t, brush.contents});
              breaks.push_back(from);
              breaks.push_back(hit.t);
            } else if (!wasInside && winding >= 1) {
              from = hit.t;
            }
          }
          if (winding >= 1) {
            intervals.push_back({from, 1.0, brush.contents});
            breaks.push_back(from);
          }
          continue;
        }
        double from = 0.0, to = 1.0;
        for (uint32_t q : brush.planes) {
          const Plane& plane = tree_.planes[q];
          const double da = plane.signedDistance(a), db = plane.signedDistance(b);
          if (da >= 0.0 && db >= 0.0) {
            from = 2.0;
            break;
          }
          if (da < 0.0 && db < 0.0) continue;
          const double t = da / (da - db);
          if (da >= 0.0)
            from = std::max(from, t);  // entering
          else
            to = std::min(to, t);  // leaving
        }
        if (from < to) {
          intervals.push_back({from, to, brush.contents});
          breaks.push_back(from);
          breaks.push_back(to);
        }
      }
      if (degenerate) {  // the segment meets an edge of a mesh brush: its crossings are ambiguous
        ++out_.tracesAmbiguous;
        continue;
      }
      std::sort(breaks.begin(), breaks.end());
      // Runs of equal solidity.
      struct Run {
        double from, to;
        bool solid;
      };
      std::vector<Run> runs;
      for (size_t i = 0; i + 1 < breaks.size(); ++i) {
        const double u = breaks[i], w = breaks[i + 1];
        if (!(w > u)) continue;
        const double mid = 0.5 * (u + w);
        int best = contentsStrength(Contents::Empty);
        uint32_t contents = uint32_t(Contents::Empty);
        for (const Interval& interval : intervals) {
          if (interval.from <= mid && mid <= interval.to) {
            const int strength = contentsStrength(static_cast<Contents>(interval.contents));
            if (strength > best) best = strength, contents = interval.contents;
          }
        }
        const bool solid = (kTraceSolidMask & contentsBit(static_cast<Contents>(contents))) != 0;
        if (!runs.empty() && runs.back().solid == solid)
          runs.back().to = w;
        else
          runs.push_back({u, w, solid});
      }
      bool ambiguous = false;
      for (const Run& run : runs) ambiguous |= (run.to - run.from) <= slack && run.to < 1.0;
      if (ambiguous) {
        ++out_.tracesAmbiguous;
        continue;
      }
      const bool startSolid = !runs.empty() && runs.front().solid;
      const bool allSolid = runs.size() == 1 && startSolid;
      double firstHit = 2.0;
      for (size_t i = 1; i < runs.size(); ++i) {
        if (runs[i].solid && !runs[i - 1].solid) {
          firstHit = runs[i].from;
          break;
        }
      }
      const TraceResult trace = traceLine(tree_, a, b);
      ++out_.traces.tested;
      const bool hit = firstHit <= 1.0;
      std::string wrong;
      if (trace.startSolid != startSolid)
        wrong = std::string("start_solid ") + (trace.startSolid ? "true" : "false");
      else if (trace.allSolid != allSolid)
        wrong = std::string("all_solid ") + (trace.allSolid ? "true" : "false");
      else if (trace.hit != hit)
        wrong = trace.hit ? "a hit at " + formatNumber(trace.hitFraction) : std::string("no hit");
      else if (hit && std::abs(trace.hitFraction - firstHit) > slack)
        wrong = "a hit at " + formatNumber(trace.hitFraction);
      if (!wrong.empty()) {
        violation(ViolationKind::TraceMismatch,
                  "segment " + std::to_string(k) + " (" + formatNumber(a.x) + ", " + formatNumber(a.y) + ", " +
                      formatNumber(a.z) + ") to (" + formatNumber(b.x) + ", " + formatNumber(b.y) + ", " +
                      formatNumber(b.z) + "): the tree gives " + wrong + ", the brushes give start_solid " +
                      (startSolid ? "true" : "false") + ", " + (hit ? "a hit at " + formatNumber(firstHit) : "no hit"));
      }
    }
  }

  const Tree& tree_;
  double epsilon_;
  const VerifyOptions& options_;
  Output& out_;
  std::vector<uint32_t> parent_;
  std::vector<uint8_t> parentFront_;
  std::vector<uint32_t> depth_;
  std::vector<BrushSolid> brushes_;
  int gridSize_ = 1;
  std::vector<std::vector<uint32_t>> grid_;
  Box world_;
  double extent_ = 1.0;
};

}  // namespace

void checkSpace(const Tree& tree, double epsilon, const VerifyOptions& options, Output& out) {
  SpaceChecker(tree, epsilon, options, out).run();
}

}  // namespace gbsp::verify_space
