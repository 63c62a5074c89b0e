// Stage 1 of the compiler: from the map as read to what the build works on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gbsp/bsp/chooser.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/geom/plane_table.h"
#include "gbsp/geom/tolerance.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

// What the build works on: repaired input polygons on deduplicated planes.
struct PreparedInput {
  Tolerance tolerance;
  PlaneTable planes{1e-6};
  std::vector<BuildPolygon> polygons;  // polygon i has source i
  std::vector<SourcePolygon> sources;
  std::vector<BrushRecord> brushes;
  std::vector<std::string> materials;
  uint32_t inputFaces = 0;     // faces read
  uint32_t droppedFaces = 0;   // degenerate faces removed (each with a warning)
  uint32_t repairedFaces = 0;  // faces split into several polygons (each with a warning)
};

// Validates and repairs the map's faces (the policy is docs/exit-codes.md, "Bad input").
// Throws Error(BadInput) for a non-finite coordinate, a map without faces, and a map none of
// whose faces is usable. Repairs with a warning: repeated vertices are merged, straight
// corners removed, faces without area dropped, non-convex faces split into few convex pieces
// and non-planar faces into planar convex pieces (the pieces cover the face exactly),
// self-intersecting faces dropped; a brush that is not a closed, consistently wound surface
// is kept with a warning naming an open edge. Every diagnostic names the file, the line and
// the brush and face. A brush's polygons enter the plane table and the source list in a
// canonical order of its faces (each face's corners started at its least vertex, the faces
// ordered by their corners, then material name and attributes), so the tree does not depend
// on the order of a brush's faces or the corner each starts from (a Draco encoder changes
// both); brushes keep their order. The brushes are repaired on up to `threads` threads (0: all
// cores); the result and the order of the warnings are the same for every thread count.
PreparedInput prepareInput(const Map& map, Diagnostics& diagnostics, uint32_t threads = 0);

}  // namespace gbsp
