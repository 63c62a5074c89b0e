// Polylines: their length, and a simplified copy of at most a given number of points (a leak's
// point file, lib/gbsp/portals/portals.h formatPointfile).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "gbsp/geom/vec.h"

namespace gbsp {

// The sum of the lengths of the polyline's segments (0 for fewer than two points).
double polylineLength(std::span<const Vec3> points);

// A copy of the polyline with its first and last points and at most `maxPoints` points in all
// (maxPoints below 2 counts as 2). First every point within `tolerance` of the segment between
// the points kept on either side of it goes (repeated points, straight runs); then, while
// more than `maxPoints` are left, the point that spans the smallest triangle with its two
// neighbours (Visvalingam–Whyatt; the earlier point on a tie). Deterministic; O(n log n).
std::vector<Vec3> simplifyPolyline(std::span<const Vec3> points, size_t maxPoints, double tolerance);

}  // namespace gbsp
