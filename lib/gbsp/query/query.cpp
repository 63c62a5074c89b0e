// Point and trace queries (lib/gbsp/query/query.h): walks with explicit stacks, so chains of any
// depth are fine, and no allocation beyond the stack's.
#include "gbsp/query/query.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <new>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "gbsp/geom/convex_cell.h"
#include "gbsp/geom/plane_index.h"

namespace gbsp {

namespace {

bool inMask(uint32_t mask, uint32_t contents) { return contents < 32 && (mask & (1u << contents)) != 0; }

uint32_t leafContents(const Tree& tree, uint32_t child) {
  const uint32_t leaf = leafIndex(child);
  return leaf < tree.leaves.size() ? tree.leaves[leaf].contents : uint32_t(Contents::Empty);
}

// A piece of the segment, [from, to] in fractions, headed for `child`; entered through the
// plane (normal facing the start) at `entry`, or from the start (entryPlane false).
struct Piece {
  uint32_t child;
  double from, to;
  bool entered;
  Vec3 normal;
  double distance;
};

Vec3 at(const Vec3& start, const Vec3& end, double t) { return lerp(start, end, t); }

// The walk's stack: on the call's own stack up to kInline pieces (a path as deep as the
// shared levels' needs a few dozen), on the heap beyond; a query allocates nothing otherwise.
class PieceStack {
 public:
  bool empty() const { return size_ == 0; }
  void push(const Piece& piece) {
    if (size_ < kInline)
      new (slot(size_)) Piece(piece);
    else
      overflow_.push_back(piece);
    ++size_;
  }
  Piece pop() {
    --size_;
    if (size_ < kInline) return *std::launder(reinterpret_cast<Piece*>(slot(size_)));
    Piece piece = overflow_.back();
    overflow_.pop_back();
    return piece;
  }

