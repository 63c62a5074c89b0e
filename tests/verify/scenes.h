// Generated robustness scenes for the oracle tests: each returns a Map built from a seed,
// deterministic for a given standard library (std::mt19937_64 is fully specified; the
// distributions are computed here by hand so that they are too).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gbsp/geom/polygon.h"
#include "gbsp/model/map.h"

namespace gbsp::scenes {

class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * (double(engine_() >> 11) * 0x1p-53); }
  int integer(int lo, int hi) { return lo + int(engine_() % uint64_t(hi - lo + 1)); }

 private:
  std::mt19937_64 engine_;
};

// A face through `points`, wound so that its normal points along `outward` (any vector
// with a positive dot product with the wanted normal).
inline Face face(std::vector<Vec3> points, const Vec3& outward) {
  std::vector<Vertex> vertices;
  for (const Vec3& p : points) vertices.push_back(Vertex{p, {}, {}});
  if (dot(newellVector(vertices), outward) < 0.0) std::reverse(vertices.begin(), vertices.end());
  Face f;
  f.vertices = std::move(vertices);
  return f;
}

inline Brush box(const std::string& name, const Vec3& lo, const Vec3& hi) {
  Brush b;
  b.name = name;
  const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  b.faces.push_back(face({{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}}, {-1, 0, 0}));
  b.faces.push_back(face({{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}}, {1, 0, 0}));
  b.faces.push_back(face({{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}}, {0, -1, 0}));
  b.faces.push_back(face({{x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}}, {0, 1, 0}));
  b.faces.push_back(face({{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}}, {0, 0, -1}));
  b.faces.push_back(face({{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}}, {0, 0, 1}));
  return b;
}

inline Map mapOf(std::vector<Brush> brushes) {
  Map map;
  map.sourceFile = "generated";
  map.brushes = std::move(brushes);
  return map;
}

inline Vec3 randomPoint(Random& r, double extent) {
  return {r.uniform(-extent, extent), r.uniform(-extent, extent), r.uniform(-extent, extent)};
}

// Random triangles and quads crossing each other anywhere in a box.
inline Map randomSoup(uint64_t seed) {
  Random r(seed);
  Brush soup;
  soup.name = "soup";
  const int count = r.integer(4, 16);
  for (int i = 0; i < count; ++i) {
    const Vec3 a = randomPoint(r, 10), b = randomPoint(r, 10), c = randomPoint(r, 10);
    soup.faces.push_back(face({a, b, c}, cross(b - a, c - a)));
  }
  return mapOf({soup});
}

// Overlapping axis-aligned boxes with integer corners: many exactly coplanar faces.
inline Map gridRooms(uint64_t seed) {
  Random r(seed);
  std::vector<Brush> brushes;
  const int count = r.integer(2, 7);
  for (int i = 0; i < count; ++i) {
    const Vec3 lo{double(r.integer(-8, 4)), double(r.integer(-8, 4)), double(r.integer(-8, 4))};
    const Vec3 hi{lo.x + r.integer(1, 6), lo.y + r.integer(1, 6), lo.z + r.integer(1, 6)};
    brushes.push_back(box("room" + std::to_string(i), lo, hi));
  }
  return mapOf(std::move(brushes));
}

// A floor with faces a few epsilons above it, slightly tilted, and boxes cutting them.
inline Map nearlyCoplanarSlivers(uint64_t seed) {
  Random r(seed);
  const double epsilon = 1e-8;  // the tolerance of a map of extent 10 (Tolerance::forExtent)
  std::vector<Brush> brushes;
  brushes.push_back(box("floor", {-10, -10, -1}, {10, 10, 0}));
  Brush slivers;
  slivers.name = "slivers";
  const int count = r.integer(2, 6);
  for (int i = 0; i < count; ++i) {
    const double offsets[] = {0.1, 0.49, 0.51, 1.0, 2.0, 10.0, 1e3};
    const double h = offsets[r.integer(0, 6)] * epsilon * (r.integer(0, 1) ? 1 : -1);
    const double tilt = r.uniform(-1, 1) * epsilon * 0.1;
    const Vec3 a{r.uniform(-9, 0), r.uniform(-9, 0), h};
    const Vec3 b{r.uniform(1, 9), r.uniform(-9, 0), h + tilt};
    const Vec3 c{r.uniform(-4, 4), r.uniform(1, 9), h - tilt};
    slivers.faces.push_back(face({a, b, c}, {0, 0, r.integer(0, 1) ? 1.0 : -1.0}));
  }
  brushes.push_back(slivers);
  const int cutters = r.integer(0, 2);
  for (int i = 0; i < cutters; ++i) {
    const Vec3 lo{r.uniform(-8, 6), r.uniform(-8, 6), -0.5};
    brushes.push_back(box("cutter" + std::to_string(i), lo, {lo.x + r.uniform(0.5, 3), lo.y + r.uniform(0.5, 3), 2}));
  }
  return mapOf(std::move(brushes));
}

