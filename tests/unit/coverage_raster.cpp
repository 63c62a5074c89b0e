#include "coverage_raster.h"

#include <algorithm>
#include <cmath>

namespace gbsp::testing {

namespace {

struct CameraPoint {
  double x = 0.0, y = 0.0, z = 0.0;
};

bool lexicographicallyLess(const CameraPoint& a, const CameraPoint& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// A clipping plane of camera space: the points with a·x + b·y + c·z − d >= 0 are kept.
struct ClipPlane {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  double at(const CameraPoint& p) const { return a * p.x + b * p.y + c * p.z - d; }
};

// Sutherland–Hodgman by one plane. The cut point of an edge is computed from its
// lexicographically smaller endpoint, so the same edge of two fragments is cut at the same
// point whichever way each walks it.
void clip(std::vector<CameraPoint>& polygon, const ClipPlane& plane, std::vector<CameraPoint>& scratch) {
  scratch.clear();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const CameraPoint& p = polygon[i];
    const CameraPoint& q = polygon[(i + 1) % n];
    const double fp = plane.at(p), fq = plane.at(q);
    if (fp >= 0.0) scratch.push_back(p);
    if ((fp >= 0.0) != (fq >= 0.0)) {
      const bool swap = lexicographicallyLess(q, p);
      const CameraPoint& from = swap ? q : p;
      const CameraPoint& to = swap ? p : q;
      const double fFrom = swap ? fq : fp, fTo = swap ? fp : fq;
      const double t = fFrom / (fFrom - fTo);
      scratch.push_back({from.x + (to.x - from.x) * t, from.y + (to.y - from.y) * t, from.z + (to.z - from.z) * t});
    }
  }
  polygon.swap(scratch);
}

constexpr int kSubpixelBits = 8;
constexpr int64_t kSubpixel = int64_t(1) << kSubpixelBits;
constexpr double kNear = 1e-2;
constexpr double kGuard = 2.0;  // the guard band: clip where the view is this many times as wide

// An edge owns the pixel centres on it when it points down the screen (+y), or exactly left:
// the same as moving every centre by an infinitesimal (−1, −ε), so of two fragments sharing an
// edge (walked opposite ways) exactly one owns each centre on it, corners included.
bool ownsCentresOn(int64_t dx, int64_t dy) { return dy > 0 || (dy == 0 && dx < 0); }

// Covers the pixel centres inside the triangle (fixed-point corners), either way round; a
// triangle without area covers none.
void fillTriangle(const int64_t (&xIn)[3], const int64_t (&yIn)[3], int width, int height,
                  std::vector<uint8_t>& covered) {
  int64_t x[3] = {xIn[0], xIn[1], xIn[2]}, y[3] = {yIn[0], yIn[1], yIn[2]};
  const int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
  if (area == 0) return;
  if (area < 0) {
    std::swap(x[1], x[2]);
    std::swap(y[1], y[2]);
  }
  const int64_t minX = std::min({x[0], x[1], x[2]}), maxX = std::max({x[0], x[1], x[2]});
  const int64_t minY = std::min({y[0], y[1], y[2]}), maxY = std::max({y[0], y[1], y[2]});
  // Pixel x has its centre at x·256 + 128.
  const int x0 = int(std::max<int64_t>(0, (minX - kSubpixel / 2 + kSubpixel - 1) >> kSubpixelBits));
  const int x1 = int(std::min<int64_t>(width - 1, (maxX - kSubpixel / 2) >> kSubpixelBits));
  const int y0 = int(std::max<int64_t>(0, (minY - kSubpixel / 2 + kSubpixel - 1) >> kSubpixelBits));
  const int y1 = int(std::min<int64_t>(height - 1, (maxY - kSubpixel / 2) >> kSubpixelBits));
  for (int py = y0; py <= y1; ++py) {
    const int64_t cy = int64_t(py) * kSubpixel + kSubpixel / 2;
    for (int px = x0; px <= x1; ++px) {
      const int64_t cx = int64_t(px) * kSubpixel + kSubpixel / 2;
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) {
        const int j = (i + 1) % 3;
        const int64_t dx = x[j] - x[i], dy = y[j] - y[i];
        const int64_t e = dx * (cy - y[i]) - dy * (cx - x[i]);
        inside = e > 0 || (e == 0 && ownsCentresOn(dx, dy));
      }
      if (inside) covered[size_t(py) * width + px] = 1;
    }
  }
}

}  // namespace

