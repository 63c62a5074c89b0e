// Polygon classification and splitting: the seed's clasifica_poligon and taie_poligon,
// with the seed's pseudocode bugs fixed (it cleared the output polygons inside the loop and
// added the original point where the intersection point was meant).
#include "gbsp/geom/polygon.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <tuple>

namespace gbsp {

bool hasAttributes(const VertexAttributes& attributes) {
  const double values[5] = {attributes.normal.x, attributes.normal.y, attributes.normal.z, attributes.uv.u,
                            attributes.uv.v};
  uint64_t bits = 0;
  for (const double value : values) {
    uint64_t b = 0;
    std::memcpy(&b, &value, sizeof b);
    bits |= b;
  }
  return bits != 0;
}

Vec3 newellVector(std::span<const Vertex> vertices) {
  Vec3 sum;
  const size_t count = vertices.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3& a = vertices[i].position;
    const Vec3& b = vertices[(i + 1) % count].position;
    sum.x += (a.y - b.y) * (a.z + b.z);
    sum.y += (a.z - b.z) * (a.x + b.x);
    sum.z += (a.x - b.x) * (a.y + b.y);
  }
  return sum;
}

double polygonArea(std::span<const Vertex> vertices) { return 0.5 * length(newellVector(vertices)); }

std::optional<Plane> polygonPlane(std::span<const Vertex> vertices) {
  if (vertices.size() < 3) return std::nullopt;
  Vec3 centroid;
  for (const Vertex& v : vertices) {
    if (!isFinite(v.position)) return std::nullopt;
    centroid = centroid + v.position;
  }
  centroid = centroid * (1.0 / static_cast<double>(vertices.size()));
  // Newell's sum on coordinates relative to the centroid: the same normal, with far less
  // cancellation for polygons far from the origin.
  Vec3 sum;
  const size_t count = vertices.size();
  for (size_t i = 0; i < count; ++i) {
    const Vec3 a = vertices[i].position - centroid;
    const Vec3 b = vertices[(i + 1) % count].position - centroid;
    sum.x += (a.y - b.y) * (a.z + b.z);
    sum.y += (a.z - b.z) * (a.x + b.x);
    sum.z += (a.x - b.x) * (a.y + b.y);
  }
  const double len = length(sum);
  if (!(len > 0.0) || !std::isfinite(len)) return std::nullopt;
  Plane plane;
  plane.normal = sum * (1.0 / len);
  plane.distance = dot(plane.normal, centroid);
  return plane;
}

double maxPlaneDeviation(std::span<const Vertex> vertices, const Plane& plane) {
  double worst = 0.0;
  for (const Vertex& v : vertices) worst = std::max(worst, std::abs(plane.signedDistance(v.position)));
  return worst;
}

namespace {

// Where the points lie against the plane: the classification of classifyPolygon and
// classifyPositions, over the points' positions as `position` gives them.
template <class Point, class PositionOf>
Classification classifyPoints(std::span<const Point> points, const Plane& plane, double epsilon, PositionOf position) {
  bool anyFront = false;
  bool anyBack = false;
  for (const Point& point : points) {
    const Side side = classifyDistance(plane.signedDistance(position(point)), epsilon);
    anyFront |= side == Side::Front;
    anyBack |= side == Side::Back;
    if (anyFront && anyBack) return Classification::Spanning;
  }
  if (anyFront) return Classification::Front;
  if (anyBack) return Classification::Back;
  return Classification::Coincident;
}

}  // namespace

Classification classifyPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon) {
  return classifyPoints(vertices, plane, epsilon, [](const Vertex& v) -> const Vec3& { return v.position; });
}

Classification classifyPositions(std::span<const Vec3> positions, const Plane& plane, double epsilon) {
  return classifyPoints(positions, plane, epsilon, [](const Vec3& p) -> const Vec3& { return p; });
}

namespace {

bool lexicographicallyLess(const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); }

Vertex interpolate(const Vertex& a, const Vertex& b, double t) {
  return Vertex{lerp(a.position, b.position, t), lerp(a.normal, b.normal, t), lerp(a.uv, b.uv, t)};
}

// Where a vertex goes when its polygon is split.
enum class Goes : uint8_t { Back, Front, Both };

