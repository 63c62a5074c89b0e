// A Quake brush from its planes: the intersection of the half-spaces behind them. Each face
// is a huge square on its plane clipped by every other plane. Every corner is the point
// common to three planes; which side of a plane it lies on is decided in double precision
// when the distance is clear, and with exact rational arithmetic (exact_planes.h) when it is
// within a doubt band of the plane or the corner's planes are nearly dependent, so the
// faces always have consistent corners, whatever the rounding.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/formats/quake/exact_planes.h"
#include "gbsp/geom/vec.h"

namespace gbsp::quake {

// Brush corners farther than this from the origin are "unbounded": the clipping box has
// this half-size. The reader keeps every plane point within kMaxCoordinate, far inside it.
inline constexpr double kClipBoxHalfSize = 4194304.0;  // 2^22

enum class BrushStatus : uint8_t {
  Ok,
  Empty,      // the half-spaces have no common interior (inside-out, or planes excluding each other)
  Unbounded,  // the half-spaces leave the brush open (or reaching beyond the clipping box)
};

struct BrushFace {
  uint32_t plane = 0;         // index into the planes given
  Vec3 normal;                // unit outward normal (double)
  std::vector<Vec3> polygon;  // convex, counter-clockwise seen from outside (along the normal)
};

struct BrushGeometry {
  BrushStatus status = BrushStatus::Ok;
  std::vector<BrushFace> faces;           // in plane order; planes that bound nothing have no face
  std::vector<uint32_t> collinearPlanes;  // ignored: their three points lie on a line
  // Ignored repeats: (the repeat, the earlier plane it repeats).
  std::vector<std::pair<uint32_t, uint32_t>> duplicatePlanes;
  uint32_t exactDecisions = 0;  // side tests the float filter left to exact arithmetic
};

// Reuses its exact plane table between brushes.
class BrushBuilder {
 public:
  BrushGeometry build(std::span<const PlanePoints> planes);

 private:
  ExactPlanes exact_;
};

}  // namespace gbsp::quake
