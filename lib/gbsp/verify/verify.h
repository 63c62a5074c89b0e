// The exact oracle: checks every invariant of a compiled tree (lib/gbsp/bsp/tree.h) with exact
// rational arithmetic on the stored doubles, and counts where the float classification the
// build uses disagrees with the exact one. docs/verify.md lists each check and where it runs.
//
// Geometric tests go through a float filter with a proven error bound (docs/verify.md); only
// when the filter cannot decide is the exact rational evaluation done. The answer is the
// exact one either way. The tree is treated as untrusted: indices, ranges and the tree shape
// are checked first, and the geometric checks only follow what the structural checks accepted.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/chooser.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/geom/plane.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"
#include "gbsp/vis/vis.h"

namespace gbsp {

inline constexpr uint32_t kNoIndex = 0xFFFFFFFFu;

enum class ViolationKind : uint8_t {
  // Structure (indices, ranges, shape).
  BadEpsilon,          // the declared epsilon is negative or not finite
  BadPlane,            // a plane's normal is not finite or not unit length (|n|² − 1 > 1e-12)
  PlaneIndex,          // a node or source polygon names a plane that does not exist
  NodeIndex,           // a child index is out of range
  NodeReachedTwice,    // a node is reached twice from the root (a cycle or a shared subtree)
  UnreachableNode,     // a node cannot be reached from the root
  NotPreOrder,         // nodes are not numbered in pre-order (root, back subtree, front subtree)
  FragmentRange,       // a node's fragment range runs past the fragment table
  FragmentOwner,       // a fragment is stored by no node, by two nodes, or names another node
  VertexRange,         // a fragment's vertex range runs past the vertex table
  DegenerateFragment,  // a fragment has fewer than 3 vertices
  NonFiniteVertex,     // a vertex coordinate is NaN or infinite
  SourceIndex,         // a fragment names a source polygon that does not exist
  BrushIndex,          // a source polygon names a brush that does not exist, or a brush range is bad
  MaterialIndex,       // a source polygon names a material that does not exist
  // Geometry (exact).
  SplitterMissing,  // no fragment at the node lies on the node's plane by its own plane (autopartition)
  Facing,           // a fragment sits in the same-facing part but faces the other way, or vice versa
  OffPlane,         // a fragment vertex is farther than epsilon from its node's plane
  WrongSide,  // a vertex in a back subtree is in front of an ancestor's plane by more than epsilon (or vice versa)
  Overlap,  // two fragments of one source polygon are not separated by an ancestor plane (at one node: by an edge line)
  Winding,  // a fragment winds the opposite way to its source polygon
  AreaMismatch,  // the fragments' areas do not add up to the source polygon's area
  SourceCount,   // the original polygons given do not match the tree's source polygons
  WorkLimit,     // the side check would need more tests than VerifyOptions::maxSideTests (not run)
  // Space (leaves; only for a tree with a leaf table).
  LeafIndex,         // a leaf child names no leaf, a leaf is reached twice or never, names another slot, or has unknown
                     // contents
  LeafContents,      // a leaf's contents are not what the brushes give a point strictly inside its cell
  TraceMismatch,     // a traced segment disagrees with the brute-force segment-brush intersection
  BoxTraceMismatch,  // a swept box disagrees with the brute-force sweep against every brush
  // Hidden fragments (only for a tree that hides some).
  HiddenVisible,    // a hidden fragment faces a leaf that can be seen into (neither opaque nor outside)
  CoplanarOverlap,  // two drawn fragments of different polygons overlap in one plane, facing the same way
  // Visibility (only with VerifyOptions::visibility).
  PvsMissing,  // two points joined by an unblocked segment lie in leaves that do not see each other,
               // or a leaf a viewer can stand in (inside a sealed, filled level) has no PVS cluster
};
inline constexpr size_t kViolationKindCount = static_cast<size_t>(ViolationKind::PvsMissing) + 1;

const char* violationKindName(ViolationKind kind);
// "front", "back" or "on".
const char* sideName(Side side);

struct Violation {
  ViolationKind kind = ViolationKind::BadEpsilon;
  uint32_t node = kNoIndex;      // the node whose invariant failed (WrongSide: the ancestor whose plane is crossed)
  uint32_t fragment = kNoIndex;  // the fragment involved
  uint32_t otherFragment = kNoIndex;  // Overlap: the second fragment
  uint32_t vertex = kNoIndex;         // index into Tree::vertices
  uint32_t sourcePolygon = kNoIndex;
  std::string brush;  // the source polygon's brush name, when known
  // Geometric violations: the exact signed distance of the vertex from the node's plane
  // (n·p − d)/|n|, rounded to double; AreaMismatch: fragment area sum minus source area.
  double value = 0.0;
  double limit = 0.0;         // the bound that was exceeded (epsilon, area tolerance)
  bool hasSides = false;      // floatSide/exactSide are meaningful
  Side floatSide = Side::On;  // classifyDistance(n·p − d in doubles, epsilon), as the build does
  Side exactSide = Side::On;  // the exact classification with the same epsilon
  std::string detail;         // what is wrong, in words
};

// How many times a check was evaluated and how many violations it found.
struct CheckCount {
  uint64_t tested = 0;
  uint64_t violations = 0;
};

struct VerifyReport {
  double epsilon = 0.0;
  bool coverageChecked = false;  // true when the original polygons were given (area sums)