 private:
  static_assert(std::is_trivially_copyable_v<Piece> && std::is_trivially_destructible_v<Piece>);
  static constexpr size_t kInline = 128;
  void* slot(size_t k) { return storage_ + k * sizeof(Piece); }
  // Raw storage: nothing is constructed until pushed (a query touches only what it uses).
  alignas(Piece) unsigned char storage_[kInline * sizeof(Piece)];
  size_t size_ = 0;
  std::vector<Piece> overflow_;
};

// Positions are walked multiplied by `scale` (a power of two, 1 but for coordinates beyond
// kScaledAbove, traceScale): plane distances are then taken as distance × scale, and the end
// is left scaled (the caller divides it by the scale once it is back within range).
void finish(TraceResult& result, const Vec3& start, const Vec3& end, double scale) {
  if (result.hit) {
    // Pull back so the end lies kTraceEpsilon in front of the plane (Quake's DIST_EPSILON).
    const double change = std::abs(dot(result.normal, end - start));
    const double back = change > 0.0 ? kTraceEpsilon * scale / change : 0.0;
    result.fraction = std::clamp(result.hitFraction - back, 0.0, 1.0);
  }
  result.end = result.fraction == 1.0 ? end : at(start, end, result.fraction);
}

// Coordinates up to this magnitude are walked as they are; beyond it (a query out to ±1e308,
// whose differences and products would overflow to infinity and give NaN fractions), the
// positions are scaled down by a power of two, which changes no side of any plane and no
// fraction.
constexpr double kScaledAbove = 1e100;

double traceScale(std::initializer_list<Vec3> points) {
  double largest = 0.0;
  for (const Vec3& p : points) largest = std::max({largest, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  if (!(largest > kScaledAbove) || !std::isfinite(largest)) return 1.0;
  return std::ldexp(1.0, 300 - std::ilogb(largest));  // the largest becomes about 2^300
}

double scaledDistance(const Plane& plane, const Vec3& p, double scale) {
  return scale == 1.0 ? plane.signedDistance(p) : dot(plane.normal, p) - plane.distance * scale;
}

// The vertices the cell cuts of buildBoxHulls may visit in all (kMaxHullCutWork, query.h).
// A cell of more face vertices than kIndexedBevelVertices finds its bevels through an index.
constexpr size_t kIndexedBevelVertices = 512;

// The bevel planes of one cell (BoxHulls). `artificial` tells the points on the box the cells
// were cut from.
template <typename Artificial>
void addBevels(const ConvexCell& cell, double tolerance, Artificial&& artificial, std::vector<Plane>& out) {
  const Vec3 mean = meanPoint(cell);
  std::vector<Vec3> faceNormals;  // outward
  for (const std::vector<Vec3>& face : cell.faces) {
    // A face thinner than the tolerance (a sliver or a point the cuts left) has no direction to
    // trust: rounding gives it any normal, which must not stand for a missing bevel (an extra
    // bevel is always sound: it supports the cell).
    Vec3 n;
    double perimeter = 0.0;
    for (size_t i = 0; i < face.size(); ++i) {
      const Vec3& next = face[(i + 1) % face.size()];
      n = n + cross(face[i] - face[0], next - face[0]);
      perimeter += length(next - face[i]);
    }
    const double len = length(n);
    if (!(len > tolerance * perimeter)) continue;
    n = n * (1.0 / len);
    if (dot(n, mean - face[0]) > 0.0) n = -n;
    faceNormals.push_back(n);
  }
  const size_t begin = out.size();
  auto known = [&](const Vec3& n) {
    for (const Vec3& m : faceNormals)
      if (dot(m, n) > 1.0 - 1e-9) return true;
    for (size_t k = begin; k < out.size(); ++k)
      if (dot(out[k].normal, n) > 1.0 - 1e-9) return true;
    return false;
  };
  // The supporting distance along n and whether it rests on the cutting box.
  auto support = [&](const Vec3& n, bool& onBox) {
    double best = -HUGE_VAL;
    const Vec3* at = nullptr;
    for (const std::vector<Vec3>& face : cell.faces) {
      for (const Vec3& p : face) {
        const double d = dot(n, p);
        if (d > best) best = d, at = &p;
      }
    }
    onBox = at == nullptr || artificial(*at);
    return best;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      Vec3 n;
      (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = sign;
      if (known(n)) continue;
      bool onBox = false;
      const double d = support(n, onBox);
      if (!onBox) out.push_back(Plane{n, d});
    }
  }
  for (const std::vector<Vec3>& face : cell.faces) {
    for (size_t i = 0; i < face.size(); ++i) {
      const Vec3& a = face[i];
      const Vec3& b = face[(i + 1) % face.size()];
      if (artificial(a) || artificial(b)) continue;
      const Vec3 edge = b - a;
      const double edgeLength = length(edge);
      if (!(edgeLength > tolerance)) continue;
      for (int axis = 0; axis < 3; ++axis) {
        Vec3 unit;
        (axis == 0 ? unit.x : axis == 1 ? unit.y : unit.z) = 1.0;
        Vec3 n = cross(edge, unit);
        const double len = length(n);
        if (!(len > 1e-9 * edgeLength)) continue;  // the edge runs along the axis
        n = n * (1.0 / len);
        for (const double sign : {-1.0, 1.0}) {
          const Vec3 m = n * sign;
          if (known(m)) continue;
          bool onBox = false;
          const double d = support(m, onBox);
          // Only a plane that touches the cell along this edge bounds the grown cell.
          if (onBox || dot(m, a) < d - tolerance || dot(m, b) < d - tolerance) continue;
          out.push_back(Plane{m, d});
        }
      }
    }
  }
}

// The same planes as addBevels for a cell of many vertices (a convex brush of N faces leaves
// one cell of N faces), in about V log V instead of V² for V vertices: the face and bevel
// normals met so far are found in a hash of their directions, and an edge's candidate plane
// asks an index of the vertices for those above the edge instead of going through them all.
template <typename Artificial>
void addBevelsIndexed(const ConvexCell& cell, double tolerance, Artificial&& artificial, std::vector<Plane>& out) {
  const Vec3 mean = meanPoint(cell);
  std::vector<Vec3> vertices;  // every face's vertices, in face order (a vertex once per face)
  for (const std::vector<Vec3>& face : cell.faces) vertices.insert(vertices.end(), face.begin(), face.end());
  // Directions within 1e-9 of each other in dot product lie less than 4.48e-5 apart: a grid of
  // cells 5e-5 wide holds any match of a direction in the 27 cells around it.
  constexpr double kCell = 5e-5;
  struct KeyHash {
    size_t operator()(const std::array<int64_t, 3>& k) const {
      uint64_t h = 0x9E3779B97F4A7C15ull;
      for (int64_t v : k) h = (h ^ uint64_t(v)) * 0xBF58476D1CE4E5B9ull, h ^= h >> 31;
      return size_t(h);
    }
  };
  std::unordered_map<std::array<int64_t, 3>, std::vector<Vec3>, KeyHash> directions;
  auto keyOf = [](const Vec3& n) {
    return std::array<int64_t, 3>{int64_t(std::floor(n.x / kCell)), int64_t(std::floor(n.y / kCell)),
                                  int64_t(std::floor(n.z / kCell))};
  };
  auto remember = [&](const Vec3& n) { directions[keyOf(n)].push_back(n); };
  auto known = [&](const Vec3& n) {
    const std::array<int64_t, 3> k = keyOf(n);
    for (int64_t x = k[0] - 1; x <= k[0] + 1; ++x) {
      for (int64_t y = k[1] - 1; y <= k[1] + 1; ++y) {
        for (int64_t z = k[2] - 1; z <= k[2] + 1; ++z) {
          const auto found = directions.find({x, y, z});
          if (found == directions.end()) continue;
          for (const Vec3& m : found->second) {
            if (dot(m, n) > 1.0 - 1e-9) return true;
          }
        }
      }
    }
    return false;
  };
  for (const std::vector<Vec3>& face : cell.faces) {
    Vec3 n;
    for (size_t i = 0; i < face.size(); ++i) n = n + cross(face[i], face[(i + 1) % face.size()]);
    const double len = length(n);
    if (!(len > 0.0)) continue;
    n = n * (1.0 / len);
    if (dot(n, mean - face[0]) > 0.0) n = -n;
    remember(n);
  }
  PlaneQueryIndex index;
  auto always = [](uint32_t) { return true; };
  index.assign(pointItems(vertices));
  // The supporting distance along n from the vertices above `floor` (the first vertex of the
  // greatest dot product, as a scan in face order finds it), or `floor` when none is above it.
  auto supportAbove = [&](const Vec3& n, double floor, const Vec3*& at) {
    double best = floor;
    uint32_t bestIndex = 0xFFFFFFFFu;
    index.query(Plane{n, 0.0}, floor, always, [&](uint32_t k) {
      const double d = dot(n, vertices[k]);
      if (d > best || (d == best && k < bestIndex && bestIndex != 0xFFFFFFFFu)) best = d, bestIndex = k;
    });
    at = bestIndex == 0xFFFFFFFFu ? nullptr : &vertices[bestIndex];
    return best;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      Vec3 n;
      (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = sign;
      if (known(n)) continue;
      double best = -HUGE_VAL;
      const Vec3* at = nullptr;
      for (const Vec3& p : vertices) {
        const double d = dot(n, p);
        if (d > best) best = d, at = &p;
      }
      if (at != nullptr && !artificial(*at)) {
        out.push_back(Plane{n, best});
        remember(n);
      }
    }
  }
  for (const std::vector<Vec3>& face : cell.faces) {
    for (size_t i = 0; i < face.size(); ++i) {
      const Vec3& a = face[i];
      const Vec3& b = face[(i + 1) % face.size()];
      if (artificial(a) || artificial(b)) continue;
      const Vec3 edge = b - a;
      const double edgeLength = length(edge);
      if (!(edgeLength > tolerance)) continue;
      for (int axis = 0; axis < 3; ++axis) {
        Vec3 unit;
        (axis == 0 ? unit.x : axis == 1 ? unit.y : unit.z) = 1.0;
        Vec3 n = cross(edge, unit);
        const double len = length(n);
        if (!(len > 1e-9 * edgeLength)) continue;  // the edge runs along the axis
        n = n * (1.0 / len);
        for (const double sign : {-1.0, 1.0}) {
          const Vec3 m = n * sign;
          if (known(m)) continue;
          const double ma = dot(m, a), mb = dot(m, b);
          // Only a plane that touches the cell along this edge bounds the grown cell: no vertex
          // lies more than the tolerance above either end.
          const double ceiling = std::min(ma, mb) + tolerance;
          if (index.any(Plane{m, 0.0}, ceiling, always, [&](uint32_t k) { return dot(m, vertices[k]) > ceiling; }))
            continue;
          const Vec3* at = nullptr;
          double d = std::max(ma, mb);
          d = supportAbove(m, d, at);
          if (at != nullptr && artificial(*at)) continue;
          out.push_back(Plane{m, d});
          remember(m);
        }
      }
    }
  }
}

}  // namespace

PointContents pointContents(const Tree& tree, const Vec3& point) {
  uint32_t child = tree.rootChild();
  while (!isLeaf(child)) {
    const Node& node = tree.nodes[child];
    child = tree.planes[node.plane].signedDistance(point) >= 0.0 ? node.front : node.back;
  }
  return PointContents{leafContents(tree, child), leafIndex(child)};
}

namespace {

TraceResult traceLineScaled(const Tree& tree, const Vec3& start, const Vec3& end, uint32_t mask, double scale) {
  TraceResult result;
  result.allSolid = true;
  bool first = true, previousSolid = false;
  PieceStack stack;
  stack.push(Piece{tree.rootChild(), 0.0, 1.0, false, {}, 0.0});
  while (!stack.empty()) {
    const Piece piece = stack.pop();
    if (isLeaf(piece.child)) {
      const uint32_t contents = leafContents(tree, piece.child);
      const bool solid = inMask(mask, contents);
      result.contents = contents;
      result.leaf = leafIndex(piece.child);
      if (first) {
        first = false;
        result.startSolid = solid;
      } else if (solid && !previousSolid && piece.entered) {
        result.hit = true;
        result.allSolid = false;
        result.hitFraction = piece.from;
        result.normal = piece.normal;
        result.distance = piece.distance;
        finish(result, start, end, scale);
        return result;
      }
      if (!solid) result.allSolid = false;
      previousSolid = solid;
      continue;
    }
    const Node& node = tree.nodes[piece.child];
    const Plane& plane = tree.planes[node.plane];
    const double d0 = scaledDistance(plane, at(start, end, piece.from), scale);
    const double d1 = scaledDistance(plane, at(start, end, piece.to), scale);
    if (d0 >= 0.0 && d1 >= 0.0) {
      stack.push(Piece{node.front, piece.from, piece.to, piece.entered, piece.normal, piece.distance});
    } else if (d0 < 0.0 && d1 < 0.0) {
      stack.push(Piece{node.back, piece.from, piece.to, piece.entered, piece.normal, piece.distance});
    } else {
      // Crosses the plane: the near side first, then the far side entered through the plane.
      const double t = std::clamp(piece.from + (piece.to - piece.from) * (d0 / (d0 - d1)), piece.from, piece.to);
      const bool nearFront = d0 >= 0.0;
      const Vec3 normal = nearFront ? plane.normal : -plane.normal;
      const double distance = nearFront ? plane.distance : -plane.distance;
      stack.push(Piece{nearFront ? node.back : node.front, t, piece.to, true, normal, distance});
      stack.push(Piece{nearFront ? node.front : node.back, piece.from, t, piece.entered, piece.normal, piece.distance});
    }
  }
  if (result.allSolid) {
    result.fraction = 0.0;
    result.hitFraction = 0.0;
  }
  finish(result, start, end, scale);
  return result;
}

}  // namespace

TraceResult traceLine(const Tree& tree, const Vec3& start, const Vec3& end, uint32_t mask) {
  const double scale = traceScale({start, end});
  if (scale == 1.0) return traceLineScaled(tree, start, end, mask, 1.0);
  TraceResult result = traceLineScaled(tree, start * scale, end * scale, mask, scale);
  result.end = result.fraction == 1.0 ? end : result.end * (1.0 / scale);
  return result;
}

BoxHulls buildBoxHulls(const Tree& tree) {
  BoxHulls hulls;
  const size_t leaves = tree.leaves.size();
  hulls.first.assign(leaves + 1, 0);
  if (leaves == 0) return hulls;
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  auto add = [&](const Vec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  };
  for (const Vec3& p : tree.vertices) add(p);
  for (const Vec3& p : tree.outlineVertices) add(p);
  if (!(lo.x <= hi.x)) lo = {}, hi = {1, 1, 1};
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1.0});
  const double scale = std::max(
      {std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x), std::abs(hi.y), std::abs(hi.z), extent});
  const double cellEpsilon = scale * 1e-12, tolerance = scale * 1e-9;
  // The cutting box: the geometry's bounds with a margin of the whole extent, so no point of
  // the geometry lies within a quarter of the margin of it.
  const double margin = extent;
  const Vec3 boxLo = lo - Vec3{margin, margin, margin}, boxHi = hi + Vec3{margin, margin, margin};
  const double near = margin * 0.25;
  auto artificial = [&](const Vec3& p) {
    return p.x - boxLo.x <= near || boxHi.x - p.x <= near || p.y - boxLo.y <= near || boxHi.y - p.y <= near ||
           p.z - boxLo.z <= near || boxHi.z - p.z <= near;
  };
  // Subtree sizes (nodes are in pre-order: children after their parent): the walk carries one
  // cell down each node's heavier child (a CellCutter, geom/convex_cell.h) and sets the other
  // child's part aside, so that a chain of N nodes (a convex brush of N faces) costs about
  // N log N and at most log2(nodes) parts wait at a time.
  const size_t nodes = tree.nodes.size();
  std::vector<uint32_t> size(nodes, 1);
  for (size_t i = nodes; i-- > 0;) {
    for (const uint32_t c : {tree.nodes[i].back, tree.nodes[i].front}) {
      if (!isLeaf(c) && c > i && c < nodes) size[i] += size[c];
    }
  }
  auto weight = [&](uint32_t child) { return isLeaf(child) || child >= nodes ? 0u : size[child]; };
  std::vector<std::vector<Plane>> perLeaf(leaves);
  auto leafBevels = [&](uint32_t child, const ConvexCell& cell) {
    const uint32_t leaf = leafIndex(child);
    if (leaf >= leaves || tree.leaves[leaf].contents == uint32_t(Contents::Empty) || cell.empty()) return;
    size_t vertices = 0;
    for (const std::vector<Vec3>& face : cell.faces) vertices += face.size();
    if (vertices > kIndexedBevelVertices)
      addBevelsIndexed(cell, tolerance, artificial, perLeaf[leaf]);
    else
      addBevels(cell, tolerance, artificial, perLeaf[leaf]);
  };
  uint64_t work = 0;  // face vertices visited by the cuts: at most kMaxHullCutWork
  std::vector<std::pair<uint32_t, ConvexCell>> stack;
  stack.push_back({tree.rootChild(), boxCell(boxLo, boxHi)});
  while (!stack.empty()) {
    auto [child, cell] = std::move(stack.back());
    stack.pop_back();
    if (isLeaf(child)) {
      leafBevels(child, cell);
      continue;
    }
    CellCutter cutter(std::move(cell));
    while (!isLeaf(child) && child < nodes) {
      const Node& node = tree.nodes[child];
      const bool heavyFront = weight(node.front) > weight(node.back);
      // Past the work limit (a crafted tree) cells are no longer cut: the leaves not reached
      // yet get no bevels.
      if (work > kMaxHullCutWork) cutter = CellCutter(ConvexCell{});
      bool keptEmpty = false;
      ConvexCell light;
      if (!cutter.empty()) {
        const uint64_t before = cutter.work();
        light = cutter.cut(tree.planes[node.plane], cellEpsilon, heavyFront, keptEmpty);
        work += cutter.work() - before;
      }
      if (keptEmpty) cutter = CellCutter(ConvexCell{});  // the heavier side vanished
      const uint32_t lightChild = heavyFront ? node.back : node.front;
      if (isLeaf(lightChild))
        leafBevels(lightChild, light);
      else
        stack.push_back({lightChild, std::move(light)});
      child = heavyFront ? node.front : node.back;
    }
    if (isLeaf(child)) leafBevels(child, cutter.cell());
  }
  for (size_t k = 0; k < leaves; ++k) {
    hulls.first[k + 1] = hulls.first[k] + static_cast<uint32_t>(perLeaf[k].size());
    hulls.planes.insert(hulls.planes.end(), perLeaf[k].begin(), perLeaf[k].end());
  }
  return hulls;
}

