// Leaves with contents and the point/trace queries (docs/queries.md), against hand-made maps
// with known answers and against brute force on the bundled and the shared Quake levels.
// GBSP_SPACE_QUERIES sets the random queries per map (default 10,000).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/compile/models.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/space/leaves.h"
#include "gbsp/verify/verify.h"
#include "scenes.h"
#include "test_maps.h"

namespace gbsp {
namespace {

using scenes::box;
using scenes::mapOf;

Brush withContents(Brush brush, Contents contents) {
  brush.contents = static_cast<uint32_t>(contents);
  return brush;
}

Tree compileMapOf(const Map& map) {
  Diagnostics diagnostics;
  return compileMap(map, unmergedOptions(), diagnostics).world().tree;
}

// A closed room: the inside is [0,10]^3, the walls one unit thick.
std::vector<Brush> roomWalls() {
  return {box("floor", {-1, -1, -1}, {11, 11, 0}), box("ceiling", {-1, -1, 10}, {11, 11, 11}),
          box("west", {-1, -1, 0}, {0, 11, 10}),   box("east", {10, -1, 0}, {11, 11, 10}),
          box("south", {0, -1, 0}, {10, 0, 10}),   box("north", {0, 10, 0}, {10, 11, 10})};
}

Map room(std::vector<Brush> extra = {}) {
  std::vector<Brush> brushes = roomWalls();
  for (Brush& b : brushes) b.contents = uint32_t(Contents::Solid);
  for (Brush& b : extra) brushes.push_back(std::move(b));
  return mapOf(std::move(brushes));
}

std::string contentsAt(const Tree& tree, const Vec3& p) {
  return std::string(contentsName(pointContents(tree, p).contents));
}

uint32_t queriesPerMap() {
  const char* text = std::getenv("GBSP_SPACE_QUERIES");
  return text ? static_cast<uint32_t>(std::strtoul(text, nullptr, 10)) : 10000u;
}

TEST(leafContents, boxRoomIsEmptyInsideAndSolidInTheWalls) {
  const Tree tree = compileMapOf(room());
  EXPECT_EQ(contentsAt(tree, {5, 5, 5}), "empty");
  EXPECT_EQ(contentsAt(tree, {0.5, 0.5, 0.5}), "empty");
  EXPECT_EQ(contentsAt(tree, {-0.5, 5, 5}), "solid");
  EXPECT_EQ(contentsAt(tree, {5, 5, 10.5}), "solid");
  EXPECT_EQ(contentsAt(tree, {10.5, 10.5, 10.5}), "solid");
  EXPECT_EQ(contentsAt(tree, {5, 5, 20}), "empty");  // outside the map
  EXPECT_EQ(contentsAt(tree, {-5, -5, -5}), "empty");
  uint32_t solid = 0, empty = 0;
  for (const Leaf& leaf : tree.leaves) (leaf.contents == uint32_t(Contents::Solid) ? solid : empty) += 1;
  EXPECT_GT(solid, 0u);
  EXPECT_GT(empty, 0u);
  EXPECT_EQ(solid + empty, tree.leaves.size());
  EXPECT_EQ(tree.leaves.size(), tree.nodes.size() + 1);  // a full binary tree
}

TEST(leafContents, waterBrushMakesWaterLeavesThatTracesPass) {
  const Tree tree = compileMapOf(room({withContents(box("pool", {2, 2, 0}, {8, 8, 3}), Contents::Water)}));
  EXPECT_EQ(contentsAt(tree, {5, 5, 1}), "water");
  EXPECT_EQ(contentsAt(tree, {5, 5, 5}), "empty");
  EXPECT_EQ(contentsAt(tree, {1, 1, 1}), "empty");
  // Straight down through the pool to the floor: water does not stop a trace, the floor does.
  const TraceResult trace = traceLine(tree, {5, 5, 5}, {5, 5, -5});
  EXPECT_TRUE(trace.hit);
  EXPECT_DOUBLE_EQ(trace.hitFraction, 0.5);
  EXPECT_EQ(std::string(contentsName(trace.contents)), "solid");
  // With water in the mask it stops at the pool's surface (z = 3).
  const TraceResult wet = traceLine(tree, {5, 5, 5}, {5, 5, -5}, kTraceSolidMask | contentsBit(Contents::Water));
  EXPECT_DOUBLE_EQ(wet.hitFraction, 0.2);
  EXPECT_EQ(std::string(contentsName(wet.contents)), "water");
}

TEST(leafContents, overlappingBrushesTakeTheStrongestContents) {
  const Tree tree = compileMapOf(room({withContents(box("water", {2, 2, 2}, {6, 6, 6}), Contents::Water),
                                       withContents(box("lava", {4, 4, 4}, {8, 8, 8}), Contents::Lava),
                                       withContents(box("pillar", {1, 1, 1}, {3, 3, 9}), Contents::Solid),
                                       withContents(box("clip", {7, 1, 1}, {9, 3, 3}), Contents::Clip),
                                       withContents(box("slime", {8, 2, 2}, {9.5, 2.5, 2.5}), Contents::Slime)}));
  EXPECT_EQ(contentsAt(tree, {3, 3, 3}), "water");
  EXPECT_EQ(contentsAt(tree, {5, 5, 5}), "lava");  // lava > water
  EXPECT_EQ(contentsAt(tree, {7, 7, 7}), "lava");
  EXPECT_EQ(contentsAt(tree, {2.5, 2.5, 2.5}), "solid");  // solid > water
  EXPECT_EQ(contentsAt(tree, {1.5, 1.5, 8}), "solid");
  EXPECT_EQ(contentsAt(tree, {7.5, 1.5, 1.5}), "clip");
  EXPECT_EQ(contentsAt(tree, {8.5, 2.25, 2.25}), "slime");  // slime > clip
  EXPECT_EQ(contentsAt(tree, {9.25, 2.25, 2.25}), "slime");
  EXPECT_EQ(contentsAt(tree, {9, 9, 9}), "empty");
  const VerifyReport report = verifyTree(tree);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  EXPECT_TRUE(report.spaceChecked);
  EXPECT_EQ(report.leafContents.tested + report.leavesUncertified, tree.leaves.size());
}

TEST(leafContents, openMeshIsASurfaceOnly) {
  Brush open = box("open", {2, 2, 2}, {6, 6, 6});
  open.faces.pop_back();  // no top: not closed
  open.contents = uint32_t(Contents::Solid);
  Tree tree = compileMapOf(room({open}));
  EXPECT_EQ(contentsAt(tree, {4, 4, 4}), "empty");
  EXPECT_EQ(contentsAt(tree, {-0.5, 5, 5}), "solid");
  const LeafContentsReport report = assignLeafContents(tree);
  EXPECT_EQ(report.surfaceBrushes, 1u);
  EXPECT_EQ(report.solidBrushes, 6u);
  EXPECT_EQ(report.leaves, tree.leaves.size());
}

// A tree large enough that the walk hands its big subtrees to tasks: the contents of every
// leaf and the counts are those of the walk on one thread.
TEST(leafContents, theContentsAreTheSameForAnyThreadCount) {
  std::vector<Brush> brushes;
  const Contents kinds[] = {Contents::Solid, Contents::Water, Contents::Lava, Contents::Slime, Contents::Clip};
  uint32_t k = 0;
  for (int x = 0; x < 14; ++x) {
    for (int y = 0; y < 14; ++y) {
      for (int z = 0; z < 3; ++z, ++k) {
        // Boxes of varying size on a jittered grid; neighbours overlap (the stronger wins).
        const Vec3 lo{x * 4.0 + (k % 3) * 0.5, y * 4.0 + (k % 5) * 0.25, z * 4.0 + (k % 7) * 0.125};
        const Vec3 hi = lo + Vec3{2.5 + (k % 4), 2.0 + (k % 3), 3.0 + (k % 2) * 2.0};
        brushes.push_back(withContents(box("b" + std::to_string(k), lo, hi), kinds[k % 5]));
      }
    }
  }
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.threads = 1;
  Tree tree = compileMap(mapOf(brushes), options, diagnostics).world().tree;
  ASSERT_GE(tree.nodes.size(), 3u * 2048u) << "too small for the walk to spawn tasks";
  Tree serial = tree, parallel = tree;
  const LeafContentsReport one = assignLeafContents(serial, 1);
  const LeafContentsReport many = assignLeafContents(parallel, 4);
  ASSERT_EQ(serial.leaves.size(), parallel.leaves.size());
  size_t differing = 0, filled = 0;
  for (size_t i = 0; i < serial.leaves.size(); ++i) {
    differing += serial.leaves[i].contents != parallel.leaves[i].contents;
    filled += serial.leaves[i].contents != uint32_t(Contents::Empty);
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_GT(filled, serial.leaves.size() / 4);  // the brushes fill leaves of every kind
  EXPECT_EQ(one.leaves, many.leaves);
  EXPECT_EQ(one.degenerateLeaves, many.degenerateLeaves);
  EXPECT_EQ(one.solidBrushes, many.solidBrushes);
  EXPECT_EQ(one.solidBrushes, brushes.size());
}

// The compiler refuses a map with no faces; a tree with no nodes (as decoded, or built from
// nothing) is one leaf.
TEST(leafContents, emptyTreeHasOneEmptyLeaf) {
  Tree tree;
  tree.epsilon = 1e-9;
  ASSERT_TRUE(attachLeaves(tree));
  ASSERT_EQ(tree.leaves.size(), 1u);
  tree.leaves[0].contents = uint32_t(Contents::Lava);
  EXPECT_EQ(assignLeafContents(tree).leaves, 1u);
  EXPECT_EQ(pointContents(tree, {1, 2, 3}).leaf, 0u);
  EXPECT_EQ(contentsAt(tree, {1, 2, 3}), "empty");
  const TraceResult trace = traceLine(tree, {0, 0, 0}, {1, 1, 1});
  EXPECT_FALSE(trace.hit);
  EXPECT_EQ(trace.fraction, 1.0);
  EXPECT_FALSE(trace.startSolid);
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(tree), file).ok);
  EXPECT_EQ(file.tree.leaves.size(), 1u);
}

TEST(leafNumbering, isPreOrderAndNamesTheSlot) {
  const Tree tree = compileMapOf(room());
  // Pre-order: walking the tree, back before front, meets leaf 0, 1, 2, ...
  std::vector<uint32_t> met;
  std::vector<uint32_t> stack{0};
  while (!stack.empty()) {
    const uint32_t x = stack.back();
    stack.pop_back();
    const Node& node = tree.nodes[x];
    // Leaves of the back slot come before anything in the front subtree: push front first.
    if (isLeaf(node.back)) met.push_back(leafIndex(node.back));
    if (!isLeaf(node.front)) stack.push_back(node.front);
    if (!isLeaf(node.back)) stack.push_back(node.back);
    if (isLeaf(node.front)) {
      // A front leaf is met after the whole back subtree: check by its slot record instead.
      const Leaf& leaf = tree.leaves[leafIndex(node.front)];
      EXPECT_EQ(leaf.node, x);
      EXPECT_TRUE(leaf.front);
    }
  }
  for (size_t k = 1; k < met.size(); ++k) EXPECT_LT(met[k - 1], met[k]);
  for (uint32_t k = 0; k < tree.leaves.size(); ++k) {
    const Node& parent = tree.nodes[tree.leaves[k].node];
    EXPECT_EQ(tree.leaves[k].front ? parent.front : parent.back, leafChild(k));
  }
}

TEST(traceLine, hitsTheWallWithItsNormalAndPullsBack) {
  const Tree tree = compileMapOf(room());
  const TraceResult trace = traceLine(tree, {5, 5, 5}, {15, 5, 5});
  ASSERT_TRUE(trace.hit);
  EXPECT_FALSE(trace.startSolid);
  EXPECT_FALSE(trace.allSolid);
  EXPECT_DOUBLE_EQ(trace.hitFraction, 0.5);
  EXPECT_DOUBLE_EQ(trace.fraction, 0.5 - kTraceEpsilon / 10.0);
  EXPECT_DOUBLE_EQ(trace.end.x, 10.0 - kTraceEpsilon);
  EXPECT_EQ(trace.normal, (Vec3{-1, 0, 0}));
  EXPECT_DOUBLE_EQ(trace.distance, -10.0);
  EXPECT_EQ(std::string(contentsName(trace.contents)), "solid");
  // Nothing in the way inside the room.
  const TraceResult free = traceLine(tree, {1, 1, 1}, {9, 9, 9});
  EXPECT_FALSE(free.hit);
  EXPECT_EQ(free.fraction, 1.0);
  EXPECT_EQ(free.end, (Vec3{9, 9, 9}));
}

TEST(traceLine, startingInSolidGoesOnToTheNextSolid) {
  const Tree tree = compileMapOf(room());
  const TraceResult trace = traceLine(tree, {-0.5, 5, 5}, {10.5, 5, 5});
  EXPECT_TRUE(trace.startSolid);
  EXPECT_FALSE(trace.allSolid);
  ASSERT_TRUE(trace.hit);
  EXPECT_DOUBLE_EQ(trace.hitFraction, 10.5 / 11.0);
  EXPECT_EQ(trace.normal, (Vec3{-1, 0, 0}));
  const TraceResult inWall = traceLine(tree, {-0.5, 1, 1}, {-0.5, 9, 9});
  EXPECT_TRUE(inWall.startSolid);
  EXPECT_TRUE(inWall.allSolid);
  EXPECT_EQ(inWall.fraction, 0.0);
}

TEST(traceBox, stopsWhenTheBoxFaceReachesTheWall) {
  const Tree tree = compileMapOf(room());
  const BoxHulls hulls = buildBoxHulls(tree);
  const TraceResult trace = traceBox(tree, hulls, {-1, -1, -1}, {1, 1, 1}, {5, 5, 5}, {15, 5, 5});
  ASSERT_TRUE(trace.hit);
  EXPECT_FALSE(trace.startSolid);
  EXPECT_DOUBLE_EQ(trace.hitFraction, 0.4);
  EXPECT_EQ(trace.normal, (Vec3{-1, 0, 0}));
  EXPECT_DOUBLE_EQ(trace.distance, -10.0);
  EXPECT_NEAR(trace.end.x, 9.0 - kTraceEpsilon, 1e-12);
  // An off-centre box: [0,2] in x reaches the wall when the point is at x = 8.
  const TraceResult offset = traceBox(tree, hulls, {0, -1, -1}, {2, 1, 1}, {5, 5, 5}, {15, 5, 5});
  EXPECT_DOUBLE_EQ(offset.hitFraction, 0.3);
  // A box that fits moves freely; one taller than the room starts in solid.
  EXPECT_FALSE(traceBox(tree, hulls, {-1, -1, -1}, {1, 1, 1}, {3, 3, 3}, {7, 7, 7}).hit);
  EXPECT_TRUE(traceBox(tree, hulls, {-1, -1, -6}, {1, 1, 6}, {5, 5, 5}, {6, 5, 5}).startSolid);
  // A zero-size box is a line trace.
  EXPECT_DOUBLE_EQ(traceBox(tree, hulls, {}, {}, {5, 5, 5}, {15, 5, 5}).hitFraction, 0.5);
}

// --- brute force -------------------------------------------------------------------------

// The map's closed convex brushes by their face planes (from the input faces, not the tree).
struct BruteBrush {
  std::vector<Plane> planes;
  uint32_t contents;
};

std::vector<BruteBrush> bruteBrushes(const Map& map) {
  std::vector<BruteBrush> out;
  for (const Brush& brush : map.brushes) {
    if (!contentsFillsSpace(static_cast<Contents>(brush.contents)) || brush.faces.size() < 4) continue;
    BruteBrush b{{}, filledContents(brush.contents)};  // a skip brush is a solid (docs/quake-map.md)
    Vec3 sum;
    double total = 0.0;
    for (const Face& face : brush.faces) {
      const Vec3 n = newellVector(face.vertices);
      sum = sum + n;
      total += length(n);
      const Vec3 unit = n * (1.0 / length(n));
      b.planes.push_back(Plane{unit, dot(unit, face.vertices[0].position)});
    }
    bool convex = length(sum) <= 1e-6 * total;
    for (const Plane& plane : b.planes) {
      for (const Face& face : brush.faces) {
        for (const Vertex& v : face.vertices) convex &= plane.signedDistance(v.position) <= 1e-6;
      }
    }
    if (convex) out.push_back(std::move(b));
  }
  return out;
}

// Contents at p; false when p is within `tolerance` of a brush's boundary.
bool bruteContents(const std::vector<BruteBrush>& brushes, const Vec3& p, double tolerance, uint32_t& contents) {
  int best = contentsStrength(Contents::Empty);
  contents = uint32_t(Contents::Empty);
  for (const BruteBrush& brush : brushes) {
    double worst = -HUGE_VAL;
    for (const Plane& plane : brush.planes) worst = std::max(worst, plane.signedDistance(p));
    if (worst > tolerance) continue;
    if (worst >= -tolerance) return false;
    const int strength = contentsStrength(static_cast<Contents>(brush.contents));
    if (strength > best) best = strength, contents = brush.contents;
  }
  return true;
}

struct Agreement {
  uint32_t tested = 0, agreed = 0, nearBoundary = 0, solid = 0;
};

Agreement randomPoints(const Map& map, const Tree& tree, uint32_t count, uint64_t seed) {
  const std::vector<BruteBrush> brushes = bruteBrushes(map);
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const Vec3& p : tree.vertices) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double tolerance = 1e-6 * std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}) + 8 * tree.epsilon;
  scenes::Random random(seed);
  Agreement a;
  for (uint32_t k = 0; k < count; ++k) {
    const Vec3 p{random.uniform(lo.x, hi.x), random.uniform(lo.y, hi.y), random.uniform(lo.z, hi.z)};
    uint32_t expected = 0;
    if (!bruteContents(brushes, p, tolerance, expected)) {
      ++a.nearBoundary;
      continue;
    }
    ++a.tested;
    a.solid += expected == uint32_t(Contents::Solid);
    const uint32_t got = pointContents(tree, p).contents;
    if (got == expected)
      ++a.agreed;
    else
      ADD_FAILURE() << map.sourceFile << ": point (" << p.x << ", " << p.y << ", " << p.z << ") is "
                    << contentsName(got) << " in the tree, " << contentsName(expected) << " by brute force";
  }
  return a;
}