CoverageView CoverageView::cube(const Vec3& eye, int direction, int width, int height, double yaw, double pitch) {
  static const Vec3 kForward[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  // The turn: pitch about x, then yaw about z.
  auto turn = [&](const Vec3& v) {
    const Vec3 p{v.x, v.y * std::cos(pitch) - v.z * std::sin(pitch), v.y * std::sin(pitch) + v.z * std::cos(pitch)};
    return Vec3{p.x * std::cos(yaw) - p.y * std::sin(yaw), p.x * std::sin(yaw) + p.y * std::cos(yaw), p.z};
  };
  CoverageView view;
  view.eye = eye;
  const Vec3 forward = kForward[direction];
  const Vec3 worldUp = direction >= 4 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
  const Vec3 right = cross(forward, worldUp);
  view.forward = turn(forward);
  view.right = turn(right);
  view.up = turn(cross(right, forward));
  view.width = width;
  view.height = height;
  return view;
}

Vec3 CoverageView::pixelRay(int x, int y) const {
  const double half = 0.5 * width;
  const double u = (x + 0.5 - half) / half * tanHalfWidth;
  const double v = (0.5 * height - (y + 0.5)) / half * tanHalfWidth;
  return forward + right * u + up * v;
}

std::vector<uint32_t> allFragments(const Tree& tree) {
  std::vector<uint32_t> list(tree.fragments.size());
  for (uint32_t f = 0; f < list.size(); ++f) list[f] = f;
  return list;
}

std::vector<uint8_t> renderCoverage(const Tree& tree, std::span<const uint32_t> fragments, const CoverageView& view) {
  const int width = view.width, height = view.height;
  std::vector<uint8_t> covered(size_t(width) * height, 0);
  const double half = 0.5 * width;
  const double t = view.tanHalfWidth;
  const double aspect = double(height) / double(width);
  const ClipPlane planes[5] = {{0, 0, 1, kNear},
                               {-1, 0, kGuard * t, 0},
                               {1, 0, kGuard * t, 0},
                               {0, -1, kGuard * t * aspect, 0},
                               {0, 1, kGuard * t * aspect, 0}};
  std::vector<CameraPoint> polygon, scratch;
  std::vector<int64_t> sx, sy;
  for (uint32_t f : fragments) {
    const Fragment& fragment = tree.fragments[f];
    if (fragment.node < tree.nodes.size()) {
      const Node& node = tree.nodes[fragment.node];
      const double side = tree.planes[node.plane].signedDistance(view.eye);
      const bool same = f < node.firstFragment + node.sameCount;
      if (!(same ? side > 0.0 : side < 0.0)) continue;  // facing away, or seen edge-on
    }
    polygon.clear();
    for (uint32_t k = 0; k < fragment.vertexCount; ++k) {
      const Vec3 d = tree.vertices[fragment.firstVertex + k] - view.eye;
      polygon.push_back({dot(d, view.right), dot(d, view.up), dot(d, view.forward)});
    }
    for (const ClipPlane& plane : planes) {
      if (polygon.size() < 3) break;
      clip(polygon, plane, scratch);
    }
    if (polygon.size() < 3) continue;
    sx.clear();
    sy.clear();
    for (const CameraPoint& p : polygon) {
      sx.push_back(std::llround((half + half * (p.x / p.z) / t) * double(kSubpixel)));
      sy.push_back(std::llround((0.5 * height - half * (p.y / p.z) / t) * double(kSubpixel)));
    }
    for (size_t k = 1; k + 1 < sx.size(); ++k) {
      const int64_t x[3] = {sx[0], sx[k], sx[k + 1]}, y[3] = {sy[0], sy[k], sy[k + 1]};
      fillTriangle(x, y, width, height, covered);
    }
  }
  return covered;
}

}  // namespace gbsp::testing
