// The questions a game asks a tree with leaves (lib/gbsp/bsp/tree.h): what is at a point, and
// where a segment first runs into something solid. docs/queries.md.
#pragma once

#include <cstdint>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"
#include "gbsp/model/contents.h"

namespace gbsp {

constexpr uint32_t contentsBit(Contents contents) { return 1u << static_cast<uint32_t>(contents); }

// What a trace collides with by default: solid, detail (solid that seals nothing), sky and
// clip (lib/gbsp/model/contents.h). Liquids, triggers, hint, skip, origin and empty let it pass.
inline constexpr uint32_t kTraceSolidMask = contentsBit(Contents::Solid) | contentsBit(Contents::Detail) |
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

// The same for an axis-aligned box [mins, maxs] (relative to the traced point) swept from
// start to end: every node plane is moved out by the box's support distance along its
// normal (Quake 3's CM_Trace), so the box's centre is traced against the leaves grown by the
// box. Near the outer edges and corners of a solid the grown cell reaches farther than the
// true swept box (no bevel planes): the box may stop up to its half-diagonal early there.
TraceResult traceBox(const Tree& tree, const Vec3& mins, const Vec3& maxs, const Vec3& start, const Vec3& end,
                     uint32_t mask = kTraceSolidMask);

}  // namespace gbsp
