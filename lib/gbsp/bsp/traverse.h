// Drawing orders from the tree: the seed's RenderSimpleBSPTree, iterative.
#pragma once

#include <cstdint>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

enum class DrawOrder : uint8_t { BackToFront, FrontToBack };

// Appends to `out` the fragment indices in drawing order for an eye at `eye`. Back to
// front: at each node with the eye in front of the plane, the back subtree, then the node's
// fragments, then the front subtree; with the eye behind (or on) the plane, the reverse.
// Within a node, the fragments facing away from the eye come first. Uses an explicit stack
// (`scratch`, reused between calls), so chains as deep as the polygon count are fine.
void drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch);

std::vector<uint32_t> drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order = DrawOrder::BackToFront);

// A tree prepared for repeated drawing orders: its nodes renumbered in pre-order (every child
// after its parent) with the plane inline and the fragment count of each subtree. An order is
// then two branch-free sweeps instead of a walk: one over the nodes in array order, where
// each node's side of the eye fixes where its subtree's fragments start in the output, and
// one over the fragments, each written to its place. Neither sweep waits on a data-dependent
// branch, and both read memory front to back.
struct DrawNode {
  Plane plane;
  uint32_t back = 0;  // child index, or the node count for none
  uint32_t front = 0;
  uint32_t backTotal = 0;   // fragments in the back subtree
  uint32_t frontTotal = 0;  // fragments in the front subtree
  uint32_t count = 0;       // the node's own fragments
};

// One fragment at its node: where it goes among the node's fragments in each of the two
// orders (stored order, or the opposite-facing ones first).
struct DrawSlot {
  uint32_t node = 0;
  uint32_t fragment = 0;
  uint32_t rankStored = 0;
  uint32_t rankOppositeFirst = 0;
};

struct DrawTree {
  std::vector<DrawNode> nodes;  // pre-order
  std::vector<DrawSlot> slots;  // by node, in the node's stored fragment order
  uint32_t fragmentCount = 0;   // fragments reachable from the root
};

// Throws std::length_error for a tree with 2^31 fragments or more.
DrawTree makeDrawTree(const Tree& tree);

// The same order as drawOrder on the tree it was made from. `scratch` holds one entry per node.
void drawOrder(const DrawTree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch);

}  // namespace gbsp
