// A small software rasterizer that checks drawing orders without trusting the tree:
// the fragments drawn in the given order, painter's style with no depth test, must give the
// same picture as a depth-buffer rendering of the same fragments.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"

namespace gbsp::testing {

struct Camera {
  Vec3 eye;
  Vec3 forward;  // unit
  Vec3 right;    // unit, perpendicular to forward
  Vec3 up;       // unit
  double tanHalfFov = 1.0;
  int width = 96;
  int height = 96;
  static Camera lookingAt(const Vec3& eye, const Vec3& target, int size);
};

struct RasterComparison {
  uint64_t pixelsCovered = 0;  // pixels where some fragment is visible
  uint64_t mismatches = 0;     // the painter shows a fragment farther than the nearest one
  uint64_t depthTies = 0;      // different fragments, equal depth within tolerance (coplanar or touching)
  uint64_t edgeTies = 0;       // different fragments where the pixel centre lies on a fragment edge
};

// Renders `order` painter-style and all fragments with a depth buffer; compares per pixel.
// A pixel differs only when the painter's fragment is farther along the pixel's ray than the
// nearest fragment by more than a relative tolerance (1e-7 of the depth); equal depths
// (coplanar fragments, shared edges seen edge-on) count as depth ties; pixel centres within
// 1e-7 pixels of an edge of either fragment count as edge ties.
RasterComparison compareDrawOrder(const Tree& tree, std::span<const uint32_t> order, const Camera& camera);

}  // namespace gbsp::testing
