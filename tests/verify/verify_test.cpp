// The oracle on real maps, and its exactness at the epsilon boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gbsp/verify/exact.h"
#include "verify_helpers.h"

namespace gbsp {
namespace {

using verifytest::count;

void expectClean(const std::string& path) {
  const verifytest::Compiled compiled = verifytest::compileFile(path);
  ASSERT_FALSE(compiled.tree.empty()) << path;
  const VerifyReport report = verifyCompiled(compiled.map, compiled.tree);
  EXPECT_TRUE(report.ok()) << path << "\n" << formatVerifyReport(report);
  EXPECT_TRUE(report.coverageChecked);
  // Every check ran: each fragment vertex against its own plane, and (for any map with more
  // than one node) against ancestors; every source polygon's area compared.
  EXPECT_GT(report.onPlane.tested, 3 * compiled.tree.fragments.size() - 1);
  EXPECT_GT(report.sides.tested, 0u);
  EXPECT_EQ(report.area.tested, compiled.tree.sourcePolygons.size());  // one test per source polygon
  EXPECT_EQ(report.splitter.tested, compiled.tree.nodes.size());
}

TEST(verifyTree, bundledMapsHaveNoViolations) {
  const std::vector<std::string> maps = verifytest::objFiles(std::string(GBSP_SOURCE_DIR) + "/maps", true);
  ASSERT_FALSE(maps.empty());
  for (const std::string& path : maps) expectClean(path);
}

TEST(verifyTree, quakeMapsHaveNoViolations) {
  const std::vector<std::string> maps = verifytest::objFiles(GBSP_QUAKE_MAPS, false);
  if (maps.empty()) GTEST_SKIP() << "no Quake maps at " << GBSP_QUAKE_MAPS;
  for (const std::string& path : maps) expectClean(path);
}

TEST(verifyTree, emptyTreeIsValid) {
  Tree tree;
  tree.epsilon = 1e-6;
  const VerifyReport report = verifyTree(tree);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  EXPECT_EQ(report.classifications, 0u);
}

// A one-node tree: plane z = 0 with an exact unit normal, one triangle whose last vertex is
// at height `z`. The signed distance is exactly z, so the oracle must accept z = epsilon and
// reject the next double above it.
Tree oneNodeTree(double epsilon, double z) {
  Tree tree;
  tree.epsilon = epsilon;
  tree.planes = {Plane{{0, 0, 1}, 0.0}, Plane{{0, 0, -1}, -0.0}};
  tree.brushes = {BrushRecord{"b", 0, 1}};
  tree.sourcePolygons = {SourcePolygon{0, kNoMaterial, 0, 0}};
  tree.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, z}};
  tree.fragments = {Fragment{0, 3, 0, 0}};
  tree.nodes = {Node{0, kNoNode, kNoNode, 0, 1, 0}};
  return tree;
}

TEST(verifyTree, epsilonBoundaryIsExact) {
  const double epsilon = 1e-6;
  EXPECT_TRUE(verifyTree(oneNodeTree(epsilon, epsilon)).ok());
  EXPECT_TRUE(verifyTree(oneNodeTree(epsilon, -epsilon)).ok());
  const double above = std::nextafter(epsilon, 1.0);
  const VerifyReport report = verifyTree(oneNodeTree(epsilon, above));
  EXPECT_EQ(count(report, ViolationKind::OffPlane), 1u) << formatVerifyReport(report);
  ASSERT_EQ(report.violations.size(), 1u);
  EXPECT_EQ(report.violations[0].vertex, 2u);
  EXPECT_EQ(report.violations[0].exactSide, Side::Front);
  EXPECT_EQ(report.violations[0].brush, "b");
  EXPECT_DOUBLE_EQ(report.violations[0].value, above);
  EXPECT_EQ(count(verifyTree(oneNodeTree(epsilon, -above)), ViolationKind::OffPlane), 1u);
}

// Vertices placed at about ±epsilon from a plane with an inexact normal: the oracle's counts
// must equal an independent tally from classifyDistance and the exact predicate, and the
// filter must reach the same verdict as exact arithmetic on every vertex.
TEST(verifyTree, countsFloatVersusExactDisagreements) {
  const double epsilon = 1e-6;
  const double nx = 0.48, ny = 0.6, nz = std::sqrt(1.0 - nx * nx - ny * ny);
  const Plane plane{{nx, ny, nz}, 0.3};
  Tree tree;
  tree.epsilon = epsilon;
  tree.planes = {plane, plane.flipped()};
  tree.brushes = {BrushRecord{"b", 0, 1}};
  tree.sourcePolygons = {SourcePolygon{0, kNoMaterial, 0, 0}};
  uint64_t expectedSide = 0, expectedSign = 0, expectedOff = 0;
  const Vec3 foot = plane.normal * plane.distance;
  const Vec3 tangent = cross(plane.normal, Vec3{0, 0, 1}) * (1.0 / length(cross(plane.normal, Vec3{0, 0, 1})));
  for (int i = 0; i < 3000; ++i) {
    const double offset = (i % 3 == 0 ? 0.0 : (i % 3 == 1 ? epsilon : -epsilon)) * (1.0 + (i % 7 - 3) * 1e-16);
    const Vec3 p = foot + tangent * (0.001 * i) + plane.normal * offset;
    tree.vertices.push_back(p);
    const Side floatSide = classifyDistance(plane.signedDistance(p), epsilon);
    const exact::PointPlane exactResult = exact::classify(plane.normal, plane.distance, p, epsilon);
    const double s = plane.signedDistance(p);
    expectedSide += floatSide != exactResult.side;
    expectedSign += ((s > 0) - (s < 0)) != exactResult.sign;
    expectedOff += exactResult.side != Side::On;
  }
  // One "fragment" holding every vertex (a fan, as far as the counts are concerned).
  tree.fragments = {Fragment{0, uint32_t(tree.vertices.size()), 0, 0}};
  tree.nodes = {Node{0, kNoNode, kNoNode, 0, 1, 0}};
  const VerifyReport report = verifyTree(tree);
  EXPECT_EQ(report.classifications, tree.vertices.size());
  EXPECT_EQ(report.classificationDisagreements, expectedSide);
  EXPECT_EQ(report.signDisagreements, expectedSign);
  EXPECT_EQ(count(report, ViolationKind::OffPlane), expectedOff);
  EXPECT_GT(expectedSide, 0u) << "the sample should contain rounding flips at the epsilon boundary";
  EXPECT_GT(expectedSign, 0u);
  EXPECT_GT(expectedOff, 0u);
  EXPECT_LT(expectedOff, tree.vertices.size() / 2);
}

}  // namespace
}  // namespace gbsp
