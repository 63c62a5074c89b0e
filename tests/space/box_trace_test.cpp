// Exact box traces (docs/queries.md, "Box trace"): the bevel planes of buildBoxHulls against a
// hand-made wedge with a known answer, against a brute-force sweep of the box against every
// brush of rotated-box scenes, and the oracle's box-trace check on the bundled and the shared
// levels. Each comparison is also run without the bevels, to show it sees what they change.
// GBSP_SPACE_QUERIES sets the random queries per map (default 10,000).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/verify.h"
#include "scenes.h"
#include "test_maps.h"

namespace gbsp {
namespace {

using scenes::face;

uint32_t queriesPerMap() {
  const char* text = std::getenv("GBSP_SPACE_QUERIES");
  return text ? static_cast<uint32_t>(std::strtoul(text, nullptr, 10)) : 10000u;
}

Tree compileMapOf(const Map& map) {
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.vis = "none";  // the tree alone is returned
  return compileMap(map, options, diagnostics).world().tree;
}

Brush solid(Brush brush) {
  brush.contents = uint32_t(Contents::Solid);
  return brush;
}

// A wedge: the triangle (0,0,0), (10,0,0), (0,0,10) in xz, from y = 0 to y = 10. Its ridge
// is the edge x = 0, z = 10, between the back face x = 0 and the slope x + z = 10.
Brush wedge() {
  Brush b;
  b.name = "wedge";
  b.faces.push_back(face({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}}, {0, 0, -1}));
  b.faces.push_back(face({{0, 0, 0}, {0, 10, 0}, {0, 10, 10}, {0, 0, 10}}, {-1, 0, 0}));
  b.faces.push_back(face({{10, 0, 0}, {10, 10, 0}, {0, 10, 10}, {0, 0, 10}}, {1, 0, 1}));
  b.faces.push_back(face({{0, 0, 0}, {10, 0, 0}, {0, 0, 10}}, {0, -1, 0}));
  b.faces.push_back(face({{0, 10, 0}, {10, 10, 0}, {0, 10, 10}}, {0, 1, 0}));
  return solid(b);
}

TEST(traceBox, passesOverTheRidgeOfAWedgeAndStopsOnItsSlope) {
  const Tree tree = compileMapOf(scenes::mapOf({wedge()}));
  const BoxHulls hulls = buildBoxHulls(tree);
  ASSERT_EQ(hulls.leafCount(), tree.leaves.size());
  const Vec3 mins{-1, -1, -1}, maxs{1, 1, 1};
  // Along x at height 11.5 the box's bottom (10.5) clears the ridge (10): no contact. The
  // wedge grown by the box through its face planes alone reaches x + z <= 12 and x >= -1,
  // so a trace without the bevels stops at x = -1.
  const TraceResult over = traceBox(tree, hulls, mins, maxs, {-5, 5, 11.5}, {5, 5, 11.5});
  EXPECT_FALSE(over.hit);
  EXPECT_FALSE(over.startSolid);
  const TraceResult grown = traceBox(tree, BoxHulls{}, mins, maxs, {-5, 5, 11.5}, {5, 5, 11.5});
  EXPECT_TRUE(grown.hit) << "without the bevels the grown cell reaches over the ridge";
  // Down onto the ridge: the box's bottom meets the top edge (z = 10) when the centre is at
  // z = 11, the axis bevel z <= 10 of the wedge, reported as the plane hit.
  const TraceResult down = traceBox(tree, hulls, mins, maxs, {-0.5, 5, 15}, {-0.5, 5, 5});
  ASSERT_TRUE(down.hit);
  EXPECT_NEAR(down.hitFraction, 0.4, 1e-12);
  EXPECT_NEAR(down.normal.z, 1.0, 1e-12);
  EXPECT_NEAR(down.distance, 10.0, 1e-9);
  // Onto the slope from above its middle: the box's corner (x − 1, z − 1) reaches x + z = 10
  // when the centre's x + z = 12.
  const TraceResult slope = traceBox(tree, hulls, mins, maxs, {5, 5, 15}, {5, 5, 0});
  ASSERT_TRUE(slope.hit);
  EXPECT_NEAR(slope.hitFraction, (15.0 - 7.0) / 15.0, 1e-12);
  EXPECT_NEAR(slope.normal.x, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(slope.normal.z, std::sqrt(0.5), 1e-12);
}

// --- brute force: every brush grown by the box --------------------------------------------

struct SweptBrush {
  std::vector<Vec3> normals;
  std::vector<double> support;
};

// The half-spaces of the brush grown by a box: face normals, the axes, and edge × axis.
SweptBrush swept(const Brush& brush) {
  SweptBrush b;
  std::vector<Vec3> points;
  for (const Face& f : brush.faces) {
    const Vec3 n = newellVector(f.vertices);
    b.normals.push_back(n * (1.0 / length(n)));
    for (size_t k = 0; k < f.vertices.size(); ++k) {
      const Vec3 edge = f.vertices[(k + 1) % f.vertices.size()].position - f.vertices[k].position;
      for (const Vec3& axis : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
        const Vec3 m = cross(edge, axis);
        if (length(m) > 1e-12) b.normals.push_back(m * (1.0 / length(m))), b.normals.push_back(m * (-1.0 / length(m)));
      }
      points.push_back(f.vertices[k].position);
    }
  }
  for (const Vec3& axis : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}})
    b.normals.push_back(axis), b.normals.push_back(-axis);
  for (const Vec3& n : b.normals) {
    double h = -HUGE_VAL;
    for (const Vec3& p : points) h = std::max(h, dot(n, p));
    b.support.push_back(h);
  }
  return b;
}

