// Drawing orders: the seed's RenderSimpleBSPTree as an iterative in-order walk of the tree
// itself, and as two sweeps over its compact copy (DrawTree).
#include "gbsp/bsp/traverse.h"

#include <stdexcept>

namespace gbsp {

namespace {
// A stack entry is a node index; the high bit records that the node's back subtree is the far
// one (drawn first): the eye is in front of the plane for a back-to-front order, behind it
// for front to back.
constexpr uint32_t kFarIsBack = 0x80000000u;

// Indices written past the output's end by the fixed-width range writes below.
constexpr size_t kSlack = 8;

// `a` when `pick` is false, `b` when true, without a branch: which side the eye is on is
// close to random from node to node, and a mispredicted branch costs more than a node's work.
inline uint32_t select(bool pick, uint32_t a, uint32_t b) { return a ^ ((a ^ b) & (0u - uint32_t(pick))); }

// Writes first, first+1, ..., first+count-1 at `write`. Short ranges (nearly all: a node
// holds one or two fragments) are one fixed-width store of kSlack values, so the loop's trip
// count is never predicted; the caller keeps kSlack free entries beyond the range.
inline uint32_t* writeRange(uint32_t* write, uint32_t first, uint32_t count) {
  if (count <= kSlack) {
    for (uint32_t k = 0; k < kSlack; ++k) write[k] = first + k;
    return write + count;
  }
  for (uint32_t k = 0; k < count; ++k) write[k] = first + k;
  return write + count;
}

}  // namespace

// In-order walk with one stack entry per node: go down the far side pushing nodes, then pop a
// node, emit its fragments and continue with its near side. Branches, not selects, choose the
// next node: its address then comes from prediction, and the walk does not wait for the
// node's plane test before loading it. The output is sized once (plus slack) and written
// through a pointer; the stack is `scratch`, sized once to the deepest possible chain.
void drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch) {
  if (tree.nodes.empty()) return;
  const bool backToFront = order == DrawOrder::BackToFront;
  const size_t base = out.size();
  out.resize(base + tree.fragments.size() + kSlack);
  uint32_t* write = out.data() + base;
  uint32_t* limit = out.data() + out.size() - kSlack;
  if (scratch.size() < tree.nodes.size() + 1) scratch.resize(tree.nodes.size() + 1);
  uint32_t* const stack = scratch.data();
  uint32_t* top = stack;
  uint32_t current = 0;
  for (;;) {
    while (!isLeaf(current)) {
      const Node& node = tree.nodes[current];
      // farIsBack: the back subtree is drawn first (the eye in front, back to front).
      const bool farIsBack = (tree.planes[node.plane].signedDistance(eye) > 0.0) == backToFront;
      *top++ = current | (farIsBack ? kFarIsBack : 0u);
      current = farIsBack ? node.back : node.front;
    }
    if (top == stack) break;
    const uint32_t entry = *--top;
    const bool farIsBack = (entry & kFarIsBack) != 0;
    const Node& node = tree.nodes[entry & ~kFarIsBack];
    // Fragments facing away from the eye are drawn first (back to front): all of them in
    // stored order, or the opposite-facing ones and then the same-facing ones.
    const uint32_t first = node.firstFragment, same = node.sameCount, opposite = node.oppositeCount;
    if (size_t(same) + opposite > size_t(limit - write)) {
      // More fragments than the tree holds: only a tree whose nodes share fragments.
      const size_t written = static_cast<size_t>(write - out.data());
      out.resize(written + size_t(same) + opposite + kSlack);
      write = out.data() + written;
      limit = out.data() + out.size() - kSlack;
    }
    write = writeRange(write, select(farIsBack, first, first + same), select(farIsBack, same + opposite, opposite));
    write = writeRange(write, first, select(farIsBack, 0u, same));
    current = farIsBack ? node.front : node.back;
  }
  // Fragments of nodes the walk cannot reach (none in a tree this library built) are left out.
  out.resize(static_cast<size_t>(write - out.data()));
}

