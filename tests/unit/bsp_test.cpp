// The BSP build and drawing order: the seed's worked example, and orders checked by a
// rasterizer that does not trust the tree.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "gbsp/bsp/traverse.h"
#include "raster.h"
#include "test_maps.h"

namespace gbsp {
namespace {

using testing::Camera;
using testing::compareDrawOrder;

// The seed's label of a wall piece: the brush name, with A and D split by C named A1/A2 and
// D2/D1 by the side of C (y = 0) they lie on.
std::string seedLabel(const std::string& brush, std::span<const Vertex> vertices) {
  if (brush != "A" && brush != "D") return brush;
  double y = 0;
  for (const Vertex& v : vertices) y += v.position.y;
  if (brush == "A") return y < 0 ? "A1" : "A2";
  return y < 0 ? "D2" : "D1";
}

// Picks the splitter by its seed label, in a fixed priority: the seed's choices C, B, D2, A2.
class NamedChooser final : public SplitterChooser {
 public:
  NamedChooser(const Tree* names, std::vector<std::string> priority) : names_(names), priority_(std::move(priority)) {}
  size_t choose(const ChooserInput& input) const override {
    for (const std::string& wanted : priority_) {
      for (size_t i = 0; i < input.polygons.size(); ++i) {
        std::vector<Vertex> vertices;
        gatherVertices(input.polygons[i], vertices);
        if (seedLabel(brushOf(input.polygons[i].source), vertices) == wanted) return i;
      }
    }
    return 0;
  }
  std::string name() const override { return "named"; }

