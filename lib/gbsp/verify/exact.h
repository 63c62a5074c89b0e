// Exact predicates on the stored doubles: every double is a rational number, and these
// functions evaluate with rational arithmetic (CGAL::Gmpq), so their answers carry no
// rounding at all. They are the slow path behind the float filter of verify.cpp.
#pragma once

#include "gbsp/geom/plane.h"
#include "gbsp/geom/vec.h"

namespace gbsp::exact {

struct PointPlane {
  int sign = 0;          // sign of n·p − d
  Side side = Side::On;  // Front when (n·p − d) > epsilon·|n|, Back when < −epsilon·|n|, else On
};

// Classifies p against the plane n·x = d (n need not be unit: the distance is
// (n·p − d)/|n|, compared through squares so that no square root is taken). epsilon >= 0.
PointPlane classify(const Vec3& normal, double distance, const Vec3& p, double epsilon);

// (n·p − d)/|n| evaluated exactly and rounded to double once (for reports only).
double signedDistance(const Vec3& normal, double distance, const Vec3& p);

}  // namespace gbsp::exact
