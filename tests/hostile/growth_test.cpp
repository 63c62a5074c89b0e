// Growth on deep chains (docs/exit-codes.md, "Growth"): the plane query index against brute
// force, the cell cutter against splitCell (bit for bit), its work down a convex brush's chain,
// and a convex brush of 2,000 faces compiled and verified (box traces included).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/geom/convex_cell.h"
#include "gbsp/geom/plane_index.h"
#include "gbsp/portals/cells.h"
#include "gbsp/query/query.h"
#include "hostile_maps.h"

namespace gbsp {
namespace {

Vec3 randomUnit(std::mt19937_64& random) {
  std::normal_distribution<double> normal;
  Vec3 v{normal(random), normal(random), normal(random)};
  return v * (1.0 / length(v));
}

// The largest signed distance over a box, exactly as a brute force would take it: the corner
// furthest along the normal.
double boxTop(const Plane& plane, const Vec3& lo, const Vec3& hi) {
  const Vec3 corner{plane.normal.x > 0 ? hi.x : lo.x, plane.normal.y > 0 ? hi.y : lo.y,
                    plane.normal.z > 0 ? hi.z : lo.z};
  return plane.signedDistance(corner);
}

TEST(planeQueryIndex, findsEveryLiveBoxReachingAboveThePlaneAndNoneFarBelow) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-100.0, 100.0), size(0.0, 10.0);
  std::vector<Vec3> lo, hi;
  std::vector<uint8_t> alive;
  PlaneQueryIndex index;
  auto live = [&](uint32_t id) { return alive[id] != 0; };
  for (int round = 0; round < 20; ++round) {
    for (int k = 0; k < 150; ++k) {  // insertions between the queries (the index merges as it grows)
      const Vec3 a{coordinate(random), coordinate(random), coordinate(random)};
      lo.push_back(a);
      hi.push_back(a + Vec3{size(random), size(random), size(random)});
      alive.push_back(1);
      index.insert(uint32_t(lo.size() - 1), lo.back(), hi.back(), live);
    }
    for (size_t k = 0; k < alive.size(); k += 7) alive[k] = 0;  // some die
    for (int q = 0; q < 20; ++q) {
      const Plane plane{randomUnit(random), coordinate(random)};
      const double threshold = coordinate(random) * 0.1;
      std::set<uint32_t> found;
      index.query(plane, threshold, live, [&](uint32_t id) { EXPECT_TRUE(found.insert(id).second) << "twice"; });
      for (uint32_t id = 0; id < lo.size(); ++id) {
        const double top = boxTop(plane, lo[id], hi[id]);
        if (alive[id] && top > threshold) EXPECT_TRUE(found.count(id)) << "box " << id << " reaches " << top;
        if (found.count(id)) {
          EXPECT_TRUE(alive[id]);
          EXPECT_GT(top, threshold - 1e-9);
        }
      }
      const bool any =
          index.any(plane, threshold, live, [&](uint32_t id) { return boxTop(plane, lo[id], hi[id]) > threshold; });
      bool brute = false;
      for (uint32_t id = 0; id < lo.size(); ++id) brute |= alive[id] && boxTop(plane, lo[id], hi[id]) > threshold;
      EXPECT_EQ(any, brute);
    }
  }
}

TEST(planeQueryIndex, maximumOfAPointSetIsTheBruteForceMaximum) {
  std::mt19937_64 random(11);
  std::vector<Vec3> points;
  for (int k = 0; k < 5000; ++k) points.push_back(randomUnit(random) * 1000.0);  // a sphere's worth
  PlaneQueryIndex index;
  index.assign(pointItems(points));
  for (int q = 0; q < 200; ++q) {
    const Vec3 n = randomUnit(random);
    double brute = -HUGE_VAL;
    for (const Vec3& p : points) brute = std::max(brute, dot(n, p));
    EXPECT_EQ(index.maximum(n, [&](uint32_t k) { return dot(n, points[k]); }), brute);
  }
}

