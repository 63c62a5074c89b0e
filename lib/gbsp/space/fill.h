// Outside fill and hidden-fragment removal: what no one standing in the level can see.
//
// A fragment is seen from the side it faces: the leaves its region borders on that side
// (the node's front subtree for a fragment facing the plane's way, the back subtree for one
// facing the other way). It is hidden when every one of those leaves is opaque or outside:
//
//   opaque   a solid of contents solid, sky or detail (lib/gbsp/model/contents.h, isOpaque): the
//            faces buried in a brush, or between two touching brushes;
//   outside  of a sealed level, a leaf the outside flood reaches (lib/gbsp/portals checkSeal):
//            the faces only the void sees.
//
// Hidden fragments leave the node's draw ranges for Tree::hiddenFragments (still in the file,
// so the oracle can show that each tiles its share of its source polygon and faces nothing
// visible). Outside leaves are flagged (Leaf::outside); their contents stay what the brushes
// give. A fragment is removed whole or not at all: a fragment part of which is visible stays.
#pragma once

#include <cstdint>
#include <span>

#include "gbsp/bsp/tree.h"

namespace gbsp {

struct FillReport {
  uint32_t fragmentsBefore = 0;
  uint32_t outsideLeaves = 0;        // leaves flagged outside (0 unless the level is sealed)
  uint32_t hiddenFacingOutside = 0;  // removed: facing outside leaves (and perhaps opaque ones)
  uint32_t hiddenFacingOpaque = 0;   // removed: facing opaque leaves only
  uint32_t fragmentsAfter = 0;
};

// `outside[leaf]` (empty, or one per leaf): the leaves to flag outside. Fragments already
// hidden stay hidden. Deterministic for any thread count (TBB over fragments).
FillReport fillAndHide(Tree& tree, std::span<const uint8_t> outside);

// Whether a leaf can be seen into: not opaque and not outside.
bool leafSeeThrough(const Leaf& leaf);

}  // namespace gbsp
