// Convex planar polygons with per-vertex attributes, and the two operations the BSP build
// rests on: classification against a plane and splitting by a plane (the BSP article of the
// seed, functions clasifica_poligon and taie_poligon).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

// One polygon corner. Attributes are interpolated linearly with the position when an edge
// is cut, exactly as graphics hardware interpolates them across a face.
struct Vertex {
  Vec3 position;
  Vec3 normal;  // zero when the input gave none
  Vec2 uv;      // zero when the input gave none
  friend bool operator==(const Vertex&, const Vertex&) = default;
};

// A vertex's attributes apart from its position: the tree keeps its positions in one table
// and these, when the level has any, in a table beside it (Tree::vertexAttributes).
struct VertexAttributes {
  Vec3 normal;
  Vec2 uv;
  friend bool operator==(const VertexAttributes&, const VertexAttributes&) = default;
};

// Whether any of the attribute doubles has a bit set (a -0.0 counts: it is stored as it is).
bool hasAttributes(const VertexAttributes& attributes);
inline bool hasAttributes(const Vertex& v) { return hasAttributes(VertexAttributes{v.normal, v.uv}); }
// The whole record of a position and its attributes (null: zero, a table without attributes).
inline Vertex vertexOf(const Vec3& position, const VertexAttributes* attributes) {
  return attributes ? Vertex{position, attributes->normal, attributes->uv} : Vertex{position, {}, {}};
}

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
// The same for a polygon given by its positions.
Classification classifyPositions(std::span<const Vec3> positions, const Plane& plane, double epsilon);

// The seed's triangle example gives back: A, A2, A1 and front: A2, B, C, A1.
struct SplitResult {
  std::vector<Vertex> back;
  std::vector<Vertex> front;
  // Only when no single chord separates the vertices (see splitPolygon): further parts of
  // each side, which together with back and front tile the polygon.
  std::vector<std::vector<Vertex>> moreBack;
  std::vector<std::vector<Vertex>> moreFront;
  uint32_t reclassified = 0;  // 1 when the projected-distance fallback was needed
};

// Splits a convex polygon by a plane. Both parts keep the original vertex order (so the
// winding and facing are kept) and together tile the polygon: no overlap, no gap. Each
// vertex is classified once with epsilon; the Front and Back vertices form one run each,
// and the parts meet along one chord between the two gaps of ON vertices that separate the
// runs: an empty gap gets an intersection point on its edge (both parts), a gap of ON
// vertices gives up its vertex nearest the plane to both parts and its other vertices to
// the side next to them; ON vertices inside a run go to that run's side. Every vertex of a
// part is within epsilon of its side. The intersection of an edge is computed from its
// endpoints in a canonical order, so two polygons sharing the edge get the same point bit
// for bit (no cracks), with every attribute interpolated by the same parameter as the
// position. A part with fewer than 3 distinct vertices comes back empty.
//
// When the runs alternate (a plane nearly parallel to a polygon whose vertices lie up to
// half of epsilon off its own plane `own`, or its Newell plane when null), the distances of
// the vertices' projections onto `own` decide instead, with half of epsilon as the band;
// should even those alternate, the polygon is split as a fan of triangles and the extra
// parts come back in moreBack / moreFront (docs/epsilon-policy.md).
SplitResult splitPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon,
                         const Plane* own = nullptr);

// Cuts a convex polygon given by its positions alone (a portal, a face of a cell) by `plane`.
// Points within `epsilon` of it go to both parts; an edge from one side to the other adds
// the point where it meets the plane (lerp of its endpoints, in the polygon's order).
// Returns Coincident when every point is within epsilon (both parts empty), Back or Front
// when nothing lies beyond epsilon on the other side (that part is the whole polygon, the
// other empty), else Spanning (a part with fewer than three points comes back empty).
// `onPlane`, when given, receives the points within epsilon, then the crossing points.
Classification splitConvexPoints(std::span<const Vec3> points, const Plane& plane, double epsilon,
                                 std::vector<Vec3>& back, std::vector<Vec3>& front,
                                 std::vector<Vec3>* onPlane = nullptr);

// The two halves of splitConvexPoints, for cutters that keep their buffers across calls (the
// portal cutter): the signed distance of each point from `plane` into `distance` (0 within
// `epsilon`) and the sides they give (Coincident, Back, Front or Spanning); then, for a
// spanning polygon, its parts from those distances (`back` and `front` cleared first; a part
// of fewer than three points comes back empty), each crossing also appended to `crossings`
// when given, in the polygon's order.
Classification convexPointDistances(std::span<const Vec3> points, const Plane& plane, double epsilon,
                                    std::vector<double>& distance);
void cutConvexPoints(std::span<const Vec3> points, std::span<const double> distance, std::vector<Vec3>& back,
                     std::vector<Vec3>& front, std::vector<Vec3>* crossings = nullptr);

// The point where edge a→b meets the plane, with interpolated attributes; the parameter is
// computed from the lexicographically smaller endpoint.
Vertex edgeIntersection(const Vertex& a, const Vertex& b, const Plane& plane);

// The corners of a polygon convex within epsilon, as indices into `positions` (ascending):
// its vertices without those lying within `epsilon` of the segment between the corners beside
// them (a vertex on an edge: the T-junction repair, lib/gbsp/space/tjunctions.h, puts the
// corners of neighbouring fragments there). Going round from the first vertex, each such vertex
// is removed as it is met, and the round is repeated until none is left; never fewer than
// three remain. The oracle applies the same rule (lib/gbsp/verify/clip2d.h).
std::vector<uint32_t> polygonCorners(std::span<const Vec3> positions, double epsilon);

// Drops consecutive duplicate positions (cyclically). Returns the cleaned list.
std::vector<Vertex> removeDuplicateVertices(std::span<const Vertex> vertices);

}  // namespace gbsp
