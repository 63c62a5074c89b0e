// The seed's alege_splitter with distinct planes scored once per node, early exit while
// scoring, and candidate sampling on large nodes.
#include "gbsp/bsp/chooser.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace gbsp {

NodePolygon makeNodePolygon(std::span<const Vec3> positions, const VertexAttributes* attributes, uint32_t plane,
                            uint32_t source) {
  NodePolygon polygon;
  polygon.positions = positions.data();
  polygon.attributes = attributes;
  polygon.count = static_cast<uint32_t>(positions.size());
  polygon.plane = plane;
  polygon.source = source;
  if (positions.empty()) return polygon;
  Vec3 low = positions[0], high = low;
  for (const Vec3& p : positions) {
    low = {std::min(low.x, p.x), std::min(low.y, p.y), std::min(low.z, p.z)};
    high = {std::max(high.x, p.x), std::max(high.y, p.y), std::max(high.z, p.z)};
  }
  polygon.boxCenter = (low + high) * 0.5;
  polygon.boxHalfSize = (high - low) * 0.5;
  return polygon;
}

Classification classifyNodePolygon(const NodePolygon& polygon, const Plane& plane, double epsilon) {
  const Vec3& n = plane.normal;
  const Vec3& h = polygon.boxHalfSize;
  // The signed distances of the box's points span center ± radius.
  const double center = plane.signedDistance(polygon.boxCenter);
  const double radius = std::abs(n.x) * h.x + std::abs(n.y) * h.y + std::abs(n.z) * h.z;
  const double margin = 2.0 * epsilon;
  if (center - radius > margin) return Classification::Front;
  if (center + radius < -margin) return Classification::Back;
  return classifyPositions(positionsOf(polygon), plane, epsilon);
}

void gatherVertices(const NodePolygon& polygon, std::vector<Vertex>& out) {
  out.clear();
  out.reserve(polygon.count);
  for (uint32_t k = 0; k < polygon.count; ++k) {
    out.push_back(vertexOf(polygon.positions[k], polygon.attributes ? polygon.attributes + k : nullptr));
  }
}

bool isAxialPlane(const Plane& plane) {
  const int zeros = (plane.normal.x == 0.0) + (plane.normal.y == 0.0) + (plane.normal.z == 0.0);
  return zeros == 2;
}

double scorePlane(std::span<const NodePolygon> polygons, uint32_t planeId, const PlaneTable& planes, double epsilon,
                  const SplitWeights& weights, double cutoff) {
  const Plane& plane = planes[planeId];
  const bool axial = isAxialPlane(plane);
  const double axialTerm = axial ? weights.axial : 0.0;
  const bool mayExit = cutoff < std::numeric_limits<double>::infinity();
  uint32_t back = 0, front = 0, spanning = 0, coincident = 0;
  const size_t count = polygons.size();
  // The bound is checked once per block: cheap next to the classifications it saves.
  constexpr size_t kBlock = 32;
  for (size_t i = 0; i < count;) {
    const size_t end = std::min(count, i + kBlock);
    for (; i < end; ++i) {
      const NodePolygon& polygon = polygons[i];
      if (PlaneTable::coplanar(polygon.plane, planeId)) {
        ++coincident;
        continue;
      }
      switch (classifyNodePolygon(polygon, plane, epsilon)) {
        case Classification::Back:
          ++back;
          break;
        case Classification::Front:
          ++front;
          break;
        case Classification::Spanning:
          ++spanning;
          break;
        case Classification::Coincident:
          ++coincident;
          break;
      }
    }
    if (mayExit && i < count) {
      // Lower bound of the final score: the remaining polygons can at best even out the
      // imbalance and all lie on the plane; spanning counts only grow. Each operation below
      // is monotone in its operands under IEEE rounding, so the bound never exceeds the
      // final score computed by splitScore.
      const uint32_t remaining = static_cast<uint32_t>(count - i);
      const uint32_t imbalance = back > front ? back - front : front - back;
      const uint32_t lowImbalance = imbalance > remaining ? imbalance - remaining : 0;
      const double bound = weights.balance * double(lowImbalance) + weights.split * double(spanning) -
                           weights.coplanar * double(coincident + remaining) - axialTerm;
      if (bound >= cutoff) return std::numeric_limits<double>::infinity();
    }
  }
  const SplitCounts counts{back, front, spanning, coincident};
  const double score = splitScore(counts, axial, weights);
  return score;
}

