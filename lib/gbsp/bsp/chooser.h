// Splitter choice: which of a node's polygons gives the node its plane (autopartition).
// The seed's alege_splitter scores each candidate plane by |back − front| + W · spanning and
// takes the minimum; the strategy is replaceable (the build takes any SplitterChooser).
//
// Three strategies:
//   exhaustive  the seed's: every distinct plane of the node is scored against every polygon.
//   sampled     the same score, but a node with more than `exhaustiveBelow` distinct planes,
//               whose exhaustive scoring would cost more than `exhaustiveWork` classifications,
//               scores only `candidates` of them (evenly spaced in polygon order, so the subset
//               is a pure function of the node's polygon list), as ZDBSP scores at most 64;
//               on nodes with very many polygons, against an evenly spaced subset of them.
//   first       no scoring: the node's first polygon (a baseline).
// Scoring stops a candidate as soon as a lower bound of its score reaches the best score so
// far (as AJBSP does); the bound never overestimates, so early exit changes no choice.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/geom/plane_table.h"
#include "gbsp/geom/polygon.h"

namespace gbsp {

// An input polygon as prepared for the build (it owns its vertices).
struct BuildPolygon {
  std::vector<Vertex> vertices;
  uint32_t plane = 0;   // its supporting plane in the PlaneTable (oriented)
  uint32_t source = 0;  // index of the input polygon it came from
};

// A polygon at a node while the tree is being built: a view of its positions and, when the level
// has normals or UVs, of their attributes (both owned by the input or by the build), and its
// axis-aligned bounding box (center and half size) for fast rejection.
struct NodePolygon {
  const Vec3* positions = nullptr;
  const VertexAttributes* attributes = nullptr;  // one per position, or null: all zero
  uint32_t count = 0;                            // of vertices
  uint32_t plane = 0;                            // its supporting plane in the PlaneTable (oriented)
  uint32_t source = 0;                           // index of the input polygon it came from
  Vec3 boxCenter;
  Vec3 boxHalfSize;
};

NodePolygon makeNodePolygon(std::span<const Vec3> positions, const VertexAttributes* attributes, uint32_t plane,
                            uint32_t source);
inline std::span<const Vec3> positionsOf(const NodePolygon& polygon) { return {polygon.positions, polygon.count}; }
// Its vertices as whole records (zero attributes when it has none), into `out`.
void gatherVertices(const NodePolygon& polygon, std::vector<Vertex>& out);

// The same answer as classifyPositions(positionsOf(polygon), plane, epsilon), usually from the
// bounding box alone: a box more than 2·epsilon clear of the plane cannot hold a vertex
// within epsilon of it (the rounding of the box distance is many orders below epsilon).
Classification classifyNodePolygon(const NodePolygon& polygon, const Plane& plane, double epsilon);

// Weights of the splitter score (all non-negative). The seed's score is balance = 1,
// split = 3 and no other term.
struct SplitWeights {
  double balance = 1.0;   // weight of |back − front|
  double split = 3.0;     // W: weight of each polygon the plane would split (the seed's 3)
  double coplanar = 0.0;  // reward (subtracted) per other polygon lying on the plane
  double axial = 0.0;     // bonus (subtracted) when the plane is perpendicular to an axis
};

// The counts one candidate plane would produce at a node.
struct SplitCounts {
  uint32_t back = 0;
  uint32_t front = 0;
  uint32_t spanning = 0;
  uint32_t coincident = 0;  // on the plane (the candidate's own polygons included)
};

// True when the plane's normal has two zero components.
bool isAxialPlane(const Plane& plane);

inline double splitScore(const SplitCounts& c, bool axial, const SplitWeights& w) {
  const double imbalance = c.back > c.front ? double(c.back - c.front) : double(c.front - c.back);
  return w.balance * imbalance + w.split * double(c.spanning) - w.coplanar * double(c.coincident) -
         (axial ? w.axial : 0.0);
}

// Scores one plane at a node. Returns the score, or +infinity as soon as the score is known
// to be at least `cutoff` (pass +infinity to always get the full score).
double scorePlane(std::span<const NodePolygon> polygons, uint32_t planeId, const PlaneTable& planes, double epsilon,
                  const SplitWeights& weights, double cutoff);

struct ChooserInput {
  std::span<const NodePolygon> polygons;  // the node's polygons, never empty
  const PlaneTable& planes;
  double epsilon;
  SplitWeights weights;
  uint32_t depth;  // depth of the node being built (root 0)
  // Optional: for each distinct plane of the node (coplanar pairs counted once), the index of
  // its first polygon, in increasing order. Empty: the chooser finds them itself.
  std::span<const uint32_t> distinctPlanes = {};
};

// The index of the first polygon on each distinct plane, in increasing order.
std::vector<uint32_t> findDistinctPlanes(std::span<const NodePolygon> polygons);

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

struct SampledChooserConfig {
  uint32_t candidates = 64;        // K: planes scored at a large node (at least 1)
  uint32_t exhaustiveBelow = 256;  // nodes with at most this many distinct planes score them all
  // Nodes where (distinct planes) × (polygons), the exhaustive chooser's classification count,
  // is at most this also score every plane (0: off). 2^22 (a few milliseconds at most) keeps
  // maps of a few thousand polygons on the exhaustive tree: their depth is sensitive to the top
  // levels' choices, which 64 candidates can miss (docs/benchmarks.md).
  uint64_t exhaustiveWork = uint64_t(1) << 22;
  // Sampled nodes with more polygons than this score the candidates against this many of
  // them (evenly spaced in polygon order); 0: against all.
  uint32_t scoreSample = 8192;
};

// Candidate sampling above a size threshold, the seed's exhaustive scoring below it.
// Same score, same tie rule (earliest polygon among the scored ones).
class SampledChooser final : public SplitterChooser {
 public:
  explicit SampledChooser(SampledChooserConfig config = {}) : config_(config) {}
  size_t choose(const ChooserInput& input) const override;
  std::string name() const override { return "sampled"; }
  const SampledChooserConfig& config() const { return config_; }

 private:
  SampledChooserConfig config_;
};

// Takes the node's first polygon (no scoring): the cheapest valid chooser, a baseline.
class FirstPolygonChooser final : public SplitterChooser {
 public:
  size_t choose(const ChooserInput&) const override { return 0; }
  std::string name() const override { return "first"; }
};

// The choosers by name ("sampled", "exhaustive", "first"), in the order help lists them.
std::span<const std::string_view> chooserNames();

// The chooser called `name` (the sampled one with `config`), or null for an unknown name.
std::unique_ptr<SplitterChooser> makeChooser(std::string_view name, const SampledChooserConfig& config = {});

}  // namespace gbsp
