// Splitter choice: which of a node's polygons gives the node its plane (autopartition).
// The seed's alege_splitter scores each candidate plane by |back − front| + W · spanning and
// takes the minimum; the strategy is replaceable (the build takes any SplitterChooser).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "geom/plane_table.h"
#include "geom/polygon.h"

namespace gbsp {

// A polygon while the tree is being built.
struct BuildPolygon {
  std::vector<Vertex> vertices;
  uint32_t plane = 0;   // its supporting plane in the PlaneTable (oriented)
  uint32_t source = 0;  // index of the input polygon it came from
};

struct SplitWeights {
  double balance = 1.0;  // weight of |back − front|
  double split = 3.0;    // W: weight of each polygon the plane would split (the seed's 3)
};

// The counts one candidate plane would produce at a node (coplanar polygons excluded).
struct SplitCounts {
  uint32_t back = 0;
  uint32_t front = 0;
  uint32_t spanning = 0;
  uint32_t coincident = 0;
};

SplitCounts countSplits(std::span<const BuildPolygon> polygons, uint32_t planeId, const PlaneTable& planes,
                        double epsilon);

inline double splitScore(const SplitCounts& c, const SplitWeights& w) {
  const double imbalance = c.back > c.front ? double(c.back - c.front) : double(c.front - c.back);
  return w.balance * imbalance + w.split * double(c.spanning);
}

struct ChooserInput {
  std::span<const BuildPolygon> polygons;  // the node's polygons, never empty
  const PlaneTable& planes;
  double epsilon;
  SplitWeights weights;
  uint32_t depth;  // depth of the node being built (root 0)
};

class SplitterChooser {
 public:
  virtual ~SplitterChooser() = default;
  // Returns the index, in input.polygons, of the polygon whose plane splits the node.
  // Must be deterministic: the same input gives the same answer.
  virtual size_t choose(const ChooserInput& input) const = 0;
  virtual std::string name() const = 0;
};

// The seed's chooser: every distinct plane of the node scored against every polygon,
// minimum score wins, ties to the earliest polygon. O(M²) classifications per node.
class ExhaustiveChooser final : public SplitterChooser {
 public:
  size_t choose(const ChooserInput& input) const override;
  std::string name() const override { return "exhaustive"; }
};

// Takes the node's first polygon (no scoring): the cheapest valid chooser, a baseline.
class FirstPolygonChooser final : public SplitterChooser {
 public:
  size_t choose(const ChooserInput&) const override { return 0; }
  std::string name() const override { return "first"; }
};

}  // namespace gbsp
