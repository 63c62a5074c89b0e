// Leaf contents (lib/gbsp/space/leaves.h): one top-down walk of the tree carrying each node's cell
// (a convex polytope as a list of faces) and the solid brushes whose bounds meet it.
#include "gbsp/space/leaves.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <optional>
#include <tuple>
#include <unordered_map>

#include "gbsp/geom/box.h"
#include "gbsp/geom/convex_cell.h"
#include "gbsp/geom/plane_index.h"
#include "gbsp/model/contents.h"

namespace gbsp {

namespace {

using Polygon3 = std::vector<Vec3>;

using Cell = ConvexCell;

Box boundsOf(const Cell& cell) {
  Box b;
  for (const Polygon3& face : cell.faces) {
    for (const Vec3& p : face) b.extend(p);
  }
  return b;
}

// --- closed meshes ------------------------------------------------------------------------

// Why a brush that is not convex is (or is not) a solid: see leaves.h.
enum class MeshShape { Closed, Open, Inverted, Flat };

// A brush's surface as loops of welded vertices (the loops of its polygons, T-junctions split).
struct WeldedSurface {
  std::vector<Vec3> positions;               // one per welded vertex: the first one met
  std::vector<std::vector<uint32_t>> loops;  // a loop per polygon with at least 3 distinct vertices
};

// Welds points within `tolerance` of a vertex met before (the lowest-numbered such vertex),
// through a hash of cells four tolerances wide: a point's match lies in the cells its
// tolerance box meets (one, mostly). A position met before takes its earlier answer.
class Welder {
 public:
  explicit Welder(double tolerance) : tolerance_(tolerance), cell_(std::max(4.0 * tolerance, 1e-300)) {}
  uint32_t add(const Vec3& p, std::vector<Vec3>& positions) {
    const Key exact{bits(p.x), bits(p.y), bits(p.z)};
    const auto known = seen_.find(exact);
    if (known != seen_.end()) return known->second;
    uint32_t best = kNoNode;
    const Key lo{key(p.x - tolerance_), key(p.y - tolerance_), key(p.z - tolerance_)};
    const Key hi{key(p.x + tolerance_), key(p.y + tolerance_), key(p.z + tolerance_)};
    for (int64_t x = lo[0]; x <= hi[0]; ++x) {
      for (int64_t y = lo[1]; y <= hi[1]; ++y) {
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          const auto found = cells_.find(Key{x, y, z});
          if (found == cells_.end()) continue;
          for (uint32_t v : found->second) {
            if (v < best && length(positions[v] - p) <= tolerance_) best = v;
          }
        }
      }
    }
    if (best == kNoNode) {
      best = static_cast<uint32_t>(positions.size());
      positions.push_back(p);
      cells_[Key{key(p.x), key(p.y), key(p.z)}].push_back(best);
    }
    seen_.emplace(exact, best);
    return best;
  }

 private:
  using Key = std::array<int64_t, 3>;
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = 0x9E3779B97F4A7C15ull;
      for (int64_t v : k) h = (h ^ uint64_t(v)) * 0xBF58476D1CE4E5B9ull, h ^= h >> 31;
      return size_t(h);
    }
  };
  static int64_t bits(double value) {
    int64_t b = 0;
    std::memcpy(&b, &value, sizeof b);
    return value == 0.0 ? 0 : b;  // −0 and +0 are one position
  }
  int64_t key(double value) const {
    const double t = std::floor(value / cell_);
    return static_cast<int64_t>(std::clamp(t, -0x1p62, 0x1p62));
  }
  double tolerance_, cell_;
  std::unordered_map<Key, std::vector<uint32_t>, KeyHash> cells_;  // looked up only: no order
  std::unordered_map<Key, uint32_t, KeyHash> seen_;
};

