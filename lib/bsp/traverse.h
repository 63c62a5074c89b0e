// Drawing orders from the tree: the seed's RenderSimpleBSPTree, iterative.
#pragma once

#include <cstdint>
#include <vector>

#include "bsp/tree.h"
#include "geom/vec.h"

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

// A compact copy of a tree's nodes for repeated drawing: one 56-byte record per node in the
// tree's pre-order with the plane inline (no lookup into the plane table), so a full walk
// reads the node array front to back with few jumps.
struct DrawNode {
  Plane plane;
  uint32_t back = kNoNode;
  uint32_t front = kNoNode;
  uint32_t firstFragment = 0;
  uint32_t sameCount = 0;
  uint32_t oppositeCount = 0;
};

struct DrawTree {
  std::vector<DrawNode> nodes;
  uint32_t fragmentCount = 0;
};

DrawTree makeDrawTree(const Tree& tree);

// The same order as drawOrder on the tree it was made from.
void drawOrder(const DrawTree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch);

}  // namespace gbsp
