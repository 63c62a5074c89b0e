// The questions a game asks a tree with leaves (lib/gbsp/bsp/tree.h): what is at a point, and
// where a segment first runs into something solid. docs/queries.md.
#pragma once

#include <cstdint>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"
#include "gbsp/model/contents.h"

namespace gbsp {

constexpr uint32_t contentsBit(Contents contents) { return 1u << static_cast<uint32_t>(contents); }

// What a trace collides with by default: solid, detail, detail_wall and detail_fence (solid
// that seals nothing), sky and clip (lib/gbsp/model/contents.h). Liquids, triggers, hint, skip,
// origin, detail_illusionary and empty let it pass.
inline constexpr uint32_t kTraceSolidMask = contentsBit(Contents::Solid) | contentsBit(Contents::Detail) |
                                            contentsBit(Contents::DetailWall) | contentsBit(Contents::DetailFence) |
                                            contentsBit(Contents::Sky) | contentsBit(Contents::Clip);

// How far a trace stops in front of the plane it hits, in map units along the plane's normal
// (Quake's DIST_EPSILON, 1/32): the end point then lies outside the solid, not on its surface.
inline constexpr double kTraceEpsilon = 0.03125;

struct PointContents {
  uint32_t contents = 0;  // a Contents value
  uint32_t leaf = 0;      // index into Tree::leaves
};

// The leaf holding `point`: at each node, front when the point's signed distance is >= 0,
// else back. The tree must have its leaves numbered (a built or decoded tree).
PointContents pointContents(const Tree& tree, const Vec3& point);

struct TraceResult {
  double fraction = 1.0;     // how far along start→end the trace got, in [0, 1]
  Vec3 end;                  // start + fraction·(end − start)
  bool hit = false;          // it ran into a leaf whose contents are in the mask
  Vec3 normal;               // the plane it hit, facing back toward the start (zero when no hit)
  double distance = 0.0;     // that plane's distance: normal·x = distance
  double hitFraction = 1.0;  // where the segment meets that plane (before the pull-back)
  uint32_t contents = 0;     // the contents of the leaf hit; with no hit, of the leaf at the end
  uint32_t leaf = 0;         // that leaf
  bool startSolid = false;   // the start point is in a leaf of the mask
  bool allSolid = false;     // every leaf along the segment is (fraction 0)
};

// Traces the segment start→end through the leaves in order. It stops where it first passes
// from a leaf outside the mask into one inside it (a trace that starts in solid goes on until
// it leaves it and stops at the next solid it enters); the end is then pulled back so that it
// lies kTraceEpsilon in front of the plane hit (never before the start). Iterative: any depth.
TraceResult traceLine(const Tree& tree, const Vec3& start, const Vec3& end, uint32_t mask = kTraceSolidMask);

// What the box trace needs beyond the tree: for each leaf that is not empty, the planes of
// the cell grown by a box (the Minkowski sum) that its own face planes do not give. A convex
// cell grown by an axis-aligned box is bounded by planes of three kinds: the cell's faces,
// moved out by the box's support distance (those lie on the leaf's root path, and the trace
// walk moves them as it goes), the six axis planes, and the planes through an edge of the
// cell parallel to an axis (normal edge × axis) that touch the cell along that edge. The
// hulls keep the last two kinds (the "bevel" planes), each as the cell's supporting plane in
// that direction, n·x = distance with the cell behind it. Cells are cut from a box around the
// tree's geometry with a margin of its whole extent; a bevel that would rest on that box
// (where the cell really goes on without end) is left out, so far beyond the geometry a box
// may stop short of the true swept box, never pass through solid. The cells are cut along
// each node's heavier child (geom/convex_cell.h CellCutter), so a chain of N nodes (a convex
// brush of N faces) costs about N log N; the cuts visit at most kMaxHullCutWork face vertices
// in all (only a crafted tree needs more), and the leaves not reached by then get no bevels.
inline constexpr uint64_t kMaxHullCutWork = uint64_t(1) << 28;
struct BoxHulls {
  std::vector<uint32_t> first;  // one per leaf, plus one: leaf i's planes are [first[i], first[i + 1])
  std::vector<Plane> planes;
  size_t leafCount() const { return first.empty() ? 0 : first.size() - 1; }
};

// The hulls of every leaf of a tree with leaf contents (empty leaves get none). Deterministic;
// single-threaded; on the largest shared level it takes a few milliseconds.
BoxHulls buildBoxHulls(const Tree& tree);

// The same as traceLine for an axis-aligned box [mins, maxs] (relative to the traced point,
// any size) swept from start to end, exactly: the box's centre is traced through the leaves
// grown by the box. At every node the plane is moved out by the box's support distance along
// its normal (Quake 3's way with a tree), and in a leaf of the mask the centre's piece is
// clipped by the leaf's bevel planes, each moved out the same way. The box stops where it
// first touches a leaf of the mask; a leaf it overlaps at the start is passed (start_solid).
// `hulls` must be buildBoxHulls(tree); with hulls of another tree (leafCount differs) the
// bevels are skipped and near the outer edges and corners of a solid the box stops early.
TraceResult traceBox(const Tree& tree, const BoxHulls& hulls, const Vec3& mins, const Vec3& maxs, const Vec3& start,
                     const Vec3& end, uint32_t mask = kTraceSolidMask);

}  // namespace gbsp
