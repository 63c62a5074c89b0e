// An axis-aligned bounding box: the one box type the stages and pictures share (the exact
// oracle in lib/gbsp/verify/ keeps its own, sharing nothing with the build).
#pragma once

#include <algorithm>
#include <cmath>

#include "gbsp/geom/vec.h"

namespace gbsp {

// The corners `min` and `max`, both inclusive. Box{} holds nothing (min +infinity, max
// -infinity), so that extend() point by point gives the bounds of the points added;
// Box{lo, hi} is the box of those corners.
struct Box {
  Vec3 min{HUGE_VAL, HUGE_VAL, HUGE_VAL};
  Vec3 max{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};

  // The box that holds nothing (the same as Box{}).
  static Box none() { return Box{}; }

  // Whether it holds no point (some max below its min, or a NaN corner).
  bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }

  void extend(const Vec3& p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
  }
  void extend(const Box& other) {
    if (other.empty()) return;
    extend(other.min);
    extend(other.max);
  }

  bool contains(const Vec3& p) const {
    return p.x >= min.x && p.y >= min.y && p.z >= min.z && p.x <= max.x && p.y <= max.y && p.z <= max.z;
  }

  // Whether the two boxes, each grown by `margin` on every side, share a point.
  bool overlaps(const Box& other, double margin = 0.0) const {
    return min.x <= other.max.x + margin && other.min.x <= max.x + margin && min.y <= other.max.y + margin &&
           other.min.y <= max.y + margin && min.z <= other.max.z + margin && other.min.z <= max.z + margin;
  }
};

}  // namespace gbsp
