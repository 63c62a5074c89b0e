// Planted faults: each corrupts a valid tree in one way and the oracle must name it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "verify_helpers.h"

namespace gbsp {
namespace {

using verifytest::count;

verifytest::Compiled hall() { return verifytest::compileFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj"); }

// The chain of (ancestor, side required of the subtree) for every node.
struct Ancestry {
  std::vector<uint32_t> parent;
  std::vector<Side> sideInParent;
  explicit Ancestry(const Tree& tree) : parent(tree.nodes.size(), kNoNode), sideInParent(tree.nodes.size(), Side::On) {
    for (uint32_t x = 0; x < tree.nodes.size(); ++x) {
      if (!isLeaf(tree.nodes[x].back)) parent[tree.nodes[x].back] = x, sideInParent[tree.nodes[x].back] = Side::Back;
      if (!isLeaf(tree.nodes[x].front))
        parent[tree.nodes[x].front] = x, sideInParent[tree.nodes[x].front] = Side::Front;
    }
  }
};

// Removes fragment `f` from the tree, keeping every other index consistent.
void eraseFragment(Tree& tree, uint32_t f) {
  Node& owner = tree.nodes[tree.fragments[f].node];
  if (f < owner.firstFragment + owner.sameCount)
    --owner.sameCount;
  else
    --owner.oppositeCount;
  tree.fragments.erase(tree.fragments.begin() + f);
  for (Node& node : tree.nodes) {
    if (node.firstFragment > f) --node.firstFragment;
  }
}

// Inserts a copy of fragment `f` right after it, at the same node and in the same part.
void duplicateFragment(Tree& tree, uint32_t f) {
  const Fragment copy = tree.fragments[f];
  Node& owner = tree.nodes[copy.node];
  if (f < owner.firstFragment + owner.sameCount)
    ++owner.sameCount;
  else
    ++owner.oppositeCount;
  tree.fragments.insert(tree.fragments.begin() + f + 1, copy);
  for (uint32_t x = 0; x < tree.nodes.size(); ++x) {
    if (x != copy.node && tree.nodes[x].firstFragment > f) ++tree.nodes[x].firstFragment;
  }
}

TEST(verifyFaults, baselineIsClean) {
  const verifytest::Compiled compiled = hall();
  const VerifyReport report = verifyCompiled(compiled.map, compiled.tree);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
}

// A vertex slides within its own node's plane until it is 1000 epsilon on the forbidden side
// of an ancestor's plane: only the side check may fire.
TEST(verifyFaults, vertexMovedAcrossAncestorPlane) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  const Ancestry ancestry(tree);
  bool planted = false;
  for (uint32_t f = 0; f < tree.fragments.size() && !planted; ++f) {
    const uint32_t x = tree.fragments[f].node;
    const uint32_t a = ancestry.parent[x];
    if (a == kNoNode) continue;
    const Plane& own = tree.planes[tree.nodes[x].plane];
    const Plane& ancestor = tree.planes[tree.nodes[a].plane];
    // The part of the ancestor's normal within the node's plane.
    const Vec3 along = ancestor.normal - own.normal * dot(ancestor.normal, own.normal);
    const double reach = length(along);
    if (reach < 0.5) continue;
    Vec3& v = tree.vertices[tree.fragments[f].firstVertex];
    const double target = (ancestry.sideInParent[x] == Side::Back ? 1000.0 : -1000.0) * tree.epsilon;
    const double step = (target - ancestor.signedDistance(v)) / (reach * reach);
    v = v + along * step;
    planted = true;
  }
  ASSERT_TRUE(planted);
  const VerifyReport report = verifyTree(tree);
  EXPECT_GE(count(report, ViolationKind::WrongSide), 1u) << formatVerifyReport(report);
  EXPECT_EQ(count(report, ViolationKind::OffPlane), 0u) << formatVerifyReport(report);
  ASSERT_FALSE(report.violations.empty());
  const Violation& first = report.violations[0];
  EXPECT_EQ(first.kind, ViolationKind::WrongSide);
  EXPECT_NEAR(std::abs(first.value), 1000.0 * tree.epsilon, 10.0 * tree.epsilon);
  EXPECT_FALSE(first.brush.empty());
}

// A vertex pushed along its node's normal: 10 epsilon is caught, 0.5 epsilon is allowed.
TEST(verifyFaults, vertexMovedOffItsPlane) {
  for (double amount : {10.0, 0.5}) {
    verifytest::Compiled compiled = hall();
    Tree& tree = compiled.tree;
    const uint32_t f = tree.nodes[0].firstFragment;
    const Plane& own = tree.planes[tree.nodes[0].plane];
    Vec3& v = tree.vertices[tree.fragments[f].firstVertex];
    v = v + own.normal * (amount * tree.epsilon);
    const VerifyReport report = verifyTree(tree);
    EXPECT_EQ(count(report, ViolationKind::OffPlane), amount > 1.0 ? 1u : 0u) << amount << "\n"
                                                                              << formatVerifyReport(report);
  }
}

TEST(verifyFaults, swappedChildren) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  bool planted = false;
  for (Node& node : tree.nodes) {
    if (!isLeaf(node.back) && !isLeaf(node.front)) {
      std::swap(node.back, node.front);
      planted = true;
      break;
    }
  }
  ASSERT_TRUE(planted);
  const VerifyReport report = verifyTree(tree);
  EXPECT_GE(count(report, ViolationKind::WrongSide), 1u) << formatVerifyReport(report);
  EXPECT_GE(count(report, ViolationKind::NotPreOrder), 1u);
}

TEST(verifyFaults, droppedFragmentBreaksCoverage) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  // A fragment of a source polygon that was split, not its node's only fragment.
  std::vector<uint32_t> perSource(tree.sourcePolygons.size(), 0);
  for (const Fragment& fragment : tree.fragments) ++perSource[fragment.sourcePolygon];
  uint32_t victim = kNoIndex;
  for (uint32_t f = 0; f < tree.fragments.size() && victim == kNoIndex; ++f) {
    if (perSource[tree.fragments[f].sourcePolygon] > 1 && tree.nodes[tree.fragments[f].node].fragmentCount() > 1)
      victim = f;
  }
  ASSERT_NE(victim, kNoIndex);
  const uint32_t source = tree.fragments[victim].sourcePolygon;
  eraseFragment(tree, victim);
  const VerifyReport report = verifyCompiled(compiled.map, tree);
  EXPECT_EQ(count(report, ViolationKind::AreaMismatch), 1u) << formatVerifyReport(report);
  ASSERT_FALSE(report.violations.empty());
  EXPECT_EQ(report.violations.back().sourcePolygon, source);
  EXPECT_EQ(report.totalViolations,
            count(report, ViolationKind::AreaMismatch) + count(report, ViolationKind::SplitterMissing));
  // The tree keeps its outlines (so does a version 2 file): the oracle alone finds it too.
  const VerifyReport fileOnly = verifyTree(tree);
  EXPECT_TRUE(fileOnly.coverageChecked);
  EXPECT_EQ(count(fileOnly, ViolationKind::AreaMismatch), 1u) << formatVerifyReport(fileOnly);
  // Without outlines (a version 1 file) the area check cannot run.
  tree.outlines.clear();
  tree.outlineVertices.clear();
  EXPECT_FALSE(verifyTree(tree).coverageChecked);
}

