// Coplanar triangle merging: glTF and triangulated OBJ give brushes as triangles, and the
// number of splits an autopartition makes grows with the number of input polygons, so the
// triangles of each brush that lie in one plane and share edges are merged back into convex
// polygons before partitioning.
//
// Method: per brush, the triangles go into a half-edge mesh (OpenMesh) with vertices welded
// by exact equality of position, normal and texture coordinate. Interior edges are then
// removed greedily, in edge order, while the two faces they separate
//   - have the same material and attribute flags,
//   - face the same way and lie in one plane (every vertex within half the map's distance
//     tolerance of the merged polygon's plane, the planarity test of the build's input
//     preparation),
//   - give a convex polygon (no corner turns the wrong way by more than the tolerance),
//   - and carry attributes that one affine map of the plane explains (a texture mapped
//     across both faces stays the same mapping after the merge).
// Passes repeat until no edge can be removed. Every merged polygon is the union of its
// triangles, with the triangles' own vertices: the covered area is unchanged.
//
// Faces with more than three vertices, degenerate triangles and triangles that would make
// the mesh non-manifold are kept as they are. Output faces keep the input order: a merged
// polygon takes the place of its first triangle.
#pragma once

#include <cstdint>

#include "gbsp/model/map.h"

namespace gbsp {

struct MergeReport {
  uint32_t inputTriangles = 0;  // triangles considered for merging
  uint32_t mergedPolygons = 0;  // polygons those triangles became (== inputTriangles: no merge)
  uint32_t otherFaces = 0;      // faces passed through unchanged (more than three vertices)
};

// Returns the map with each brush's coplanar adjacent triangles merged; everything but the
// brushes' faces is kept unchanged. Pass an rvalue to merge without copying the map. The
// brushes are merged in parallel on at most `threads` threads (0: one per core); the result
// is the same for any count.
Map mergeCoplanarTriangles(Map map, MergeReport* report = nullptr, uint32_t threads = 0);

// The same for one brush's faces; `epsilon` is the map's distance tolerance (Tolerance).
std::vector<Face> mergeCoplanarFaces(const std::vector<Face>& faces, double epsilon, MergeReport* report = nullptr);

}  // namespace gbsp
