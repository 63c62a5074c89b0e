// Convex cells: a convex polytope kept as its faces (each a convex polygon of positions, in no
// particular orientation), the shape a node's region of space takes when a box around the map
// is cut by the planes on its root path. The leaf contents walk (lib/gbsp/space/leaves.h) and
// the box-trace hulls (lib/gbsp/query/query.h) carry one down the tree.
#pragma once

#include <cstdint>
#include <set>
#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/plane_index.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

struct ConvexCell {
  std::vector<std::vector<Vec3>> faces;  // none: the cell vanished
  bool empty() const { return faces.empty(); }
};

// The axis-aligned box [lo, hi] as a cell of six faces.
ConvexCell boxCell(const Vec3& lo, const Vec3& hi);

// Splits a convex cell by a plane into the parts behind and in front of it. Vertices within
// `epsilon` of the plane count as on it; the cut adds the same cap face to both parts (the cut
// points in angular order about their mean, points within epsilon of the previous one dropped).
// A side with no vertex beyond epsilon gets an empty cell, the other the whole cell.
void splitCell(const ConvexCell& cell, const Plane& plane, double epsilon, ConvexCell& back, ConvexCell& front);

// The mean of the cell's face vertices (each counted once per face it is on): a point
// strictly inside a cell that has volume.
Vec3 meanPoint(const ConvexCell& cell);

// A convex cell carried down a tree along one path, keeping one side of each node's plane (a
// walk keeps its heavier child's side and sets the other aside): cut() gives the same parts as
// splitCell, face for face and bit for bit, but a cell of many faces keeps them in a
// PlaneQueryIndex, so a cut looks only at the faces the plane reaches. A convex brush of N
// faces builds a chain of N nodes whose cell has up to N faces: N cuts then cost about N log N
// instead of N² (docs/exit-codes.md, "Growth").
class CellCutter {
 public:
  explicit CellCutter(ConvexCell cell);

  // Cuts the cell by `plane` as splitCell(cell, plane, epsilon, ...) would: the part on the
  // kept side (the front when `keepFront`) stays, the other part is returned. When nothing of
  // the cell lies beyond epsilon on the kept side, the kept part would be empty: the cell is
  // left as it was, `keptEmpty` is set and the whole cell is returned.
  ConvexCell cut(const Plane& plane, double epsilon, bool keepFront, bool& keptEmpty);

  // The cell's faces, in the order splitCell would have them.
  ConvexCell cell() const;
  bool empty() const { return live_ == 0; }
  // The bounds of the cell's vertices (false for an empty cell).
  bool bounds(Vec3& lo, Vec3& hi) const;
  // The face vertices the cuts have looked at so far (a measure of their work).
  uint64_t work() const { return work_; }

 private:
  void add(std::vector<Vec3> face);  // a new face, last in order
  void replace(uint32_t slot, std::vector<Vec3> face);
  void remove(uint32_t slot);
  void enter(uint32_t slot);              // into the index, with the face's bounds
  void track(uint32_t slot, bool added);  // the per-axis bounds of an indexed cell
  void indexAll();
  bool current(uint32_t entry) const { return slotEntry_[entrySlot_[entry]] == entry; }

  std::vector<std::vector<Vec3>> faces_;  // by slot, in order; removed ones empty
  size_t live_ = 0;
  bool indexed_ = false;
  PlaneQueryIndex index_;
  std::vector<uint32_t> entrySlot_, slotEntry_;  // index entries and each slot's latest
  std::vector<Vec3> slotMin_, slotMax_;          // each live slot's bounds
  std::multiset<double> lo_[3], hi_[3];          // the live faces' bounds, per axis
  uint64_t work_ = 0;
};

}  // namespace gbsp