std::vector<std::string> allMaps() {
  std::vector<std::string> maps = testing::bundledObjMaps();
  for (const std::string& q : testing::quakeMaps()) maps.push_back(q);
  return maps;
}

TEST(pointContents, agreesWithBruteForceOnTheBundledAndQuakeLevels) {
  const uint32_t count = queriesPerMap();
  for (const std::string& path : allMaps()) {
    Diagnostics diagnostics;
    const Map map = readMapFile(path, InputOptions{}, diagnostics);
    const Tree tree = compileMapOf(map);
    Map world = map;  // the world's brushes: a brush entity's are its own model's (takeSubmodels)
    takeSubmodels(world);
    const Agreement a = randomPoints(world, tree, count, 7);
    EXPECT_EQ(a.agreed, a.tested) << path;
    EXPECT_GE(a.tested, count * 9 / 10) << path << ": too many points near a boundary";
    std::printf("%s: %u/%u random points agree (%u near a boundary, %u solid)\n", path.c_str(), a.agreed, a.tested,
                a.nearBoundary, a.solid);
  }
}

TEST(pointContents, quakeLevelsHaveSolidAndEmptyWhereTheBrushesSay) {
  const std::vector<std::string> maps = testing::quakeMaps();
  if (maps.empty()) GTEST_SKIP() << "no shared Quake levels in " << GBSP_QUAKE_MAPS;
  for (const std::string& path : maps) {
    const Tree tree = testing::compileFile(path);
    uint32_t solid = 0, empty = 0;
    for (const Leaf& leaf : tree.leaves) {
      solid += leaf.contents == uint32_t(Contents::Solid);
      empty += leaf.contents == uint32_t(Contents::Empty);
    }
    EXPECT_GT(solid, tree.leaves.size() / 10) << path;
    EXPECT_GT(empty, tree.leaves.size() / 10) << path;
  }
}

