// Polygon classification and splitting: the seed's clasifica_poligon and taie_poligon,
// with the seed's pseudocode bugs fixed (it cleared the output polygons inside the loop and
// added the original point where the intersection point was meant).
#include "geom/polygon.h"

#include <cmath>
#include <tuple>

namespace gbsp {

Vec3 newellVector(std::span<const Vertex> vertices) {
  Vec3 sum;
  const size_t count = vertices.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3& a = vertices[i].position;
    const Vec3& b = vertices[(i + 1) % count].position;
    sum.x += (a.y - b.y) * (a.z + b.z);
    sum.y += (a.z - b.z) * (a.x + b.x);
    sum.z += (a.x - b.x) * (a.y + b.y);
  }
  return sum;
}

double polygonArea(std::span<const Vertex> vertices) { return 0.5 * length(newellVector(vertices)); }

std::optional<Plane> polygonPlane(std::span<const Vertex> vertices) {
  if (vertices.size() < 3) return std::nullopt;
  Vec3 centroid;
  for (const Vertex& v : vertices) {
    if (!isFinite(v.position)) return std::nullopt;
    centroid = centroid + v.position;
  }
  centroid = centroid * (1.0 / static_cast<double>(vertices.size()));
  // Newell's sum on coordinates relative to the centroid: the same normal, with far less
  // cancellation for polygons far from the origin.
  Vec3 sum;
  const size_t count = vertices.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3 a = vertices[i].position - centroid;
    const Vec3 b = vertices[(i + 1) % count].position - centroid;
    sum.x += (a.y - b.y) * (a.z + b.z);
    sum.y += (a.z - b.z) * (a.x + b.x);
    sum.z += (a.x - b.x) * (a.y + b.y);
  }
  const double len = length(sum);
  if (!(len > 0.0) || !std::isfinite(len)) return std::nullopt;
  Plane plane;
  plane.normal = sum * (1.0 / len);
  plane.distance = dot(plane.normal, centroid);
  return plane;
}

double maxPlaneDeviation(std::span<const Vertex> vertices, const Plane& plane) {
  double worst = 0.0;
  for (const Vertex& v : vertices) worst = std::max(worst, std::abs(plane.signedDistance(v.position)));
  return worst;
}

Classification classifyPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon) {
  bool anyFront = false;
  bool anyBack = false;
  for (const Vertex& v : vertices) {
    const Side side = classifyDistance(plane.signedDistance(v.position), epsilon);
    anyFront |= side == Side::Front;
    anyBack |= side == Side::Back;
    if (anyFront && anyBack) return Classification::Spanning;
  }
  if (anyFront) return Classification::Front;
  if (anyBack) return Classification::Back;
  return Classification::Coincident;
}

namespace {

bool lexicographicallyLess(const Vec3& a, const Vec3& b) {
  return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
}

Vertex interpolate(const Vertex& a, const Vertex& b, double t) {
  return Vertex{lerp(a.position, b.position, t), lerp(a.normal, b.normal, t), lerp(a.uv, b.uv, t)};
}

}  // namespace

Vertex edgeIntersection(const Vertex& a, const Vertex& b, const Plane& plane) {
  // Canonical order: the same edge walked in either direction yields the same point.
  const bool swap = lexicographicallyLess(b.position, a.position);
  const Vertex& from = swap ? b : a;
  const Vertex& to = swap ? a : b;
  const double dFrom = plane.signedDistance(from.position);
  const double dTo = plane.signedDistance(to.position);
  // t = −(s·n + d) / ((e − s)·n) of the seed, written with the two signed distances; the
  // caller guarantees they have opposite signs, so the denominator is not zero.
  const double t = dFrom / (dFrom - dTo);
  return interpolate(from, to, t);
}

std::vector<Vertex> removeDuplicateVertices(std::span<const Vertex> vertices) {
  std::vector<Vertex> out;
  out.reserve(vertices.size());
  for (const Vertex& v : vertices) {
    if (out.empty() || !(out.back().position == v.position)) out.push_back(v);
  }
  while (out.size() > 1 && out.front().position == out.back().position) out.pop_back();
  return out;
}

SplitResult splitPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon) {
  SplitResult result;
  const size_t count = vertices.size();
  result.back.reserve(count + 2);
  result.front.reserve(count + 2);

  // Classify each vertex once; the loop then looks at edge i → i+1.
  std::vector<double> distance(count);
  std::vector<Side> side(count);
  for (size_t i = 0; i < count; ++i) {
    distance[i] = plane.signedDistance(vertices[i].position);
    side[i] = classifyDistance(distance[i], epsilon);
  }

  for (size_t i = 0; i < count; ++i) {
    const size_t next = (i + 1) % count;
    const Vertex& current = vertices[i];
    if (side[i] != Side::Front) result.back.push_back(current);
    if (side[i] != Side::Back) result.front.push_back(current);
    const bool crosses = (side[i] == Side::Front && side[next] == Side::Back) ||
                         (side[i] == Side::Back && side[next] == Side::Front);
    if (crosses) {
      const Vertex cut = edgeIntersection(current, vertices[next], plane);
      result.back.push_back(cut);
      result.front.push_back(cut);
    }
  }

  result.back = removeDuplicateVertices(result.back);
  result.front = removeDuplicateVertices(result.front);
  if (result.back.size() < 3) result.back.clear();
  if (result.front.size() < 3) result.front.clear();
  return result;
}

}  // namespace gbsp