 private:
  std::string brushOf(uint32_t source) const { return names_->brushes[names_->sourcePolygons[source].brush].name; }
  const Tree* names_;
  std::vector<std::string> priority_;
};

struct SeedExample {
  Tree tree;
  std::string brushOfFragment(uint32_t f) const {
    return tree.brushes[tree.sourcePolygons[tree.fragments[f].sourcePolygon].brush].name;
  }
  std::string label(uint32_t f) const {
    const Fragment& fragment = tree.fragments[f];
    return seedLabel(brushOfFragment(f), tree.fragmentVertices(fragment));
  }
  std::string nodeLabel(uint32_t node) const { return label(tree.nodes[node].firstFragment); }
};

SeedExample buildSeedExample() {
  Diagnostics diagnostics;
  const Map map = readMapFile(testing::sourcePath("maps/seed_example.obj"), InputOptions{}, diagnostics);
  PreparedInput input = prepareInput(map, diagnostics);
  // The chooser looks names up in a tree carrying the brush and source tables.
  Tree names;
  names.brushes = input.brushes;
  names.sourcePolygons = input.sources;
  const NamedChooser chooser(&names, {"C", "B", "D2", "A2"});
  BuildOptions options;
  options.chooser = &chooser;
  return SeedExample{buildTree(std::move(input), options)};
}

TEST(seedExample, treeHasTheSeedsShape) {
  const SeedExample seed = buildSeedExample();
  const Tree& t = seed.tree;
  ASSERT_EQ(t.fragments.size(), 6u);  // C cuts A and D
  ASSERT_EQ(t.nodes.size(), 6u);
  const Node& root = t.nodes[0];
  EXPECT_EQ(seed.nodeLabel(0), "C");
  ASSERT_FALSE(isLeaf(root.back));
  ASSERT_FALSE(isLeaf(root.front));
  // Behind C: B, with nothing behind it and A1, D2 in front.
  const Node& b = t.nodes[root.back];
  EXPECT_EQ(seed.nodeLabel(root.back), "B");
  EXPECT_TRUE(isLeaf(b.back));
  ASSERT_FALSE(isLeaf(b.front));
  const Node& d2 = t.nodes[b.front];
  EXPECT_EQ(seed.nodeLabel(b.front), "D2");
  EXPECT_TRUE(isLeaf(d2.front));
  ASSERT_FALSE(isLeaf(d2.back));
  EXPECT_EQ(seed.nodeLabel(d2.back), "A1");
  // In front of C: A2, with D1 in front of it.
  const Node& a2 = t.nodes[root.front];
  EXPECT_EQ(seed.nodeLabel(root.front), "A2");
  EXPECT_TRUE(isLeaf(a2.back));
  ASSERT_FALSE(isLeaf(a2.front));
  EXPECT_EQ(seed.nodeLabel(a2.front), "D1");
  // Pre-order numbering: root, back subtree, front subtree.
  EXPECT_EQ(root.back, 1u);
}

TEST(seedExample, drawOrderIsTheSeeds) {
  const SeedExample seed = buildSeedExample();
  const std::vector<uint32_t> order = drawOrder(seed.tree, Vec3{0, 2, 0.5});
  std::vector<std::string> labels;
  for (uint32_t f : order) labels.push_back(seed.label(f));
  EXPECT_EQ(labels, (std::vector<std::string>{"B", "D2", "A1", "C", "A2", "D1"}));
  const std::vector<uint32_t> reverse = drawOrder(seed.tree, Vec3{0, 2, 0.5}, DrawOrder::FrontToBack);
  EXPECT_EQ(std::vector<uint32_t>(order.rbegin(), order.rend()), reverse);
}

TEST(seedExample, drawOrderPassesTheRasterCheck) {
  const SeedExample seed = buildSeedExample();
  const Camera camera = Camera::lookingAt(Vec3{0, 2, 0.5}, Vec3{0, -3, 0.5}, 96);
  const testing::RasterComparison r = compareDrawOrder(seed.tree, drawOrder(seed.tree, camera.eye), camera);
  EXPECT_GT(r.pixelsCovered, 1000u);
  EXPECT_EQ(r.mismatches, 0u);
}

// The rasterizer must catch a wrong order, or passing it would mean nothing.
TEST(rasterCheck, catchesAReversedOrder) {
  const SeedExample seed = buildSeedExample();
  const Camera camera = Camera::lookingAt(Vec3{0, 2, 0.5}, Vec3{0, -3, 0.5}, 96);
  const std::vector<uint32_t> wrong = drawOrder(seed.tree, camera.eye, DrawOrder::FrontToBack);
  EXPECT_GT(compareDrawOrder(seed.tree, wrong, camera).mismatches, 100u);
}

struct Bounds {
  Vec3 min{1e300, 1e300, 1e300}, max{-1e300, -1e300, -1e300};
};
Bounds boundsOf(const Tree& tree) {
  Bounds b;
  for (const Vec3& p : tree.vertices) {
    b.min = Vec3{std::min(b.min.x, p.x), std::min(b.min.y, p.y), std::min(b.min.z, p.z)};
    b.max = Vec3{std::max(b.max.x, p.x), std::max(b.max.y, p.y), std::max(b.max.z, p.z)};
  }
  return b;
}

// Renders `views` random views from inside and around the map; returns the totals.
testing::RasterComparison checkRandomViews(const Tree& tree, int views, uint32_t seed, int size = 80) {
  std::mt19937_64 rng(seed);
  const Bounds b = boundsOf(tree);
  auto inside = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  testing::RasterComparison total;
  for (int i = 0; i < views; ++i) {
    const Vec3 pad = (b.max - b.min) * 0.1;
    const Vec3 eye{inside(b.min.x - pad.x, b.max.x + pad.x), inside(b.min.y - pad.y, b.max.y + pad.y),
                   inside(b.min.z - pad.z, b.max.z + pad.z)};
    const Vec3 target{inside(b.min.x, b.max.x), inside(b.min.y, b.max.y), inside(b.min.z, b.max.z)};
    if (length(target - eye) < 1e-6) continue;
    const Camera camera = Camera::lookingAt(eye, target, size);
    const testing::RasterComparison r = compareDrawOrder(tree, drawOrder(tree, eye), camera);
    total.pixelsCovered += r.pixelsCovered;
    total.mismatches += r.mismatches;
    total.depthTies += r.depthTies;
    total.edgeTies += r.edgeTies;
  }
  return total;
}

void expectValidOrders(const Tree& tree, int views, uint32_t seed) {
  const testing::RasterComparison r = checkRandomViews(tree, views, seed);
  EXPECT_GT(r.pixelsCovered, 0u);
  EXPECT_EQ(r.mismatches, 0u) << "painter's order disagrees with the depth buffer";
  // Ties are pixels on shared edges or coplanar overlaps: a small share of what is covered.
  EXPECT_LT(r.depthTies + r.edgeTies, r.pixelsCovered / 20 + 10);
}

TEST(drawOrder, validForEveryBundledMap) {
  for (const std::string& path : testing::bundledObjMaps()) {
    SCOPED_TRACE(path);
    expectValidOrders(testing::compileFile(path), 24, 7);
  }
}

TEST(drawOrder, validForTheQuakeLevels) {
  const std::vector<std::string> maps = testing::quakeMaps();
  if (maps.empty()) GTEST_SKIP() << "no Quake levels at " << GBSP_QUAKE_MAPS;
  for (const std::string& path : maps) {
    SCOPED_TRACE(path);
    expectValidOrders(testing::compileFile(path), 12, 11);
  }
}

// Intersecting random triangles: the tree must split them so that an order exists.
TEST(drawOrder, validForRandomIntersectingTriangles) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> coordinate(-10.0, 10.0);
    Map map;
    map.sourceFile = "random";
    for (int b = 0; b < 12; ++b) {
      Brush brush;
      brush.name = "tri" + std::to_string(b);
      Face face;
      for (int k = 0; k < 3; ++k)
        face.vertices.push_back(Vertex{{coordinate(rng), coordinate(rng), coordinate(rng)}, {}, {}});
      brush.faces.push_back(face);
      map.brushes.push_back(brush);
    }
    Diagnostics diagnostics;
    const Tree tree = compileMap(map, unmergedOptions(), diagnostics).world().tree;
    expectValidOrders(tree, 6, seed);
  }
}

