// Leaf contents: what fills each leaf cell of a built tree (lib/gbsp/bsp/tree.h), from the brushes
// the tree stores. docs/queries.md describes the rule; lib/gbsp/verify checks it independently.
//
// In an autopartition every brush face is a splitter wherever its fragments land, so no brush
// surface crosses the interior of a leaf cell: a cell is wholly inside or wholly outside each
// closed brush, and one point strictly inside the cell decides it. The point is the mean of
// the vertices of the cell (a box 1% larger than the map, clipped top-down by the node planes
// on the leaf's root path). Against a brush face whose plane lies on that path, the side is
// taken from the path (exact); against any other face plane, from the point.
//
// A brush is a solid of its contents when it is closed and convex: at least four faces, every
// outline vertex within the tree's epsilon behind every face plane of the brush, and its face
// area vectors summing to zero (within 1e-6 of their total). Any other brush (an open mesh, a
// non-convex one) is a surface only: it gives no leaf its contents. Where several solid brushes
// hold a cell, the strongest contents wins (contentsStrength, lib/gbsp/model/contents.h); where none
// does, the leaf is empty.
#pragma once

#include <cstdint>

#include "gbsp/bsp/tree.h"

namespace gbsp {

struct LeafContentsReport {
  uint32_t leaves = 0;
  uint32_t solidBrushes = 0;      // closed convex brushes with contents other than empty
  uint32_t surfaceBrushes = 0;    // brushes that are not closed and convex: no solid (see above)
  uint32_t degenerateLeaves = 0;  // cells that vanished when clipped (thinner than rounding): the
                                  // point of the parent cell decided them
};

// Sets Tree::leaves[i].contents for every leaf. The leaves must be numbered (attachLeaves;
// buildTree and decodeGbsp do it). Deterministic; single-threaded; never throws for a tree
// whose indices are valid.
LeafContentsReport assignLeafContents(Tree& tree);

}  // namespace gbsp
