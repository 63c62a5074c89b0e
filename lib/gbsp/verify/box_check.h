// The oracle's box-trace check (docs/queries.md), private to lib/gbsp/verify: pseudo-random
// axis-aligned boxes swept along pseudo-random segments, traced through the tree (traceBox
// with buildBoxHulls) and against a brute-force sweep of the box against every closed convex
// brush. Shares nothing with lib/gbsp/query beyond calling the query it checks.
#pragma once

#include <cstdint>
#include <vector>

#include "gbsp/verify/verify.h"

namespace gbsp::verify_box {

struct Output {
  bool ran = false;
  CheckCount traces;
  uint32_t ambiguous = 0;  // near a brush boundary, or near a brush the brute force cannot sweep (not compared)
  std::vector<Violation> violations;
};

// `count` box traces; none when the tree has no outlines (a hand-made tree) or count is 0.
void checkBoxTraces(const Tree& tree, double epsilon, uint32_t count, Output& out);

}  // namespace gbsp::verify_box
