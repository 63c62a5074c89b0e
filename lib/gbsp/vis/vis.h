// The potentially visible set (PVS): for each vis cluster of a sealed level (the leaves below
// one structural leaf, lib/gbsp/vis/clusters.h), the clusters a viewer anywhere in it might
// see, computed from the portals between clusters.
//
//   visInput            Tree + leaf portals + inside leaves → clusters and their portals
//   computeVisibility   → one bit row per cluster
//   encode/decode       the rows, zero-run compressed, as the .gbsp Visibility lump
//                       (gbsp/vis/visibility.h: the part a game reading a .gbsp needs)
//
// Two modes, both conservative (a cluster that some unblocked segment reaches is never left
// out):
//   fast   per directed portal, a flood through the portals that reach beyond the tolerance
//          in front of it and that it reaches beyond the tolerance behind ("might see")
//   full   the portal flow with separating planes (Quake's vis), which walks every chain of
//          portals a line could follow and finishes; vis.cpp describes it
// Rows are made symmetric (a sees b exactly when b sees a) and every cluster sees itself.
// Deterministic for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/portals/portals.h"
#include "gbsp/vis/clusters.h"
#include "gbsp/vis/visibility.h"

namespace gbsp {

struct VisOptions {
  VisMode mode = VisMode::Full;
  double epsilon = 0.0;  // the tree's distance tolerance (Tree::epsilon)
  uint32_t threads = 0;  // 0: all cores; the result never depends on it
  // Full mode: at most this many frames (clusters entered by a chain) in all (0: no limit).
  // Past it the flow stops and every cluster gets its might-see set (the fast mode's answer),
  // with VisReport::flowAbandoned set; the limit never makes the flow's own answer looser.
  uint64_t maxFlowSteps = 0;
  // Both modes: at most this many portal pairs tested by the might-see flood in all (0: no
  // limit). Past it the flood stops, every cluster sees every other (conservative, and what a
  // level that costs this much mostly is: open space that sees itself) and
  // VisReport::floodAbandoned is set. The flood tests up to portals² pairs.
  uint64_t maxFloodTests = kDefaultFloodTests;
  static constexpr uint64_t kDefaultFloodTests = uint64_t(1) << 31;
  // Full mode: called after each wave of portals with the portal directions done and their
  // number (for a progress line). May be empty.
  std::function<void(uint64_t, uint64_t)> progress;
};

struct VisReport {
  uint32_t insideLeaves = 0;    // leaves with a cluster
  uint32_t clusters = 0;        // clusters (rows)
  uint32_t portals = 0;         // portals between two clusters
  uint64_t flowSteps = 0;       // full mode: frames the flow entered (a measure of its work)
  bool flowAbandoned = false;   // full mode: the flow passed VisOptions::maxFlowSteps (fast sets kept)
  uint64_t floodTests = 0;      // portal pairs the might-see flood tested (its work)
  bool floodAbandoned = false;  // the flood passed VisOptions::maxFloodTests (every cluster sees all)
};

// What the PVS is computed on: the inside leaves' clusters and the portals between clusters
// (lib/gbsp/vis/clusters.h), from the tree, its leaf portals and SealCheck::inside.
struct VisInput {
  LeafClusters clusters;
  PortalGraph portals;  // its "leaves" are the clusters
};
VisInput visInput(const Tree& tree, const PortalGraph& leafPortals, const std::vector<uint8_t>& inside);

// The PVS of the clusters. Mode None gives an empty Visibility. Never prints; uses its own TBB
// arena when threads is set.
Visibility computeVisibility(const VisInput& input, const VisOptions& options, VisReport* report = nullptr);

}  // namespace gbsp
