// T-junction repair: neighbouring drawn fragments share their edges exactly.
//
// Where a corner of one drawn fragment lies in the middle of another's edge (a floor cut by a
// wall's plane meets the wall along an edge the wall has no corner on; the pieces of a face the
// fill cut and joined back), the two edges are not the same edge: a renderer rounds each to its
// own line on screen, and the pixels between are drawn by neither (a crack, sparkling as the
// view moves). The repair makes every such corner a vertex of the edge too, so each stretch of
// the shared line is one edge of both fragments, with the same two positions bit for bit.
//
// First, positions of one point reached by different roundings (the corners of two brushes
// computed from their own planes, a few ulps apart) become one: a drawn vertex whose position
// lies within a thousandth of epsilon of a lexicographically smaller drawn position takes that
// position (the smallest such, followed to the end of a chain). A fragment keeps its positions
// when a welded one would be more than 0.999 epsilon off its node's plane or on the wrong side
// of an ancestor's, or two of its corners would become one (counted).
//
// Then, for each drawn fragment and each of its edges A → B, every position of a drawn fragment's
// vertex (of the same tree) that
//   - lies within epsilon (the tree's ON tolerance) of the line through A and B,
//   - strictly between them (its projection on the line), and
//   - is not already a vertex of the fragment,
// is inserted into the edge, in order along it, at its own position (so the two fragments
// hold the same double triple); its normal and texture coordinates are interpolated along
// A → B at its parameter (from the lexicographically smaller endpoint, as the build's cuts do).
// A position near two edges of the fragment (beside a corner) goes to the nearer one only.
// Positions close to a corner but farther than the welding distance are inserted too: each
// neighbour then finds its own corner on the edge, and where a neighbour's corner lies a little
// beyond the fragment's, the fragment's corner goes into the neighbour's edge in turn.
//
// An inserted vertex must keep the fragment where the oracle requires it (lib/gbsp/verify):
// within half of epsilon of its node's plane, and not more than half of epsilon on the wrong
// side of any ancestor's plane; and the fragment's corners (polygonCorners, lib/gbsp/geom/
// polygon.h: the vertices not within epsilon of the segment between the corners beside them,
// the rule the oracle takes its edge lines by) must stay exactly its corners before, so that
// the inserted vertex is a point of an edge and no corner gives way to it (a neighbour's corner
// within epsilon of the fragment's outline but beside its corner, on input rounded to float32,
// could otherwise take that corner's place). A candidate failing either is left out and
// counted. The fragment stays convex and planar within epsilon, its area and its place in the
// draw order do not change, and hidden fragments are not touched.
//
// The positions are found through a hash grid (welding looks in it too): each position is
// listed in the cells its box of twice epsilon meets, and each edge walks the cells its segment passes through (3D
// DDA). The work is linear in the vertices and in the edges' lengths over the cell size (the
// mean edge length). Fragments are processed in parallel, each on its own; the result does
// not depend on the thread count.
#pragma once

#include <cstdint>

#include "gbsp/bsp/tree.h"

namespace gbsp {

struct TJunctionReport {
  uint32_t fragments = 0;           // drawn fragments looked at
  uint32_t fragmentsTouched = 0;    // drawn fragments that gained at least one vertex
  uint64_t verticesAdded = 0;       // vertices inserted into edges
  uint64_t candidatesRejected = 0;  // positions on an edge left out (off the node's plane or an ancestor's side)
  uint64_t verticesWelded = 0;      // drawn vertices moved onto another position a thousandth of epsilon away or less
  uint64_t weldsRefused = 0;        // drawn vertices that would have been welded but are not (see above)
};

// Repairs the T-junctions among `tree`'s drawn fragments. `threads` 0: all cores (never more
// than the process allows). The vertex table is rebuilt (fragments, drawn then hidden, keep
// their order) only when a vertex is added.
TJunctionReport repairTJunctions(Tree& tree, uint32_t threads = 0);

}  // namespace gbsp
