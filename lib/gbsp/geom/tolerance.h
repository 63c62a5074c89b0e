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

  // Relative part for input whose coordinates were rounded to float32 (every glTF file, and
  // OBJ files written from float32 data): 64 float32 half-ulps of the largest coordinate.
  // Rounding moves each vertex by up to sqrt(3)·2^-24·M (M the largest coordinate); a plane
  // fitted to one face and extended across a coplanar neighbour several times that face's
  // size deviates by up to about 20 times that, and the plane table joins a face to a plane
  // only within half of epsilon. So faces that were coplanar before rounding share their
  // plane again, and triangles of one face merge back into it (docs/epsilon-policy.md).
  static constexpr double kFloat32Relative = 0x1p-18;  // 64 · 2^-24 ≈ 3.8e-6

  // The tolerance for a map whose largest absolute coordinate is `maxAbsCoordinate`.
  static Tolerance forExtent(double maxAbsCoordinate, bool float32Rounded = false) {
    const double extent = std::max(1.0, maxAbsCoordinate);
    const double relative = float32Rounded ? kFloat32Relative : kRelative;
    return Tolerance{std::max(kAbsoluteFloor, relative * extent)};
  }

  // The largest epsilon a map of this extent may declare (the oracle's bound on a file).
  static double largestFor(double maxAbsCoordinate) { return forExtent(maxAbsCoordinate, true).distance; }
};

}  // namespace gbsp