std::vector<uint32_t> findDistinctPlanes(std::span<const NodePolygon> polygons) {
  std::vector<std::pair<uint32_t, uint32_t>> byPlane(polygons.size());
  for (size_t i = 0; i < polygons.size(); ++i) byPlane[i] = {polygons[i].plane >> 1, static_cast<uint32_t>(i)};
  std::sort(byPlane.begin(), byPlane.end());
  std::vector<uint32_t> first;
  for (size_t i = 0; i < byPlane.size(); ++i) {
    if (i == 0 || byPlane[i].first != byPlane[i - 1].first) first.push_back(byPlane[i].second);
  }
  std::sort(first.begin(), first.end());
  return first;
}

namespace {

// Scores the planes of the given polygons (indices into input.polygons) in order against
// `scored` (the node's polygons or a sample of them); the minimum wins, ties to the earliest.
template <typename Indices>
size_t chooseAmong(const ChooserInput& input, const Indices& indices, std::span<const NodePolygon> scored) {
  size_t best = indices.empty() ? 0 : indices[0];
  double bestScore = std::numeric_limits<double>::infinity();
  for (const uint32_t index : indices) {
    const double score =
        scorePlane(scored, input.polygons[index].plane, input.planes, input.epsilon, input.weights, bestScore);
    if (score < bestScore) {
      bestScore = score;
      best = index;
    }
  }
  return best;
}

template <typename Indices>
size_t chooseAmong(const ChooserInput& input, const Indices& indices) {
  return chooseAmong(input, indices, input.polygons);
}

}  // namespace

size_t ExhaustiveChooser::choose(const ChooserInput& input) const {
  if (!input.distinctPlanes.empty()) return chooseAmong(input, input.distinctPlanes);
  return chooseAmong(input, findDistinctPlanes(input.polygons));
}

size_t SampledChooser::choose(const ChooserInput& input) const {
  std::vector<uint32_t> computed;
  std::span<const uint32_t> distinct = input.distinctPlanes;
  if (distinct.empty()) {
    computed = findDistinctPlanes(input.polygons);
    distinct = computed;
  }
  const size_t k = std::max<uint32_t>(1, config_.candidates);
  if (distinct.size() <= std::max<size_t>(k, config_.exhaustiveBelow) ||
      uint64_t(distinct.size()) * input.polygons.size() <= config_.exhaustiveWork) {
    return chooseAmong(input, distinct);
  }
  // K planes evenly spaced over the node's distinct planes, in polygon order.
  std::vector<uint32_t> sample(k);
  for (size_t j = 0; j < k; ++j) sample[j] = distinct[(j * distinct.size()) / k];
  const size_t count = input.polygons.size();
  if (config_.scoreSample == 0 || count <= config_.scoreSample) return chooseAmong(input, sample);
  // A very large node: every candidate is scored against the same evenly spaced subset.
  std::vector<NodePolygon> scored;
  scored.reserve(config_.scoreSample);
  for (size_t j = 0; j < config_.scoreSample; ++j) scored.push_back(input.polygons[(j * count) / config_.scoreSample]);
  return chooseAmong(input, sample, scored);
}

std::span<const std::string_view> chooserNames() {
  static constexpr std::string_view kNames[] = {"sampled", "exhaustive", "first"};
  return kNames;
}

std::unique_ptr<SplitterChooser> makeChooser(std::string_view name, const SampledChooserConfig& config) {
  if (name == "sampled") return std::make_unique<SampledChooser>(config);
  if (name == "exhaustive") return std::make_unique<ExhaustiveChooser>();
  if (name == "first") return std::make_unique<FirstPolygonChooser>();
  return nullptr;
}

}  // namespace gbsp
