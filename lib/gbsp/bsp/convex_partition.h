// Convex partition of a polygon face: ear clipping followed by the Hertel–Mehlhorn merge
// (Hertel and Mehlhorn, "Fast triangulation of simple polygons", 1983): triangulate, then
// remove diagonals, in the order they were made, while both corners at the diagonal's ends
// stay convex. The pieces use only the outline's own vertices, so together they cover exactly
// the region the outline bounds; Hertel–Mehlhorn gives at most four times the fewest
// possible convex pieces.
//
// For an outline that is not planar the same partition runs in the projection onto its
// best-fit plane, and a merge must also keep the piece planar (every vertex within half the
// tolerance of the piece's own plane); the triangles themselves are always planar.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/geom/polygon.h"

namespace gbsp {

// The partition's self-intersection test and ear clipping are quadratic in the outline's
// length: outlines of more vertices are not split (docs/exit-codes.md, "Limits"); a
// convex planar face of any size is kept as it is without partitioning.
inline constexpr size_t kMaxPartitionVertices = 4096;

enum class PartitionStatus : uint8_t {
  Ok,
  SelfIntersecting,  // two edges of the outline cross or touch (in the projection)
  NoEar,             // ear clipping found no ear: a degenerate outline
  TooManyVertices,   // more than kMaxPartitionVertices: not attempted
};

struct ConvexPartition {
  PartitionStatus status = PartitionStatus::Ok;
  // Each piece lists indices into the outline, in the outline's winding order.
  std::vector<std::vector<uint32_t>> pieces;
};

// Partitions `outline` (at least 3 vertices, no consecutive duplicates, no straight corners,
// oriented counter-clockwise seen from the front of `normal`) into convex pieces.
// `epsilon` is the distance tolerance in map units: a corner is convex when its vertex is not
// more than epsilon to the right of the line through the previous edge. With
// `requirePlanar`, merged pieces must also be planar within epsilon / 2.
ConvexPartition partitionConvex(std::span<const Vertex> outline, const Vec3& normal, double epsilon,
                                bool requirePlanar);

// Whether no two edges of the outline cross or touch in its projection along `normal`
// (neighbouring edges share only their common vertex).
bool outlineIsSimple(std::span<const Vertex> outline, const Vec3& normal);

// Whether every corner of the outline is convex within `epsilon` (see partitionConvex).
bool outlineIsConvex(std::span<const Vertex> outline, const Vec3& normal, double epsilon);

}  // namespace gbsp