TEST(allBehind, decidesAsEveryPairWould) {
  std::mt19937_64 random(3);
  std::vector<Vec3> points;
  for (int k = 0; k < 3000; ++k) points.push_back(randomUnit(random) * 10.0);
  std::vector<Plane> planes;
  for (int k = 0; k < 500; ++k) planes.push_back(Plane{randomUnit(random), 10.0});  // the sphere's tangents
  EXPECT_TRUE(allBehind(planes, points, 1e-9));
  planes.push_back(Plane{randomUnit(random), 9.9});  // cuts a cap off
  EXPECT_FALSE(allBehind(planes, points, 1e-9));
}

bool sameCell(const ConvexCell& a, const ConvexCell& b) { return a.faces == b.faces; }

// A box cut by `cuts` tangent planes of a sphere inside it, splitCell's way: a cell of many
// faces (above the cutter's index threshold).
ConvexCell manyFacedCell(std::mt19937_64& random, int cuts) {
  ConvexCell cell = boxCell({-20, -20, -20}, {20, 20, 20});
  for (int k = 0; k < cuts; ++k) {
    ConvexCell back, front;
    splitCell(cell, Plane{randomUnit(random), 10.0}, 1e-9, back, front);
    if (!back.empty()) cell = std::move(back);
  }
  return cell;
}

TEST(cellCutter, givesSplitCellsPartsFaceForFaceAndBitForBit) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> offset(-12.0, 12.0);
  for (int trial = 0; trial < 20; ++trial) {
    ConvexCell reference = manyFacedCell(random, trial < 10 ? 8 : 120);
    CellCutter cutter(reference);
    for (int k = 0; k < 60; ++k) {
      const bool keepFront = (k % 3) == 0;
      Plane plane{randomUnit(random), offset(random)};
      if (k % 11 == 5) plane.distance = 1e3;  // misses the cell
      ConvexCell back, front;
      splitCell(reference, plane, 1e-9, back, front);
      bool keptEmpty = false;
      const ConvexCell other = cutter.cut(plane, 1e-9, keepFront, keptEmpty);
      const ConvexCell& kept = keepFront ? front : back;
      const ConvexCell& off = keepFront ? back : front;
      if (kept.empty()) {
        EXPECT_TRUE(keptEmpty);
        EXPECT_TRUE(sameCell(other, reference));  // the whole cell, left in place
        EXPECT_TRUE(sameCell(cutter.cell(), reference));
        continue;
      }
      EXPECT_FALSE(keptEmpty);
      ASSERT_TRUE(sameCell(other, off)) << "trial " << trial << " cut " << k;
      ASSERT_TRUE(sameCell(cutter.cell(), kept)) << "trial " << trial << " cut " << k;
      Vec3 lo, hi;
      ASSERT_TRUE(cutter.bounds(lo, hi));
      Vec3 plo = kept.faces[0][0], phi = plo;
      for (const auto& face : kept.faces) {
        for (const Vec3& p : face) {
          plo = {std::min(plo.x, p.x), std::min(plo.y, p.y), std::min(plo.z, p.z)};
          phi = {std::max(phi.x, p.x), std::max(phi.y, p.y), std::max(phi.z, p.z)};
        }
      }
      EXPECT_EQ(lo, plo);
      EXPECT_EQ(hi, phi);
      reference = kept;
    }
  }
}

// The tangent planes of the convex brush of N faces, in its file order (a chain keeps the
// inside of each: the cell ends as the brush).
std::vector<Plane> tangentPlanes(size_t n) {
  Diagnostics diagnostics;
  const std::string text = hostile::convexBrushObj(n);
  const Map map = readMapBytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
                               "convex.obj", ".", InputOptions{-1, "obj"}, diagnostics);
  std::vector<Plane> planes;
  for (const Face& face : map.brushes.at(0).faces) {
    const std::optional<Plane> plane = polygonPlane(face.vertices);
    planes.push_back(*plane);
  }
  return planes;
}

