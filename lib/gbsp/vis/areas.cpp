#include "gbsp/vis/areas.h"

#include <algorithm>
#include <limits>

namespace gbsp {

double brushOutsideDistance(const Tree& tree, uint32_t b, const Vec3& point) {
  const BrushRecord& brush = tree.brushes[b];
  Vec3 centre;
  size_t count = 0;
  for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
    if (s >= tree.outlines.size()) continue;
    const Outline& outline = tree.outlines[s];
    for (uint32_t v = outline.firstVertex; v < outline.firstVertex + outline.vertexCount; ++v) {
      centre = centre + tree.outlineVertices[v];
      ++count;
    }
  }
  if (count == 0) return std::numeric_limits<double>::infinity();
  centre = centre * (1.0 / double(count));
  double worst = -std::numeric_limits<double>::infinity();
  for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
    const Plane& plane = tree.planes[tree.sourcePolygons[s].plane];
    const double inner = plane.signedDistance(centre);
    const double d = plane.signedDistance(point);
    worst = std::max(worst, inner <= 0.0 ? d : -d);
  }
  return worst;
}

uint32_t quake2ContentsAt(const Tree& tree, const Vec3& point, double tolerance) {
  uint32_t bits = 0;
  for (uint32_t b = 0; b < tree.brushes.size(); ++b) {
    if (tree.brushes[b].quake2Contents != 0 && brushOutsideDistance(tree, b, point) <= tolerance)
      bits |= tree.brushes[b].quake2Contents;
  }
  return bits;
}

}  // namespace gbsp