// Boxes and triangles whose coordinates are near 1e6 units.
inline Map farFromOrigin(uint64_t seed) {
  Random r(seed);
  const Vec3 origin{1e6, -1e6, r.uniform(-1e6, 1e6)};
  std::vector<Brush> brushes;
  const int count = r.integer(2, 5);
  for (int i = 0; i < count; ++i) {
    const Vec3 lo = origin + randomPoint(r, 100);
    brushes.push_back(
        box("far" + std::to_string(i), lo, lo + Vec3{r.uniform(1, 50), r.uniform(1, 50), r.uniform(1, 50)}));
  }
  Brush soup;
  soup.name = "farsoup";
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = origin + randomPoint(r, 100), b = origin + randomPoint(r, 100), c = origin + randomPoint(r, 100);
    soup.faces.push_back(face({a, b, c}, cross(b - a, c - a)));
  }
  brushes.push_back(soup);
  return mapOf(std::move(brushes));
}

// Features near 1e-4 units: tiny boxes and thin plates next to a unit box.
inline Map tinyFeatures(uint64_t seed) {
  Random r(seed);
  std::vector<Brush> brushes;
  brushes.push_back(box("unit", {0, 0, 0}, {1, 1, 1}));
  const int count = r.integer(2, 6);
  for (int i = 0; i < count; ++i) {
    const double size = 1e-4 * r.uniform(0.5, 3);
    const Vec3 lo{r.uniform(-0.2, 1.2), r.uniform(-0.2, 1.2), r.uniform(-0.2, 1.2)};
    const Vec3 hi = lo + Vec3{size, size * r.uniform(0.5, 2), r.integer(0, 1) ? size : r.uniform(0.1, 1)};
    brushes.push_back(box("tiny" + std::to_string(i), lo, hi));
  }
  return mapOf(std::move(brushes));
}

// Boxes whose corners lie on other boxes' edges (T-junctions), at non-dyadic coordinates.
inline Map tJunctions(uint64_t seed) {
  Random r(seed);
  std::vector<Brush> brushes;
  const double w = r.integer(2, 9) / 3.0, h = r.integer(1, 7) / 7.0, depth = r.integer(1, 5) / 10.0;
  brushes.push_back(box("base", {0, 0, 0}, {w, w, depth}));
  const int parts = r.integer(2, 5);
  double y = 0.0;
  for (int i = 0; i < parts; ++i) {
    const double next = i + 1 == parts ? w : y + (w - y) * r.uniform(0.2, 0.7);
    brushes.push_back(box("side" + std::to_string(i), {w, y, 0}, {w + h, next, depth}));
    brushes.push_back(box("top" + std::to_string(i), {y, 0, depth}, {next, w * 0.5, depth + h}));
    y = next;
  }
  return mapOf(std::move(brushes));
}

// A convex polyhedron approximating a sphere (latitude-longitude quads, triangles at the
// poles), randomly rotated: every polygon is in front of every other, a chain as deep as
// the face count.
inline Map convexMesh(uint64_t seed, int minRings = 3, int maxRings = 6) {
  Random r(seed);
  const int rings = r.integer(minRings, maxRings), sectors = r.integer(2 * minRings, 2 * maxRings);
  const double radius = r.uniform(0.5, 50);
  const Vec3 center = randomPoint(r, 20);
  // A random rotation from three angles.
  const double a = r.uniform(0, 6.28), b = r.uniform(0, 6.28), c = r.uniform(0, 6.28);
  auto rotate = [&](Vec3 p) {
    p = {p.x * std::cos(a) - p.y * std::sin(a), p.x * std::sin(a) + p.y * std::cos(a), p.z};
    p = {p.x, p.y * std::cos(b) - p.z * std::sin(b), p.y * std::sin(b) + p.z * std::cos(b)};
    p = {p.x * std::cos(c) - p.z * std::sin(c), p.y, p.x * std::sin(c) + p.z * std::cos(c)};
    return p;
  };
  auto point = [&](int ring, int sector) {
    const double theta = M_PI * ring / rings, phi = 2 * M_PI * sector / sectors;
    return center +
           rotate(Vec3{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)} * radius);
  };
  Brush sphere;
  sphere.name = "sphere";
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sectors; ++j) {
      std::vector<Vec3> corners;
      if (i != 0) corners.push_back(point(i, j));
      corners.push_back(point(i + 1, j));
      if (i + 1 != rings) corners.push_back(point(i + 1, j + 1));
      corners.push_back(point(i, j + 1));
      Vec3 mid;
      for (const Vec3& p : corners) mid = mid + p;
      sphere.faces.push_back(face(corners, mid * (1.0 / corners.size()) - center));
    }
  }
  return mapOf({sphere});
}

}  // namespace gbsp::scenes