// Traces against the oracle's brute force (every brush clips the segment).
TEST(traceLine, agreesWithBruteForceOnTheBundledAndQuakeLevels) {
  const uint32_t count = queriesPerMap();
  for (const std::string& path : allMaps()) {
    const Tree tree = testing::compileFile(path);
    VerifyOptions options;
    options.traceSegments = count;
    const VerifyReport report = verifyTree(tree, options);
    EXPECT_TRUE(report.ok()) << path << "\n" << formatVerifyReport(report);
    EXPECT_EQ(report.traces.violations, 0u) << path;
    EXPECT_GE(report.traces.tested, count * 9 / 10) << path;
    EXPECT_EQ(report.leafContents.violations, 0u) << path;
    std::printf("%s: %llu/%u traces agree (%u ambiguous); %llu leaves checked, %u uncertified\n", path.c_str(),
                static_cast<unsigned long long>(report.traces.tested - report.traces.violations), count,
                report.tracesAmbiguous, static_cast<unsigned long long>(report.leafContents.tested),
                report.leavesUncertified);
  }
}

// On a map of axis-aligned boxes every leaf cell is a box, so growing it by the swept box's
// support is exact: the box trace must meet the brute force (each brush grown by the box,
// the segment of the box's centre clipped by it) wherever the box starts clear of solid.
TEST(traceBox, agreesWithBruteForceOnAnAxisAlignedMap) {
  Diagnostics diagnostics;
  const Map map = readMapFile(testing::sourcePath("maps/hall.obj"), InputOptions{}, diagnostics);
  const Tree tree = compileMapOf(map);
  const BoxHulls hulls = buildBoxHulls(tree);
  const std::vector<BruteBrush> brushes = bruteBrushes(map);
  for (const BruteBrush& b : brushes) {
    for (const Plane& p : b.planes) ASSERT_EQ(std::abs(p.normal.x) + std::abs(p.normal.y) + std::abs(p.normal.z), 1.0);
  }
  scenes::Random random(3);
  uint32_t compared = 0, hits = 0;
  const uint32_t count = queriesPerMap();
  for (uint32_t k = 0; k < count; ++k) {
    const Vec3 half{random.uniform(0.05, 1.0), random.uniform(0.05, 1.0), random.uniform(0.05, 1.0)};
    const Vec3 a{random.uniform(-9, 9), random.uniform(-7, 7), random.uniform(-2, 5)};
    const Vec3 b{random.uniform(-9, 9), random.uniform(-7, 7), random.uniform(-2, 5)};
    // Brute force: the first entry of the centre into a grown brush; skip when the box
    // starts overlapping one, or grazes one (an entry within 1e-9 of leaving).
    bool startSolid = false, graze = false;
    double first = 2.0;
    for (const BruteBrush& brush : brushes) {
      if ((kTraceSolidMask & contentsBit(static_cast<Contents>(brush.contents))) == 0) continue;
      double from = -HUGE_VAL, to = HUGE_VAL;
      bool miss = false;
      for (const Plane& plane : brush.planes) {
        const double r =
            std::abs(plane.normal.x) * half.x + std::abs(plane.normal.y) * half.y + std::abs(plane.normal.z) * half.z;
        const double da = plane.signedDistance(a) - r, db = plane.signedDistance(b) - r;
        if (da >= 0 && db >= 0) miss = true;
        if (da < 0 && db < 0) continue;
        const double t = da / (da - db);
        if (da >= 0)
          from = std::max(from, t);
        else
          to = std::min(to, t);
      }
      if (miss || !(from < to)) continue;
      if (from < 0.0 && to > 0.0) startSolid = true;
      if (std::abs(to - from) < 1e-9 || std::abs(from) < 1e-9) graze = true;
      if (from >= 0.0 && from <= 1.0) first = std::min(first, from);
    }
    if (startSolid || graze) continue;
    ++compared;
    const TraceResult trace = traceBox(tree, hulls, half * -1.0, half, a, b);
    EXPECT_FALSE(trace.startSolid) << "segment " << k;
    EXPECT_EQ(trace.hit, first <= 1.0) << "segment " << k;
    if (trace.hit && first <= 1.0) {
      ++hits;
      EXPECT_NEAR(trace.hitFraction, first, 1e-9) << "segment " << k;
    }
  }
  EXPECT_GT(compared, count / 4);
  EXPECT_GT(hits, compared / 10);
  std::printf("hall.obj: %u box traces compared with brute force (%u hits)\n", compared, hits);
}

