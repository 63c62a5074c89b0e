// A plain reference for the choosers' scoring: the counts a candidate plane produces at a
// node, one classification per polygon, with no early exit (the choosers' scorePlane stops
// once a score cannot win; the tests compare the two).
#pragma once

#include <span>

#include "gbsp/bsp/chooser.h"

namespace gbsp::testing {

inline SplitCounts countSplits(std::span<const NodePolygon> polygons, uint32_t planeId, const PlaneTable& planes,
                               double epsilon) {
  SplitCounts counts;
  const Plane& plane = planes[planeId];
  for (const NodePolygon& polygon : polygons) {
    if (PlaneTable::coplanar(polygon.plane, planeId)) {
      ++counts.coincident;
      continue;
    }
    switch (classifyNodePolygon(polygon, plane, epsilon)) {
      case Classification::Back:
        ++counts.back;
        break;
      case Classification::Front:
        ++counts.front;
        break;
      case Classification::Spanning:
        ++counts.spanning;
        break;
      case Classification::Coincident:
        ++counts.coincident;
        break;
    }
  }
  return counts;
}

inline double splitScore(const SplitCounts& c, const SplitWeights& w) { return gbsp::splitScore(c, false, w); }

}  // namespace gbsp::testing