// The directed edges of the loops that have no partner running the other way, or that
// appear more than once (each as (from, to), sorted).
std::vector<std::pair<uint32_t, uint32_t>> unmatchedEdges(const WeldedSurface& surface) {
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  for (const std::vector<uint32_t>& loop : surface.loops) {
    for (size_t i = 0; i < loop.size(); ++i) edges.push_back({loop[i], loop[(i + 1) % loop.size()]});
  }
  std::sort(edges.begin(), edges.end());
  std::vector<std::pair<uint32_t, uint32_t>> unmatched;
  for (size_t i = 0; i < edges.size(); ++i) {
    const bool repeated = (i > 0 && edges[i - 1] == edges[i]) || (i + 1 < edges.size() && edges[i + 1] == edges[i]);
    const std::pair<uint32_t, uint32_t> reverse{edges[i].second, edges[i].first};
    const auto range = std::equal_range(edges.begin(), edges.end(), reverse);
    if (repeated || range.second - range.first != 1) unmatched.push_back(edges[i]);
  }
  return unmatched;
}

// Splits every unmatched edge at the vertices (of other unmatched edges) that lie on it within
// `tolerance`: a long edge against several short ones (a T-junction) then meets them edge for
// edge. Only the ends of unmatched edges can lie on one; beyond kMaxRepairEdges none is tried.
constexpr size_t kMaxRepairEdges = 4096;

void splitTJunctions(WeldedSurface& surface, const std::vector<std::pair<uint32_t, uint32_t>>& unmatched,
                     double tolerance) {
  std::vector<uint32_t> ends;
  for (const auto& [from, to] : unmatched) ends.push_back(from), ends.push_back(to);
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  for (std::vector<uint32_t>& loop : surface.loops) {
    std::vector<uint32_t> split;
    for (size_t i = 0; i < loop.size(); ++i) {
      const uint32_t from = loop[i], to = loop[(i + 1) % loop.size()];
      split.push_back(from);
      if (!std::binary_search(unmatched.begin(), unmatched.end(), std::make_pair(from, to))) continue;
      const Vec3 a = surface.positions[from], d = surface.positions[to] - a;
      const double lengthSquared = dot(d, d);
      if (!(lengthSquared > 0.0)) continue;
      std::vector<std::pair<double, uint32_t>> inner;
      for (uint32_t w : ends) {
        if (w == from || w == to) continue;
        const Vec3 q = surface.positions[w] - a;
        const double t = dot(q, d) / lengthSquared;
        if (!(t > 0.0 && t < 1.0)) continue;
        if (length(q - d * t) <= tolerance) inner.push_back({t, w});
      }
      std::sort(inner.begin(), inner.end());
      for (const auto& [t, w] : inner) split.push_back(w);
    }
    loop = std::move(split);
  }
}

// The shape of a brush's surface: welded within `tolerance`, closed when every directed edge
// meets exactly one partner run the other way (after T-junctions are split), and then by the
// sign of its volume: outward (Closed) when the volume exceeds tolerance × half the area (a
// skin thicker than the tolerance), inward (Inverted) when below minus that, else Flat.
MeshShape shapeOf(const std::vector<Polygon3>& polygons, double tolerance, WeldedSurface& surface) {
  Welder welder(tolerance);
  for (const Polygon3& polygon : polygons) {
    std::vector<uint32_t> loop;
    for (const Vec3& p : polygon) {
      const uint32_t v = welder.add(p, surface.positions);
      if (loop.empty() || loop.back() != v) loop.push_back(v);
    }
    while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
    if (loop.size() >= 3) surface.loops.push_back(std::move(loop));
  }
  if (surface.loops.size() < 4) return MeshShape::Open;
  std::vector<std::pair<uint32_t, uint32_t>> unmatched = unmatchedEdges(surface);
  if (!unmatched.empty()) {
    if (unmatched.size() > kMaxRepairEdges) return MeshShape::Open;
    splitTJunctions(surface, unmatched, tolerance);
    if (!unmatchedEdges(surface).empty()) return MeshShape::Open;
  }
  // The volume about the first vertex (small numbers), by fan triangles.
  const Vec3 origin = surface.positions[surface.loops[0][0]];
  double volume = 0.0, area = 0.0;
  for (const std::vector<uint32_t>& loop : surface.loops) {
    const Vec3 a = surface.positions[loop[0]] - origin;
    for (size_t i = 1; i + 1 < loop.size(); ++i) {
      const Vec3 b = surface.positions[loop[i]] - origin, c = surface.positions[loop[i + 1]] - origin;
      volume += dot(a, cross(b, c)) / 6.0;
      area += 0.5 * length(cross(b - a, c - a));
    }
  }
  const double skin = tolerance * 0.5 * area;
  if (volume > skin) return MeshShape::Closed;
  if (volume < -skin) return MeshShape::Inverted;
  return MeshShape::Flat;
}