  CheckCount structure;                 // tables, indices, ranges, shape (one test per record)
  CheckCount splitter;                  // per node: one fragment on the node's own plane
  CheckCount facing;                    // per fragment: same/opposite part matches its orientation
  CheckCount onPlane;                   // per fragment vertex: on its node's plane within epsilon
  CheckCount sides;                     // per (fragment vertex, ancestor): on the correct side within epsilon
  CheckCount overlap;                   // per pair of fragments of one source adjacent in tree order
  CheckCount winding;                   // per fragment: projected area sign
  CheckCount area;                      // per source polygon (only with the original polygons)
  CheckCount leaves;                    // per leaf: index, slot and contents range (structure of the leaf table)
  CheckCount leafContents;              // per leaf with a certified interior point: its contents (exact)
  CheckCount traces;                    // per pseudo-random segment: tree trace against brute force
  CheckCount boxTraces;                 // per pseudo-random swept box: tree box trace against brute force
  CheckCount hidden;                    // per hidden fragment: nothing it faces can be seen into (exact)
  CheckCount coplanar;                  // per pair of drawn coplanar fragments of different polygons: no z-fight
  uint64_t hiddenCovered = 0;           // hidden fragments held by a drawn coplanar cover (passed)
  uint64_t hiddenNeverDrawn = 0;        // hidden fragments of brushes never drawn (clip, trigger, ...): not tested
  bool spaceChecked = false;            // the tree has a leaf table and a sound shape: the space checks ran
  uint32_t leavesUncertified = 0;       // leaves whose cell yielded no point proven strictly inside (not checked)
  uint32_t tracesAmbiguous = 0;         // segments passing within the tolerance of a brush boundary (not checked)
  uint32_t boxTracesAmbiguous = 0;      // boxes within the tolerance of a brush boundary, or near a brush the
                                        // brute force cannot sweep (not checked; docs/queries.md)
  CheckCount visibility;                // per unblocked pair of points: each in the other's PVS
  bool visibilityChecked = false;       // a PVS was given and the check ran
  uint64_t visibilityPairsBlocked = 0;  // pairs drawn whose segment is blocked (not tested)

  // Vertex-plane classifications (onPlane + sides): the float classification with epsilon,
  // as the build computes it, against the exact classification with the same epsilon.
  uint64_t classifications = 0;
  uint64_t classificationDisagreements = 0;
  // The sign of the float signed distance against its exact sign (epsilon 0): how often a
  // build without a tolerance would put a vertex on the wrong side of a plane or off it.
  uint64_t signDisagreements = 0;
  uint64_t expansionEvaluations = 0;  // filter inconclusive on a sign: exact float expansion used
  uint64_t exactEvaluations = 0;      // still undecided (epsilon boundary): rational arithmetic used

  uint32_t sourcesWithoutFragments = 0;  // informational without the original polygons
  // Sources whose geometric overlap check stopped at its budget (64 box-meeting pairs per
  // fragment) before clipping every pair; 0 on every map tested.
  uint32_t overlapSourcesCut = 0;

  std::array<uint64_t, kViolationKindCount> violationsByKind{};
  uint64_t totalViolations = 0;
  std::vector<Violation> violations;  // the first VerifyOptions::maxStoredViolations, in check order

  bool ok() const { return totalViolations == 0; }
};

struct VerifyOptions {
  size_t maxStoredViolations = 100;
  // The side check tests every fragment vertex against every ancestor's plane: the vertices
  // times the depth. A tree needing more than this many tests (a crafted chain of 100k nodes
  // needs 5e9) is not walked; the report then holds one work-limit violation, so a verify
  // that could not finish never passes. 2^32 is about 40 times what a 1M-polygon level needs.
  uint64_t maxSideTests = uint64_t(1) << 32;
  // The original (prepared) polygons, polygon i being source polygon i, as the build got
  // them (PreparedInput::polygons). Empty: the area check cannot run (a .gbsp file alone
  // does not store them) and lost source polygons are only counted.
  std::span<const BuildPolygon> originals;
  // Pseudo-random segments (deterministic, in the map's box) traced through the tree and
  // against every brush (docs/queries.md); 0 turns the trace check off.
  uint32_t traceSegments = 256;
  // Pseudo-random boxes swept along pseudo-random segments, traced with traceBox and against
  // every closed convex brush (docs/queries.md); 0 turns the box-trace check off.
  uint32_t boxTraceSegments = 256;
  // The leaf-contents check tests each leaf's point exactly against every plane on its path:
  // at most this many leaf-plane tests (the sum of the leaves' depths), else it is not run (a
  // work-limit). Each costs the same at any depth (the cells are cut once, top-down): a
  // convex brush of 60,000 faces (a chain) needs 1.8e9.
  uint64_t maxLeafClips = uint64_t(1) << 31;
  // The PVS to check (null: none): pairs of pseudo-random points in leaves with a row, drawn
  // from `visibilitySeed`, whose segment is unblocked, must see each other's leaves.
  const Visibility* visibility = nullptr;
  uint32_t visibilityPairs = 100000;
  uint64_t visibilitySeed = 0x5EED0F5EE;
};

// Checks `tree` against every invariant; never throws for a bad tree, never prints.
VerifyReport verifyTree(const Tree& tree, const VerifyOptions& options = {});

// Re-derives the prepared polygons of `map` (prepareInput, deterministic) and runs verifyTree
// with them, so the area check runs too. `tree` must have been compiled from `map`.
VerifyReport verifyCompiled(const Map& map, const Tree& tree, VerifyOptions options = {});

// A plain-text report: one line per check (tested, violations), the classification counts,
// then the stored violations, each line starting with `prefix`.
std::string formatVerifyReport(const VerifyReport& report, const std::string& prefix = "");

}  // namespace gbsp
