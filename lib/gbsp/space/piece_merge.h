// Merging pieces back: convex polygons in one plane that share a full edge become one polygon
// when their union is convex (lib/gbsp/space/fill.cpp joins the pieces its cuts leave apart).
//
//   joinConvexPolygons  two polygons sharing an edge, as one convex polygon, or nothing
//   mergeConvexPieces   a list of pieces, joined greedily within groups until none joins
//
// Two polygons share a full edge when one runs p → q and the other q → p with the same
// positions bit for bit (the cuts compute a shared cut point once, or from the same endpoints
// in the same order: docs/epsilon-policy.md). The union is convex when no corner dents inward
// by more than `epsilon` (the distance of the corner from the chord of its neighbours, the
// convexity tolerance of the input repair); a corner within `epsilon` of that chord is
// collinear and removed. Both polygons wind the same way about their plane.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "gbsp/geom/polygon.h"

namespace gbsp {

// The union of `a` and `b` as one convex polygon (the first vertex is the end of the shared
// edge in `a`, then `a`'s vertices in order, then `b`'s), when they share a full edge and the
// union is convex within `epsilon`; nothing otherwise. Vertices keep their attributes.
std::optional<std::vector<Vertex>> joinConvexPolygons(std::span<const Vertex> a, std::span<const Vertex> b,
                                                      double epsilon);

struct MergedPiece {
  uint32_t first = 0;            // the lowest index among the input pieces it joins
  std::vector<uint32_t> joined;  // every input piece it joins, ascending (first among them)
  std::vector<Vertex> vertices;  // the joined polygon (the input piece itself when alone)
};

// Joins pieces of the same group (`groups[k]` the group of piece k; pieces of different groups
// never join) greedily: each piece in index order takes the first later piece of its group it
// joins with (joinConvexPolygons), again until it joins none, and the whole pass repeats until
// no piece joins another. The result is in the order of each merged piece's first input
// piece; deterministic (no thread, no hash order).
std::vector<MergedPiece> mergeConvexPieces(std::span<const std::span<const Vertex>> pieces,
                                           std::span<const uint64_t> groups, double epsilon);

}  // namespace gbsp