// --- the oracle catches planted faults ---------------------------------------------------

TEST(spaceOracle, catchesALeafWithTheWrongContents) {
  Tree tree = compileMapOf(room());
  ASSERT_TRUE(verifyTree(tree).ok());
  const uint32_t leaf = pointContents(tree, {5, 5, 5}).leaf;
  tree.leaves[leaf].contents = uint32_t(Contents::Lava);
  const VerifyReport report = verifyTree(tree);
  EXPECT_EQ(report.violationsByKind[size_t(ViolationKind::LeafContents)], 1u) << formatVerifyReport(report);
  EXPECT_EQ(report.leafContents.violations, 1u);
  EXPECT_NE(formatVerifyReport(report).find("leaf-contents"), std::string::npos);
}

TEST(spaceOracle, catchesATraceThatPassesThroughAWall) {
  Tree tree = compileMapOf(room());
  VerifyOptions options;
  options.traceSegments = 512;
  ASSERT_TRUE(verifyTree(tree, options).ok());
  // Every solid leaf made clip-free water: no longer in the trace mask, and wrong contents.
  for (Leaf& leaf : tree.leaves) {
    if (leaf.contents == uint32_t(Contents::Solid)) leaf.contents = uint32_t(Contents::Water);
  }
  const VerifyReport report = verifyTree(tree, options);
  EXPECT_GT(report.violationsByKind[size_t(ViolationKind::TraceMismatch)], 0u) << formatVerifyReport(report);
  EXPECT_GT(report.traces.violations, 0u);
}

