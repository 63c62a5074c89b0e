// The BSP compiler's stages, each a plain function from one struct to the next:
//   prepareInput   Map → PreparedInput   (validate, repair, plane table, tolerance)
//   buildTree      PreparedInput → Tree  (autopartition, the seed's BSPTSimplu made iterative)
#pragma once

#include <cstdint>
#include <vector>

#include "bsp/chooser.h"
#include "bsp/prepare.h"
#include "bsp/tree.h"
#include "geom/plane_table.h"
#include "geom/tolerance.h"
#include "map/diagnostics.h"
#include "map/map.h"

namespace gbsp {

struct BuildOptions {
  SplitWeights weights;
  const SplitterChooser* chooser = nullptr;  // null: ExhaustiveChooser
};

struct BuildReport {
  uint32_t splits = 0;          // split operations performed
  uint32_t droppedSlivers = 0;  // split parts with no area left, dropped
  uint32_t maxDepth = 0;
};

// Builds the autopartitioned tree. Every node's plane is the supporting plane of one of
// its polygons; polygons on the plane stay at the node; the rest go to the back or front
// child, split when they span the plane. Iterative (explicit stack): a convex input makes a
// chain as deep as its polygon count. Consumes `input`.
Tree buildTree(PreparedInput&& input, const BuildOptions& options, BuildReport* report = nullptr);

}  // namespace gbsp
