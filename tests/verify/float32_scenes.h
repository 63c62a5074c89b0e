// What an exporter does to a level that was not built on the axes, as a test generator: a
// random rotation, a translation to large coordinates, positions rounded to float32 and every
// face fanned into triangles (glTF stores triangles). Plus scenes built for the failure this
// causes: rooms of shared walls, and pairs of faces at 1e-7 … 1e-4 rad from each other.
//
// Deterministic: the random numbers come from scenes::Random (std::mt19937_64, fully
// specified) with distributions computed here.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "scenes.h"

namespace gbsp::float32 {

// A rotation as a 3×3 matrix (rows), from a uniformly random unit quaternion.
struct Rotation {
  Vec3 row[3];
  Vec3 apply(const Vec3& p) const { return {dot(row[0], p), dot(row[1], p), dot(row[2], p)}; }
};

inline Rotation randomRotation(scenes::Random& r) {
  // Shoemake's method: three uniforms give a uniform unit quaternion.
  const double u1 = r.uniform(0, 1), u2 = r.uniform(0, 2 * M_PI), u3 = r.uniform(0, 2 * M_PI);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double w = a * std::sin(u2), x = a * std::cos(u2), y = b * std::sin(u3), z = b * std::cos(u3);
  Rotation m;
  m.row[0] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)};
  m.row[1] = {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)};
  m.row[2] = {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)};
  return m;
}

// Through a volatile: GCC 12's SLP vectorizer at -O3 drops a double → float → double round
// trip of neighbouring values.
inline double roundToFloat(double x) {
  volatile float narrowed = static_cast<float>(x);
  return static_cast<double>(narrowed);
}

struct ExportOptions {
  bool rotate = true;
  double translation = 1e4;  // each axis uniform in ±translation
  bool roundToFloat32 = true;
  bool triangulate = true;
  // Each brush a node at its centre (the mean of its corners, as binary32), its positions
  // binary32 values relative to it; the world position is the node's translation plus the
  // local position, in doubles, as the glTF reader computes it (no binary32 value then).
  bool nodeTransforms = false;
};

// The map as an exporter would write it (see the file comment); its point entities moved
// with it (their origins rounded to binary32 like the brushes' positions).
inline Map exportLike(Map map, uint64_t seed, const ExportOptions& options = {}) {
  scenes::Random r(seed ^ 0xF10A7F10A7ull);
  const Rotation rotation = randomRotation(r);
  const Vec3 offset{r.uniform(-options.translation, options.translation),
                    r.uniform(-options.translation, options.translation),
                    r.uniform(-options.translation, options.translation)};
  auto place = [&](const Vec3& position) { return (options.rotate ? rotation.apply(position) : position) + offset; };
  auto round = [](const Vec3& p) { return Vec3{roundToFloat(p.x), roundToFloat(p.y), roundToFloat(p.z)}; };
  for (MapEntity& entity : map.entities) {
    if (!entity.origin) continue;
    entity.origin = options.roundToFloat32 ? round(place(*entity.origin)) : place(*entity.origin);
  }
  for (Brush& brush : map.brushes) {
    Vec3 node{0, 0, 0};
    if (options.nodeTransforms) {
      size_t corners = 0;
      for (const Face& face : brush.faces) {
        for (const Vertex& v : face.vertices) node = node + place(v.position), ++corners;
      }
      node = round(node * (1.0 / double(std::max<size_t>(1, corners))));
    }
    std::vector<Face> faces;
    for (Face& face : brush.faces) {
      for (Vertex& v : face.vertices) {
        Vec3 p = place(v.position);
        if (options.nodeTransforms) {
          p = node + round(p - node);
        } else if (options.roundToFloat32) {
          p = round(p);
        }
        v.position = p;
        if (options.rotate) v.normal = rotation.apply(v.normal);
      }
      if (!options.triangulate || face.vertices.size() <= 3) {
        faces.push_back(std::move(face));
        continue;
      }
      for (size_t k = 1; k + 1 < face.vertices.size(); ++k) {
        Face triangle = face;
        triangle.vertices = {face.vertices[0], face.vertices[k], face.vertices[k + 1]};
        faces.push_back(std::move(triangle));
      }
    }
    brush.faces = std::move(faces);
  }
  // What the glTF reader finds in such a file's local positions (Map::float32Rounded).
  if (options.nodeTransforms && options.roundToFloat32) map.float32Rounded = true;
  return map;
}

