// The areas of a Quake 2 level: the connected sets of the world's inside leaves that a player
// can move between without crossing a wall or an areaportal (the brush of a func_areaportal,
// contents areaportal). A game opens and closes each areaportal (a door's, usually) and draws,
// hears and networks only what lies in the areas joined by open portals.
//
// The stored form, as the areas lump holds it (docs/gbsp-format.md): per leaf its area, per
// areaportal the two areas it joins. The compiler's flood is lib/gbsp/vis/area_flood.h.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "gbsp/bsp/tree.h"

namespace gbsp {

// A leaf in no area (solid, sky, detail, outside or unreached, or an areaportal's own leaf),
// and a side of an areaportal that touches no area.
inline constexpr uint32_t kNoArea = 0;

struct Areas {
  uint32_t count = 0;               // the areas are 1 .. count
  std::vector<uint32_t> leafAreas;  // per world leaf (pre-order): its area, or kNoArea
  // Areaportal k + 1 (the func_areaportal whose "style" is k + 1): the areas on its two sides,
  // the lower first; kNoArea where it touches fewer than two.
  std::vector<std::array<uint32_t, 2>> portals;

  // No areas computed: the level is not Quake 2 and has no areaportal, or it is not sealed.
  bool empty() const { return leafAreas.empty(); }
  // The area of `leaf`, or kNoArea (also for a leaf beyond the table).
  uint32_t areaOfLeaf(uint32_t leaf) const { return leaf < leafAreas.size() ? leafAreas[leaf] : kNoArea; }
  friend bool operator==(const Areas&, const Areas&) = default;
};

// How far `point` lies outside brush `b` of `tree` (<= 0: inside): the largest distance past one
// of its face planes (those of its source polygons), each plane's inner side being the side of
// the centre of the brush's outline vertices. For a convex brush; infinity when it has no
// outline (a version 1 file).
double brushOutsideDistance(const Tree& tree, uint32_t b, const Vec3& point);

// The Quake 2 content bits at `point`: the OR of BrushRecord::quake2Contents of every brush
// holding it (within `tolerance`), unknown bits included; 0 without Quake 2 brushes.
uint32_t quake2ContentsAt(const Tree& tree, const Vec3& point, double tolerance);

}  // namespace gbsp