namespace {

// Clips the piece [enter, leave] of the box's centre from `from` to `to` by the bevel planes of
// leaf `leaf`, each moved out by the box's half extents `half`: the entering plane replaces
// (normal, distance) and sets `entered`. False when the box misses the leaf's cell.
bool clipByBevels(const BoxHulls& hulls, uint32_t leaf, const Vec3& from, const Vec3& to, const Vec3& half,
                  double scale, double& enter, double& leave, bool& entered, Vec3& normal, double& distance) {
  for (uint32_t k = hulls.first[leaf]; k < hulls.first[leaf + 1]; ++k) {
    const Plane& bevel = hulls.planes[k];
    const Vec3& n = bevel.normal;
    const double moved =
        bevel.distance * scale + std::abs(n.x) * half.x + std::abs(n.y) * half.y + std::abs(n.z) * half.z;
    const double a = dot(n, from) - moved, b = dot(n, to - from);  // the centre's distance: a + b·t
    if (b == 0.0) {
      if (a > 0.0) return false;
    } else if (b < 0.0) {
      const double t = -a / b;
      if (t > enter) enter = t, entered = true, normal = n, distance = moved;
    } else {
      leave = std::min(leave, -a / b);
    }
    if (enter > leave) return false;
  }
  return true;
}

// A piece whose box crosses `node`'s plane (its centre's scaled distances d0 at the start and d1
// at the end, the box's reach r): the near side keeps it until the box has wholly crossed, the
// far side is entered where the box first touches the plane.
void pushCrossingPieces(const Piece& piece, const Node& node, const Plane& plane, double r, double d0, double d1,
                        double scale, PieceStack& stack) {
  const Vec3& n = plane.normal;
  // Where the centre's distance is +r and -r along the piece (clamped to it).
  auto whereDistance = [&](double value) {
    return std::clamp(piece.from + (piece.to - piece.from) * ((d0 - value) / (d0 - d1)), piece.from, piece.to);
  };
  const bool towardBack = d0 > d1;
  // The side the piece starts on keeps it until the box has wholly crossed; the other side
  // is entered where the box first touches the plane (unless it already straddles it).
  const double leaveNear = whereDistance(towardBack ? -r : r);
  const double enterFar = whereDistance(towardBack ? r : -r);
  const uint32_t nearChild = towardBack ? node.front : node.back, farChild = towardBack ? node.back : node.front;
  const bool straddlesAtStart = towardBack ? d0 < r : d0 > -r;
  Piece far{
      farChild, enterFar, piece.to, true, towardBack ? n : -n, (towardBack ? plane.distance : -plane.distance) * scale};
  if (straddlesAtStart && enterFar == piece.from) {
    far.entered = piece.entered;
    far.normal = piece.normal;
    far.distance = piece.distance;
  } else {
    // The plane the centre meets: the node's plane moved out by r toward the start.
    far.distance += r;
  }
  stack.push(far);
  stack.push(Piece{nearChild, piece.from, leaveNear, piece.entered, piece.normal, piece.distance});
}

// traceBox with its positions and sizes multiplied by `scale` (finish).
TraceResult traceBoxScaled(const Tree& tree, const BoxHulls& hulls, const Vec3& mins, const Vec3& maxs,
                           const Vec3& start, const Vec3& end, uint32_t mask, double scale) {
  // A box centred off the traced point: trace its centre instead.
  const Vec3 offset = mins * 0.5 + maxs * 0.5;
  const Vec3 half{std::abs(maxs.x * 0.5 - mins.x * 0.5), std::abs(maxs.y * 0.5 - mins.y * 0.5),
                  std::abs(maxs.z * 0.5 - mins.z * 0.5)};
  const Vec3 from = start + offset, to = end + offset;
  if (half.x == 0.0 && half.y == 0.0 && half.z == 0.0) {
    TraceResult line = traceLineScaled(tree, from, to, mask, scale);
    line.end = scale == 1.0           ? line.end - offset
               : line.fraction == 1.0 ? end * (1.0 / scale)
                                      : at(start, end, line.fraction) * (1.0 / scale);
    if (line.hit) line.distance -= dot(line.normal, offset) / scale;
    return line;
  }
  const bool bevels = hulls.leafCount() == tree.leaves.size();
  TraceResult result;
  bool anyOpen = false;
  double best = 2.0;
  uint32_t bestLeaf = 0, bestContents = 0;
  Vec3 bestNormal;
  double bestDistance = 0.0;
  PieceStack stack;
  stack.push(Piece{tree.rootChild(), 0.0, 1.0, false, {}, 0.0});
  while (!stack.empty()) {
    const Piece piece = stack.pop();
    if (piece.from >= best) continue;  // cannot improve on the hit found
    if (isLeaf(piece.child)) {
      const uint32_t contents = leafContents(tree, piece.child);
      if (!inMask(mask, contents)) {
        anyOpen = true;
        continue;
      }
      // The walk has clipped the piece by the leaf's path planes moved out by the box; its
      // bevel planes, moved out the same way, clip it to where the box really meets the cell.
      double enter = piece.from, leave = piece.to;
      bool entered = piece.entered;
      Vec3 normal = piece.normal;
      double distance = piece.distance;
      const uint32_t leaf = leafIndex(piece.child);
      const bool miss = bevels && leaf < hulls.leafCount() &&
                        !clipByBevels(hulls, leaf, from, to, half, scale, enter, leave, entered, normal, distance);
      if (miss || enter >= best) continue;
      if (!entered) {
        // The box overlaps this solid at the start: ignored, as Quake 3 does.
        if (!result.startSolid) result.contents = contents, result.leaf = leaf;
        result.startSolid = true;
        continue;
      }
      best = enter;
      bestLeaf = leaf;
      bestContents = contents;
      bestNormal = normal;
      bestDistance = distance;
      continue;
    }
    const Node& node = tree.nodes[piece.child];
    const Plane& plane = tree.planes[node.plane];
    const Vec3& n = plane.normal;
    const double r = std::abs(n.x) * half.x + std::abs(n.y) * half.y + std::abs(n.z) * half.z;
    const double d0 = scaledDistance(plane, at(from, to, piece.from), scale);
    const double d1 = scaledDistance(plane, at(from, to, piece.to), scale);
    if (d0 >= r && d1 >= r) {
      stack.push(Piece{node.front, piece.from, piece.to, piece.entered, piece.normal, piece.distance});
      continue;
    }
    if (d0 < -r && d1 < -r) {
      stack.push(Piece{node.back, piece.from, piece.to, piece.entered, piece.normal, piece.distance});
      continue;
    }
    if (d0 == d1) {  // parallel, the box straddling the plane all along
      stack.push(Piece{node.front, piece.from, piece.to, piece.entered, piece.normal, piece.distance});
      stack.push(Piece{node.back, piece.from, piece.to, piece.entered, piece.normal, piece.distance});
      continue;
    }
    pushCrossingPieces(piece, node, plane, r, d0, d1, scale, stack);
  }
  result.allSolid = result.startSolid && !anyOpen;
  if (result.allSolid) {
    result.fraction = 0.0;
    result.hitFraction = 0.0;
  } else if (best <= 1.0) {
    result.hit = true;
    result.hitFraction = best;
    result.leaf = bestLeaf;
    result.contents = bestContents;
    result.normal = bestNormal;
    result.distance = bestDistance;
  }
  finish(result, from, to, scale);
  const Vec3 centreEnd = result.end;  // scaled
  // The traced point's end. Scaled, from its own start and end: through the centre, an offset
  // of 1e307 would leave nothing of a coordinate of 64.
  result.end = scale == 1.0             ? centreEnd - offset
               : result.fraction == 1.0 ? end * (1.0 / scale)
                                        : at(start, end, result.fraction) * (1.0 / scale);
  if (result.hit) {
    // Report the solid's own plane (the node's), not the one moved out by r that the centre met.
    const Vec3& nn = result.normal;
    const double r = std::abs(nn.x) * half.x + std::abs(nn.y) * half.y + std::abs(nn.z) * half.z;
    result.distance = (result.distance - r) / scale;
  }
  if (!result.hit && !result.allSolid) {
    // Where the centre ends.
    uint32_t child = tree.rootChild();
    while (!isLeaf(child)) {
      const Node& node = tree.nodes[child];
      child = scaledDistance(tree.planes[node.plane], centreEnd, scale) >= 0.0 ? node.front : node.back;
    }
    result.contents = leafContents(tree, child);
    result.leaf = leafIndex(child);
  }
  return result;
}

}  // namespace

TraceResult traceBox(const Tree& tree, const BoxHulls& hulls, const Vec3& mins, const Vec3& maxs, const Vec3& start,
                     const Vec3& end, uint32_t mask) {
  const double scale = traceScale({mins, maxs, start, end});
  if (scale == 1.0) return traceBoxScaled(tree, hulls, mins, maxs, start, end, mask, 1.0);
  return traceBoxScaled(tree, hulls, mins * scale, maxs * scale, start * scale, end * scale, mask, scale);
}

}  // namespace gbsp