// A closed mesh's fan triangles, binned by a grid over their (y, z) extent, for the inside
// test: a ray from the point towards +x. Each triangle it pierces adds the sign of its normal's
// x (leaving an outward surface: +1), so the sum over the triangles ahead is the winding number.
class MeshInside {
 public:
  MeshInside(const WeldedSurface& surface, const Box& bounds) : bounds_(bounds) {
    for (const std::vector<uint32_t>& loop : surface.loops) {
      for (size_t i = 1; i + 1 < loop.size(); ++i) {
        triangles_.push_back({surface.positions[loop[0]], surface.positions[loop[i]], surface.positions[loop[i + 1]]});
      }
    }
    size_ = std::clamp(static_cast<int>(std::sqrt(double(triangles_.size()) / 2.0)), 1, 256);
    std::vector<uint32_t> counts(size_t(size_) * size_ + 1, 0);
    auto forCells = [&](const std::array<Vec3, 3>& t, auto&& visit) {
      const double y0 = std::min({t[0].y, t[1].y, t[2].y}), y1 = std::max({t[0].y, t[1].y, t[2].y});
      const double z0 = std::min({t[0].z, t[1].z, t[2].z}), z1 = std::max({t[0].z, t[1].z, t[2].z});
      for (int y = cellOf(y0, bounds_.min.y, bounds_.max.y); y <= cellOf(y1, bounds_.min.y, bounds_.max.y); ++y) {
        for (int z = cellOf(z0, bounds_.min.z, bounds_.max.z); z <= cellOf(z1, bounds_.min.z, bounds_.max.z); ++z)
          visit(size_t(y) * size_ + size_t(z));
      }
    };
    for (const auto& t : triangles_) forCells(t, [&](size_t cell) { ++counts[cell + 1]; });
    for (size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
    cellStart_ = counts;
    cellTriangles_.resize(counts.back());
    for (uint32_t k = 0; k < triangles_.size(); ++k) {
      forCells(triangles_[k], [&](size_t cell) { cellTriangles_[counts[cell]++] = k; });
    }
  }

  // Inside when the mesh winds around p at least once. Where the ray meets an edge or a vertex
  // (in projection), the point counts as moved by (δ, δ²) in (y, z) for an infinitesimal δ:
  // each edge's side is then a function of the edge alone and flips with its direction, so the
  // two triangles of an edge never both (or neither) count a crossing.
  bool contains(const Vec3& p) const {
    if (p.y < bounds_.min.y || p.y > bounds_.max.y || p.z < bounds_.min.z || p.z > bounds_.max.z) return false;
    if (p.x > bounds_.max.x) return false;
    const size_t cell =
        size_t(cellOf(p.y, bounds_.min.y, bounds_.max.y)) * size_ + size_t(cellOf(p.z, bounds_.min.z, bounds_.max.z));
    int winding = 0;
    for (uint32_t k = cellStart_[cell]; k < cellStart_[cell + 1]; ++k) {
      const std::array<Vec3, 3>& t = triangles_[cellTriangles_[k]];
      const Vec3 a = t[0] - p, b = t[1] - p, c = t[2] - p;
      if (a.x < 0.0 && b.x < 0.0 && c.x < 0.0) continue;  // wholly behind
      const int ab = side(a, b), bc = side(b, c), ca = side(c, a);
      if (ab == 0 || ab != bc || bc != ca) continue;
      const double eab = a.y * b.z - a.z * b.y, ebc = b.y * c.z - b.z * c.y, eca = c.y * a.z - c.z * a.y;
      const double ahead = ebc * a.x + eca * b.x + eab * c.x;  // (hit x − p.x) × the projected area
      if (ab > 0 ? ahead > 0.0 : ahead < 0.0) winding += ab;
    }
    return winding >= 1;
  }

 private:
  // The side of the perturbed point of the projected edge u→v (positions relative to the point):
  // the sign of u.y·v.z − u.z·v.y, else of u.z − v.z, else of v.y − u.y (see contains).
  static int side(const Vec3& u, const Vec3& v) {
    const double e = u.y * v.z - u.z * v.y;
    if (e != 0.0) return e > 0.0 ? 1 : -1;
    const double dz = u.z - v.z;
    if (dz != 0.0) return dz > 0.0 ? 1 : -1;
    const double dy = v.y - u.y;
    return dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  }
  int cellOf(double value, double lo, double hi) const {
    const double t = hi > lo ? (value - lo) / (hi - lo) * size_ : 0.0;
    if (!(t > 0.0)) return 0;
    return t >= size_ - 1 ? size_ - 1 : static_cast<int>(t);
  }
  Box bounds_;
  std::vector<std::array<Vec3, 3>> triangles_;
  int size_ = 1;
  std::vector<uint32_t> cellStart_, cellTriangles_;
};

struct SolidBrush {
  uint32_t brush = 0;
  uint32_t contents = 0;
  Box bounds;
  uint32_t mesh = kNoNode;  // into the closed meshes when not convex: the inside test is the ray's
};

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
        for (uint32_t k = 0; k < fragment.vertexCount; ++k) points.push_back(tree.vertices[fragment.firstVertex + k]);
        visit(s, points);
      }
    }
  }
}

