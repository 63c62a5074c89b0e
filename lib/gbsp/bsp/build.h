// The BSP compiler's stages, each a plain function from one struct to the next:
//   prepareInput   Map → PreparedInput   (validate, repair, plane table, tolerance)
//   buildTree      PreparedInput → Tree  (autopartition, the seed's BSPTSimplu made iterative)
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "gbsp/bsp/chooser.h"
#include "gbsp/bsp/prepare.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/geom/plane_table.h"
#include "gbsp/geom/tolerance.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

struct BuildOptions {
  SplitWeights weights;
  // null: a SampledChooser with its default configuration (the seed's exhaustive scoring on
  // nodes with at most 256 distinct planes, 64 sampled candidates above).
  const SplitterChooser* chooser = nullptr;
  // Worker threads for independent subtrees; 0: all cores. The tree is the same, byte for
  // byte, for every value.
  unsigned threads = 0;
  // When set: called now and then, from worker threads, with the fragments placed at a node
  // so far and that count plus the polygons still waiting (the total grows as splits add
  // parts), and once at the end with both equal. Must be thread-safe.
  std::function<void(uint64_t placed, uint64_t total)> progress;
};

struct BuildReport {
  uint32_t splits = 0;              // split operations performed
  uint32_t droppedSlivers = 0;      // split parts with no area left, dropped
  uint32_t reclassifiedSplits = 0;  // splits decided by projected distances (nearly parallel planes)
  uint32_t maxDepth = 0;
};

// Builds the autopartitioned tree. Every node's plane is the supporting plane of one of
// its polygons; polygons on the plane stay at the node; the rest go to the back or front
// child, split when they span the plane. Iterative (explicit stack): a convex input makes a
// chain as deep as its polygon count. Consumes `input`. Every empty child slot becomes a
// leaf (attachLeaves, lib/gbsp/bsp/tree.h) with contents empty: assignLeafContents
// (lib/gbsp/space/leaves.h) fills them in, as compileMap does.
//
// Large subtrees are built as separate tasks into local trees, then spliced in pre-order, so
// neither the node array nor the fragment order depends on scheduling. The chooser is called
// concurrently and must be thread-safe (every chooser here is stateless). The fragments of
// brushes that are never drawn (contentsNeverDrawn: clip, trigger, ...) end in
// Tree::hiddenFragments (hideNeverDrawn).
Tree buildTree(PreparedInput&& input, const BuildOptions& options, BuildReport* report = nullptr);

// Moves the fragments of brushes whose contents are never drawn (lib/gbsp/model/contents.h:
// clip, trigger, hint, skip, origin) out of the nodes' draw ranges into Tree::hiddenFragments,
// in node order, each in its part (same-facing or opposite). They still split space. A tree
// without such fragments is left as it is.
void hideNeverDrawn(Tree& tree);

}  // namespace gbsp