// Decides where each vertex of a spanning polygon goes so that the two parts tile it.
//
// Going round a convex polygon, the Front and Back vertices form one run each. Between the
// runs lie two gaps of vertices ON the plane (within epsilon), possibly empty. The parts meet
// along one chord, from a point of one gap to a point of the other: an empty gap gives a cut
// point on its edge; a gap of ON vertices gives its vertex nearest the plane (the pivot),
// which both parts keep. The gap's other vertices go to the side they lie next to, and ON
// vertices inside a run go to that run's side. Sending every ON vertex to both parts, as
// the seed does, is only right when each gap holds at most one vertex and no run holds any:
// with a nearly parallel plane the ON band crosses the polygon in a wide strip and the parts
// would overlap over it.
//
// Returns false when the Front and Back vertices alternate more than twice (possible only
// when the plane is nearly parallel to a polygon that is not exactly planar): no chord
// separates them.
bool assignSplitSides(std::span<const double> distance, std::span<const Side> side, std::vector<Goes>& goes) {
  const size_t count = side.size();
  goes.assign(count, Goes::Both);
  // The non-ON vertices in cyclic order: how often their side changes, and a Front vertex
  // whose previous non-ON vertex is Back (where the Front run starts).
  size_t transitions = 0;
  size_t start = count;
  size_t first = count, previous = count;
  for (size_t i = 0; i < count; ++i) {
    if (side[i] == Side::On) continue;
    if (first == count) first = i;
    if (previous != count && side[previous] != side[i]) {
      ++transitions;
      if (side[i] == Side::Front) start = i;
    }
    previous = i;
  }
  if (first == count) return false;
  if (side[previous] != side[first]) {
    ++transitions;
    if (side[first] == Side::Front) start = first;
  }
  if (transitions != 2 || start == count) return false;

  // Walk from `start`: the Front run (with ON vertices inside it), gap 1, the Back run,
  // gap 2, back to `start`.
  auto at = [&](size_t position) { return (start + position) % count; };
  size_t firstBack = 0;
  while (side[at(firstBack)] != Side::Back) ++firstBack;
  size_t lastFront = firstBack;
  while (side[at(lastFront)] != Side::Front) --lastFront;
  size_t lastBack = count - 1;
  while (side[at(lastBack)] != Side::Back) --lastBack;

  for (size_t p = 0; p <= lastFront; ++p) goes[at(p)] = Goes::Front;
  for (size_t p = firstBack; p <= lastBack; ++p) goes[at(p)] = Goes::Back;
  // A gap (exclusive range of positions): before the pivot to `before`, after it to `after`.
  auto resolveGap = [&](size_t begin, size_t end, Goes before, Goes after) {
    if (begin >= end) return;
    size_t pivot = begin;
    for (size_t p = begin + 1; p < end; ++p) {
      if (std::abs(distance[at(p)]) < std::abs(distance[at(pivot)])) pivot = p;
    }
    for (size_t p = begin; p < end; ++p) goes[at(p)] = p < pivot ? before : (p == pivot ? Goes::Both : after);
  };
  resolveGap(lastFront + 1, firstBack, Goes::Front, Goes::Back);
  resolveGap(lastBack + 1, count, Goes::Back, Goes::Front);
  return true;
}

// The point where edge a→b meets the zero of a distance function whose values at the two
// endpoints are da and db (opposite signs), with interpolated attributes; the parameter is
// computed from the lexicographically smaller endpoint, so the same edge walked either way
// yields the same point.
Vertex cutEdge(const Vertex& a, const Vertex& b, double da, double db) {
  const bool swap = lexicographicallyLess(b.position, a.position);
  const Vertex& from = swap ? b : a;
  const Vertex& to = swap ? a : b;
  const double dFrom = swap ? db : da;
  const double dTo = swap ? da : db;
  return interpolate(from, to, dFrom / (dFrom - dTo));
}

// Builds the two parts from each vertex's destination; an edge from a Front to a Back vertex
// (no ON vertex between them) gets its cut point in both parts.
void emitParts(std::span<const Vertex> vertices, std::span<const double> distance, std::span<const Side> side,
               std::span<const Goes> goes, SplitResult& result) {
  const size_t count = vertices.size();
  for (size_t i = 0; i < count; ++i) {
    const size_t next = (i + 1) % count;
    if (goes[i] != Goes::Front) result.back.push_back(vertices[i]);
    if (goes[i] != Goes::Back) result.front.push_back(vertices[i]);
    const bool crosses =
        (side[i] == Side::Front && side[next] == Side::Back) || (side[i] == Side::Back && side[next] == Side::Front);
    if (crosses) {
      const Vertex cut = cutEdge(vertices[i], vertices[next], distance[i], distance[next]);
      result.back.push_back(cut);
      result.front.push_back(cut);
    }
  }
}