TEST(verifyFaults, duplicatedFragmentOverlaps) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  duplicateFragment(tree, 0);
  // Caught twice as an overlap (both at one node; and their projections coincide) and once
  // as too much area.
  const VerifyReport report = verifyTree(tree);
  EXPECT_EQ(count(report, ViolationKind::Overlap), 2u) << formatVerifyReport(report);
  EXPECT_EQ(count(report, ViolationKind::AreaMismatch), 1u) << formatVerifyReport(report);
  EXPECT_EQ(report.totalViolations, 3u) << formatVerifyReport(report);
}

// The failure the geometric overlap check exists for: two fragments of one source on
// opposite sides of a nearly parallel plane, each within epsilon of its side, overlapping
// by a large area; and an overlap hidden by a gap of the same area, which the area sum
// cannot see. A hand-made tree: a 10 × 10 square at z = 0, a node plane tilted by 5e-10 rad
// (its band of epsilon is a strip 4 units wide across the square), the square's two
// fragments both covering that strip.
TEST(verifyFaults, overlapAcrossANearlyParallelPlaneIsCaught) {
  auto makeTree = [](bool hideBehindGap) {
    Tree tree;
    tree.epsilon = 1e-9;
    const double tilt = 0.5e-9;
    tree.planes.push_back(Plane{{0, 0, 1}, 0});  // the source's own plane
    const double len = std::sqrt(1 + tilt * tilt);
    tree.planes.push_back(Plane{{tilt / len, 0, 1 / len}, 5 * tilt / len});  // z = tilt·(5 − x)
    // Root: the square's plane is not a node plane here, so a splitter-missing violation
    // would mask nothing: node 0 holds a fragment of another source on the tilted plane.
    tree.nodes.push_back(Node{1, 1, 2, 0, 1, 0});
    tree.nodes.push_back(Node{0, kNoNode, kNoNode, 1, 1, 0});  // back child: on z = 0
    tree.nodes.push_back(Node{0, kNoNode, kNoNode, 2, 1, 0});  // front child: on z = 0
    auto quad = [&](double x0, double x1, double y0, double y1, double z) {
      const uint32_t first = uint32_t(tree.vertices.size());
      for (const Vec3& p : {Vec3{x0, y0, z}, Vec3{x1, y0, z}, Vec3{x1, y1, z}, Vec3{x0, y1, z}}) {
        tree.vertices.push_back(p);
      }
      return first;
    };
    // Fragment 0: the tilted source, at the root.
    const double x = 5;
    tree.fragments.push_back(Fragment{quad(4, 6, 20, 22, 0), 4, 1, 0});
    // The square's pieces: back x ∈ [0, 6] (x ≥ 5 lies within 1e-9 in front), front [4, 10];
    // with the gap, the front piece stops short at y = 8 so that the sum is right.
    tree.fragments.push_back(Fragment{quad(0, x + 1, 0, 10, 0), 4, 0, 1});
    tree.fragments.push_back(Fragment{quad(x - 1, 10, 0, hideBehindGap ? 10 - 20.0 / 6 : 10, 0), 4, 0, 2});
    // Source 1 (the tilted face) has its own plane index 1 and is the root's splitter.
    tree.sourcePolygons = {SourcePolygon{0, kNoMaterial, 0, 0}, SourcePolygon{0, kNoMaterial, 1, 0}};
    tree.brushes = {BrushRecord{"square", 0, 2, 1}};
    tree.outlines = {Outline{0, 4}, Outline{4, 4}};
    tree.outlineVertices = {Vec3{0, 0, 0},  Vec3{10, 0, 0}, Vec3{10, 10, 0}, Vec3{0, 10, 0},
                            Vec3{4, 20, 0}, Vec3{6, 20, 0}, Vec3{6, 22, 0},  Vec3{4, 22, 0}};
    // Put the tilted fragment's vertices on its plane.
    for (uint32_t k = 0; k < 4; ++k) {
      Vec3& p = tree.vertices[k];
      p.z = tilt * (5 - p.x);
      tree.outlineVertices[4 + k].z = p.z;
    }
    return tree;
  };
  const VerifyReport overlap = verifyTree(makeTree(false));
  EXPECT_EQ(count(overlap, ViolationKind::Overlap), 1u) << formatVerifyReport(overlap);
  EXPECT_EQ(count(overlap, ViolationKind::AreaMismatch), 1u) << formatVerifyReport(overlap);
  const VerifyReport hidden = verifyTree(makeTree(true));
  EXPECT_EQ(count(hidden, ViolationKind::AreaMismatch), 0u) << formatVerifyReport(hidden);
  EXPECT_EQ(count(hidden, ViolationKind::Overlap), 1u) << formatVerifyReport(hidden);
  EXPECT_EQ(count(hidden, ViolationKind::WrongSide), 0u) << formatVerifyReport(hidden);
}

