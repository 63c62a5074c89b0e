// Outside fill and hidden-fragment removal: what no one standing in the level can see.
//
// A fragment is seen from the side it faces: the leaves its region borders on that side
// (the node's front subtree for a fragment facing the plane's way, the back subtree for one
// facing the other way). It is hidden when every one of those leaves is opaque or outside:
//
//   opaque   a solid of contents solid, sky, detail or detail_wall (lib/gbsp/model/contents.h,
//            contentsOpaque): the faces buried in a brush, or between two touching brushes
//            (detail_fence is seen through: it hides nothing); for a liquid's fragment, also a
//            leaf of the same or a stronger liquid (seenFrom, below); a brush with noClipFaces
//            sees into leaves of its own contents;
//   outside  of a sealed level, a leaf the outside flood reaches or, unless kept, one no entity
//            reaches (lib/gbsp/portals sealedOutside): the faces only the void or a sealed
//            pocket sees.
//
// Hidden fragments leave the node's draw ranges for Tree::hiddenFragments (still in the file,
// so the oracle can show that each tiles its share of its source polygon and faces nothing
// visible). Outside leaves are flagged (Leaf::outside); their contents stay what the brushes
// give. A fragment part of which is seen and part not is cut, along the planes of the subtree
// it faces that separate the two, into pieces that are drawn and pieces that are hidden (all
// with its source polygon, at its node; their vertices' attributes interpolated as the build's
// splits do). A fragment is never cut along a detail_wall leaf (contentsHidesOnlyWhole): the
// part of a seen fragment that faces one stays drawn, so a detail_wall hides only the faces it
// covers wholly. A fragment is left whole when its facing subtree would take it to more than
// 512 leaves (it is then drawn or hidden whole).
//
// Drawn fragments of different polygons that overlap in one plane, facing the same way (two
// brushes sharing a face plane where they overlap), would z-fight: the stronger (contents,
// then the higher BrushRecord::chopOrder, then the later brush, as qbsp) keeps the overlap, and the other's covered
// part is cut away along the stronger one's edge lines and hidden (the oracle checks it lies within a drawn fragment of
// its node part). This runs with `cut` false too.
//
// Last, the pieces the cuts and the coplanar resolution leave of one source polygon in one
// node part are joined again where one convex polygon holds them (lib/gbsp/space/piece_merge.h:
// a full shared edge, a union convex within epsilon, collinear corners removed), greedily in
// their order: the drawn pieces, and the hidden pieces this call cut that face the same kind
// of leaves (outside, or opaque only); a covered piece is never joined. `merge` false leaves
// every piece as cut.
#pragma once

#include <cstdint>
#include <span>

#include "gbsp/bsp/tree.h"
#include "gbsp/model/contents.h"

namespace gbsp {

struct FillReport {
  uint32_t fragmentsBefore = 0;
  uint32_t outsideLeaves = 0;        // leaves flagged outside (0 unless the level is sealed): the void's
                                     // and the unreached pockets' (SealCheck)
  uint32_t hiddenFacingOutside = 0;  // removed: facing outside leaves (and perhaps opaque ones)
  uint32_t hiddenFacingOpaque = 0;   // removed: facing opaque leaves only
  uint32_t fragmentsCut = 0;         // fragments cut into drawn and hidden pieces
  uint32_t piecesAdded = 0;          // fragments the cuts added (pieces beyond one per cut fragment)
  uint32_t coplanarResolved = 0;     // node parts where drawn fragments of different polygons overlapped
  uint32_t hiddenCovered = 0;        // removed: covered by a stronger coplanar fragment facing the same way
  uint32_t piecesMerged = 0;         // pieces joined into another (each join leaves one piece fewer)
  uint32_t fragmentsAfter = 0;
  // fragmentsAfter + hiddenFacingOutside + hiddenFacingOpaque + hiddenCovered
  //   = fragmentsBefore + piecesAdded - piecesMerged
  // (hidden fragments and pieces counted alike, after the joins; fragments hidden before the
  // call not at all).
};

// `outside[leaf]` (empty, or one per leaf): the leaves to flag outside. Fragments already
// hidden stay hidden. Deterministic for any thread count (TBB over fragments).
// `cut` false: fragments are hidden only whole (none is cut).
FillReport fillAndHide(Tree& tree, std::span<const uint8_t> outside, bool cut = true, bool merge = true);

// Whether a leaf can be seen into: not opaque and not outside.
bool leafSeeThrough(const Leaf& leaf);

// What decides whether a fragment is seen from a leaf: its brush's contents and face rules.
struct FaceOwner {
  Contents contents = Contents::Empty;
  bool noClipFaces = false;  // BrushRecord::noClipFaces (`_noclipfaces 1`)
};
FaceOwner fragmentOwner(const Tree& tree, const Fragment& fragment);

// Whether a fragment of `owner` is seen from `leaf` (the face rules, docs/quake-map.md "Which
// faces are drawn"): never from an outside leaf; from a leaf of the owner's own contents when
// the owner keeps such faces (`_noclipfaces`); never from an opaque leaf; and a liquid's face
// not from a leaf of the same or a stronger liquid (two touching water brushes draw no face
// between them; where water meets lava only the lava's face is drawn, seen from the water).
bool seenFrom(const Leaf& leaf, const FaceOwner& owner);

}  // namespace gbsp
