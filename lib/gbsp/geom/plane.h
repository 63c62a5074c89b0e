// Oriented planes n·p = d with unit normal n; the front side is where n·p − d > 0.
#pragma once

#include <cstdint>

#include "gbsp/geom/vec.h"

namespace gbsp {

struct Plane {
  Vec3 normal;  // unit length
  double distance = 0.0;

  friend bool operator==(const Plane&, const Plane&) = default;
  double signedDistance(const Vec3& p) const { return dot(normal, p) - distance; }
  Plane flipped() const { return {-normal, -distance}; }
};

// Where a point or a polygon lies relative to a plane.
enum class Side : uint8_t { Front, Back, On };
enum class Classification : uint8_t { Front, Back, Spanning, Coincident };

inline Side classifyDistance(double signedDistance, double epsilon) {
  if (signedDistance > epsilon) return Side::Front;
  if (signedDistance < -epsilon) return Side::Back;
  return Side::On;
}

}  // namespace gbsp
