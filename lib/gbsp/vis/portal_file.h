// The portal file Quake's vis tools and editors read (TrenchBroom draws it): PRT1 when every
// cluster is one leaf, PRT2 (clusters and their leaves, the form ericw-tools' qbsp writes for
// maps with detail) otherwise.
//
//   PRT1: "PRT1", the leaf count, the portal count, then per portal a line: its point count,
//         the two leaves' numbers, and its points "(x y z)".
//   PRT2: "PRT2", the leaf count, the cluster count, the portal count, the portal lines (with
//         cluster numbers), then per cluster a line of its leaves' numbers ended by -1.
//
// Leaves are numbered 0.. in tree leaf order over the leaves that have a cluster (in PRT1 a
// leaf's number is its cluster's). Each portal is written the way vis reads it: the plane vis
// computes from the winding's first three points, (p0 − p1) × (p2 − p1), faces the first leaf
// (cluster) named. The winding starts at the corner whose triangle with its two successors
// has the largest area, so that plane is as well conditioned as the winding allows.
#pragma once

#include <string>

#include "gbsp/vis/vis.h"

namespace gbsp {

std::string formatPortalFile(const VisInput& input);

}  // namespace gbsp
