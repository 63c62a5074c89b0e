// Portals: the convex windings through which one leaf of the tree sees its neighbours, the
// outside flood and the leak check built on them, and the .pts leak line editors draw (the
// portal file editors read is written from the vis clusters: lib/gbsp/vis/portal_file.h).
//
//   buildPortals    Tree → PortalGraph      every leaf's boundary, cut into shared windings
//   floodOutside    graph + sealing leaves  the leaves the void reaches
//   findLeak        + entity origins        the first entity the void reaches, and a path
//
// The tree is enclosed in a box a little larger than its geometry; what lies beyond the box
// is one cell, the outside (kOutsideCell), bordering every leaf that reaches the box.
#pragma once

#include <array>
#include <cassert>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/box.h"
#include "gbsp/geom/plane.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

inline constexpr uint32_t kNoLeaf = 0xFFFFFFFFu;       // "no leaf" in the portal tables
inline constexpr uint32_t kOutsideCell = 0xFFFFFFFEu;  // the void beyond the bounding box

// The leaf that holds point `p` (on a plane: the front side), or kOutsideCell beyond `box`.
uint32_t leafAt(const Tree& tree, const Box& box, const Vec3& p);

// The faces of the box come first in a graph's plane table (PortalGraph::planes), then the
// tree's planes: a node's portal has plane kBoxPlanes + the node's plane.
inline constexpr uint32_t kBoxPlanes = 6;

struct Portal {
  uint32_t node = kNoNode;  // the node whose plane it lies in (kNoNode: a face of the box)
  uint32_t plane = 0;       // its plane (PortalGraph::plane): cells[0] behind, cells[1] in front
  std::array<uint32_t, 2> cells{kNoLeaf, kNoLeaf};  // leaves, or kOutsideCell
  // Its winding (convex, at least three points): PortalGraph::points from firstPoint on.
  uint32_t firstPoint = 0;
  uint32_t pointCount = 0;
};

// The portals, their windings in one table and each leaf's portals in another (one list after
// another, in leaf order), so that a graph of millions of portals is a few blocks.
struct PortalGraph {
  Box box;                                // the geometry's bounds with a margin
  std::vector<Portal> portals;            // in a deterministic order
  std::vector<Plane> planes;              // the box's six faces (kBoxPlanes), then the tree's planes
  std::vector<Vec3> points;               // the portals' windings (Portal::firstPoint)
  std::vector<uint32_t> leafPortalStart;  // per leaf, where its list starts in leafPortalList; then the end
  std::vector<uint32_t> leafPortalList;   // per leaf, the portals on its boundary
  // false: cut without keeping the windings (PortalOptions::windings): every portal's
  // pointCount is 0 and `points` is empty; the cells, the lists and the planes are the same.
  bool hasWindings = true;
  // Per leaf, its cell's volume summed as the cut settled each portal (PortalOptions::leafVolumes);
  // empty unless asked for.
  std::vector<double> volumes;

  std::span<const Vec3> winding(const Portal& portal) const {
    assert(hasWindings);
    return std::span<const Vec3>(points).subspan(portal.firstPoint, portal.pointCount);
  }
  std::span<const Vec3> winding(uint32_t portal) const { return winding(portals[portal]); }
  const Plane& plane(const Portal& portal) const { return planes[portal.plane]; }
  const Plane& plane(uint32_t portal) const { return plane(portals[portal]); }
  // The leaves (the entries of leafPortalStart but its last).
  size_t leafCount() const { return leafPortalStart.empty() ? 0 : leafPortalStart.size() - 1; }
  std::span<const uint32_t> leafPortals(uint32_t leaf) const {
    return std::span<const uint32_t>(leafPortalList)
        .subspan(leafPortalStart[leaf], leafPortalStart[leaf + 1] - leafPortalStart[leaf]);
  }
  // Appends `winding` to the table as the portal's.
  void setWinding(Portal& portal, std::span<const Vec3> winding);
  // Appends the next leaf's list.
  void addLeafPortals(std::span<const uint32_t> list);
};

// What buildPortals keeps besides the portals, their planes and cells, and each leaf's list.
struct PortalOptions {
  // Each portal's winding (PortalGraph::points). Its readers: the leak path (portal centres),
  // the Quake 2 area flood, the vis clusters and the portal file of a sealed level, the leaf
  // cells and leafVolumes, the viewer. Without, the cutter still cuts its working windings,
  // but a portal keeps none once both its sides are leaves (about 60 % of a graph's memory).
  bool windings = true;
  // Each leaf's volume (PortalGraph::volumes), summed as each portal settles: every settled
  // winding adds its pyramid to the two leaves it joins, about a corner of the leaf's first
  // settled winding, and the apex is moved to the mean of the leaf's corners once the cut ends
  // (where leafVolumes(graph) puts it). The two agree to rounding (a few ulps of the cell's
  // diameter × its area), not bit for bit: the terms come in another order.
  bool leafVolumes = false;
};

