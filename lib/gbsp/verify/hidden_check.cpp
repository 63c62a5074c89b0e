#include "gbsp/verify/hidden_check.h"

#include <cfloat>
#include <cmath>
#include <utility>

#include "gbsp/model/contents.h"
#include "gbsp/verify/exact.h"

namespace gbsp::verify_hidden {

namespace {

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

bool seeThrough(const Leaf& leaf) { return !leaf.outside && !contentsOpaque(static_cast<Contents>(leaf.contents)); }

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
    ++out.hidden.tested;
    const Node& node = tree.nodes[f.node];
    if (node.plane >= tree.planes.size()) continue;
    const Vec3 facing = hidden.opposite ? -tree.planes[node.plane].normal : tree.planes[node.plane].normal;
    stack.clear();
    std::vector<Vec3> points;
    for (uint32_t k = 0; k < f.vertexCount; ++k) points.push_back(tree.vertices[f.firstVertex + k].position);
    stack.push_back({hidden.opposite ? node.back : node.front, std::move(points)});
    bool seen = false;
    uint32_t seenLeaf = 0;
    while (!stack.empty() && !seen) {
      Item item = std::move(stack.back());
      stack.pop_back();
      if (isLeaf(item.child)) {
        const uint32_t leaf = leafIndex(item.child);
        if (leaf >= tree.leaves.size() || seeThrough(tree.leaves[leaf])) {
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
    ++out.hidden.violations;
    Violation v;
    v.kind = ViolationKind::HiddenVisible;
    v.node = f.node;
    v.fragment = static_cast<uint32_t>(h);
    v.sourcePolygon = f.sourcePolygon < tree.sourcePolygons.size() ? f.sourcePolygon : kNoIndex;
    v.detail = "hidden fragment " + std::to_string(h) + " faces " +
               (seenLeaf == kNoIndex
                    ? std::string("a broken child link")
                    : "leaf " + std::to_string(seenLeaf) + ", which can be seen into (neither opaque nor outside)");
    out.violations.push_back(std::move(v));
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
