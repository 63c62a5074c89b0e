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

}  // namespace gbsp