// The map's extent and the tolerances that follow it.
struct WorldScale {
  Box world;
  double extent = 1.0;
  double cellEpsilon = 0.0;
  double convexTolerance = 0.0;
};

WorldScale measureWorld(const Tree& tree) {
  WorldScale s;
  Box& world = s.world;
  for (const Vec3& p : tree.vertices) world.extend(p);
  for (const Vec3& p : tree.outlineVertices) world.extend(p);
  if (!(world.min.x <= world.max.x)) world.extend(Vec3{}), world.extend(Vec3{1, 1, 1});
  s.extent = std::max({world.max.x - world.min.x, world.max.y - world.min.y, world.max.z - world.min.z, 1.0});
  const double scale = std::max({std::abs(world.min.x), std::abs(world.min.y), std::abs(world.min.z),
                                 std::abs(world.max.x), std::abs(world.max.y), std::abs(world.max.z), s.extent});
  s.cellEpsilon = scale * 1e-12;
  s.convexTolerance = 4.0 * tree.epsilon + scale * 1e-12;
  return s;
}

// The brushes that fill space, with what the inside test needs.
struct Solids {
  std::vector<SolidBrush> solids;
  std::vector<MeshInside> meshes;
  std::vector<std::vector<uint32_t>> facePlanes;  // per solid: its face planes, sorted
};