TEST(verifyFaults, reversedFragmentWinding) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  const Fragment& fragment = tree.fragments[0];
  std::reverse(tree.vertices.begin() + fragment.firstVertex,
               tree.vertices.begin() + fragment.firstVertex + fragment.vertexCount);
  const VerifyReport report = verifyTree(tree);
  EXPECT_EQ(count(report, ViolationKind::Winding), 1u) << formatVerifyReport(report);
}

TEST(verifyFaults, wrongFacingPart) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  bool planted = false;
  for (Node& node : tree.nodes) {
    if (node.sameCount > 0 && node.oppositeCount == 0) {
      std::swap(node.sameCount, node.oppositeCount);
      planted = true;
      break;
    }
  }
  ASSERT_TRUE(planted);
  const VerifyReport report = verifyTree(tree);
  EXPECT_GE(count(report, ViolationKind::Facing), 1u) << formatVerifyReport(report);
}

TEST(verifyFaults, badIndicesAndShapesAreReportedNotFollowed) {
  const Tree valid = hall().tree;
  ASSERT_GT(valid.nodes.size(), 3u);
  {
    Tree tree = valid;
    tree.nodes[1].back = 1000000;
    EXPECT_GE(count(verifyTree(tree), ViolationKind::NodeIndex), 1u);
  }
  {
    Tree tree = valid;  // a cycle back to the root
    for (Node& node : tree.nodes) {
      if (isLeaf(node.front)) {
        node.front = 0;
        break;
      }
    }
    const VerifyReport report = verifyTree(tree);
    EXPECT_EQ(count(report, ViolationKind::NodeReachedTwice), 1u) << formatVerifyReport(report);
  }
  {
    Tree tree = valid;
    tree.nodes.push_back(Node{0, kNoNode, kNoNode, 0, 0, 0});
    EXPECT_EQ(count(verifyTree(tree), ViolationKind::UnreachableNode), 1u);
  }
  {
    Tree tree = valid;
    tree.fragments[2].sourcePolygon = 99999;
    EXPECT_EQ(count(verifyTree(tree), ViolationKind::SourceIndex), 1u);
  }
  {
    Tree tree = valid;
    tree.fragments.back().vertexCount = 1000;
    EXPECT_EQ(count(verifyTree(tree), ViolationKind::VertexRange), 1u);
  }
  {
    Tree tree = valid;
    tree.nodes.back().firstFragment = 0xFFFFFFF0u;
    EXPECT_GE(count(verifyTree(tree), ViolationKind::FragmentRange), 1u);
  }
  {
    Tree tree = valid;
    tree.vertices[5].y = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(count(verifyTree(tree), ViolationKind::NonFiniteVertex), 1u);
  }
  {
    Tree tree = valid;
    tree.nodes[0].plane = 77777;
    EXPECT_GE(count(verifyTree(tree), ViolationKind::PlaneIndex), 1u);
  }
  {
    Tree tree = valid;
    tree.planes[0].normal = tree.planes[0].normal * 2.0;
    EXPECT_EQ(count(verifyTree(tree), ViolationKind::BadPlane), 1u);
  }
  {
    Tree tree = valid;
    tree.epsilon = -1.0;
    EXPECT_EQ(count(verifyTree(tree), ViolationKind::BadEpsilon), 1u);
  }
  {
    Tree tree = valid;
    tree.sourcePolygons[0].brush = 4242;
    EXPECT_GE(count(verifyTree(tree), ViolationKind::BrushIndex), 1u);
  }
  {
    Tree tree = valid;  // the same fragment in two nodes' ranges
    tree.nodes[1].firstFragment = tree.nodes[0].firstFragment;
    EXPECT_GE(count(verifyTree(tree), ViolationKind::FragmentOwner), 1u);
  }
}

