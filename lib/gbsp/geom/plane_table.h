// A table of deduplicated oriented planes. Planes come in pairs: id 2k is the canonical
// orientation (largest normal component positive) and 2k + 1 its flip, so coplanarity is
// (a >> 1) == (b >> 1) and equal facing is a == b. Each distinct plane is then scored once per
// node by the splitter chooser.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/polygon.h"

namespace gbsp {

inline constexpr uint32_t kNoPlane = 0xFFFFFFFFu;

class PlaneTable {
 public:
  explicit PlaneTable(double epsilon) : epsilon_(epsilon) {}

  // Returns the id of a plane that every vertex lies on within epsilon / 2 and that faces
  // the same way as `plane`; adds `plane` when no stored plane qualifies.
  uint32_t insert(const Plane& plane, std::span<const Vertex> vertices);

  const Plane& operator[](uint32_t id) const { return planes_[id]; }
  uint32_t size() const { return static_cast<uint32_t>(planes_.size()); }
  const std::vector<Plane>& planes() const { return planes_; }

  static bool coplanar(uint32_t a, uint32_t b) { return (a >> 1) == (b >> 1); }

 private:
  struct Key {
    int64_t nx, ny, nz, d;
    friend bool operator==(const Key&, const Key&) = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  Key keyOf(const Plane& canonical) const;

  double epsilon_;
  std::vector<Plane> planes_;
  // Pairs by grid cell: the first and last pair of each cell's chain, linked through next_
  // (one entry per pair) in insertion order.
  struct Chain {
    uint32_t first, last;
  };
  std::unordered_map<Key, Chain, KeyHash> index_;
  std::vector<uint32_t> next_;
};

}  // namespace gbsp
