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
// A brush is a solid of its contents when it is closed. A convex one (at least four faces,
// every outline vertex within 4·epsilon (plus 1e-12 of the map's extent) behind every face
// plane of the brush, its face area vectors summing to zero within 1e-6 of their total) takes
// the face-plane test: inside when behind every face plane. Any other brush is tested as a
// mesh: its outline vertices welded within the same tolerance (each to the first vertex met
// within it), the edges that find no partner split at the vertices lying on them within that
// tolerance (T-junctions), and then closed when every directed edge is met by exactly one
// running the other way; an outward closed mesh (its volume above tolerance × half its area)
// is a solid, inside where the mesh winds around the point at least once (a ray's signed
// crossings). An open mesh, an inward one (negative volume: `invertedBrushes`) or a flat one
// is a surface only: it gives no leaf its contents. Where several solid brushes hold a cell,
// the strongest contents wins (contentsStrength, lib/gbsp/model/contents.h); where none does,
// the leaf is empty.
#pragma once

#include <cstdint>

#include "gbsp/bsp/tree.h"

namespace gbsp {

struct LeafContentsReport {
  uint32_t leaves = 0;
  uint32_t solidBrushes = 0;      // closed brushes with contents other than empty
  uint32_t meshBrushes = 0;       // of those, the non-convex ones (the mesh inside test)
  uint32_t surfaceBrushes = 0;    // brushes that are not closed outward solids (see above)
  uint32_t invertedBrushes = 0;   // of those, closed meshes facing inward
  uint32_t degenerateLeaves = 0;  // cells that vanished when clipped (thinner than rounding): the
                                  // point of the parent cell decided them
};

// Sets Tree::leaves[i].contents for every leaf. The leaves must be numbered (attachLeaves;
// buildTree and decodeGbsp do it). Deterministic: the same contents and counts for every
// thread count (`threads`, 0: all cores; large subtrees are walked in parallel); never throws
// for a tree whose indices are valid.
LeafContentsReport assignLeafContents(Tree& tree, uint32_t threads = 0);

}  // namespace gbsp