TEST(verifyFaults, storedViolationsAreCappedButAllCounted) {
  verifytest::Compiled compiled = hall();
  Tree& tree = compiled.tree;
  tree.epsilon = 0.0;                                            // every vertex off its plane by rounding now counts...
  for (Vec3& v : tree.vertices) v = v + Vec3{0.25, 0.5, 0.125};  // ...and these surely are
  VerifyOptions options;
  options.maxStoredViolations = 5;
  const VerifyReport report = verifyTree(tree, options);
  EXPECT_EQ(report.violations.size(), 5u);
  EXPECT_GT(report.totalViolations, 50u);
  uint64_t sum = 0;
  for (uint64_t k : report.violationsByKind) sum += k;
  EXPECT_EQ(sum, report.totalViolations);
}

}  // namespace
}  // namespace gbsp

namespace gbsp {
namespace {

// The oracle does not trust the file's epsilon: a vertex moved by 1e6 with the declared
// epsilon raised to 1e300 to hide it is still caught.
TEST(verifyFaults, declaredEpsilonIsBoundedByTheCoordinates) {
  verifytest::Compiled compiled = verifytest::compileFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj");
  Tree& tree = compiled.tree;
  const Vec3 normal = tree.planes[tree.nodes[tree.fragments[0].node].plane].normal;
  Vec3& moved = tree.vertices[tree.fragments[0].firstVertex];
  moved = moved + normal * 1e6;
  tree.epsilon = 1e300;
  const VerifyReport report = verifyTree(tree);
  EXPECT_EQ(verifytest::count(report, ViolationKind::BadEpsilon), 1u) << formatVerifyReport(report);
  EXPECT_GT(verifytest::count(report, ViolationKind::OffPlane), 0u) << formatVerifyReport(report);
  // The legitimate values pass: the tree's own epsilon and the float32 one of its extent.
  compiled = verifytest::compileFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj");
  EXPECT_TRUE(verifyTree(compiled.tree).ok());
}

}  // namespace
}  // namespace gbsp

