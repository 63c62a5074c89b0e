// Ear clipping and the Hertel–Mehlhorn merge (see convex_partition.h).
#include "gbsp/bsp/convex_partition.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

namespace gbsp {

namespace {

struct Point2 {
  double x = 0.0, y = 0.0;
  friend bool operator==(const Point2&, const Point2&) = default;
};

// The outline dropped onto the coordinate plane most nearly parallel to it, mirrored when
// needed so that a counter-clockwise outline (seen from the front) stays counter-clockwise.
// Distances shrink by at most a factor 1/sqrt(3).
std::vector<Point2> project(std::span<const Vertex> outline, const Vec3& normal) {
  const double ax = std::abs(normal.x), ay = std::abs(normal.y), az = std::abs(normal.z);
  const int drop = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  const bool mirror = normal[drop] < 0.0;
  std::vector<Point2> points;
  points.reserve(outline.size());
  for (const Vertex& vertex : outline) {
    const double pu = vertex.position[u], pv = vertex.position[v];
    points.push_back(mirror ? Point2{pv, pu} : Point2{pu, pv});
  }
  return points;
}

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Signed distance of c from the line through a→b (positive on the left, the inside of a
// counter-clockwise outline); 0 when a and b coincide.
double leftDistance(const Point2& a, const Point2& b, const Point2& c) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  return length > 0.0 ? cross(a, b, c) / length : 0.0;
}

// The corner at b (coming from a, going to c) turns left or goes straight, within epsilon.
bool convexCorner(const Point2& a, const Point2& b, const Point2& c, double epsilon) {
  return leftDistance(a, b, c) >= -epsilon;
}

int sign(double value) { return (value > 0.0) - (value < 0.0); }

bool onSegment(const Point2& p, const Point2& a, const Point2& b) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

// Segments ab and cd share a point (crossing, touching or overlapping).
bool segmentsMeet(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const int d1 = sign(cross(a, b, c)), d2 = sign(cross(a, b, d));
  const int d3 = sign(cross(c, d, a)), d4 = sign(cross(c, d, b));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && onSegment(c, a, b)) || (d2 == 0 && onSegment(d, a, b)) || (d3 == 0 && onSegment(a, c, d)) ||
         (d4 == 0 && onSegment(b, c, d));
}

// p inside or on the boundary of the counter-clockwise triangle abc.
bool inTriangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  return cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0;
}

bool isPlanar(std::span<const Vertex> outline, const std::vector<uint32_t>& piece, double epsilon) {
  std::vector<Vertex> vertices;
  vertices.reserve(piece.size());
  for (uint32_t i : piece) vertices.push_back(outline[i]);
  const std::optional<Plane> plane = polygonPlane(vertices);
  return plane && maxPlaneDeviation(vertices, *plane) <= 0.5 * epsilon;
}

struct Triangulation {
  bool ok = true;
  std::vector<std::vector<uint32_t>> triangles;
  std::vector<std::pair<uint32_t, uint32_t>> diagonals;  // (a, b) in the order they were cut
};

// Ear clipping over a doubly linked ring. Only vertices that were reflex (or straight) at
// the start can lie inside an ear, and a convex corner stays convex as ears are cut, so the
// containment test scans that shrinking list. Positions equal to an ear's corner (a vertex
// the outline visits twice) do not block the ear.
Triangulation earClip(const std::vector<Point2>& p, double epsilon) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  Triangulation out;
  std::vector<uint32_t> next(n), prev(n);
  for (uint32_t i = 0; i < n; ++i) {
    next[i] = (i + 1) % n;
    prev[i] = (i + n - 1) % n;
  }
  std::vector<uint8_t> removed(n, 0);
  std::vector<uint32_t> reflex;
  for (uint32_t i = 0; i < n; ++i) {
    if (cross(p[prev[i]], p[i], p[next[i]]) <= 0.0) reflex.push_back(i);
  }
  auto isEar = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (cross(p[a], p[b], p[c]) <= 0.0) return false;
    for (uint32_t r : reflex) {
      if (removed[r] || r == a || r == b || r == c) continue;
      if (p[r] == p[a] || p[r] == p[b] || p[r] == p[c]) continue;
      if (inTriangle(p[r], p[a], p[b], p[c])) return false;
    }
    return true;
  };
  uint32_t remaining = n, i = 0, sinceLastEar = 0;
  while (remaining > 3) {
    if (sinceLastEar > remaining) {
      // No ear left: fine when what remains has no area (every corner straight), a failure
      // otherwise.
      double twiceArea = 0.0, perimeter = 0.0;
      uint32_t k = i;
      do {
        twiceArea += cross(p[i], p[k], p[next[k]]);
        perimeter += std::hypot(p[next[k]].x - p[k].x, p[next[k]].y - p[k].y);
        k = next[k];
      } while (k != i);
      out.ok = std::abs(twiceArea) <= epsilon * perimeter;
      return out;
    }
    const uint32_t a = prev[i], c = next[i];
    if (!isEar(a, i, c)) {
      i = c;
      ++sinceLastEar;
      continue;
    }
    out.triangles.push_back({a, i, c});
    out.diagonals.emplace_back(a, c);
    removed[i] = 1;
    next[a] = c;
    prev[c] = a;
    --remaining;
    sinceLastEar = 0;
    i = a;  // the corner at a changed: look at it again first
  }
  out.triangles.push_back({prev[i], i, next[i]});
  return out;
}

}  // namespace