// Brush b as a solid (convex, or a closed outward mesh added to `meshes`); nullopt when it
// fills nothing (a surface, counted in the report, or contents that do not fill space).
std::optional<SolidBrush> solidOf(const Tree& tree, const std::vector<std::vector<uint32_t>>& fragmentsBySource,
                                  uint32_t b, double convexTolerance, std::vector<MeshInside>& meshes,
                                  LeafContentsReport& report) {
  const BrushRecord& brush = tree.brushes[b];
  SolidBrush solid{b, filledContents(brush.contents), {}};
  std::vector<uint32_t> planes;
  Vec3 areaSum;
  double areaTotal = 0.0;
  std::vector<Polygon3> polygons;
  forEachBrushPolygon(tree, fragmentsBySource, b, [&](uint32_t s, const std::vector<Vec3>& polygon) {
    planes.push_back(tree.sourcePolygons[s].plane);
    Vec3 area;
    for (size_t i = 0; i < polygon.size(); ++i) {
      area = area + cross(polygon[i] - polygon[0], polygon[(i + 1) % polygon.size()] - polygon[0]);
      solid.bounds.extend(polygon[i]);
    }
    areaSum = areaSum + area;
    areaTotal += length(area);
    polygons.push_back(polygon);
  });
  std::sort(planes.begin(), planes.end());
  planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
  bool closedConvex =
      brush.sourcePolygonCount >= 4 && planes.size() >= 4 && areaTotal > 0.0 && length(areaSum) <= 1e-6 * areaTotal;
  if (closedConvex) {
    std::vector<Plane> facePlanesOf;
    facePlanesOf.reserve(planes.size());
    for (uint32_t q : planes) facePlanesOf.push_back(tree.planes[q]);
    std::vector<Vec3> points;
    for (const Polygon3& polygon : polygons) points.insert(points.end(), polygon.begin(), polygon.end());
    closedConvex = allBehind(facePlanesOf, points, convexTolerance);
  }
  if (!closedConvex) {
    // Not convex: a solid when its surface is a closed, outward mesh (the ray's inside test).
    WeldedSurface surface;
    const MeshShape shape = shapeOf(polygons, convexTolerance, surface);
    if (shape != MeshShape::Closed) {
      ++report.surfaceBrushes;
      report.invertedBrushes += shape == MeshShape::Inverted;
      return std::nullopt;
    }
    if (!contentsFillsSpace(static_cast<Contents>(brush.contents))) return std::nullopt;
    solid.mesh = static_cast<uint32_t>(meshes.size());
    meshes.emplace_back(surface, solid.bounds);
    ++report.meshBrushes;
  }
  if (!contentsFillsSpace(static_cast<Contents>(brush.contents))) return std::nullopt;
  return solid;
}

// The solid brushes, and each one's face planes for the inside test.
Solids collectSolids(const Tree& tree, double convexTolerance, LeafContentsReport& report, tbb::task_arena& arena) {
  std::vector<std::vector<uint32_t>> fragmentsBySource;
  if (tree.outlines.size() != tree.sourcePolygons.size()) {
    fragmentsBySource.resize(tree.sourcePolygons.size());
    for (uint32_t f = 0; f < tree.fragments.size(); ++f)
      fragmentsBySource[tree.fragments[f].sourcePolygon].push_back(f);
  }
  // Each brush is looked at on its own, in parallel; the solids, their meshes and the counts
  // are then taken in brush order, the same for any thread count.
  struct BrushSolid {
    std::optional<SolidBrush> solid;
    std::vector<MeshInside> mesh;  // its closed mesh when not convex
    LeafContentsReport counts;
  };
  const uint32_t brushCount = static_cast<uint32_t>(tree.brushes.size());
  std::vector<BrushSolid> found(brushCount);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, brushCount, 256), [&](const tbb::blocked_range<uint32_t>& r) {
      for (uint32_t b = r.begin(); b != r.end(); ++b) {
        found[b].solid = solidOf(tree, fragmentsBySource, b, convexTolerance, found[b].mesh, found[b].counts);
      }
    });
  });
  Solids set;
  for (BrushSolid& brush : found) {
    report.surfaceBrushes += brush.counts.surfaceBrushes;
    report.invertedBrushes += brush.counts.invertedBrushes;
    report.meshBrushes += brush.counts.meshBrushes;
    if (!brush.solid) continue;
    if (!brush.mesh.empty()) {
      brush.solid->mesh = static_cast<uint32_t>(set.meshes.size());
      set.meshes.push_back(std::move(brush.mesh.front()));
    }
    ++report.solidBrushes;
    set.solids.push_back(*brush.solid);
  }
  found = {};
  // Each solid brush's face planes, for the inside test.
  set.facePlanes.resize(set.solids.size());
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, set.solids.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const BrushRecord& brush = tree.brushes[set.solids[k].brush];
        std::vector<uint32_t>& planes = set.facePlanes[k];
        for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
          planes.push_back(tree.sourcePolygons[s].plane);
        }
        std::sort(planes.begin(), planes.end());
        planes.erase(std::unique(planes.begin(), planes.end()), planes.end());
      }
    });
  });
  return set;
}