void finishPart(std::vector<Vertex>& part) {
  part = removeDuplicateVertices(part);
  if (part.size() < 3) part.clear();
}

void classifyVertices(std::span<const Vertex> vertices, const Plane& plane, double epsilon,
                      std::vector<double>& distance, std::vector<Side>& side) {
  distance.resize(vertices.size());
  side.resize(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    distance[i] = plane.signedDistance(vertices[i].position);
    side[i] = classifyDistance(distance[i], epsilon);
  }
}

}  // namespace

Vertex edgeIntersection(const Vertex& a, const Vertex& b, const Plane& plane) {
  // t = −(s·n + d) / ((e − s)·n) of the seed, written with the two signed distances; the
  // caller guarantees they have opposite signs, so the denominator is not zero.
  return cutEdge(a, b, plane.signedDistance(a.position), plane.signedDistance(b.position));
}

std::vector<uint32_t> polygonCorners(std::span<const Vec3> positions, double epsilon) {
  std::vector<uint32_t> corners(positions.size());
  for (uint32_t k = 0; k < corners.size(); ++k) corners[k] = k;
  auto onChord = [&](const Vec3& u, const Vec3& v, const Vec3& w) {
    const Vec3 chord = w - u, offset = v - u;
    const double length2 = dot(chord, chord);
    if (!(length2 > 0.0)) return v == u;
    const double t = dot(offset, chord) / length2;
    if (!(t >= 0.0 && t <= 1.0)) return false;
    const Vec3 c = cross(chord, offset);
    return dot(c, c) <= epsilon * epsilon * length2;
  };
  for (bool removed = true; removed;) {
    removed = false;
    for (size_t k = 0; k < corners.size() && corners.size() > 3;) {
      const size_t m = corners.size();
      if (onChord(positions[corners[(k + m - 1) % m]], positions[corners[k]], positions[corners[(k + 1) % m]])) {
        corners.erase(corners.begin() + static_cast<std::ptrdiff_t>(k));
        removed = true;
      } else {
        ++k;
      }
    }
  }
  return corners;
}

std::vector<Vertex> removeDuplicateVertices(std::span<const Vertex> vertices) {
  std::vector<Vertex> out;
  out.reserve(vertices.size());
  for (const Vertex& v : vertices) {
    if (out.empty() || !(out.back().position == v.position)) out.push_back(v);
  }
  while (out.size() > 1 && out.front().position == out.back().position) out.pop_back();
  return out;
}