bool outlineIsSimple(std::span<const Vertex> outline, const Vec3& normal) {
  const std::vector<Point2> p = project(outline, normal);
  const size_t n = p.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    const Point2& a = p[i];
    const Point2& b = p[(i + 1) % n];
    // The neighbouring edge must not fold back over this one.
    const Point2& c = p[(i + 2) % n];
    if (sign(cross(a, b, c)) == 0 && (onSegment(c, a, b) || onSegment(a, b, c))) return false;
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // edges n-1 and 0 are neighbours
      if (segmentsMeet(a, b, p[j], p[(j + 1) % n])) return false;
    }
  }
  return true;
}

bool outlineIsConvex(std::span<const Vertex> outline, const Vec3& normal, double epsilon) {
  const std::vector<Point2> p = project(outline, normal);
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i) {
    if (!convexCorner(p[i], p[(i + 1) % n], p[(i + 2) % n], epsilon)) return false;
  }
  return true;
}

ConvexPartition partitionConvex(std::span<const Vertex> outline, const Vec3& normal, double epsilon,
                                bool requirePlanar) {
  ConvexPartition result;
  if (outline.size() > kMaxPartitionVertices) {
    result.status = PartitionStatus::TooManyVertices;
    return result;
  }
  if (!outlineIsSimple(outline, normal)) {
    result.status = PartitionStatus::SelfIntersecting;
    return result;
  }
  const std::vector<Point2> p = project(outline, normal);
  Triangulation triangulation = earClip(p, epsilon);
  if (!triangulation.ok) {
    result.status = PartitionStatus::NoEar;
    return result;
  }

  // Pieces start as the triangles; `owner` finds the piece a triangle was merged into.
  std::vector<std::vector<uint32_t>> pieces = std::move(triangulation.triangles);
  std::vector<uint32_t> owner(pieces.size());
  std::iota(owner.begin(), owner.end(), 0u);
  auto find = [&](uint32_t t) {
    while (owner[t] != t) t = owner[t] = owner[owner[t]];
    return t;
  };
  // Which two triangles each diagonal separates.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> sides;
  for (uint32_t t = 0; t < pieces.size(); ++t) {
    for (size_t k = 0; k < 3; ++k) {
      const uint32_t a = pieces[t][k], b = pieces[t][(k + 1) % 3];
      sides[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  }
  // Position of vertex `v` in a piece's ring.
  auto positionIn = [](const std::vector<uint32_t>& piece, uint32_t v) {
    return static_cast<size_t>(std::find(piece.begin(), piece.end(), v) - piece.begin());
  };

  for (const auto& [d0, d1] : triangulation.diagonals) {
    const std::vector<uint32_t>& adjacent = sides[{std::min(d0, d1), std::max(d0, d1)}];
    if (adjacent.size() != 2) continue;
    uint32_t first = find(adjacent[0]), second = find(adjacent[1]);
    if (first == second) continue;
    // Orient: `first` runs a→b along the diagonal, `second` runs b→a.
    std::vector<uint32_t>* pa = &pieces[first];
    std::vector<uint32_t>* pb = &pieces[second];
    uint32_t a = d0, b = d1;
    {
      const size_t ia = positionIn(*pa, a);
      if ((*pa)[(ia + 1) % pa->size()] != b) std::swap(a, b);
    }
    const std::vector<uint32_t>& P = *pa;
    const std::vector<uint32_t>& Q = *pb;
    const size_t iaP = positionIn(P, a), ibP = positionIn(P, b);
    const size_t iaQ = positionIn(Q, a), ibQ = positionIn(Q, b);
    if (P[(iaP + 1) % P.size()] != b || Q[(ibQ + 1) % Q.size()] != a) continue;  // not a shared edge
    const uint32_t x = P[(iaP + P.size() - 1) % P.size()];                       // before a in P
    const uint32_t y = P[(ibP + 1) % P.size()];                                  // after b in P
    const uint32_t w = Q[(iaQ + 1) % Q.size()];                                  // after a in Q
    const uint32_t u = Q[(ibQ + Q.size() - 1) % Q.size()];                       // before b in Q
    if (!convexCorner(p[x], p[a], p[w], epsilon) || !convexCorner(p[u], p[b], p[y], epsilon)) continue;
    // The merged ring: P from b round to a, then Q from after a round to before b.
    std::vector<uint32_t> merged;
    merged.reserve(P.size() + Q.size() - 2);
    for (size_t k = 0; k < P.size(); ++k) merged.push_back(P[(ibP + k) % P.size()]);      // b ... a
    for (size_t k = 1; k + 1 < Q.size(); ++k) merged.push_back(Q[(iaQ + k) % Q.size()]);  // w ... u
    if (requirePlanar && !isPlanar(outline, merged, epsilon)) continue;
    pieces[first] = std::move(merged);
    pieces[second].clear();
    owner[second] = first;
  }

  for (uint32_t t = 0; t < pieces.size(); ++t) {
    if (owner[t] == t && !pieces[t].empty()) result.pieces.push_back(std::move(pieces[t]));
  }
  return result;
}

}  // namespace gbsp