// [enter, leave]: where the centre c0 + t(c1 − c0) is inside the brush grown by half + grow.
std::pair<double, double> interval(const SweptBrush& b, const Vec3& half, double grow, const Vec3& c0, const Vec3& c1) {
  double enter = -HUGE_VAL, leave = HUGE_VAL;
  for (size_t k = 0; k < b.normals.size(); ++k) {
    const Vec3& n = b.normals[k];
    const double h = b.support[k] + std::abs(n.x) * half.x + std::abs(n.y) * half.y + std::abs(n.z) * half.z + grow;
    const double a = dot(n, c0) - h, s = dot(n, c1 - c0);
    if (s == 0.0) {
      if (a > 0.0) return {HUGE_VAL, -HUGE_VAL};
    } else if (s < 0.0) {
      enter = std::max(enter, -a / s);
    } else {
      leave = std::min(leave, -a / s);
    }
  }
  return {enter, leave};
}

struct Comparison {
  uint32_t compared = 0, hits = 0, disagreements = 0;
};

// Random boxes swept through the scene, the box trace against the brute force.
Comparison compare(const Map& map, const Tree& tree, const BoxHulls& hulls, uint32_t count, double extent) {
  std::vector<SweptBrush> brushes;
  for (const Brush& b : map.brushes) brushes.push_back(swept(b));
  const double tolerance = 1e-9 * extent;
  scenes::Random random(11);
  Comparison c;
  for (uint32_t k = 0; k < count; ++k) {
    const Vec3 half{random.uniform(0.2, 4), random.uniform(0.2, 4), random.uniform(0.2, 4)};
    const Vec3 a = scenes::randomPoint(random, extent), b = scenes::randomPoint(random, extent);
    bool startSure = false, startMaybe = false;
    double earliest = HUGE_VAL, latest = HUGE_VAL;
    for (const SweptBrush& brush : brushes) {
      const auto [e0, l0] = interval(brush, half, tolerance, a, b);
      if (e0 <= l0 && e0 <= 0.0 && l0 >= 0.0) startMaybe = true;
      if (e0 <= l0 && e0 >= 0.0 && e0 <= 1.0) earliest = std::min(earliest, e0);
      const auto [e1, l1] = interval(brush, half, -tolerance, a, b);
      if (e1 <= l1 && e1 < 0.0 && l1 > 0.0) startSure = true;
      if (e1 <= l1 && e1 >= 0.0 && e1 <= 1.0) latest = std::min(latest, e1);
    }
    if (startMaybe) continue;  // start-solid traces are checked by the oracle's test below
    ++c.compared;
    const TraceResult trace = traceBox(tree, hulls, half * -1.0, half, a, b);
    const double at = trace.hit ? trace.hitFraction : HUGE_VAL;
    const bool agree = !startSure && !trace.startSolid && at >= earliest - 1e-12 && at <= latest + 1e-12;
    c.hits += trace.hit;
    c.disagreements += !agree;
  }
  return c;
}