SplitResult splitPolygon(std::span<const Vertex> vertices, const Plane& plane, double epsilon, const Plane* own) {
  SplitResult result;
  const size_t count = vertices.size();
  result.back.reserve(count + 2);
  result.front.reserve(count + 2);

  std::vector<double> distance;
  std::vector<Side> side;
  classifyVertices(vertices, plane, epsilon, distance, side);
  const bool anyFront = std::find(side.begin(), side.end(), Side::Front) != side.end();
  const bool anyBack = std::find(side.begin(), side.end(), Side::Back) != side.end();
  std::vector<Goes> goes;
  if (!anyFront || !anyBack) {
    // Not spanning: the whole polygon goes to its side (to both when it lies on the plane).
    goes.assign(count, !anyFront && anyBack ? Goes::Back : (anyFront && !anyBack ? Goes::Front : Goes::Both));
    emitParts(vertices, distance, side, goes, result);
  } else if (assignSplitSides(distance, side, goes)) {
    emitParts(vertices, distance, side, goes, result);
  } else {
    // The sides alternate: the plane is nearly parallel to a polygon whose vertices are off
    // its own plane by up to half of epsilon, and that noise decides the signs. Project the
    // vertices onto the polygon's own plane first (along its normal): the distance of the
    // projection is affine on a planar convex polygon, so its signs change twice. A band of
    // half of epsilon on the projected distance keeps every vertex within epsilon of its side
    // (the projection moved it by at most half of epsilon).
    ++result.reclassified;
    const std::optional<Plane> fitted = own ? std::optional<Plane>(*own) : polygonPlane(vertices);
    bool done = false;
    if (fitted) {
      const double along = dot(fitted->normal, plane.normal);
      for (size_t i = 0; i < count; ++i) {
        distance[i] -= fitted->signedDistance(vertices[i].position) * along;
        side[i] = classifyDistance(distance[i], 0.5 * epsilon);
      }
      const bool front = std::find(side.begin(), side.end(), Side::Front) != side.end();
      const bool back = std::find(side.begin(), side.end(), Side::Back) != side.end();
      if (front && back && assignSplitSides(distance, side, goes)) {
        emitParts(vertices, distance, side, goes, result);
        done = true;
      }
    }
    if (!done) {
      // Last resort: a fan of triangles, each split on its own (three vertices always form
      // one Front and one Back run). The pieces tile each triangle, the triangles the polygon.
      result.back.clear();
      result.front.clear();
      classifyVertices(vertices, plane, epsilon, distance, side);
      for (size_t k = 1; k + 1 < count; ++k) {
        const std::array<Vertex, 3> triangle{vertices[0], vertices[k], vertices[k + 1]};
        SplitResult piece = splitPolygon(triangle, plane, epsilon, nullptr);
        if (!piece.back.empty()) result.moreBack.push_back(std::move(piece.back));
        if (!piece.front.empty()) result.moreFront.push_back(std::move(piece.front));
        for (auto& part : piece.moreBack) result.moreBack.push_back(std::move(part));
        for (auto& part : piece.moreFront) result.moreFront.push_back(std::move(part));
      }
      // The first piece of each side becomes the main part.
      if (!result.moreBack.empty()) {
        result.back = std::move(result.moreBack.front());
        result.moreBack.erase(result.moreBack.begin());
      }
      if (!result.moreFront.empty()) {
        result.front = std::move(result.moreFront.front());
        result.moreFront.erase(result.moreFront.begin());
      }
      return result;
    }
  }
  finishPart(result.back);
  finishPart(result.front);
  return result;
}

Classification convexPointDistances(std::span<const Vec3> points, const Plane& plane, double epsilon,
                                    std::vector<double>& distance) {
  const size_t n = points.size();
  distance.resize(n);
  bool hasBack = false, hasFront = false;
  for (size_t i = 0; i < n; ++i) {
    double d = plane.signedDistance(points[i]);
    if (std::abs(d) <= epsilon) d = 0.0;  // on the plane
    distance[i] = d;
    hasBack |= d < 0.0;
    hasFront |= d > 0.0;
  }
  if (!hasBack && !hasFront) return Classification::Coincident;
  if (!hasFront) return Classification::Back;
  if (!hasBack) return Classification::Front;
  return Classification::Spanning;
}

void cutConvexPoints(std::span<const Vec3> points, std::span<const double> distance, std::vector<Vec3>& back,
                     std::vector<Vec3>& front, std::vector<Vec3>* crossings) {
  back.clear();
  front.clear();
  const size_t n = points.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    const double di = distance[i], dj = distance[j];
    if (di <= 0.0) back.push_back(points[i]);
    if (di >= 0.0) front.push_back(points[i]);
    if ((di < 0.0 && dj > 0.0) || (di > 0.0 && dj < 0.0)) {
      const Vec3 crossing = lerp(points[i], points[j], di / (di - dj));
      back.push_back(crossing);
      front.push_back(crossing);
      if (crossings) crossings->push_back(crossing);
    }
  }
  if (back.size() < 3) back.clear();
  if (front.size() < 3) front.clear();
}

Classification splitConvexPoints(std::span<const Vec3> points, const Plane& plane, double epsilon,
                                 std::vector<Vec3>& back, std::vector<Vec3>& front, std::vector<Vec3>* onPlane) {
  back.clear();
  front.clear();
  std::vector<double> distance;
  const Classification side = convexPointDistances(points, plane, epsilon, distance);
  if (onPlane) {
    for (size_t i = 0; i < points.size(); ++i) {
      if (distance[i] == 0.0) onPlane->push_back(points[i]);
    }
  }
  switch (side) {
    case Classification::Coincident:
      break;
    case Classification::Back:
      back.assign(points.begin(), points.end());
      break;
    case Classification::Front:
      front.assign(points.begin(), points.end());
      break;
    case Classification::Spanning:
      cutConvexPoints(points, distance, back, front, onPlane);
      break;
  }
  return side;
}

}  // namespace gbsp