// The top-down walk that decides each leaf's contents.
//
// The path: pathPlane[k], pathFront[k] for the ancestors at depth k; pairDepth[plane pair]
// is where that pair was last entered (valid when the path still holds it there).
//
// Subtree sizes (nodes are in pre-order: children after their parent): the walk carries one
// cell down each node's heavier child with a CellCutter (geom/convex_cell.h) and sets the
// other child's part aside, so that a chain as deep as the polygon count (a convex brush of
// many faces) costs about N log N, not N².
//
// Parallel: a lighter child whose subtree holds at least `taskWeight` nodes is walked by a
// walk of its own (a task of `group`) that starts from a copy of the path above it. Each
// leaf's contents depend only on its path and its cell, never on the order the walks run in,
// and the degenerate leaves are a sum: the result is the same for every thread count.
struct WalkShared {
  Tree& tree;
  const Solids& set;
  const double convexTolerance, cellEpsilon;
  std::vector<uint32_t> weight;  // per node: the nodes of its subtree, itself included
  uint32_t taskWeight = 0;       // 0: one walk, no tasks
  tbb::task_group* group = nullptr;
  std::atomic<uint32_t> degenerateLeaves{0};
};

// Subtrees smaller than this are walked by their parent's walk.
constexpr uint32_t kLeafTaskMinimum = 2048;

class LeafWalk {
 public:
  explicit LeafWalk(WalkShared& shared)
      : shared_(shared),
        tree_(shared.tree),
        set_(shared.set),
        convexTolerance_(shared.convexTolerance),
        cellEpsilon_(shared.cellEpsilon),
        pairDepth_((shared.tree.planes.size() + 1) / 2, kNoNode) {}

  void run(Cell root) {
    std::vector<uint32_t> all(set_.solids.size());
    for (uint32_t k = 0; k < all.size(); ++k) all[k] = k;
    runFrom(Entry{tree_.rootChild(), 0, false, std::move(root), std::move(all), false}, {}, {});
  }

 private:
  struct Entry {
    uint32_t child;
    uint32_t depth;
    bool front;  // which slot of its parent (depth > 0)
    Cell cell;
    std::vector<uint32_t> candidates;
    bool degenerate;
  };

  // Walks the subtree of `start`, whose ancestors' planes and sides are `pathPlane` and
  // `pathFront` (one entry per depth above it).
  void runFrom(Entry start, std::vector<uint32_t> pathPlane, std::vector<uint8_t> pathFront) {
    pathPlane_ = std::move(pathPlane);
    pathFront_ = std::move(pathFront);
    for (uint32_t depth = 0; depth < pathPlane_.size(); ++depth) pairDepth_[pathPlane_[depth] >> 1] = depth;
    stack_.push_back(std::move(start));
    while (!stack_.empty()) {
      Entry entry = std::move(stack_.back());
      stack_.pop_back();
      if (entry.depth > 0) pathFront_[entry.depth - 1] = entry.front ? 1 : 0;
      if (isLeaf(entry.child)) {
        const uint32_t leaf = leafIndex(entry.child);
        if (leaf >= tree_.leaves.size()) continue;
        if (entry.degenerate) ++degenerateLeaves_;
        classify(leaf, meanPoint(entry.cell), entry.candidates, entry.depth);
        continue;
      }
      walkChain(std::move(entry));
    }
    shared_.degenerateLeaves.fetch_add(degenerateLeaves_, std::memory_order_relaxed);
    degenerateLeaves_ = 0;
  }

  // The lighter child's part: on this walk's stack, or a walk of its own when it is large.
  void setAside(Entry entry) {
    if (shared_.group == nullptr || childWeight(entry.child) < shared_.taskWeight) {
      stack_.push_back(std::move(entry));
      return;
    }
    struct Task {
      Entry entry;
      std::vector<uint32_t> pathPlane;
      std::vector<uint8_t> pathFront;
    };
    const uint32_t depth = entry.depth;
    auto task = std::make_shared<Task>(Task{std::move(entry),
                                            std::vector<uint32_t>(pathPlane_.begin(), pathPlane_.begin() + depth),
                                            std::vector<uint8_t>(pathFront_.begin(), pathFront_.begin() + depth)});
    WalkShared& shared = shared_;
    shared.group->run([&shared, task] {
      LeafWalk walk(shared);
      walk.runFrom(std::move(task->entry), std::move(task->pathPlane), std::move(task->pathFront));
    });
  }

