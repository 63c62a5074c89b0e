// The only file of formats/quake that includes CGAL (slow to compile).
#include "gbsp/formats/quake/exact_planes.h"

#include <CGAL/Gmpq.h>

#include <array>
#include <vector>

namespace gbsp::quake {

namespace {

using Rational = CGAL::Gmpq;
using RationalVec = std::array<Rational, 3>;

RationalVec toRational(const Vec3& v) { return {Rational(v.x), Rational(v.y), Rational(v.z)}; }
RationalVec minus(const RationalVec& a, const RationalVec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
RationalVec crossProduct(const RationalVec& a, const RationalVec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Rational dotProduct(const RationalVec& a, const RationalVec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
bool isZero(const RationalVec& v) { return CGAL::sign(v[0]) == 0 && CGAL::sign(v[1]) == 0 && CGAL::sign(v[2]) == 0; }

struct ExactPlane {
  RationalVec normal;
  Rational distance;
  bool collinear = false;
};

// The point common to three planes, as numerator / determinant (Cramer's rule).
struct Intersection {
  RationalVec numerator;
  Rational determinant;
};

Intersection intersect(const ExactPlane& a, const ExactPlane& b, const ExactPlane& c) {
  const RationalVec bc = crossProduct(b.normal, c.normal);
  const RationalVec ca = crossProduct(c.normal, a.normal);
  const RationalVec ab = crossProduct(a.normal, b.normal);
  Intersection x;
  x.determinant = dotProduct(a.normal, bc);
  for (int k = 0; k < 3; ++k) x.numerator[k] = a.distance * bc[k] + b.distance * ca[k] + c.distance * ab[k];
  return x;
}

}  // namespace

struct ExactPlanes::Impl {
  std::vector<ExactPlane> planes;
};

ExactPlanes::ExactPlanes() : impl_(std::make_unique<Impl>()) {}
ExactPlanes::~ExactPlanes() = default;

void ExactPlanes::clear() { impl_->planes.clear(); }

uint32_t ExactPlanes::add(const PlanePoints& points) {
  const RationalVec a = toRational(points.a), b = toRational(points.b), c = toRational(points.c);
  ExactPlane plane;
  plane.normal = crossProduct(minus(c, a), minus(b, a));
  plane.distance = dotProduct(plane.normal, a);
  plane.collinear = isZero(plane.normal);
  impl_->planes.push_back(std::move(plane));
  return static_cast<uint32_t>(impl_->planes.size() - 1);
}

bool ExactPlanes::collinear(uint32_t plane) const { return impl_->planes[plane].collinear; }

int ExactPlanes::coincidence(uint32_t first, uint32_t second) const {
  const ExactPlane& p = impl_->planes[first];
  const ExactPlane& q = impl_->planes[second];
  if (!isZero(crossProduct(p.normal, q.normal))) return 0;
  // Parallel: q.normal = λ p.normal with λ = (p·q)/(p·p); the same plane when q.d = λ p.d.
  const Rational pq = dotProduct(p.normal, q.normal);
  if (q.distance * dotProduct(p.normal, p.normal) != p.distance * pq) return 0;
  return CGAL::sign(pq) > 0 ? 1 : -1;
}

int ExactPlanes::side(uint32_t a, uint32_t b, uint32_t c, uint32_t m) const {
  const auto& planes = impl_->planes;
  const Intersection x = intersect(planes[a], planes[b], planes[c]);
  const ExactPlane& plane = planes[m];
  // sign((n·num)/det − d) = sign(n·num − d·det) · sign(det)
  const Rational value = dotProduct(plane.normal, x.numerator) - plane.distance * x.determinant;
  return static_cast<int>(CGAL::sign(value)) * static_cast<int>(CGAL::sign(x.determinant));
}

Vec3 ExactPlanes::point(uint32_t a, uint32_t b, uint32_t c) const {
  const auto& planes = impl_->planes;
  const Intersection x = intersect(planes[a], planes[b], planes[c]);
  return {CGAL::to_double(x.numerator[0] / x.determinant), CGAL::to_double(x.numerator[1] / x.determinant),
          CGAL::to_double(x.numerator[2] / x.determinant)};
}

}  // namespace gbsp::quake