namespace gbsp {
namespace {

// A crafted chain of 100,000 nodes, one triangle each, all of one source: the side check
// would need 1.5e10 tests. The oracle refuses the work (a work-limit violation, so the file
// does not pass) instead of running for minutes; the stacked fragments fail as overlaps.
TEST(verifyFaults, deepChainStopsAtTheWorkLimit) {
  Tree tree;
  tree.epsilon = 1e-9;
  tree.planes.push_back(Plane{{0, 0, 1}, 0});
  const uint32_t depth = 100000;
  for (uint32_t i = 0; i < depth; ++i) {
    tree.nodes.push_back(Node{0, kNoNode, i + 1 < depth ? i + 1 : kNoNode, i, 1, 0});
    tree.fragments.push_back(Fragment{3 * i, 3, 0, i});
    for (const Vec3& p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}}) tree.vertices.push_back(p);
  }
  tree.sourcePolygons = {SourcePolygon{0, kNoMaterial, 0, 0}};
  tree.brushes = {BrushRecord{"chain", 0, 1, 1}};
  const VerifyReport report = verifyTree(tree);
  EXPECT_EQ(verifytest::count(report, ViolationKind::WorkLimit), 1u) << formatVerifyReport(report);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.sides.tested, 0u);
  // The same tree under a limit it fits in is walked as usual.
  VerifyOptions generous;
  generous.maxSideTests = uint64_t(1) << 40;
  Tree small = tree;
  small.nodes.resize(100);
  small.nodes.back().front = kNoNode;
  small.fragments.resize(100);
  small.vertices.resize(300);
  const VerifyReport walked = verifyTree(small, generous);
  EXPECT_EQ(verifytest::count(walked, ViolationKind::WorkLimit), 0u);
  EXPECT_GT(walked.sides.tested, 0u);
}

}  // namespace
}  // namespace gbsp
