// Polylines (lib/gbsp/geom/polyline.h).
#include "gbsp/geom/polyline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <tuple>

namespace gbsp {

namespace {

// The distance of p from the segment from a to b.
double offSegment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 d = b - a;
  const double lengthSquared = dot(d, d);
  const double t = lengthSquared > 0.0 ? std::clamp(dot(p - a, d) / lengthSquared, 0.0, 1.0) : 0.0;
  return length(p - (a + d * t));
}

double triangleArea(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * length(cross(b - a, c - a)); }

}  // namespace

double polylineLength(std::span<const Vec3> points) {
  double total = 0.0;
  for (size_t i = 1; i < points.size(); ++i) total += length(points[i] - points[i - 1]);
  return total;
}

std::vector<Vec3> simplifyPolyline(std::span<const Vec3> points, size_t maxPoints, double tolerance) {
  maxPoints = std::max<size_t>(maxPoints, 2);
  std::vector<Vec3> kept;
  kept.reserve(points.size());
  // 1. Straight runs: a point within the tolerance of the segment from the last point kept to
  // the next one goes (a stack: each point is pushed and popped at most once).
  for (const Vec3& p : points) {
    while (kept.size() >= 2 && offSegment(kept[kept.size() - 2], p, kept.back()) <= tolerance) kept.pop_back();
    if (kept.size() == 1 && length(p - kept.back()) <= tolerance && &p != &points.back()) continue;
    kept.push_back(p);
  }
  if (points.size() >= 2 && kept.size() == 1) kept.push_back(points.back());
  if (kept.size() <= maxPoints) return kept;

  // 2. Visvalingam–Whyatt down to maxPoints: a heap of (area, index) with stale entries skipped.
  const size_t n = kept.size();
  std::vector<uint32_t> previous(n), next(n);
  std::vector<double> area(n, HUGE_VAL);
  for (size_t i = 0; i < n; ++i) {
    previous[i] = static_cast<uint32_t>(i == 0 ? 0 : i - 1);
    next[i] = static_cast<uint32_t>(i + 1 == n ? n - 1 : i + 1);
  }
  using Entry = std::pair<double, uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  for (size_t i = 1; i + 1 < n; ++i) {
    area[i] = triangleArea(kept[i - 1], kept[i], kept[i + 1]);
    heap.push({area[i], static_cast<uint32_t>(i)});
  }
  std::vector<uint8_t> removed(n, 0);
  size_t left = n;
  while (left > maxPoints && !heap.empty()) {
    const auto [value, i] = heap.top();
    heap.pop();
    if (removed[i] || value != area[i]) continue;  // stale
    removed[i] = 1;
    --left;
    const uint32_t a = previous[i], b = next[i];
    next[a] = b;
    previous[b] = a;
    for (const uint32_t k : {a, b}) {
      if (k == 0 || k + 1 == n) continue;
      area[k] = triangleArea(kept[previous[k]], kept[k], kept[next[k]]);
      heap.push({area[k], k});
    }
  }
  std::vector<Vec3> out;
  out.reserve(left);
  for (size_t i = 0; i < n; ++i) {
    if (!removed[i]) out.push_back(kept[i]);
  }
  return out;
}

}  // namespace gbsp
