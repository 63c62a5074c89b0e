// Exact predicates on Quake brush planes (the only translation unit of formats/quake that
// includes CGAL). A plane is given by the three points written in the .map; its normal is
// (c − a) × (b − a) and the brush lies behind it: n·x ≤ n·a. Every double is a rational
// number, so with rational arithmetic (CGAL::Gmpq) the answers below carry no rounding.
#pragma once

#include <cstdint>
#include <memory>

#include "gbsp/geom/vec.h"

namespace gbsp::quake {

struct PlanePoints {
  Vec3 a, b, c;
};

class ExactPlanes {
 public:
  ExactPlanes();
  ~ExactPlanes();
  ExactPlanes(const ExactPlanes&) = delete;
  ExactPlanes& operator=(const ExactPlanes&) = delete;

  void clear();
  uint32_t add(const PlanePoints& points);  // the new plane's index

  // The three points lie on one line (no plane).
  bool collinear(uint32_t plane) const;
  // +1: the same plane facing the same way; −1: the same plane facing the other way; 0: not
  // the same plane. Both planes must not be collinear.
  int coincidence(uint32_t first, uint32_t second) const;
  // The sign of n_m·X − d_m at X, the one point common to planes a, b and c (which must be
  // independent): +1 in front of m, 0 on it, −1 behind it.
  int side(uint32_t a, uint32_t b, uint32_t c, uint32_t m) const;
  // X rounded to doubles.
  Vec3 point(uint32_t a, uint32_t b, uint32_t c) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gbsp::quake
