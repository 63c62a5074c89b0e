// The one place where the geometric epsilon is defined. See docs/epsilon-policy.md.
//
// A point is ON a plane when its signed distance is within `distance` of zero. The value
// scales with the size of the map: the rounding error of a signed distance n·p − d grows
// with |p|, and a fixed absolute epsilon is either too large for small features or too small
// for coordinates near 1e6. Every classification in the build (points, polygons, splits)
// uses this value, and the value is stored in the .gbsp INFO lump so that the oracle checks
// the file against the same declared epsilon.
#pragma once

#include <algorithm>

namespace gbsp {

struct Tolerance {
  // Units: map units. Points with |signed distance| <= distance are ON the plane.
  double distance = 1e-6;

  // Relative part: about 4.5e6 ulps of the largest coordinate, far above the
  // rounding of n·p − d (a few ulps) and of split points (a few ulps per split level),
  // far below any feature a map author draws (features near 1e-4 units at magnitude 1 are
  // 1e5 times larger).
  static constexpr double kRelative = 1e-9;
  // Floor for maps whose coordinates are all near zero.
  static constexpr double kAbsoluteFloor = 1e-9;

  // The tolerance for a map whose largest absolute coordinate is `maxAbsCoordinate`.
  static Tolerance forExtent(double maxAbsCoordinate) {
    return Tolerance{std::max(kAbsoluteFloor, kRelative * std::max(1.0, maxAbsCoordinate))};
  }
};

}  // namespace gbsp
