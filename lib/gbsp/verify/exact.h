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

// The sign of det(a − p, b − p, c − p) = (a − p)·((b − a) × (c − a)): positive when p lies
// behind the plane of the triangle abc (its normal by the right-hand rule), zero on it.
int orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p);

// The sign of det(r, a − p, b − p): which side of the plane through p, spanned by the direction r
// and the point a, the point b lies on (zero when the ray's line and the edge ab are coplanar).
int rayOrientation(const Vec3& r, const Vec3& p, const Vec3& a, const Vec3& b);

}  // namespace gbsp::exact
