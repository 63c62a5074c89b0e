// The oracle's box-trace check (lib/gbsp/verify/box_check.h).
//
// The brute force: a box swept along a segment first touches a convex brush where its centre
// enters the brush grown by the box (the Minkowski sum). The grown brush is the intersection
// of the half-spaces n·x <= h(n) + r(n) over enough directions n: h the brush's support along
// n (the largest n·v over its vertices), r the box's. The directions taken are every face
// normal, the six axes and, for every edge of every face, the two normals of edge × axis for
// each axis: the facets of a convex polytope grown by a box have normals among those, and
// every such half-space holds the grown brush, so the intersection is exactly it. This uses
// the brushes' own outlines, not the leaf cells the query sweeps against.
//
// With the tolerance t (8·epsilon + 1e-9 of the map's scale), the brushes grown by r + t give
// the earliest contact that can count and the brushes grown by r − t the latest; the tree's
// hit must lie between them, a start overlapping a brush by more than t must be start-solid,
// one clear of every brush by more than t must not. A box near a brush that is not closed and
// convex but has contents, or near a brush whose contents outside the trace mask beat one in
// it (water over clip), is not compared (counted ambiguous).
#include "gbsp/verify/box_check.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "gbsp/geom/plane_index.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/space_check.h"
#include "gbsp/verify/splitmix.h"

