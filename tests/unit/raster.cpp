#include "raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gbsp::testing {

namespace {

Vec3 normalized(const Vec3& v) { return v * (1.0 / length(v)); }

struct ScreenPolygon {
  std::vector<double> x, y;  // pixel coordinates of the clipped, projected polygon
  Plane plane;               // world plane for exact per-pixel depth
  bool valid = false;
};

// A fragment's corners: its vertices without those within the tree's epsilon of the segment
// between the corners beside them (the corners of neighbours the T-junction repair puts on its
// edges, lib/gbsp/space/tjunctions.h), never fewer than three. A vertex just beside a corner
// would otherwise give an edge line pointing anywhere, and the inside test below cuts by
// every edge line.
std::vector<Vec3> cornersOf(const Tree& tree, const Fragment& fragment) {
  std::vector<Vec3> corners;
  for (uint32_t i = 0; i < fragment.vertexCount; ++i) corners.push_back(tree.vertices[fragment.firstVertex + i]);
  const double epsilon = tree.epsilon;
  for (bool removed = true; removed;) {
    removed = false;
    for (size_t k = 0; k < corners.size() && corners.size() > 3;) {
      const size_t m = corners.size();
      const Vec3 u = corners[(k + m - 1) % m], v = corners[k], w = corners[(k + 1) % m];
      const Vec3 chord = w - u, offset = v - u;
      const double length2 = dot(chord, chord), t = length2 > 0.0 ? dot(offset, chord) / length2 : -1.0;
      const Vec3 c = cross(chord, offset);
      if (t >= 0.0 && t <= 1.0 && dot(c, c) <= epsilon * epsilon * length2) {
        corners.erase(corners.begin() + static_cast<std::ptrdiff_t>(k));
        removed = true;
      } else {
        ++k;
      }
    }
  }
  return corners;
}

// Clips to the near plane in camera space and projects to pixels.
ScreenPolygon project(const Tree& tree, const Fragment& fragment, const Camera& c) {
  struct CameraPoint {
    double x, y, z;
  };
  std::vector<CameraPoint> in, out;
  for (const Vec3& corner : cornersOf(tree, fragment)) {
    const Vec3 d = corner - c.eye;
    in.push_back({dot(d, c.right), dot(d, c.up), dot(d, c.forward)});
  }
  const double zNear = 1e-4;
  for (size_t i = 0; i < in.size(); ++i) {
    const CameraPoint& a = in[i];
    const CameraPoint& b = in[(i + 1) % in.size()];
    const bool aIn = a.z >= zNear, bIn = b.z >= zNear;
    if (aIn) out.push_back(a);
    if (aIn != bIn) {
      const double t = (zNear - a.z) / (b.z - a.z);
      out.push_back({a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, zNear});
    }
  }
  ScreenPolygon s;
  if (out.size() < 3) return s;
  const double half = 0.5 * c.width;
  for (const CameraPoint& p : out) {
    s.x.push_back(half + half * (p.x / p.z) / c.tanHalfFov);
    s.y.push_back(0.5 * c.height - 0.5 * c.height * (p.y / p.z) / c.tanHalfFov);
  }
  s.plane = tree.planes[tree.sourcePolygons[fragment.sourcePolygon].plane];
  s.valid = true;
  return s;
}

}  // namespace

Camera Camera::lookingAt(const Vec3& eye, const Vec3& target, int size) {
  Camera c;
  c.eye = eye;
  c.forward = normalized(target - eye);
  Vec3 worldUp{0, 0, 1};
  if (std::abs(dot(worldUp, c.forward)) > 0.95) worldUp = Vec3{0, 1, 0};
  c.right = normalized(cross(c.forward, worldUp));
  c.up = cross(c.right, c.forward);
  c.width = c.height = size;
  return c;
}

RasterComparison compareDrawOrder(const Tree& tree, std::span<const uint32_t> order, const Camera& c) {
  const size_t pixels = size_t(c.width) * c.height;
  const uint32_t none = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> painter(pixels, none), nearest(pixels, none);
  std::vector<double> painterDepth(pixels, 0.0), nearestDepth(pixels, std::numeric_limits<double>::infinity());
  std::vector<uint8_t> onEdge(pixels, 0);

  auto rasterize = [&](uint32_t f, bool depthTest) {
    const ScreenPolygon s = project(tree, tree.fragments[f], c);
    if (!s.valid) return;
    const double minX = *std::min_element(s.x.begin(), s.x.end());
    const double maxX = *std::max_element(s.x.begin(), s.x.end());
    const double minY = *std::min_element(s.y.begin(), s.y.end());
    const double maxY = *std::max_element(s.y.begin(), s.y.end());
    const int x0 = std::max(0, int(std::floor(minX))), x1 = std::min(c.width - 1, int(std::ceil(maxX)));
    const int y0 = std::max(0, int(std::floor(minY))), y1 = std::min(c.height - 1, int(std::ceil(maxY)));
    // Orientation of the projected polygon, to accept either winding.
    double area = 0.0;
    for (size_t i = 0; i < s.x.size(); ++i) {
      const size_t j = (i + 1) % s.x.size();
      area += s.x[i] * s.y[j] - s.x[j] * s.y[i];
    }
    if (area == 0.0) return;
    const double sign = area > 0 ? 1.0 : -1.0;
    for (int py = y0; py <= y1; ++py) {
      for (int px = x0; px <= x1; ++px) {
        const double cx = px + 0.5, cy = py + 0.5;
        bool inside = true, edge = false;
        for (size_t i = 0; i < s.x.size() && inside; ++i) {
          const size_t j = (i + 1) % s.x.size();
          const double ex = s.x[j] - s.x[i], ey = s.y[j] - s.y[i];
          const double e = sign * (ex * (cy - s.y[i]) - ey * (cx - s.x[i]));
          const double len = std::hypot(ex, ey);
          if (e < -1e-7 * len)
            inside = false;
          else if (e <= 1e-7 * len)
            edge = true;
        }
        if (!inside) continue;
        // Exact depth along the pixel's ray from the fragment's plane.
        const double ndcX = (cx / (0.5 * c.width) - 1.0) * c.tanHalfFov;
        const double ndcY = (1.0 - cy / (0.5 * c.height)) * c.tanHalfFov;
        const Vec3 ray = c.forward + c.right * ndcX + c.up * ndcY;
        const double denominator = dot(s.plane.normal, ray);
        if (denominator == 0.0) continue;
        const double t = -s.plane.signedDistance(c.eye) / denominator;
        if (!(t > 0.0)) continue;
        const size_t p = size_t(py) * c.width + px;
        if (edge) onEdge[p] = 1;
        if (depthTest) {
          if (t < nearestDepth[p]) {
            nearestDepth[p] = t;
            nearest[p] = f;
          }
        } else {
          painter[p] = f;
          painterDepth[p] = t;
        }
      }
    }
  };

  for (uint32_t f : order) rasterize(f, false);
  for (uint32_t f = 0; f < tree.fragments.size(); ++f) rasterize(f, true);

  RasterComparison result;
  for (size_t p = 0; p < pixels; ++p) {
    if (nearest[p] == none) continue;
    ++result.pixelsCovered;
    if (painter[p] == nearest[p]) continue;
    const double tolerance = 1e-7 * std::max(1.0, nearestDepth[p]);
    if (painter[p] != none && painterDepth[p] - nearestDepth[p] <= tolerance)
      ++result.depthTies;
    else if (onEdge[p])
      ++result.edgeTies;
    else
      ++result.mismatches;
  }
  return result;
}

}  // namespace gbsp::testing
