// The oracle's space checks (docs/queries.md), private to lib/gbsp/verify: the leaf table, each
// leaf's contents at a point proven strictly inside its cell (exact), and pseudo-random traces
// against a brute-force intersection with every brush. Shares nothing with lib/gbsp/space beyond
// the tree's data; the trace check does call the query it checks (lib/gbsp/query).
#pragma once

#include <vector>

#include "gbsp/verify/verify.h"

namespace gbsp::verify_space {

struct Output {
  bool ran = false;
  CheckCount leaves, leafContents, traces;
  uint32_t leavesUncertified = 0;
  uint32_t tracesAmbiguous = 0;
  std::vector<Violation> violations;
};

void checkSpace(const Tree& tree, double epsilon, const VerifyOptions& options, Output& out);

// Whether a brush, given its polygons (its outlines, or its fragments), is closed and convex by
// the rule of docs/queries.md: at least four faces on four distinct planes, area vectors summing
// to zero within 1e-6 of their total, every vertex within `tolerance` behind every face plane.
// `planes` receives the brush's distinct face planes (tree plane indices, sorted).
bool closedConvexBrush(const Tree& tree, const BrushRecord& record, const std::vector<std::vector<Vec3>>& polygons,
                       double tolerance, std::vector<uint32_t>& planes);

}  // namespace gbsp::verify_space
