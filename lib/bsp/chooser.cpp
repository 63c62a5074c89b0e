// The seed's alege_splitter with distinct planes scored once per node.
#include "bsp/chooser.h"

#include <limits>
#include <unordered_set>

namespace gbsp {

SplitCounts countSplits(std::span<const BuildPolygon> polygons, uint32_t planeId, const PlaneTable& planes,
                        double epsilon) {
  SplitCounts counts;
  const Plane& plane = planes[planeId];
  for (const BuildPolygon& polygon : polygons) {
    if (PlaneTable::coplanar(polygon.plane, planeId)) {
      ++counts.coincident;
      continue;
    }
    switch (classifyPolygon(polygon.vertices, plane, epsilon)) {
      case Classification::Back: ++counts.back; break;
      case Classification::Front: ++counts.front; break;
      case Classification::Spanning: ++counts.spanning; break;
      case Classification::Coincident: ++counts.coincident; break;
    }
  }
  return counts;
}

size_t ExhaustiveChooser::choose(const ChooserInput& input) const {
  size_t best = 0;
  double bestScore = std::numeric_limits<double>::infinity();
  std::unordered_set<uint32_t> scoredPairs;
  for (size_t i = 0; i < input.polygons.size(); ++i) {
    const uint32_t plane = input.polygons[i].plane;
    if (!scoredPairs.insert(plane >> 1).second) continue;  // same plane, same score
    const double score = splitScore(countSplits(input.polygons, plane, input.planes, input.epsilon), input.weights);
    if (score < bestScore) {
      bestScore = score;
      best = i;
    }
  }
  return best;
}

}  // namespace gbsp