// Cuts every leaf's boundary into portals (the established way: each node's plane, clipped
// to its cell, becomes a portal between its children; the cell's other portals are split by
// it). `epsilon` is the tree's distance tolerance. Deterministic, single-threaded. The
// portals, their cells and the leaves' lists do not depend on the options.
PortalGraph buildPortals(const Tree& tree, const PortalOptions& options = {});
// The box buildPortals(tree) clips to: the bounds of the tree's vertices and outlines with a
// margin of 8 units plus a thousandth of their diagonal.
Box portalBox(const Tree& tree);

// The leaves reached from the outside through portals whose two cells are both open
// (`open[leaf]`): 1 where reached.
std::vector<uint8_t> floodOutside(const PortalGraph& graph, const std::vector<uint8_t>& open);

struct LeakSource {
  std::string name;  // as messages name it ("info_player_start at (…)")
  Vec3 origin;
};

struct LeakReport {
  bool leaked = false;
  uint32_t source = 0;     // the first source (in the order given) the outside reaches
  std::vector<Vec3> path;  // from the source's origin through portal centres to a point outside
  uint32_t portalsCrossed = 0;
};

// Every leaf within `tolerance` of `p` (one, unless p lies within it of a node's plane: then
// the leaves on both sides), front sides first; {kOutsideCell} beyond `box`.
void leavesNear(const Tree& tree, const Box& box, const Vec3& p, double tolerance, std::vector<uint32_t>& out);

// Whether the void reaches any source, and the shortest path (in portals) from the first
// such source to the outside. A source stands in the leaves within the tree's epsilon of its
// origin (leavesNear): when one of them is open and the outside flood does not reach it, it
// occupies it; when every one is open and reached, it is in the void; when one seals (solid,
// sky) and the open ones (if any) are reached, it is on (or in) a wall. A source on a wall is
// decided on the wall's side, as qbsp decides a point on a plane, so an entity on a wall's
// outer face plane is no leak; but when no source occupies a leaf (every one is on or in a
// wall), the first one on a wall leaks through its open side (entities standing on the
// floor of a room open to the void). A source beyond the box is in the void, its path a
// 16-unit line from its origin away from the box.
LeakReport findLeak(const Tree& tree, const PortalGraph& graph, const std::vector<uint8_t>& open,
                    std::span<const LeakSource> sources);

// Whether leaves of these contents stop the flood: solid and sky do; detail, liquids, clip
// and the other editor brushes let it through (a gap closed only by a detail brush leaks).
bool sealsTheVoid(uint32_t contents);

// open[leaf]: the leaf's contents do not seal (Tree::leaves).
std::vector<uint8_t> openLeaves(const Tree& tree);

// The leak check of a compiled tree, the sources being the entities with an origin. Three
// floods decide every open leaf (docs/cli.md, "Leaks"):
//   outside    the flood from beyond the box reaches it (outsideLeaves);
//   inside     the flood from the leaves the sources occupy (findLeak's rule) reaches it:
//              the level a player can stand in, which the PVS and the portal file cover;
//   unreached  neither: a sealed pocket no entity is in (unreachedLeaves), which the fill
//              treats like the outside unless told to keep it (sealedOutside).
// A level that leaks has no inside and no unreached leaves.
struct SealCheck {
  // false: no source stands in open space or leaks (no entity, or every one inside a wall);
  // nothing can be said, nothing is inside.
  bool checked = false;
  LeakReport leak;
  std::vector<LeakSource> sources;
  std::vector<uint8_t> inside;     // per leaf
  std::vector<uint8_t> unreached;  // per leaf
  uint32_t outsideLeaves = 0;      // open leaves the outside flood reaches
  uint32_t insideLeaves = 0;
  uint32_t unreachedLeaves = 0;
  uint32_t occupiedLeaves = 0;  // leaves a source stands in (the inside flood's seeds)
  uint32_t sourcesInWalls = 0;  // sources within the bounds on or in a wall (findLeak's rule), not checked
  // Sources beyond the bounding box while another source lies within it: strays (an entity
  // left in the void beside the level), not checked; indices into `sources`. When every
  // source is beyond the box, the level has no inside and the first of them leaks.
  std::vector<uint32_t> strays;
};
SealCheck checkSeal(const Tree& tree, const PortalGraph& graph, std::vector<LeakSource> sources);

// Per leaf, whether the fill treats it as outside a sealed level: open and not inside (the
// outside flood's leaves, and the unreached ones unless `fillUnreached` is false), when the
// check ran and found no leak; empty otherwise (nothing can be called outside).
std::vector<uint8_t> sealedOutside(const Tree& tree, const SealCheck& seal, bool fillUnreached = true);

// A point file: one "x y z" line per point (editors draw the line through them; Quake's
// `pointfile` command puts a particle at each). The path's corners, simplified to at most
// `maxPoints` (straight runs first, then the corners that matter least: simplifyPolyline,
// geom/polyline.h), with points between them at most `spacing` apart, the spacing widened
// where that would pass maxPoints in all. The path's first and last points are kept; a path of
// any length writes at most maxPoints lines.
inline constexpr size_t kMaxPointfilePoints = 4096;
std::string formatPointfile(std::span<const Vec3> path, double spacing = 8.0, size_t maxPoints = kMaxPointfilePoints);

}  // namespace gbsp