// Rotated boxes and wedges, some overlapping, all slanted: every cell edge is off the axes.
Map rotatedScene(uint64_t seed) {
  scenes::Random r(seed);
  std::vector<Brush> brushes;
  for (int k = 0; k < 14; ++k) {
    const Vec3 center = scenes::randomPoint(r, 30);
    const Vec3 h{r.uniform(1, 8), r.uniform(1, 8), r.uniform(1, 8)};
    const double a = r.uniform(0.1, 3.0), b = r.uniform(0.1, 3.0);
    auto place = [&](Vec3 p) {
      p = {p.x * std::cos(a) - p.y * std::sin(a), p.x * std::sin(a) + p.y * std::cos(a), p.z};
      p = {p.x, p.y * std::cos(b) - p.z * std::sin(b), p.y * std::sin(b) + p.z * std::cos(b)};
      return center + p;
    };
    std::vector<Vec3> corners;
    for (int i = 0; i < 8; ++i) corners.push_back(place({i & 1 ? h.x : -h.x, i & 2 ? h.y : -h.y, i & 4 ? h.z : -h.z}));
    const bool isWedge = k % 3 == 2;  // the top face's far edge brought down to the bottom
    if (isWedge) corners[6] = corners[2], corners[7] = corners[3];
    Vec3 inside;  // the mean of the distinct corners: inside the box and the wedge
    for (int i = 0; i < (isWedge ? 6 : 8); ++i) inside = inside + corners[i];
    inside = inside * (1.0 / (isWedge ? 6 : 8));
    auto quad = [&](int p, int q, int s, int t) {
      std::vector<Vec3> pts{corners[p], corners[q], corners[s], corners[t]};
      Vec3 mid;
      for (const Vec3& x : pts) mid = mid + x;
      return face(pts, mid * 0.25 - inside);
    };
    Brush brush;
    brush.name = "rotated_" + std::to_string(k);
    brush.faces = {quad(0, 2, 3, 1), quad(0, 1, 5, 4)};
    if (isWedge) {
      brush.faces.push_back(quad(4, 5, 3, 2));  // the slope
      brush.faces.push_back(face({corners[0], corners[4], corners[2]}, corners[0] - corners[1]));
      brush.faces.push_back(face({corners[1], corners[3], corners[5]}, corners[1] - corners[0]));
    } else {
      brush.faces.push_back(quad(4, 5, 7, 6));
      brush.faces.push_back(quad(2, 6, 7, 3));
      brush.faces.push_back(quad(0, 4, 6, 2));
      brush.faces.push_back(quad(1, 3, 7, 5));
    }
    brushes.push_back(solid(brush));
  }
  return scenes::mapOf(std::move(brushes));
}

TEST(traceBox, agreesWithBruteForceOnRotatedBoxesAndWedges) {
  const uint32_t count = queriesPerMap();
  uint32_t without = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Map map = rotatedScene(seed);
    const Tree tree = compileMapOf(map);
    const BoxHulls hulls = buildBoxHulls(tree);
    const Comparison exact = compare(map, tree, hulls, count, 45);
    EXPECT_EQ(exact.disagreements, 0u) << "seed " << seed;
    EXPECT_GT(exact.compared, count / 2) << "seed " << seed;
    EXPECT_GT(exact.hits, exact.compared / 5) << "seed " << seed;
    without += compare(map, tree, BoxHulls{}, count, 45).disagreements;
    std::printf("rotated scene %llu: %u box traces agree with brute force (%u hits)\n",
                static_cast<unsigned long long>(seed), exact.compared - exact.disagreements, exact.hits);
  }
  std::printf("without the bevel planes: %u disagreements\n", without);
  EXPECT_GT(without, 0u) << "the comparison does not see what the bevels change";
}

// The oracle's check (lib/gbsp/verify/box_check.cpp) on every bundled and shared level.
TEST(traceBox, theOracleFindsNoMismatchOnTheBundledAndQuakeLevels) {
  const uint32_t count = queriesPerMap();
  std::vector<std::string> maps = testing::bundledObjMaps();
  for (const std::string& q : testing::quakeMaps()) {
    maps.push_back(q);
    const std::string source = q.substr(0, q.size() - 4) + ".map";  // the same level from its .map source
    if (std::filesystem::exists(source)) maps.push_back(source);
  }
  for (const std::string& path : maps) {
    const Tree tree = testing::compileFile(path);
    VerifyOptions options;
    options.traceSegments = 0;
    options.boxTraceSegments = count;
    const VerifyReport report = verifyTree(tree, options);
    EXPECT_EQ(report.boxTraces.violations, 0u) << path << "\n" << formatVerifyReport(report);
    EXPECT_GE(report.boxTraces.tested + report.boxTracesAmbiguous, count) << path;
    // Boxes near an open or non-convex brush are not compared (seed_example has many).
    EXPECT_GE(report.boxTraces.tested, count / 4) << path;
    std::printf("%s: %llu/%u box traces agree (%u not compared)\n", path.c_str(),
                static_cast<unsigned long long>(report.boxTraces.tested - report.boxTraces.violations), count,
                report.boxTracesAmbiguous);
  }
}

// A planted fault: the wedge's leaves all made empty. The box traces that run into it now
// pass through, and the check says so.
TEST(spaceOracle, catchesBoxTracesThroughASolidMadeEmpty) {
  std::vector<Brush> brushes{wedge()};
  Tree tree = compileMapOf(scenes::mapOf(std::move(brushes)));
  uint32_t emptied = 0;
  for (Leaf& leaf : tree.leaves) {
    if (leaf.contents == uint32_t(Contents::Solid)) leaf.contents = uint32_t(Contents::Empty), ++emptied;
  }
  ASSERT_GT(emptied, 0u);
  VerifyOptions options;
  options.boxTraceSegments = 512;
  const VerifyReport report = verifyTree(tree, options);
  EXPECT_GT(report.violationsByKind[size_t(ViolationKind::BoxTraceMismatch)], 0u) << formatVerifyReport(report);
}

}  // namespace
}  // namespace gbsp
