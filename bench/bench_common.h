// Shared by the benchmarks: generated levels compiled in-process, and eye positions.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gbsp/bsp/build.h"
#include "gbsp/bsp/prepare.h"
#include "gbsp/geom/vec.h"
#include "mapgen/level_generator.h"

namespace gbsp::bench {

inline PreparedInput preparedLevel(uint64_t polygons, uint64_t seed = 1) {
  Diagnostics diagnostics;
  const Map map = mapgen::generateLevel(mapgen::LevelOptions{seed, polygons});
  return prepareInput(map, diagnostics);
}

// Eyes spread over the level's bounding box (a fixed lattice, so runs are comparable).
inline std::vector<Vec3> eyePositions(const Tree& tree, int perAxis = 4) {
  Vec3 low{1e300, 1e300, 1e300}, high{-1e300, -1e300, -1e300};
  for (const Vec3& p : tree.vertices) {
    low = {std::min(low.x, p.x), std::min(low.y, p.y), std::min(low.z, p.z)};
    high = {std::max(high.x, p.x), std::max(high.y, p.y), std::max(high.z, p.z)};
  }
  std::vector<Vec3> eyes;
  for (int i = 0; i < perAxis; ++i) {
    for (int j = 0; j < perAxis; ++j) {
      const double u = (i + 0.37) / perAxis, v = (j + 0.61) / perAxis;
      eyes.push_back({low.x + (high.x - low.x) * u, low.y + (high.y - low.y) * v, (low.z + high.z) * 0.5 + 0.25});
    }
  }
  return eyes;
}

}  // namespace gbsp::bench