TEST(buildTree, everyNodePlaneIsThePlaneOfOneOfItsPolygons) {
  const Tree tree = testing::compileFile(testing::sourcePath("maps/hall.obj"));
  for (uint32_t n = 0; n < tree.nodes.size(); ++n) {
    const Node& node = tree.nodes[n];
    ASSERT_GT(node.sameCount, 0u) << "node " << n << " stores no polygon facing its plane";
    for (uint32_t f = node.firstFragment; f < node.firstFragment + node.sameCount; ++f) {
      EXPECT_EQ(tree.sourcePolygons[tree.fragments[f].sourcePolygon].plane >> 1, node.plane >> 1);
    }
  }
}

TEST(buildTree, deepConvexChainDoesNotOverflowTheStack) {
  // A prism with many sides: every face sees all others behind it, a chain of depth N.
  Map map;
  map.sourceFile = "prism";
  Brush brush;
  brush.name = "prism";
  const int sides = 3000;
  for (int i = 0; i < sides; ++i) {
    const double a0 = 2 * M_PI * i / sides, a1 = 2 * M_PI * (i + 1) / sides;
    Face face;
    face.vertices = {Vertex{{std::cos(a0) * 1000, std::sin(a0) * 1000, 0}, {}, {}},
                     Vertex{{std::cos(a1) * 1000, std::sin(a1) * 1000, 0}, {}, {}},
                     Vertex{{std::cos(a1) * 1000, std::sin(a1) * 1000, 10}, {}, {}},
                     Vertex{{std::cos(a0) * 1000, std::sin(a0) * 1000, 10}, {}, {}}};
    brush.faces.push_back(face);
  }
  map.brushes.push_back(brush);
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  FirstPolygonChooser first;
  options.chooserObject = &first;
  const CompileOutput result = compileMap(map, options, diagnostics);
  EXPECT_EQ(result.world().tree.fragments.size(), size_t(sides));
  EXPECT_EQ(result.world().build.maxDepth, uint32_t(sides - 1));
  EXPECT_EQ(drawOrder(result.world().tree, Vec3{0, 0, 5}).size(), size_t(sides));
}

}  // namespace
}  // namespace gbsp
