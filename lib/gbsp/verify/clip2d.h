// 2D convex clipping for the oracle's overlap checks (private to lib/gbsp/verify): the area
// of the intersection of two projected fragments (counter-clockwise, convex up to epsilon),
// by Sutherland–Hodgman.
#pragma once

#include <algorithm>
#include <vector>

namespace gbsp::verify_clip {

struct Point2 {
  double u = 0.0, v = 0.0;
};

inline double twiceArea2(const std::vector<Point2>& polygon) {
  double sum = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % polygon.size()];
    sum += a.u * b.v - a.v * b.u;
  }
  return sum;
}

inline double intersectionTwiceArea(const std::vector<Point2>& subject, const std::vector<Point2>& clip) {
  std::vector<Point2> output = subject, input;
  for (size_t i = 0; i < clip.size() && !output.empty(); ++i) {
    const Point2& a = clip[i];
    const Point2& b = clip[(i + 1) % clip.size()];
    auto side = [&](const Point2& p) { return (b.u - a.u) * (p.v - a.v) - (b.v - a.v) * (p.u - a.u); };
    input.swap(output);
    output.clear();
    for (size_t k = 0; k < input.size(); ++k) {
      const Point2& p = input[k];
      const Point2& q = input[(k + 1) % input.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0.0) output.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0)) {
        const double t = sp / (sp - sq);
        output.push_back(Point2{p.u + (q.u - p.u) * t, p.v + (q.v - p.v) * t});
      }
    }
  }
  return output.size() < 3 ? 0.0 : std::max(0.0, twiceArea2(output));
}

}  // namespace gbsp::verify_clip
