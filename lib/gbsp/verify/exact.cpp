// The only translation unit that includes CGAL (slow to compile): exact rationals of the
// stored doubles. A double converts to CGAL::Gmpq without rounding.
#include "gbsp/verify/exact.h"

#include <CGAL/Gmpq.h>

#include <cmath>

namespace gbsp::exact {

namespace {

using Rational = CGAL::Gmpq;

Rational signedNumerator(const Vec3& n, double d, const Vec3& p) {
  return Rational(n.x) * Rational(p.x) + Rational(n.y) * Rational(p.y) + Rational(n.z) * Rational(p.z) - Rational(d);
}

Rational squaredLength(const Vec3& n) {
  return Rational(n.x) * Rational(n.x) + Rational(n.y) * Rational(n.y) + Rational(n.z) * Rational(n.z);
}

}  // namespace

PointPlane classify(const Vec3& normal, double distance, const Vec3& p, double epsilon) {
  const Rational s = signedNumerator(normal, distance, p);
  PointPlane result;
  result.sign = CGAL::sign(s);
  if (result.sign == 0) return result;  // on the plane exactly: On for any epsilon >= 0
  // |s|/|n| > epsilon  ⇔  s² > epsilon²·|n|²  (both sides non-negative).
  const Rational e(epsilon);
  if (s * s > e * e * squaredLength(normal)) result.side = result.sign > 0 ? Side::Front : Side::Back;
  return result;
}

double signedDistance(const Vec3& normal, double distance, const Vec3& p) {
  const Rational s = signedNumerator(normal, distance, p);
  return CGAL::to_double(s) / std::sqrt(CGAL::to_double(squaredLength(normal)));
}

}  // namespace gbsp::exact
