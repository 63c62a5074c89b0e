#include "gbsp/geom/plane_table.h"

#include <cmath>

namespace gbsp {

namespace {

// The orientation of a plane pair stored at the even id: its largest normal component
// (by magnitude, first axis on ties) is positive.
bool isCanonical(const Plane& plane) {
  const double ax = std::abs(plane.normal.x), ay = std::abs(plane.normal.y), az = std::abs(plane.normal.z);
  if (ax >= ay && ax >= az) return plane.normal.x > 0.0;
  if (ay >= az) return plane.normal.y > 0.0;
  return plane.normal.z > 0.0;
}

// Normals of one true plane computed from different polygons differ by a few ulps; a grid
// of 1e-11 merges them while the distance check below guarantees correctness.
constexpr double kNormalGrid = 1e-11;

}  // namespace

size_t PlaneTable::KeyHash::operator()(const Key& k) const {
  uint64_t h = 1469598103934665603ull;
  for (int64_t v : {k.nx, k.ny, k.nz, k.d}) {
    h ^= static_cast<uint64_t>(v);
    h *= 1099511628211ull;
  }
  return static_cast<size_t>(h);
}

PlaneTable::Key PlaneTable::keyOf(const Plane& canonical) const {
  const double distanceGrid = 4.0 * epsilon_;
  return Key{std::llround(canonical.normal.x / kNormalGrid), std::llround(canonical.normal.y / kNormalGrid),
             std::llround(canonical.normal.z / kNormalGrid), std::llround(canonical.distance / distanceGrid)};
}

uint32_t PlaneTable::insert(const Plane& plane, std::span<const Vertex> vertices) {
  const bool canonical = isCanonical(plane);
  const Plane even = canonical ? plane : plane.flipped();
  const Key key = keyOf(even);
  const auto cell = index_.try_emplace(key, Chain{kNoPlane, kNoPlane}).first;
  for (uint32_t pair = cell->second.first; pair != kNoPlane; pair = next_[pair]) {
    if (maxPlaneDeviation(vertices, planes_[2 * pair]) <= 0.5 * epsilon_) {
      return 2 * pair + (canonical ? 0 : 1);
    }
  }
  const uint32_t pair = static_cast<uint32_t>(planes_.size() / 2);
  planes_.push_back(even);
  planes_.push_back(even.flipped());
  next_.push_back(kNoPlane);
  Chain& chain = cell->second;
  if (chain.first == kNoPlane)
    chain.first = pair;
  else
    next_[chain.last] = pair;
  chain.last = pair;
  return 2 * pair + (canonical ? 0 : 1);
}

}  // namespace gbsp