TEST(spaceOracle, catchesATraceWithTheLeavesRightButTheTreeWrong) {
  Tree tree = compileMapOf(room());
  VerifyOptions options;
  options.traceSegments = 512;
  // Move the root's plane 3 units away from the room's middle (into the wall under it): leaf
  // contents stay as assigned, the walk now sends points of that wall wrong. (Moved the other
  // way, it moves the face planes of the brushes under it along, and they still agree.)
  const uint32_t plane = tree.nodes[0].plane;
  const double shift = tree.planes[plane].signedDistance({5, 5, 5}) > 0.0 ? -3.0 : 3.0;
  tree.planes[plane].distance += shift;
  tree.planes[plane ^ 1u].distance -= shift;
  const VerifyReport report = verifyTree(tree, options);
  EXPECT_GT(report.violationsByKind[size_t(ViolationKind::TraceMismatch)], 0u) << formatVerifyReport(report);
}

TEST(spaceOracle, catchesABadLeafIndex) {
  Tree tree = compileMapOf(room());
  const uint32_t last = static_cast<uint32_t>(tree.leaves.size() - 1);
  Node& parent = tree.nodes[tree.leaves[last].node];
  (tree.leaves[last].front ? parent.front : parent.back) = leafChild(last + 5);
  const VerifyReport report = verifyTree(tree);
  EXPECT_GE(report.violationsByKind[size_t(ViolationKind::LeafIndex)], 1u) << formatVerifyReport(report);
}

