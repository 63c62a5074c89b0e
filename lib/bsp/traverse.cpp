// Drawing orders from the tree: the seed's RenderSimpleBSPTree as an iterative in-order walk,
// on the tree itself or on its compact copy (DrawTree).
#include "bsp/traverse.h"

namespace gbsp {

namespace {
// A stack entry is a node index; the high bit records that the eye is in front of its plane.
constexpr uint32_t kEyeInFront = 0x80000000u;

// In-order walk with one stack entry per node: go down the far side pushing nodes, then pop a
// node, emit its fragments and continue with its near side. `planeOf(node)` gives a node's
// plane. The output is sized once and written through a pointer.
template <typename NodeT, typename PlaneOf>
void walk(const NodeT* nodes, size_t nodeCount, size_t fragmentCount, PlaneOf planeOf, const Vec3& eye,
          DrawOrder order, std::vector<uint32_t>& out, std::vector<uint32_t>& scratch) {
  if (nodeCount == 0) return;
  const bool backToFront = order == DrawOrder::BackToFront;
  const size_t base = out.size();
  out.resize(base + fragmentCount);
  uint32_t* write = out.data() + base;
  scratch.clear();
  uint32_t current = 0;
  for (;;) {
    while (current != kNoNode) {
      const NodeT& node = nodes[current];
      const bool eyeInFront = planeOf(node).signedDistance(eye) > 0.0;
      scratch.push_back(current | (eyeInFront ? kEyeInFront : 0u));
      // Far side first: the back subtree when the eye is in front (back to front).
      current = (eyeInFront == backToFront) ? node.back : node.front;
    }
    if (scratch.empty()) break;
    const uint32_t entry = scratch.back();
    scratch.pop_back();
    const bool eyeInFront = (entry & kEyeInFront) != 0;
    const NodeT& node = nodes[entry & ~kEyeInFront];
    // Fragments facing away from the eye are drawn first (back to front).
    const uint32_t sameBegin = node.firstFragment, sameEnd = sameBegin + node.sameCount;
    const uint32_t oppositeEnd = sameEnd + node.oppositeCount;
    if (size_t(oppositeEnd - sameBegin) > size_t(out.data() + out.size() - write)) {
      // More fragments than the tree holds: only a tree whose nodes share fragments.
      const size_t written = static_cast<size_t>(write - out.data());
      out.resize(written + (oppositeEnd - sameBegin));
      write = out.data() + written;
    }
    if (eyeInFront != backToFront) {
      for (uint32_t f = sameBegin; f < oppositeEnd; ++f) *write++ = f;
    } else {
      for (uint32_t f = sameEnd; f < oppositeEnd; ++f) *write++ = f;
      for (uint32_t f = sameBegin; f < sameEnd; ++f) *write++ = f;
    }
    current = (eyeInFront == backToFront) ? node.front : node.back;
  }
  // Fragments of nodes the walk cannot reach (none in a tree this library built) are left out.
  out.resize(static_cast<size_t>(write - out.data()));
}

}  // namespace

void drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch) {
  const Plane* planes = tree.planes.data();
  walk(tree.nodes.data(), tree.nodes.size(), tree.fragments.size(), [planes](const Node& n) -> const Plane& {
    return planes[n.plane];
  }, eye, order, out, scratch);
}

DrawTree makeDrawTree(const Tree& tree) {
  DrawTree draw;
  draw.nodes.reserve(tree.nodes.size());
  for (const Node& node : tree.nodes) {
    draw.nodes.push_back(
        DrawNode{tree.planes[node.plane], node.back, node.front, node.firstFragment, node.sameCount, node.oppositeCount});
  }
  draw.fragmentCount = static_cast<uint32_t>(tree.fragments.size());
  return draw;
}

void drawOrder(const DrawTree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch) {
  walk(tree.nodes.data(), tree.nodes.size(), tree.fragmentCount, [](const DrawNode& n) -> const Plane& {
    return n.plane;
  }, eye, order, out, scratch);
}

std::vector<uint32_t> drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order) {
  std::vector<uint32_t> out, scratch;
  out.reserve(tree.fragments.size());
  drawOrder(tree, eye, order, out, scratch);
  return out;
}

}  // namespace gbsp
