// The oracle's visibility check (docs/verify.md), private to lib/gbsp/verify: the PVS must be
// conservative. Pairs of pseudo-random points (deterministic) in leaves that have a row, whose
// segment a line trace (lib/gbsp/query) finds unblocked, must each have the other's leaf in its
// leaf's row.
#pragma once

#include <vector>

#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/verify.h"
#include "gbsp/vis/vis.h"

namespace gbsp::verify_vis {

struct Output {
  bool ran = false;
  CheckCount pairs;           // unblocked pairs tested, and those whose leaves do not see each other
  uint64_t pairsBlocked = 0;  // pairs drawn whose segment the trace found blocked (not tested)
  uint64_t pointsDrawn = 0;   // random points drawn to find points in leaves with a row
  std::vector<Violation> violations;
};

// Sight stops where a trace does and in the leaves that block vis though nothing collides with
// them (illusionary_visblocker, contentsBlocksVis).
inline constexpr uint32_t kSightMask = kTraceSolidMask | contentsBit(Contents::IllusionaryVisblocker);

// Draws `pairs` unblocked pairs (or stops after a bounded number of draws on a level with
// little open space) with the seed `seed`; a segment is unblocked when a line trace with
// `sightMask` finds nothing (the oracle always uses kSightMask; the tests pass another mask to
// show what the check catches).
void checkVisibility(const Tree& tree, const Visibility& visibility, uint32_t pairs, uint64_t seed, Output& out,
                     uint32_t sightMask = kSightMask);

}  // namespace gbsp::verify_vis