// --- the file ----------------------------------------------------------------------------

TEST(gbspLeaves, version3KeepsLeafContentsAndTheNodesAsBefore) {
  const Tree tree = compileMapOf(room({withContents(box("pool", {2, 2, 0}, {8, 8, 3}), Contents::Water)}));
  const std::vector<uint8_t> bytes = encodeGbsp(tree);
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(bytes, file).ok);
  EXPECT_EQ(file.version, kGbspVersion);
  ASSERT_EQ(file.tree.leaves.size(), tree.leaves.size());
  for (size_t k = 0; k < tree.leaves.size(); ++k) {
    EXPECT_EQ(file.tree.leaves[k].contents, tree.leaves[k].contents);
    EXPECT_EQ(file.tree.leaves[k].node, tree.leaves[k].node);
    EXPECT_EQ(file.tree.leaves[k].front, tree.leaves[k].front);
  }
  for (size_t x = 0; x < tree.nodes.size(); ++x) {
    EXPECT_EQ(file.tree.nodes[x].back, tree.nodes[x].back);
    EXPECT_EQ(file.tree.nodes[x].front, tree.nodes[x].front);
  }
  EXPECT_EQ(encodeGbsp(file.tree), bytes);
  EXPECT_EQ(std::string(contentsName(pointContents(file.tree, {5, 5, 1}).contents)), "water");
}

}  // namespace
}  // namespace gbsp