  uint32_t childWeight(uint32_t child) const {
    return isLeaf(child) || child >= tree_.nodes.size() ? 0u : shared_.weight[child];
  }

  std::vector<uint32_t> filtered(const std::vector<uint32_t>& from, const Box& bounds) const {
    std::vector<uint32_t> candidates;
    for (uint32_t k : from) {
      if (set_.solids[k].bounds.overlaps(bounds, convexTolerance_)) candidates.push_back(k);
    }
    return candidates;
  }

  // Down the heavier children from this node; each lighter child's part waits on the stack
  // (a leaf is decided at once, so a chain keeps no cells for its leaves).
  void walkChain(Entry entry) {
    CellCutter cutter(std::move(entry.cell));
    uint32_t child = entry.child, depth = entry.depth;
    std::vector<uint32_t> candidates = std::move(entry.candidates);
    bool degenerate = entry.degenerate;
    for (;;) {
      if (child >= tree_.nodes.size()) break;
      const Node& node = tree_.nodes[child];
      if (node.plane >= tree_.planes.size()) break;
      pathPlane_.resize(depth + 1);
      pathFront_.resize(depth + 1);
      pathPlane_[depth] = node.plane;
      pairDepth_[node.plane >> 1] = depth;
      const bool heavyFront = childWeight(node.front) > childWeight(node.back);
      bool keptEmpty = false;
      Cell light = cutter.cut(tree_.planes[node.plane], cellEpsilon_, heavyFront, keptEmpty);
      // The lighter child. A part that vanished (thinner than rounding): the parent's cell
      // stands in.
      bool lightDegenerate = degenerate;
      if (light.empty()) {
        light = cutter.cell();
        lightDegenerate = true;
      }
      const uint32_t lightSlot = heavyFront ? node.back : node.front;
      std::vector<uint32_t> lightCandidates = filtered(candidates, boundsOf(light));
      if (isLeaf(lightSlot)) {
        const uint32_t leaf = leafIndex(lightSlot);
        if (leaf < tree_.leaves.size()) {
          pathFront_[depth] = heavyFront ? 0 : 1;
          if (lightDegenerate) ++degenerateLeaves_;
          classify(leaf, meanPoint(light), lightCandidates, depth + 1);
        }
      } else {
        setAside(
            Entry{lightSlot, depth + 1, !heavyFront, std::move(light), std::move(lightCandidates), lightDegenerate});
      }
      // The heavier child: the cutter's cell (left whole when its part vanished).
      degenerate = degenerate || keptEmpty;
      Box heavyBounds;
      cutter.bounds(heavyBounds.min, heavyBounds.max);
      candidates = filtered(candidates, heavyBounds);
      const uint32_t heavySlot = heavyFront ? node.front : node.back;
      pathFront_[depth] = heavyFront ? 1 : 0;
      if (isLeaf(heavySlot)) {
        const uint32_t leaf = leafIndex(heavySlot);
        if (leaf < tree_.leaves.size()) {
          if (degenerate) ++degenerateLeaves_;
          classify(leaf, meanPoint(cutter.cell()), candidates, depth + 1);
        }
        break;
      }
      child = heavySlot;
      ++depth;
    }
  }

  // Whether the leaf's parent plane (at path depth `at`) is a face plane of convex solid k with
  // the leaf in front of it: then the leaf is outside k, decided as the full test below would
  // decide it, without going through k's other planes (a convex brush of N faces builds a
  // chain whose N leaves each lie in front of one face).
  bool leavesByParentPlane(uint32_t k, size_t at) const {
    const uint32_t p = pathPlane_[at];
    const std::vector<uint32_t>& facePlanes = set_.facePlanes[k];
    for (const uint32_t q : {p & ~1u, p | 1u}) {
      if (!std::binary_search(facePlanes.begin(), facePlanes.end(), q)) continue;
      const bool behind = (p == q) != (pathFront_[at] != 0);
      if (!behind) return true;
    }
    return false;
  }

