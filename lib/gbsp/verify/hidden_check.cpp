#include "gbsp/verify/hidden_check.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <span>
#include <string>
#include <utility>

#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/verify/clip2d.h"
#include "gbsp/verify/exact.h"

namespace gbsp::verify_hidden {

namespace {

using verify_clip::intersectionTwiceArea;
using verify_clip::Point2;
using verify_clip::twiceArea2;

// The side of p with the tree's tolerance: a float filter with a rounding bound, then the
// exact classification where the filter cannot decide.
Side sideOf(const Plane& plane, const Vec3& p, double epsilon, uint64_t& exactEvaluations) {
  const Vec3& n = plane.normal;
  const double d = n.x * p.x + n.y * p.y + n.z * p.z - plane.distance;
  const double bound =
      8.0 * DBL_EPSILON *
      (std::abs(n.x * p.x) + std::abs(n.y * p.y) + std::abs(n.z * p.z) + std::abs(plane.distance) + epsilon);
  if (d - epsilon > bound) return Side::Front;
  if (d + epsilon < -bound) return Side::Back;
  if (std::abs(d) < epsilon - bound) return Side::On;
  ++exactEvaluations;
  return exact::classify(n, plane.distance, p, epsilon).side;
}

// A liquid's rank in the Quake order (lava over slime over water), 0 for the rest. Written
// out here rather than taken from the fill, so that the check is of the rule itself.
int liquidRank(uint32_t contents) {
  switch (static_cast<Contents>(contents)) {
    case Contents::Water:
      return 1;
    case Contents::Slime:
      return 2;
    case Contents::Lava:
      return 3;
    default:
      return 0;
  }
}

// Whether a hidden fragment of a brush of `own` contents sees into `leaf`: not when the leaf
// is outside; into a leaf of its own contents when the brush keeps those faces
// (BrushRecord::noClipFaces); not into an opaque leaf; and a liquid's fragment not into the
// same or a stronger liquid (no face between touching brushes of one liquid, and where two
// liquids meet only the stronger one's).
bool seesInto(const Leaf& leaf, uint32_t own, bool noClipFaces) {
  if (leaf.outside) return false;
  if (noClipFaces && leaf.contents == own) return true;
  if (contentsOpaque(static_cast<Contents>(leaf.contents))) return false;
  const int ownRank = liquidRank(own), leafRank = liquidRank(leaf.contents);
  return !(ownRank > 0 && leafRank >= ownRank);
}

std::span<const Vec3> verticesOf(const Tree& tree, const Fragment& f) {
  if (f.vertexCount < 3 || uint64_t(f.firstVertex) + f.vertexCount > tree.vertices.size()) return {};
  return tree.positions(f);
}

// Whether every point of `inner` lies within epsilon inside the convex `outer`'s edge lines
// (in the plane whose normal is `n`; the lines through its corners).
bool within(std::span<const Vec3> inner, std::span<const Vec3> outer, const Vec3& n, double epsilon) {
  for (const Plane& line : verify_clip::outwardEdgeLines(verify_clip::cornersOf(outer, epsilon), n)) {
    for (const Vec3& v : inner) {
      if (line.signedDistance(v) > epsilon) return false;
    }
  }
  return true;
}

// A drawn fragment of the node part (`opposite`) of another polygon than `source` that holds
// `piece`, or kNoIndex.
uint32_t coveringFragment(const Tree& tree, const Fragment& piece, bool opposite, double epsilon) {
  const Node& node = tree.nodes[piece.node];
  const std::span<const Vec3> inner = verticesOf(tree, piece);
  if (inner.empty()) return kNoIndex;
  const uint64_t begin = uint64_t(node.firstFragment) + (opposite ? node.sameCount : 0);
  const uint64_t end = begin + (opposite ? node.oppositeCount : node.sameCount);
  for (uint64_t f = begin; f < end && f < tree.fragments.size(); ++f) {
    const Fragment& drawn = tree.fragments[f];
    if (drawn.sourcePolygon == piece.sourcePolygon) continue;
    const std::span<const Vec3> outer = verticesOf(tree, drawn);
    if (!outer.empty() && within(inner, outer, tree.planes[node.plane].normal, epsilon))
      return static_cast<uint32_t>(f);
  }
  return kNoIndex;
}

}  // namespace

void checkHidden(const Tree& tree, double epsilon, Output& out) {
  struct Item {
    uint32_t child;
    std::vector<Vec3> points;
  };
  std::vector<Item> stack;
  std::vector<Side> sides;
  for (size_t h = 0; h < tree.hiddenFragments.size(); ++h) {
    const HiddenFragment& hidden = tree.hiddenFragments[h];
    const Fragment& f = hidden.fragment;
    if (f.node >= tree.nodes.size() || f.vertexCount < 3 ||
        uint64_t(f.firstVertex) + f.vertexCount > tree.vertices.size())
      continue;
    // A fragment of a brush that is never drawn (clip, trigger, ...) is out of the draw order
    // by its contents, whatever it faces.
    uint32_t ownContents = uint32_t(Contents::Empty);
    bool noClipFaces = false;
    if (f.sourcePolygon < tree.sourcePolygons.size()) {
      const uint32_t brush = tree.sourcePolygons[f.sourcePolygon].brush;
      if (brush < tree.brushes.size() && contentsNeverDrawn(static_cast<Contents>(tree.brushes[brush].contents))) {
        ++out.neverDrawn;
        continue;
      }
      if (brush < tree.brushes.size()) {
        ownContents = tree.brushes[brush].contents;
        noClipFaces = tree.brushes[brush].noClipFaces;
      }
    }
    ++out.hidden.tested;
    const Node& node = tree.nodes[f.node];
    if (node.plane >= tree.planes.size()) continue;
    const Vec3 facing = hidden.opposite ? -tree.planes[node.plane].normal : tree.planes[node.plane].normal;
    stack.clear();
    std::vector<Vec3> points;
    for (uint32_t k = 0; k < f.vertexCount; ++k) points.push_back(tree.vertices[f.firstVertex + k]);
    stack.push_back({hidden.opposite ? node.back : node.front, std::move(points)});
    bool seen = false;
    uint32_t seenLeaf = 0;
    while (!stack.empty() && !seen) {
      Item item = std::move(stack.back());
      stack.pop_back();
      if (isLeaf(item.child)) {
        const uint32_t leaf = leafIndex(item.child);
        if (leaf >= tree.leaves.size() || seesInto(tree.leaves[leaf], ownContents, noClipFaces)) {
          seen = true;
          seenLeaf = leaf;
        }
        continue;
      }
      if (item.child >= tree.nodes.size() || tree.nodes[item.child].plane >= tree.planes.size()) {
        seen = true;  // a broken link: nothing proves the fragment hidden
        seenLeaf = kNoIndex;
        continue;
      }
      const Node& at = tree.nodes[item.child];
      const Plane& plane = tree.planes[at.plane];
      sides.clear();
      bool anyFront = false, anyBack = false;
      for (const Vec3& p : item.points) {
        sides.push_back(sideOf(plane, p, epsilon, out.exactEvaluations));
        anyFront = anyFront || sides.back() == Side::Front;
        anyBack = anyBack || sides.back() == Side::Back;
      }
      if (!anyFront && !anyBack) {
        stack.push_back({dot(facing, plane.normal) >= 0.0 ? at.front : at.back, std::move(item.points)});
      } else if (!anyBack) {
        stack.push_back({at.front, std::move(item.points)});
      } else if (!anyFront) {
        stack.push_back({at.back, std::move(item.points)});
      } else {
        std::vector<Vec3> front, back;
        const size_t count = item.points.size();
        for (size_t k = 0; k < count; ++k) {
          const Vec3& a = item.points[k];
          const Vec3& b = item.points[(k + 1) % count];
          const Side sa = sides[k], sb = sides[(k + 1) % count];
          if (sa != Side::Back) front.push_back(a);
          if (sa != Side::Front) back.push_back(a);
          if ((sa == Side::Front && sb == Side::Back) || (sa == Side::Back && sb == Side::Front)) {
            const double da = plane.signedDistance(a), db = plane.signedDistance(b);
            const Vec3 cut = a + (b - a) * (da / (da - db));
            front.push_back(cut);
            back.push_back(cut);
          }
        }
        if (front.size() >= 3) stack.push_back({at.front, std::move(front)});
        if (back.size() >= 3) stack.push_back({at.back, std::move(back)});
      }
    }
    if (!seen) continue;
    // A piece covered by a drawn coplanar fragment of another polygon facing the same way
    // (a z-fighting overlap the fill resolved) may face what can be seen: the cover is drawn.
    if (seenLeaf != kNoIndex && coveringFragment(tree, f, hidden.opposite, epsilon) != kNoIndex) {
      ++out.covered;
      continue;
    }
    ++out.hidden.violations;
    Violation v;
    v.kind = ViolationKind::HiddenVisible;
    v.node = f.node;
    v.fragment = static_cast<uint32_t>(h);
    v.sourcePolygon = f.sourcePolygon < tree.sourcePolygons.size() ? f.sourcePolygon : kNoIndex;
    v.detail = "hidden fragment " + std::to_string(h) + " faces " +
               (seenLeaf == kNoIndex
                    ? std::string("a broken child link")
                    : "leaf " + std::to_string(seenLeaf) +
                          ", which it is seen from (neither opaque, outside, nor a liquid as strong as its own)");
    out.violations.push_back(std::move(v));
  }
}

void checkCoplanar(const Tree& tree, double epsilon, Output& out) {
  struct Piece {
    uint32_t fragment, source;
    std::vector<Point2> points;
    double lo[2], hi[2];
    double perimeter;
  };
  std::vector<Piece> pieces;
  for (uint32_t n = 0; n < tree.nodes.size(); ++n) {
    const Node& node = tree.nodes[n];
    if (node.plane >= tree.planes.size()) continue;
    const Vec3 normal = tree.planes[node.plane].normal;
    const double ax = std::abs(normal.x), ay = std::abs(normal.y), az = std::abs(normal.z);
    const int drop = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
    const int u = (drop + 1) % 3, v = (drop + 2) % 3;
    for (int part = 0; part < 2; ++part) {
      const uint64_t begin = uint64_t(node.firstFragment) + (part ? node.sameCount : 0);
      const uint64_t count = part ? node.oppositeCount : node.sameCount;
      if (count < 2 || begin + count > tree.fragments.size()) continue;
      pieces.clear();
      for (uint64_t f = begin; f < begin + count; ++f) {
        const std::span<const Vec3> vertices = verticesOf(tree, tree.fragments[f]);
        if (vertices.empty()) continue;
        Piece piece{static_cast<uint32_t>(f), tree.fragments[f].sourcePolygon, {},
                    {HUGE_VAL, HUGE_VAL},     {-HUGE_VAL, -HUGE_VAL},          0.0};
        for (const Vec3& p : verify_clip::cornersOf(vertices, epsilon)) {
          piece.points.push_back(Point2{p[u], p[v]});
        }
        for (size_t k = 0; k < vertices.size(); ++k) {
          const Vec3& p = vertices[k];
          piece.lo[0] = std::min(piece.lo[0], p[u]), piece.hi[0] = std::max(piece.hi[0], p[u]);
          piece.lo[1] = std::min(piece.lo[1], p[v]), piece.hi[1] = std::max(piece.hi[1], p[v]);
          const Vec3 d = vertices[(k + 1) % vertices.size()] - p;
          piece.perimeter += std::sqrt(dot(d, d));
        }
        if (twiceArea2(piece.points) < 0.0) std::reverse(piece.points.begin(), piece.points.end());
        pieces.push_back(std::move(piece));
      }
      for (size_t a = 0; a < pieces.size(); ++a) {
        for (size_t b = a + 1; b < pieces.size(); ++b) {
          if (pieces[a].source == pieces[b].source) continue;  // the per-polygon overlap check's
          if (pieces[b].lo[0] > pieces[a].hi[0] || pieces[a].lo[0] > pieces[b].hi[0] ||
              pieces[b].lo[1] > pieces[a].hi[1] || pieces[a].lo[1] > pieces[b].hi[1])
            continue;
          ++out.coplanar.tested;
          const double twice = intersectionTwiceArea(pieces[a].points, pieces[b].points);
          const double limit = 8.0 * epsilon * std::min(pieces[a].perimeter, pieces[b].perimeter) + 1e-9;
          if (!(twice > limit)) continue;
          ++out.coplanar.violations;
          Violation violation;
          violation.kind = ViolationKind::CoplanarOverlap;
          violation.node = n;
          violation.fragment = pieces[a].fragment;
          violation.otherFragment = pieces[b].fragment;
          violation.sourcePolygon = pieces[a].source;
          violation.value = 0.5 * twice;
          violation.limit = 0.5 * limit;
          violation.detail = "drawn fragments " + std::to_string(pieces[a].fragment) + " and " +
                             std::to_string(pieces[b].fragment) + " of different polygons overlap by " +
                             formatNumber(0.5 * twice) + " (projected area) in one plane, facing the same way";
          out.violations.push_back(std::move(violation));
        }
      }
    }
  }
}

Tree withHiddenFragments(const Tree& tree) {
  if (tree.hiddenFragments.empty()) return tree;
  Tree whole = tree;
  std::vector<std::vector<const HiddenFragment*>> byNode(tree.nodes.size());
  for (const HiddenFragment& h : tree.hiddenFragments) {
    if (h.fragment.node < tree.nodes.size()) byNode[h.fragment.node].push_back(&h);
  }
  whole.fragments.clear();
  whole.hiddenFragments.clear();
  for (size_t n = 0; n < tree.nodes.size(); ++n) {
    const Node& node = tree.nodes[n];
    Node& out = whole.nodes[n];
    out.firstFragment = static_cast<uint32_t>(whole.fragments.size());
    out.sameCount = out.oppositeCount = 0;
    for (int part = 0; part < 2; ++part) {
      const uint32_t begin = node.firstFragment + (part ? node.sameCount : 0);
      const uint32_t count = part ? node.oppositeCount : node.sameCount;
      for (uint32_t k = 0; k < count; ++k) {
        if (uint64_t(begin) + k >= tree.fragments.size()) break;
        whole.fragments.push_back(tree.fragments[begin + k]);
        ++(part ? out.oppositeCount : out.sameCount);
      }
      for (const HiddenFragment* h : byNode[n]) {
        if (h->opposite != (part == 1)) continue;
        whole.fragments.push_back(h->fragment);
        ++(part ? out.oppositeCount : out.sameCount);
      }
    }
  }
  return whole;
}

}  // namespace gbsp::verify_hidden
