// Leaf cells: every leaf of a tree as the convex polyhedron it is, its faces the portals on its
// boundary (buildPortals cuts them, so a cell's faces are exactly the windings the flood and
// the PVS cross). The cells are clipped to the portal box (PortalGraph::box: the geometry's
// bounds with a margin of 8 units plus a thousandth of their diagonal); together they tile it.
//
//   leafCells     PortalGraph (or the Tree) → one cell per leaf
//   cellVolume    the cell's volume
//   cellSection   the cell's cross-section at a height: a convex polygon, or nothing
//   leafVolumes   every cell's volume straight from the portal graph
//   statsWithVolumes  a tree's statistics with its leaves' volumes by contents
#pragma once

#include <cstdint>
#include <vector>

#include "gbsp/bsp/stats.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"
#include "gbsp/portals/portals.h"

namespace gbsp {

struct CellFace {
  std::vector<Vec3> polygon;      // convex, counter-clockwise seen from outside the cell
  Vec3 outward;                   // unit normal pointing out of the cell
  uint32_t neighbour = kNoLeaf;   // the leaf beyond the face, or kOutsideCell beyond the box
  bool pointsBelongHere = false;  // a point on the face lies in this cell by the point query's
                                  // rule (on a node's plane: its front side)
};

struct LeafCell {
  std::vector<CellFace> faces;  // none: the leaf's cell vanished (thinner than rounding)
  Vec3 min, max;                // the bounds of its vertices (zero without faces)
  bool empty() const { return faces.empty(); }
};

struct LeafCells {
  Box box;                      // the box the cells tile
  std::vector<LeafCell> cells;  // one per leaf, in Tree::leaves order
};

// The cells of the leaves of a tree from its portal graph (buildPortals).
LeafCells leafCells(const PortalGraph& graph);
// The same, building the portal graph.
LeafCells leafCells(const Tree& tree);

// The volume of a cell (0 for an empty one), from its faces (the divergence theorem about
// the mean of its vertices).
double cellVolume(const LeafCell& cell);

// A tree's statistics (computeStats) with its leaves' volumes (addLeafVolumes): the cells of
// leafCells(tree) (their volumes as the cut sums them, PortalOptions::leafVolumes), clipped to the tree's own portal
// box (its geometry's bounds with the margin above), which `volumeBox` receives. The world and each submodel get their
// own box, so a model's volumes add up to the volume of its own box (a tree without a node is one leaf: the whole box;
// a tree without geometry has the box of (-1 -1 -1) to (1 1 1) with the margin).
TreeStats statsWithVolumes(const Tree& tree, size_t topBrushes, Box& volumeBox);
// The same from the leaves' volumes given, or those of `graph` (PortalGraph::volumes), when
// the graph is the tree's own (buildPortals(tree): the same leaves and portal box; the
// volumes may have been cut from a graph since emptied to its box), which saves cutting the
// portals again; otherwise (or null) from a cut of the tree's portals without windings. The
// volumes are always those summed by the cut (PortalOptions::leafVolumes).
TreeStats statsWithVolumes(const Tree& tree, const PortalGraph* graph, const std::vector<double>* volumes,
                           size_t topBrushes, Box& volumeBox);

// cellVolume of every cell of leafCells(graph), in leaf order, without making the cells (a
// graph with windings).
std::vector<double> leafVolumes(const PortalGraph& graph);

// The cross-section of the cell by the horizontal plane at height `z`: a convex polygon,
// counter-clockwise seen from above, its points at height z; empty when the plane misses the
// cell. Vertices within `epsilon` of z count as on the plane. A plane through a horizontal face
// of the cell (within epsilon) gives the face only to the cell the point query puts its points
// in (CellFace::pointsBelongHere), so that the sections of all cells at one height tile the
// box's cut without overlap, as the point query partitions it.
std::vector<Vec3> cellSection(const LeafCell& cell, double z, double epsilon);

// The area of a polygon projected on the xy plane (positive counter-clockwise from above).
double planArea(const std::vector<Vec3>& polygon);

}  // namespace gbsp
