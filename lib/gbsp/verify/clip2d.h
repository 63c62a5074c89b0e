// Convex polygons in a plane for the oracle's overlap checks (private to lib/gbsp/verify): the
// area of the intersection of two projected fragments (counter-clockwise, convex up to
// epsilon) by Sutherland–Hodgman, and a polygon's outward edge lines.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/polygon.h"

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

// The lines through a convex polygon's edges in its plane (normal `n`), as planes
// perpendicular to it whose fronts face away from the polygon; edges without length are left out.
inline std::vector<Plane> outwardEdgeLines(std::span<const Vertex> polygon, const Vec3& n) {
  Vec3 centre{0.0, 0.0, 0.0};
  for (const Vertex& v : polygon) centre = centre + v.position;
  centre = centre * (1.0 / static_cast<double>(polygon.size()));
  std::vector<Plane> lines;
  lines.reserve(polygon.size());
  for (size_t e = 0; e < polygon.size(); ++e) {
    const Vec3 p = polygon[e].position, q = polygon[(e + 1) % polygon.size()].position;
    Vec3 m = cross(q - p, n);
    const double length = std::sqrt(dot(m, m));
    if (!(length > 1e-12)) continue;
    m = m * (1.0 / length);
    if (dot(m, centre - p) > 0.0) m = -m;
    lines.push_back(Plane{m, dot(m, p)});
  }
  return lines;
}

}  // namespace gbsp::verify_clip
