// Vis clusters: the unit the potentially visible set is computed and stored for.
//
// The structure (solid, sky, hint and empty brushes: contentsSplitTier 0) is built first, and
// detail, the liquids and the never-drawn brushes only cut the cells it leaves (a node holding
// any structural polygon chooses among the structural planes, lib/gbsp/bsp/build.h). So the
// tree has a structural top, and below each of its leaves — a convex cell of the structure — a
// subtree of detail cuts. A cluster is one such structural leaf: every leaf below it, whatever
// the detail does inside. Detail never splits a cluster; a hint does, as any structural face.
//
//   clusterLeaves    Tree + inside leaves → each inside leaf's cluster (kNoCluster elsewhere)
//   clusterPortals   the leaf portals → the portals between clusters
//
// Which node is structural is read from the fragments stored at it (a node's splitter is one of
// its own polygons, of the lowest tier it held), so a decoded tree gives the same clusters.
#pragma once

#include <cstdint>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/portals/portals.h"
#include "gbsp/vis/visibility.h"

namespace gbsp {

// Per node: 1 when its plane is a face plane of the structure (the lowest split tier among the
// fragments it stores, drawn and hidden, is 0), or when it stores no fragment at all.
std::vector<uint8_t> structuralNodes(const Tree& tree);

struct LeafClusters {
  uint32_t count = 0;                 // clusters holding an inside leaf, numbered 0.. in leaf order
  std::vector<uint32_t> leafCluster;  // per leaf: its cluster, or kNoCluster (not inside)
  uint32_t leavesInClusters = 0;      // inside leaves
  bool anyShared() const { return leavesInClusters > count; }  // some cluster holds several leaves
};

// The clusters of the inside leaves (`inside[leaf]`, SealCheck::inside): the leaves below one
// structural leaf of the tree (see above) share one; clusters are numbered in the order of their
// first leaf.
LeafClusters clusterLeaves(const Tree& tree, const std::vector<uint8_t>& inside);

// Whether a viewer in a leaf of these contents, inside the level, sees through it: not solid,
// sky, detail, detail_wall or illusionary_visblocker (contentsBlocksVis); liquids, mist and
// detail_fence are seen through.
bool seeThroughLeaf(const Tree& tree, uint32_t leaf);

// The portals between clusters: for each pair of clusters whose cells touch, the convex hull
// (in their common plane) of the leaf portals between a see-through inside leaf of one and one
// of the other; pairs with no such leaf portal (the opening filled by opaque detail) get none.
// A line between two clusters' open leaves crosses their common face where both leaves are
// open, so it crosses the hull: the PVS computed on these portals stays conservative. The
// graph's "leaves" are the clusters (PortalGraph::leafPortals has one entry per cluster); each
// portal's `node` is the structural node whose plane it lies in, its plane has cells[0] behind
// and cells[1] in front, its winding counter-clockwise seen from the front. Deterministic.
PortalGraph clusterPortals(const Tree& tree, const PortalGraph& leafPortals, const LeafClusters& clusters,
                           const std::vector<uint8_t>& inside);

}  // namespace gbsp