DrawTree makeDrawTree(const Tree& tree) {
  DrawTree draw;
  if (tree.nodes.empty()) return draw;
  // Pre-order from the root, back subtree first (the order a built tree already has).
  std::vector<uint32_t> sourceOf;  // new index -> tree node
  sourceOf.reserve(tree.nodes.size());
  struct Pending {
    uint32_t node;
    uint32_t parent;  // new index of the parent, or kNoNode
    bool front;
  };
  std::vector<Pending> stack{{0, kNoNode, false}};
  draw.nodes.reserve(tree.nodes.size());
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    const uint32_t index = static_cast<uint32_t>(draw.nodes.size());
    if (p.parent != kNoNode) (p.front ? draw.nodes[p.parent].front : draw.nodes[p.parent].back) = index;
    const Node& node = tree.nodes[p.node];
    DrawNode d;
    d.plane = tree.planes[node.plane];
    d.count = node.fragmentCount();
    d.back = d.front = kNoNode;
    draw.nodes.push_back(d);
    sourceOf.push_back(p.node);
    if (!isLeaf(node.front)) stack.push_back({node.front, index, true});
    if (!isLeaf(node.back)) stack.push_back({node.back, index, false});
  }
  const uint32_t none = static_cast<uint32_t>(draw.nodes.size());
  // Subtree totals, children before parents; "none" becomes the node count (a spare slot of
  // the sweep's position array).
  uint64_t total = 0;
  for (size_t i = draw.nodes.size(); i-- > 0;) {
    DrawNode& d = draw.nodes[i];
    auto subtree = [&](uint32_t child) -> uint64_t {
      if (child == kNoNode) return 0;
      const DrawNode& c = draw.nodes[child];
      return uint64_t(c.count) + c.backTotal + c.frontTotal;
    };
    const uint64_t back = subtree(d.back), front = subtree(d.front);
    total = back + front + d.count;
    if (total >= (uint64_t(1) << 31)) throw std::length_error("draw tree: 2^31 fragments or more");
    d.backTotal = static_cast<uint32_t>(back);
    d.frontTotal = static_cast<uint32_t>(front);
  }
  for (DrawNode& d : draw.nodes) {
    if (d.back == kNoNode) d.back = none;
    if (d.front == kNoNode) d.front = none;
  }
  draw.fragmentCount = static_cast<uint32_t>(total);
  draw.slots.reserve(draw.fragmentCount);
  for (uint32_t i = 0; i < draw.nodes.size(); ++i) {
    const Node& node = tree.nodes[sourceOf[i]];
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      const uint32_t oppositeFirst = k < node.sameCount ? node.oppositeCount + k : k - node.sameCount;
      draw.slots.push_back(DrawSlot{i, node.firstFragment + k, k, oppositeFirst});
    }
  }
  return draw;
}

void drawOrder(const DrawTree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch) {
  const size_t nodeCount = tree.nodes.size();
  if (nodeCount == 0) return;
  const bool backToFront = order == DrawOrder::BackToFront;
  // Sweep 1: position[i] is where node i's subtree starts in the output (set by its parent,
  // which comes earlier); it is replaced by where the node's own fragments start, with the
  // high bit set when they go opposite-facing first. Absent children write the spare entry.
  if (scratch.size() < nodeCount + 1) scratch.resize(nodeCount + 1);
  uint32_t* const position = scratch.data();
  position[0] = 0;
  const DrawNode* nodes = tree.nodes.data();
  for (size_t i = 0; i < nodeCount; ++i) {
    const DrawNode& node = nodes[i];
    const bool farIsBack = (node.plane.signedDistance(eye) > 0.0) == backToFront;
    const uint32_t start = position[i];
    const uint32_t own = start + select(farIsBack, node.frontTotal, node.backTotal);
    position[select(farIsBack, node.front, node.back)] = start;
    position[select(farIsBack, node.back, node.front)] = own + node.count;
    position[i] = own | (farIsBack ? kFarIsBack : 0u);
  }
  // Sweep 2: every fragment to its place.
  const size_t base = out.size();
  out.resize(base + tree.fragmentCount);
  uint32_t* const write = out.data() + base;
  for (const DrawSlot& slot : tree.slots) {
    const uint32_t entry = position[slot.node];
    const uint32_t rank = select((entry & kFarIsBack) != 0, slot.rankStored, slot.rankOppositeFirst);
    write[(entry & ~kFarIsBack) + rank] = slot.fragment;
  }
}

std::vector<uint32_t> drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order) {
  std::vector<uint32_t> out, scratch;
  out.reserve(tree.fragments.size());
  drawOrder(tree, eye, order, out, scratch);
  return out;
}

}  // namespace gbsp