// Down a chain of N cuts the cutter looks at the faces the planes reach: about N log N face
// vertices in all, where splitCell looks at the whole cell each time (N² / 2 faces).
TEST(cellCutter, aConvexBrushsChainCostsAboutNLogNNotNSquared) {
  for (const size_t n : {500u, 4000u}) {
    const std::vector<Plane> planes = tangentPlanes(n);
    CellCutter cutter(boxCell({-1100, -1100, -1100}, {1100, 1100, 1100}));
    uint64_t wholeCell = 0;  // what splitCell would look at: every face of the cell, every cut
    for (const Plane& plane : planes) {
      wholeCell += cutter.cell().faces.size() * 6;  // about six vertices a face
      bool keptEmpty = false;
      cutter.cut(plane, 1e-9, false, keptEmpty);
      ASSERT_FALSE(keptEmpty);
    }
    EXPECT_EQ(cutter.cell().faces.size(), n);  // the box is cut away: the brush's N faces are left
    const double nLogN = double(n) * std::log2(double(n));
    EXPECT_LT(double(cutter.work()), 40.0 * nLogN) << "n " << n << ": " << cutter.work() << " face vertices looked at";
    if (n == 4000) EXPECT_LT(cutter.work() * 20, wholeCell);
  }
}

CompileOutput compileConvex(size_t n, bool verify) {
  Diagnostics diagnostics;
  const std::string text = hostile::convexBrushObj(n);
  CompileInput input;
  input.map = readMapBytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
                           "convex.obj", ".", InputOptions{-1, "obj"}, diagnostics);
  CompileOptions options;
  options.chooser = "first";  // the file's order (the build of a chain is not what is tested)
  options.verify = verify;
  Context context(&diagnostics);
  return compile(context, std::move(input), options);
}

// A convex brush of 2,000 faces: a chain of 2,000 nodes whose inside cell has 2,000 faces. Its
// box hulls once stopped carrying a cell past 4,096 vertices, and the oracle then found box
// traces stopping short of the brush (box-trace-mismatch) on valid input.
TEST(convexBrush, twoThousandFacesVerifyWithoutViolationsBoxTracesIncluded) {
  const CompileOutput output = compileConvex(2000, true);
  ASSERT_TRUE(output.world().verify.has_value());
  EXPECT_EQ(output.world().verify->totalViolations, 0u) << formatVerifyReport(*output.world().verify);
  EXPECT_GT(output.world().verify->boxTraces.tested, 0u);
  EXPECT_GT(output.world().verify->leafContents.tested, 1999u);
  size_t solid = 0;
  for (const Leaf& leaf : output.world().tree.leaves) solid += leaf.contents == uint32_t(Contents::Solid);
  EXPECT_EQ(solid, 1u);  // the inside of the chain
  // The solid leaf has its bevels: a box swept at the brush stops where it touches it.
  const BoxHulls hulls = buildBoxHulls(output.world().tree);
  const TraceResult hit = traceBox(output.world().tree, hulls, {-10, -10, -10}, {10, 10, 10}, {0, 0, 3000}, {0, 0, 0});
  EXPECT_TRUE(hit.hit);
  EXPECT_NEAR(hit.end.z, 1010.0, 2.0);  // the brush reaches 1000 (a tangent plane's distance) along z
}

// The leaf cells of the chain tile the portal box: their volumes add up to the box's.
TEST(convexBrush, leafCellsOfItsChainTileThePortalBox) {
  const CompileOutput output = compileConvex(1500, false);
  const LeafCells cells = leafCells(output.world().portals);
  double total = 0.0;
  size_t withFaces = 0;
  for (const LeafCell& cell : cells.cells) {
    total += cellVolume(cell);
    withFaces += !cell.empty();
  }
  const Vec3 size = cells.box.max - cells.box.min;
  EXPECT_NEAR(total, size.x * size.y * size.z, 1e-9 * size.x * size.y * size.z);
  EXPECT_EQ(withFaces, cells.cells.size());
}

}  // namespace
}  // namespace gbsp
