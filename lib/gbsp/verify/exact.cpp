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

struct RationalVec {
  Rational x, y, z;
};

RationalVec difference(const Vec3& a, const Vec3& p) {
  return {Rational(a.x) - Rational(p.x), Rational(a.y) - Rational(p.y), Rational(a.z) - Rational(p.z)};
}

int determinantSign(const RationalVec& u, const RationalVec& v, const RationalVec& w) {
  const Rational det = u.x * (v.y * w.z - v.z * w.y) - u.y * (v.x * w.z - v.z * w.x) + u.z * (v.x * w.y - v.y * w.x);
  return CGAL::sign(det);
}

}  // namespace

int orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  return determinantSign(difference(a, p), difference(b, p), difference(c, p));
}

int rayOrientation(const Vec3& r, const Vec3& p, const Vec3& a, const Vec3& b) {
  return determinantSign({Rational(r.x), Rational(r.y), Rational(r.z)}, difference(a, p), difference(b, p));
}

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