namespace gbsp::verify_box {

namespace {

struct Bounds {
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  void add(const Vec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  bool meets(const Bounds& o) const {
    return lo.x <= o.hi.x && o.lo.x <= hi.x && lo.y <= o.hi.y && o.lo.y <= hi.y && lo.z <= o.hi.z && o.lo.z <= hi.z;
  }
};

struct SweptBrush {
  uint32_t contents = 0;
  bool convex = false;          // closed and convex: swept by the brute force
  std::vector<Vec3> normals;    // unit directions of the grown brush's half-spaces
  std::vector<double> support;  // the brush's support along each
  Bounds bounds;
};

std::string text(const Vec3& v) {
  return "(" + formatNumber(v.x) + ", " + formatNumber(v.y) + ", " + formatNumber(v.z) + ")";
}

// The brushes, classified by the rule of docs/queries.md (verify_space::closedConvexBrush).
std::vector<SweptBrush> sweptBrushes(const Tree& tree, double convexTolerance) {
  std::vector<SweptBrush> out;
  for (const BrushRecord& record : tree.brushes) {
    SweptBrush brush;
    brush.contents = filledContents(record.contents);
    std::vector<std::vector<Vec3>> faces;
    for (uint32_t s = record.firstSourcePolygon; s < record.firstSourcePolygon + record.sourcePolygonCount; ++s) {
      const Outline& outline = tree.outlines[s];
      faces.emplace_back(tree.outlineVertices.begin() + outline.firstVertex,
                         tree.outlineVertices.begin() + outline.firstVertex + outline.vertexCount);
      for (const Vec3& p : faces.back()) brush.bounds.add(p);
    }
    std::vector<uint32_t> planes;
    brush.convex = verify_space::closedConvexBrush(tree, record, faces, convexTolerance, planes);
    if (brush.convex) {
      for (const uint32_t q : planes) brush.normals.push_back(tree.planes[q].normal);
      std::vector<Vec3> onBrush(brush.normals.size());  // a vertex each direction reaches at least
      for (size_t k = 0; k < brush.normals.size(); ++k) onBrush[k] = faces.empty() ? Vec3{} : faces[0][0];
      for (int axis = 0; axis < 3; ++axis) {
        Vec3 unit;
        (axis == 0 ? unit.x : axis == 1 ? unit.y : unit.z) = 1.0;
        brush.normals.push_back(unit);
        brush.normals.push_back(-unit);
        onBrush.push_back(faces[0][0]);
        onBrush.push_back(faces[0][0]);
        for (const std::vector<Vec3>& face : faces) {
          for (size_t k = 0; k < face.size(); ++k) {
            const Vec3 n = cross(face[(k + 1) % face.size()] - face[k], unit);
            const double len = length(n);
            if (!(len > 0.0)) continue;
            brush.normals.push_back(n * (1.0 / len));
            brush.normals.push_back(n * (-1.0 / len));
            onBrush.push_back(face[k]);
            onBrush.push_back(face[k]);
          }
        }
      }
      // Each direction's supporting distance: the largest n·p over the vertices, found
      // through an index of them (geom/plane_index.h: a brush of N faces has about 18N
      // directions, N log N instead of N²).
      std::vector<Vec3> points;
      for (const std::vector<Vec3>& face : faces) points.insert(points.end(), face.begin(), face.end());
      PlaneQueryIndex index;
      index.assign(pointItems(points));
      for (size_t k = 0; k < brush.normals.size(); ++k) {
        const Vec3& n = brush.normals[k];
        brush.support.push_back(index.maximum(
            n, [&](uint32_t i) { return dot(n, points[i]); }, dot(n, onBrush[k])));
      }
    }
    out.push_back(std::move(brush));
  }
  return out;
}

// Where the centre c0 + t·(c1 − c0) is inside the brush grown by the box of half-extents
// `half` and by `grow` more: [enter, leave] over all t (empty when enter > leave).
void sweep(const SweptBrush& brush, const Vec3& half, double grow, const Vec3& c0, const Vec3& c1, double& enter,
           double& leave) {
  enter = -HUGE_VAL;
  leave = HUGE_VAL;
  for (size_t k = 0; k < brush.normals.size(); ++k) {
    const Vec3& n = brush.normals[k];
    const double h = brush.support[k] + std::abs(n.x) * half.x + std::abs(n.y) * half.y + std::abs(n.z) * half.z + grow;
    const double a = dot(n, c0) - h, b = dot(n, c1 - c0);
    if (b == 0.0) {
      if (a > 0.0) enter = HUGE_VAL, leave = -HUGE_VAL;
      continue;
    }
    const double t = -a / b;
    if (b < 0.0)
      enter = std::max(enter, t);
    else
      leave = std::min(leave, t);
  }
}

}  // namespace

void checkBoxTraces(const Tree& tree, double epsilon, uint32_t count, Output& out) {
  if (count == 0 || tree.outlines.size() != tree.sourcePolygons.size() || tree.outlineVertices.empty()) return;
  out.ran = true;
  Bounds world;
  for (const Vec3& p : tree.outlineVertices) world.add(p);
  const double extent = std::max({world.hi.x - world.lo.x, world.hi.y - world.lo.y, world.hi.z - world.lo.z, 1.0});
  const double scale = std::max({std::abs(world.lo.x), std::abs(world.lo.y), std::abs(world.lo.z), std::abs(world.hi.x),
                                 std::abs(world.hi.y), std::abs(world.hi.z), extent});
  const double tolerance = 8.0 * epsilon + 1e-9 * scale;
  const std::vector<SweptBrush> brushes = sweptBrushes(tree, 4.0 * epsilon + 1e-12 * scale);
  const BoxHulls hulls = buildBoxHulls(tree);

  uint64_t state = 0xD1B54A32D192ED03ull;  // splitmix64: the same boxes on every run
  auto next = [&state] { return verify_random::unit(state); };
  auto randomPoint = [&] {
    return Vec3{lerp(world.lo.x, world.hi.x, next()), lerp(world.lo.y, world.hi.y, next()),
                lerp(world.lo.z, world.hi.z, next())};
  };
  auto inMask = [](uint32_t contents) { return contents < 32 && (kTraceSolidMask & (1u << contents)) != 0; };
  for (uint32_t k = 0; k < count; ++k) {
    // Boxes from a thousandth to a twentieth of the extent on each axis, off-centre; every
    // other segment short (a step), the rest across the map.
    const Vec3 half{extent * (0.001 + 0.049 * next()), extent * (0.001 + 0.049 * next()),
                    extent * (0.001 + 0.049 * next())};
    const Vec3 offset = Vec3{next() - 0.5, next() - 0.5, next() - 0.5} * (0.5 * extent * 0.01);
    const Vec3 mins = offset - half, maxs = offset + half;
    const Vec3 start = randomPoint();
    Vec3 end = randomPoint();
    if (k % 2 == 1) end = start + (end - start) * 0.1;
    const Vec3 c0 = start + offset, c1 = end + offset;

    Bounds swept;
    for (const Vec3& c : {c0, c1}) {
      swept.add(c - half - Vec3{tolerance, tolerance, tolerance});
      swept.add(c + half + Vec3{tolerance, tolerance, tolerance});
    }
    bool ambiguous = false;
    int weakestInMask = 1 << 30, strongestOutside = -1;
    for (const SweptBrush& brush : brushes) {
      if (!contentsFillsSpace(static_cast<Contents>(brush.contents)) || !brush.bounds.meets(swept)) continue;
      const int strength = contentsStrength(static_cast<Contents>(brush.contents));
      if (!brush.convex) ambiguous = true;
      if (inMask(brush.contents))
        weakestInMask = std::min(weakestInMask, strength);
      else
        strongestOutside = std::max(strongestOutside, strength);
    }
    if (ambiguous || strongestOutside > weakestInMask) {
      ++out.ambiguous;
      continue;
    }
    bool startSure = false, startMaybe = false;
    double earliest = HUGE_VAL, latest = HUGE_VAL;  // first contact: grown by +t, by −t
    for (const SweptBrush& brush : brushes) {
      if (!brush.convex || !inMask(brush.contents) || !brush.bounds.meets(swept)) continue;
      double enter, leave;
      sweep(brush, half, tolerance, c0, c1, enter, leave);
      if (enter <= leave) {
        if (enter <= 0.0 && leave >= 0.0) startMaybe = true;
        if (enter >= 0.0 && enter <= 1.0) earliest = std::min(earliest, enter);
      }
      sweep(brush, half, -tolerance, c0, c1, enter, leave);
      if (enter <= leave) {
        if (enter < 0.0 && leave > 0.0) startSure = true;
        if (enter >= 0.0 && enter <= 1.0) latest = std::min(latest, enter);
      }
    }
    if (startMaybe && !startSure) {
      ++out.ambiguous;
      continue;
    }
    ++out.traces.tested;
    const TraceResult trace = traceBox(tree, hulls, mins, maxs, start, end);
    const std::string what =
        "box " + text(mins) + " to " + text(maxs) + " swept from " + text(start) + " to " + text(end) + ": ";
    std::string wrong;
    if (startSure) {
      if (!trace.startSolid) wrong = "it starts overlapping a solid brush, and the trace says it does not";
    } else if (trace.startSolid) {
      wrong = "the trace says it starts in solid, and it overlaps no brush";
    } else if (trace.hit && trace.hitFraction < earliest - 1e-12) {
      wrong = "the trace stops at " + formatNumber(trace.hitFraction) + " (normal " + text(trace.normal) +
              "), before it can touch any brush (" +
              (earliest <= 1.0 ? "first contact " + formatNumber(earliest) : std::string("no contact")) + ")";
    } else if ((trace.hit ? trace.hitFraction : HUGE_VAL) > latest + 1e-12) {
      wrong = "it runs into a brush at " + formatNumber(latest) + ", and the trace " +
              (trace.hit ? "stops only at " + formatNumber(trace.hitFraction) : std::string("passes"));
    }
    if (!wrong.empty()) {
      ++out.traces.violations;
      Violation v;
      v.kind = ViolationKind::BoxTraceMismatch;
      v.value = trace.hitFraction;
      v.limit = tolerance;
      v.detail = what + wrong;
      out.violations.push_back(std::move(v));
    }
  }
}

}  // namespace gbsp::verify_box
