// Convex planar polygons with per-vertex attributes, and the two operations the BSP build
// rests on: classification against a plane and splitting by a plane (the BSP article of the
// seed, functions clasifica_poligon and taie_poligon).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "geom/plane.h"
#include "geom/vec.h"

namespace gbsp {

// One polygon corner. Attributes are interpolated linearly with the position when an edge
// is cut, exactly as graphics hardware interpolates them across a face.
struct Vertex {
  Vec3 position;
  Vec3 normal;  // zero when the input gave none
  Vec2 uv;      // zero when the input gave none
  friend bool operator==(const Vertex&, const Vertex&) = default;
};

// The plane through a polygon by Newell's method (robust for any planar polygon, exact
// normal direction for triangles up to rounding), passing through the vertex centroid.
// Empty when the polygon has no area (fewer than 3 vertices, collinear, or non-finite).
std::optional<Plane> polygonPlane(std::span<const Vertex> vertices);

// Twice-area vector (Newell sum); its length is twice the polygon's area.
Vec3 newellVector(std::span<const Vertex> vertices);
double polygonArea(std::span<const Vertex> vertices);

// The largest distance of any vertex from `plane`.
double maxPlaneDeviation(std::span<const Vertex> vertices, const Plane& plane);

// Classifies a polygon against a plane: Front or Back when every vertex is on that side or
// ON; Spanning when some vertex is in front and some behind by more than epsilon;
// Coincident when every vertex is ON.
Classification classifyPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon);

// The seed's triangle example gives back: A, A2, A1 and front: A2, B, C, A1.
struct SplitResult {
  std::vector<Vertex> back;
  std::vector<Vertex> front;
};

// Splits a convex polygon by a plane. Both parts keep the original vertex order (so the
// winding and facing are kept); vertices ON the plane go to both parts; each edge that
// crosses from front to back (or back to front) adds its intersection point to both parts,
// with every attribute interpolated by the same parameter t as the position. The
// intersection of an edge is computed from its endpoints in a canonical order, so two
// polygons sharing the edge get the same point bit for bit (no cracks). A part with fewer
// than 3 distinct vertices comes back empty.
SplitResult splitPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon);

// The point where edge a→b meets the plane, with interpolated attributes; the parameter is
// computed from the lexicographically smaller endpoint.
Vertex edgeIntersection(const Vertex& a, const Vertex& b, const Plane& plane);

// Drops consecutive duplicate positions (cyclically). Returns the cleaned list.
std::vector<Vertex> removeDuplicateVertices(std::span<const Vertex> vertices);

}  // namespace gbsp