// Rooms of a level: axis-aligned boxes sharing walls, floors and ceilings exactly (touching
// brushes give opposite-facing coplanar faces: the pairs that rounding tilts apart), with
// pillars, steps and an occasional wedge (a non-axial plane).
inline Map rooms(uint64_t seed) {
  scenes::Random r(seed);
  std::vector<Brush> brushes;
  const int roomsX = r.integer(1, 3), roomsY = r.integer(1, 2);
  const double size = double(r.integer(4, 16)) * 32.0, wall = 16.0, height = double(r.integer(4, 8)) * 32.0;
  for (int i = 0; i < roomsX; ++i) {
    for (int j = 0; j < roomsY; ++j) {
      const double x0 = i * size, y0 = j * size;
      const std::string room = "room" + std::to_string(i) + "_" + std::to_string(j);
      brushes.push_back(scenes::box(room + "_floor", {x0, y0, -wall}, {x0 + size, y0 + size, 0}));
      brushes.push_back(scenes::box(room + "_ceiling", {x0, y0, height}, {x0 + size, y0 + size, height + wall}));
      brushes.push_back(scenes::box(room + "_west", {x0, y0, 0}, {x0 + wall, y0 + size, height}));
      brushes.push_back(scenes::box(room + "_south", {x0 + wall, y0, 0}, {x0 + size, y0 + wall, height}));
      if (r.integer(0, 1)) {
        const double px = x0 + double(r.integer(2, 5)) * 16, py = y0 + double(r.integer(2, 5)) * 16;
        brushes.push_back(scenes::box(room + "_pillar", {px, py, 0}, {px + 32, py + 32, height}));
      }
      if (r.integer(0, 2) == 0) {
        const double sx = x0 + size * 0.5, sy = y0 + wall;
        for (int k = 0; k < 3; ++k) {
          brushes.push_back(scenes::box(room + "_step" + std::to_string(k), {sx, sy + 16 * k, 0},
                                        {sx + 64, sy + 16 * (k + 1), 8.0 * (k + 1)}));
        }
      }
      if (r.integer(0, 2) == 0) {
        // A wedge: a ramp against the south wall, its top a non-axial plane.
        Brush wedge;
        wedge.name = room + "_ramp";
        const double wx = x0 + wall + 8, wy = y0 + wall, length = double(r.integer(2, 6)) * 16, rise = 24;
        const Vec3 a{wx, wy, 0}, b{wx + 48, wy, 0}, c{wx + 48, wy + length, 0}, d{wx, wy + length, 0};
        const Vec3 e{wx, wy, rise}, f{wx + 48, wy, rise};
        wedge.faces.push_back(scenes::face({a, b, c, d}, {0, 0, -1}));
        wedge.faces.push_back(scenes::face({a, b, f, e}, {0, -1, 0}));
        wedge.faces.push_back(scenes::face({e, f, c, d}, {0, length, rise}));
        wedge.faces.push_back(scenes::face({a, d, e}, {-1, 0, 0}));
        wedge.faces.push_back(scenes::face({b, c, f}, {1, 0, 0}));
        brushes.push_back(std::move(wedge));
      }
    }
  }
  brushes.push_back(scenes::box("east", {roomsX * size, 0, 0}, {roomsX * size + wall, roomsY * size, height}));
  brushes.push_back(scenes::box("north", {0, roomsY * size, 0}, {roomsX * size, roomsY * size + wall, height}));
  return scenes::mapOf(std::move(brushes));
}

// A prism over a regular n-gon of radius `radius` around the z axis, from z = bottom(x, y)
// to z = top; `bottom` may tilt the lower face.
template <typename Bottom>
Brush prism(const std::string& name, int sides, double radius, double phase, Bottom bottom, double top) {
  std::vector<Vec3> low, high;
  for (int i = 0; i < sides; ++i) {
    const double a = phase + 2 * M_PI * i / sides;
    const double x = radius * std::cos(a), y = radius * std::sin(a);
    low.push_back({x, y, bottom(x, y)});
    high.push_back({x, y, top});
  }
  Brush brush;
  brush.name = name;
  brush.faces.push_back(scenes::face(low, {0, 0, -1}));
  brush.faces.push_back(scenes::face(high, {0, 0, 1}));
  for (int i = 0; i < sides; ++i) {
    const int j = (i + 1) % sides;
    const Vec3 outward{low[i].x + low[j].x, low[i].y + low[j].y, 0};
    brush.faces.push_back(scenes::face({low[i], low[j], high[j], high[i]}, outward));
  }
  return brush;
}

// Two many-sided slabs whose facing sides are tilted against each other by 1e-7 … 1e-4 rad
// around a random axis through their centre, plus boxes cutting both: the nearly parallel
// splitter of a float32 level, made on purpose. The ON band of one face's plane crosses the
// other face in a strip 2·epsilon / angle wide, which holds several of its vertices when the
// angle is small: the case where sending every ON vertex to both parts overlaps them.
//
// `bandTargeted`: instead of 1e-7 … 1e-4 rad at random, the angle that makes the ON band of a
// float32 map (epsilon 2^-18 of the extent, Tolerance) 0.05 to 2 times the slab's radius wide
// (3.8e-6 … 1.5e-4 rad): the scenes where the band holds several vertices of the other face.
inline Map nearlyParallelPair(uint64_t seed, bool bandTargeted = false) {
  scenes::Random r(seed);
  const double fraction = std::pow(10.0, r.uniform(std::log10(0.05), std::log10(2.0)));
  const double angle =
      (bandTargeted ? 2.0 * Tolerance::kFloat32Relative / fraction : std::pow(10.0, r.uniform(-7, -4))) *
      (r.integer(0, 1) ? 1 : -1);
  const double axisAngle = r.uniform(0, 2 * M_PI);
  const Vec3 across{-std::sin(axisAngle), std::cos(axisAngle), 0};
  const double extent = double(r.integer(16, 512));
  const double slope = std::tan(angle);
  const int sides = r.integer(6, 32);
  std::vector<Brush> brushes;
  brushes.push_back(prism(
      "lower", sides, extent, r.uniform(0, 1), [](double, double) { return -32.0; }, 0.0));
  // The upper slab's bottom: z = slope · (p · across), through the axis; slightly smaller or
  // larger than the lower slab, with its own corners.
  const double radius = extent * r.uniform(0.5, 1.2);
  brushes.push_back(prism(
      "upper", r.integer(6, 32), radius, r.uniform(0, 1),
      [&](double x, double y) { return slope * (x * across.x + y * across.y); }, 16.0));
  const int cutters = r.integer(1, 3);
  for (int i = 0; i < cutters; ++i) {
    const Vec3 lo{r.uniform(-extent, extent * 0.5), r.uniform(-extent, extent * 0.5), -8};
    brushes.push_back(
        scenes::box("cutter" + std::to_string(i), lo, {lo.x + r.uniform(8, extent), lo.y + r.uniform(8, extent), 24}));
  }
  return scenes::mapOf(std::move(brushes));
}

}  // namespace gbsp::float32
