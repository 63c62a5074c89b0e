// Point and trace queries (lib/gbsp/query/query.h): walks with explicit stacks, so chains of any
// depth are fine, and no allocation beyond the stack's.
#include "gbsp/query/query.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <type_traits>
#include <vector>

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

void finish(TraceResult& result, const Vec3& start, const Vec3& end) {
  if (result.hit) {
    // Pull back so the end lies kTraceEpsilon in front of the plane (Quake's DIST_EPSILON).
    const double change = std::abs(dot(result.normal, end - start));
    const double back = change > 0.0 ? kTraceEpsilon / change : 0.0;
    result.fraction = std::clamp(result.hitFraction - back, 0.0, 1.0);
  }
  result.end = result.fraction == 1.0 ? end : at(start, end, result.fraction);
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

TraceResult traceLine(const Tree& tree, const Vec3& start, const Vec3& end, uint32_t mask) {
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
        finish(result, start, end);
        return result;
      }
      if (!solid) result.allSolid = false;
      previousSolid = solid;
      continue;
    }
    const Node& node = tree.nodes[piece.child];
    const Plane& plane = tree.planes[node.plane];
    const double d0 = plane.signedDistance(at(start, end, piece.from));
    const double d1 = plane.signedDistance(at(start, end, piece.to));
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
  finish(result, start, end);
  return result;
}

TraceResult traceBox(const Tree& tree, const Vec3& mins, const Vec3& maxs, const Vec3& start, const Vec3& end,
                     uint32_t mask) {
  // A box centred off the traced point: trace its centre instead.
  const Vec3 offset = (mins + maxs) * 0.5;
  const Vec3 half{std::abs(maxs.x - mins.x) * 0.5, std::abs(maxs.y - mins.y) * 0.5, std::abs(maxs.z - mins.z) * 0.5};
  const Vec3 from = start + offset, to = end + offset;
  if (half.x == 0.0 && half.y == 0.0 && half.z == 0.0) {
    TraceResult line = traceLine(tree, from, to, mask);
    line.end = line.end - offset;
    if (line.hit) line.distance -= dot(line.normal, offset);
    return line;
  }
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
      if (!piece.entered) {
        // The box overlaps this solid at the start: ignored, as Quake 3 does.
        if (!result.startSolid) result.contents = contents, result.leaf = leafIndex(piece.child);
        result.startSolid = true;
        continue;
      }
      if (piece.from < best) {
        best = piece.from;
        bestLeaf = leafIndex(piece.child);
        bestContents = contents;
        bestNormal = piece.normal;
        bestDistance = piece.distance;
      }
      continue;
    }
    const Node& node = tree.nodes[piece.child];
    const Plane& plane = tree.planes[node.plane];
    const Vec3& n = plane.normal;
    const double r = std::abs(n.x) * half.x + std::abs(n.y) * half.y + std::abs(n.z) * half.z;
    const double d0 = plane.signedDistance(at(from, to, piece.from));
    const double d1 = plane.signedDistance(at(from, to, piece.to));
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
    Piece far{farChild, enterFar, piece.to, true, towardBack ? n : -n, towardBack ? plane.distance : -plane.distance};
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
  finish(result, from, to);
  result.end = result.end - offset;
  if (result.hit) {
    // Report the solid's own plane (the node's), not the one moved out by r that the centre met.
    const Vec3& nn = result.normal;
    const double r = std::abs(nn.x) * half.x + std::abs(nn.y) * half.y + std::abs(nn.z) * half.z;
    result.distance = result.distance - r;
  }
  if (!result.hit && !result.allSolid) {
    const PointContents atEnd = pointContents(tree, result.end + offset);  // where the centre ends
    result.contents = atEnd.contents;
    result.leaf = atEnd.leaf;
  }
  return result;
}

}  // namespace gbsp
