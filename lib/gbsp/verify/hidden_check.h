// The oracle's check of removed fragments (docs/verify.md), private to lib/gbsp/verify: every
// hidden fragment (Tree::hiddenFragments) is pushed through the subtree on the side it faces,
// each vertex classified exactly against each plane (with the tree's epsilon, as the build
// classifies); no piece may reach a leaf it is seen from (neither opaque nor outside nor, for a
// liquid's fragment, the same or a stronger liquid; a brush with noClipFaces is seen from a
// leaf of its own contents).
// The other checks run on the tree with the hidden fragments put back (withHiddenFragments),
// so hidden and drawn fragments together must still tile their source polygons.
#pragma once

#include <vector>

#include "gbsp/verify/verify.h"

namespace gbsp::verify_hidden {

struct Output {
  CheckCount hidden;              // per hidden fragment
  CheckCount coplanar;            // per pair of drawn fragments of different polygons in one node part
  uint64_t covered = 0;           // hidden fragments that face what can be seen but a drawn cover holds
  uint64_t neverDrawn = 0;        // hidden fragments of never-drawn brushes (clip, trigger, ...): not tested
  uint64_t exactEvaluations = 0;  // vertex-plane sides the float filter could not decide
  std::vector<Violation> violations;
};

// A hidden fragment that faces a leaf that can be seen into passes when it lies within (by
// epsilon) a drawn fragment of another polygon in the same node part: a coplanar overlap the
// fill resolved, where the stronger fragment is drawn.
void checkHidden(const Tree& tree, double epsilon, Output& out);

// No two drawn fragments of different polygons in one node part (coplanar, facing the same
// way) overlap by more than an epsilon strip along the shorter boundary: they would z-fight.
void checkCoplanar(const Tree& tree, double epsilon, Output& out);

// The tree with every hidden fragment back in its node's part (drawn same-facing fragments,
// then the hidden ones, then the same for the opposite part); `tree` when it hides none.
// Hidden fragments naming no node are left out (the structure check of `tree` reports them).
Tree withHiddenFragments(const Tree& tree);

}  // namespace gbsp::verify_hidden
