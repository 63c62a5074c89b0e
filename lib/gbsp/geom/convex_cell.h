// Convex cells: a convex polytope kept as its faces (each a convex polygon of positions, in no
// particular orientation), the shape a node's region of space takes when a box around the map
// is cut by the planes on its root path. The leaf contents walk (lib/gbsp/space/leaves.h) and
// the box-trace hulls (lib/gbsp/query/query.h) carry one down the tree.
#pragma once

#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

struct ConvexCell {
  std::vector<std::vector<Vec3>> faces;  // none: the cell vanished
  bool empty() const { return faces.empty(); }
};

// The axis-aligned box [lo, hi] as a cell of six faces.
ConvexCell boxCell(const Vec3& lo, const Vec3& hi);

// Splits a convex cell by a plane into the parts behind and in front of it. Vertices within
// `epsilon` of the plane count as on it; the cut adds the same cap face to both parts (the cut
// points in angular order about their mean, points within epsilon of the previous one dropped).
// A side with no vertex beyond epsilon gets an empty cell, the other the whole cell.
void splitCell(const ConvexCell& cell, const Plane& plane, double epsilon, ConvexCell& back, ConvexCell& front);

// The mean of the cell's face vertices (each counted once per face it is on): a point
// strictly inside a cell that has volume.
Vec3 meanPoint(const ConvexCell& cell);

}  // namespace gbsp
