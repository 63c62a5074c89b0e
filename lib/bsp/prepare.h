// Stage 1 of the compiler: from the map as read to what the build works on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bsp/chooser.h"
#include "bsp/tree.h"
#include "geom/plane_table.h"
#include "geom/tolerance.h"
#include "map/diagnostics.h"
#include "map/map.h"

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

// Validates and repairs the map's faces. Non-finite coordinates are errors (throws Error);
// faces with fewer than 3 distinct vertices or no area are dropped with a warning; non-planar
// or non-convex faces are split into triangles with a warning. `file` names the input in
// diagnostics.
PreparedInput prepareInput(const Map& map, Diagnostics& diagnostics);

}  // namespace gbsp
