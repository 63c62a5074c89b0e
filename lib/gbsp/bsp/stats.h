// Tree statistics, computed from the tree alone (so bspinfo gets them from a .gbsp file).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/tree.h"

namespace gbsp {

struct BrushSplits {
  uint32_t brush = 0;
  std::string name;
  uint32_t polygonsSplit = 0;   // the brush's input polygons that became several fragments
  uint32_t extraFragments = 0;  // fragments beyond one per input polygon
};

struct TreeStats {
  uint32_t inputPolygons = 0;
  uint32_t fragments = 0;
  uint32_t polygonsSplit = 0;    // input polygons stored at more than one node (split by the build)
  uint32_t polygonsLost = 0;     // input polygons with no fragment, drawn or hidden (split into slivers only)
  uint32_t hiddenFragments = 0;  // fragments out of the draw order (Tree::hiddenFragments)
  uint32_t polygonsHidden = 0;   // input polygons whose every fragment is hidden
  uint32_t fillPieces = 0;     // fragments beyond one per polygon and node: the fill's cuts into drawn and hidden parts
  uint32_t outsideLeaves = 0;  // leaves flagged outside (Leaf::outside)
  uint32_t nodes = 0;
  uint32_t coincidentPolygons = 0;  // drawn polygons stored at a node besides its splitter (a cut one counts once)
  // Drawn fragments' vertices lying on an edge, within epsilon of the segment between the
  // corners beside them (the corners of neighbouring fragments the T-junction repair adds,
  // lib/gbsp/space/tjunctions.h; the oracle's rule, docs/verify.md), and the drawn fragments
  // that have one.
  uint64_t edgeVertices = 0;
  uint32_t fragmentsWithEdgeVertices = 0;
  uint32_t brushes = 0;
  uint32_t planes = 0;
  uint32_t maxDepth = 0;                 // root at depth 0
  double meanDepth = 0.0;                // mean over nodes
  double meanFragmentDepth = 0.0;        // mean over fragments
  std::vector<uint32_t> depthHistogram;  // nodes per depth, index = depth
  uint32_t rootBackHeight = 0;           // height of the root's back subtree (0 when absent)
  uint32_t rootFrontHeight = 0;
  double meanImbalance = 0.0;  // mean over nodes with children of |back − front| / (back + front), in fragments
  // Splits count drawn and hidden fragments alike (a hidden fragment is still a piece).
  std::vector<BrushSplits> mostSplitBrushes;  // sorted by extra fragments, then brush index
  // Per contents value (lib/gbsp/model/contents.h), in value order, only the values some brush has:
  // its brushes, their source polygons and their fragments.
  struct ContentsCount {
    uint32_t contents = 0;
    uint32_t brushes = 0;
    uint32_t polygons = 0;
    uint32_t fragments = 0;
  };
  std::vector<ContentsCount> byContents;
  // Leaves (lib/gbsp/bsp/tree.h), and per contents value in value order (only values some leaf has).
  uint32_t leaves = 0;
  struct LeafContentsCount {
    uint32_t contents = 0;
    uint32_t leaves = 0;
    double volume = 0.0;  // the leaves' cells' total volume (set by addLeafVolumes)
  };
  std::vector<LeafContentsCount> leavesByContents;
  // Whether addLeafVolumes ran: the volumes above and outsideVolume (the outside leaves' cells)
  // are then known.
  bool hasVolumes = false;
  double outsideVolume = 0.0;
};

// `topBrushes` limits mostSplitBrushes (brushes with no split are never listed).
TreeStats computeStats(const Tree& tree, size_t topBrushes = 10);

// Sums `leafVolumes` (one per leaf of `tree`: its cell's volume, lib/gbsp/portals/cells.h) per
// contents into stats.leavesByContents, and over the outside leaves into stats.outsideVolume,
// in leaf order. Nothing happens when the sizes differ.
void addLeafVolumes(TreeStats& stats, const Tree& tree, std::span<const double> leafVolumes);

}  // namespace gbsp