  // Whether `point` (of a leaf at path depth `depth`) is inside convex solid k.
  bool insideConvex(uint32_t k, const Vec3& point, size_t depth) const {
    if (depth > 0 && leavesByParentPlane(k, depth - 1)) return false;
    for (uint32_t q : set_.facePlanes[k]) {
      const uint32_t at = pairDepth_[q >> 1];
      bool behind;
      if (at != kNoNode && at < depth && (pathPlane_[at] >> 1) == (q >> 1)) {
        behind = (pathPlane_[at] == q) != (pathFront_[at] != 0);
      } else {
        behind = tree_.planes[q].signedDistance(point) < 0.0;
      }
      if (!behind) return false;
    }
    return true;
  }

  // The leaf takes the contents of the strongest candidate solid its point is inside.
  void classify(uint32_t leaf, const Vec3& point, const std::vector<uint32_t>& candidates, size_t depth) {
    int best = contentsStrength(Contents::Empty);
    uint32_t contents = uint32_t(Contents::Empty);
    for (uint32_t k : candidates) {
      const SolidBrush& solid = set_.solids[k];
      const int strength = contentsStrength(static_cast<Contents>(solid.contents));
      if (strength <= best) continue;
      const bool inside =
          solid.mesh != kNoNode ? set_.meshes[solid.mesh].contains(point) : insideConvex(k, point, depth);
      if (inside) {
        best = strength;
        contents = solid.contents;
      }
    }
    tree_.leaves[leaf].contents = contents;
  }

  WalkShared& shared_;
  Tree& tree_;
  const Solids& set_;
  const double convexTolerance_, cellEpsilon_;
  uint32_t degenerateLeaves_ = 0;
  std::vector<uint32_t> pathPlane_;
  std::vector<uint8_t> pathFront_;
  std::vector<uint32_t> pairDepth_;
  std::vector<Entry> stack_;
};

}  // namespace

LeafContentsReport assignLeafContents(Tree& tree, uint32_t threads) {
  LeafContentsReport report;
  report.leaves = static_cast<uint32_t>(tree.leaves.size());
  for (Leaf& leaf : tree.leaves) leaf.contents = uint32_t(Contents::Empty);
  if (tree.leaves.empty()) return report;

  const unsigned wanted = threads ? threads : unsigned(tbb::info::default_concurrency());
  const unsigned allowed =
      static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const unsigned concurrency = std::clamp(wanted, 1u, std::max(1u, allowed));
  tbb::task_arena arena(static_cast<int>(concurrency));

  // The map's extent, and the solid brushes.
  const WorldScale scale = measureWorld(tree);
  const Solids set = collectSolids(tree, scale.convexTolerance, report, arena);

  // The root cell: the map's box, 1% (and at least one unit) larger on every side.
  const double margin = std::max(scale.extent * 0.01, 1.0);
  const Vec3 lo = scale.world.min - Vec3{margin, margin, margin}, hi = scale.world.max + Vec3{margin, margin, margin};
  WalkShared shared{tree, set, scale.convexTolerance, scale.cellEpsilon, std::vector<uint32_t>(tree.nodes.size(), 1)};
  const size_t nodeCount = tree.nodes.size();
  for (size_t i = nodeCount; i-- > 0;) {
    for (const uint32_t c : {tree.nodes[i].back, tree.nodes[i].front}) {
      if (!isLeaf(c) && c > i && c < nodeCount) shared.weight[i] += shared.weight[c];
    }
  }
  tbb::task_group group;
  if (concurrency > 1) {
    // A few dozen tasks per thread, each at least a few thousand nodes (its path copy and plane
    // map are then small beside its work).
    shared.taskWeight = std::max<uint32_t>(kLeafTaskMinimum, static_cast<uint32_t>(nodeCount / (32 * concurrency)));
    shared.group = &group;
  }
  arena.execute([&] {
    LeafWalk walk(shared);
    walk.run(boxCell(lo, hi));
    group.wait();
  });
  report.degenerateLeaves += shared.degenerateLeaves.load();
  return report;
}

}  // namespace gbsp
