// The potentially visible set (PVS): for each leaf a level is made of (SealCheck::inside),
// the leaves a viewer anywhere in it might see, computed from the portals between them.
//
//   computeVisibility   PortalGraph + inside leaves → one bit row per leaf
//   encode/decode       the rows, zero-run compressed, as the .gbsp Visibility lump
//                       (gbsp/vis/visibility.h: the part a game reading a .gbsp needs)
//
// Two modes, both conservative (a leaf that some unblocked segment reaches is never left
// out):
//   fast   per directed portal, a flood through the portals that reach beyond the tolerance
//          in front of it and that it reaches beyond the tolerance behind (the only ones a
//          line through it can cross later, but for lines within the tolerance of its plane)
//   full   the portal flow with separating planes: a line from the source portal through
//          each portal of the chain bounds where the next portal can be seen, and the
//          windings are clipped accordingly (Quake's vis, within the fast mode's sets), with
//          a bounded amount of work per leaf
// Every clip of the full mode keeps what lies within the tree's tolerance of the kept side,
// so rounding can only widen its result. Rows are made symmetric (a sees b exactly when b sees a) and every
// inside leaf sees itself. Deterministic for any thread count (each directed portal's flow
// is independent of the others').
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/portals/portals.h"
#include "gbsp/vis/visibility.h"

namespace gbsp {

struct VisOptions {
  VisMode mode = VisMode::Full;
  double epsilon = 0.0;  // the tree's distance tolerance (Tree::epsilon)
  uint32_t threads = 0;  // 0: all cores; the result never depends on it
  // Full mode: at most this many flow steps (leaves entered) per passage (0: no limit). A
  // passage that runs out takes every leaf its open chains could still reach (by the sets
  // known) as visible: looser, still conservative, and the same for any thread count.
  uint64_t maxFlowSteps = 4096;
};

struct VisReport {
  uint32_t insideLeaves = 0;        // leaves with a row
  uint32_t portals = 0;             // portals between two inside leaves
  uint64_t flowSteps = 0;           // full mode: portals entered by the flow (a measure of its work)
  uint32_t passagesOverBudget = 0;  // full mode: passages whose flow stopped at VisOptions::maxFlowSteps
};

// The PVS of the inside leaves (`inside[leaf]`, one entry per leaf of the graph). Mode None
// gives an empty Visibility. Never prints; uses its own TBB arena when threads is set.
Visibility computeVisibility(const PortalGraph& graph, const std::vector<uint8_t>& inside, const VisOptions& options,
                             VisReport* report = nullptr);

}  // namespace gbsp
