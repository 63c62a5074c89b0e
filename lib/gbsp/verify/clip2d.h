// Convex polygons in a plane for the oracle's overlap checks (private to lib/gbsp/verify): the
// area of the intersection of two projected fragments (counter-clockwise, convex up to
// epsilon) by Sutherland–Hodgman, a polygon's corners, and its outward edge lines.
//
// A fragment may have vertices on its edges: the T-junction repair (lib/gbsp/space/
// tjunctions.h) adds there the corners of neighbouring fragments, each within epsilon of the
// edge's line. Such a vertex is a point of the edge, not a corner: the edge's line is the one
// through the corners at its ends. A line through a short piece of the edge (from a corner to a
// vertex just beside it, off the line by rounding) would point anywhere, so the checks take a
// polygon's edge lines, and clip by it, through its corners only.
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

// The corners of a polygon (convex up to epsilon): its vertices without those lying within
// `epsilon` of the segment between their neighbouring corners (removed one at a time until
// none is left), never fewer than three (a sliver thinner than epsilon keeps three).
inline std::vector<Vec3> cornersOf(std::span<const Vec3> polygon, double epsilon) {
  std::vector<Vec3> corners(polygon.begin(), polygon.end());
  auto onChord = [&](const Vec3& u, const Vec3& v, const Vec3& w) {
    const Vec3 chord = w - u, offset = v - u;
    const double length2 = dot(chord, chord);
    if (!(length2 > 0.0)) return v == u;
    const double t = dot(offset, chord) / length2;
    if (!(t >= 0.0 && t <= 1.0)) return false;
    const Vec3 c = cross(chord, offset);
    return dot(c, c) <= epsilon * epsilon * length2;
  };
  for (bool removed = true; removed;) {
    removed = false;
    for (size_t k = 0; k < corners.size() && corners.size() > 3;) {
      const size_t m = corners.size();
      if (onChord(corners[(k + m - 1) % m], corners[k], corners[(k + 1) % m])) {
        corners.erase(corners.begin() + static_cast<std::ptrdiff_t>(k));
        removed = true;
      } else {
        ++k;
      }
    }
  }
  return corners;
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
// perpendicular to it whose fronts face away from the polygon; edges without length are left
// out. `polygon` should be its corners (cornersOf).
inline std::vector<Plane> outwardEdgeLines(std::span<const Vec3> polygon, const Vec3& n) {
  Vec3 centre{0.0, 0.0, 0.0};
  for (const Vec3& v : polygon) centre = centre + v;
  centre = centre * (1.0 / static_cast<double>(polygon.size()));
  std::vector<Plane> lines;
  lines.reserve(polygon.size());
  for (size_t e = 0; e < polygon.size(); ++e) {
    const Vec3 p = polygon[e], q = polygon[(e + 1) % polygon.size()];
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
