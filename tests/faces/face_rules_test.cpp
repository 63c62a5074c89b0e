// Which faces are drawn where brushes meet (lib/gbsp/space/fill.h, docs/quake-map.md "Which
// faces are drawn"): each test compiles a small map of tests/maps/ (or a variant of it with one
// key changed) with the oracle and asks what a Quake mapper asks: which face is drawn at this
// point, with which texture, from which side; the contents at a point; whether the level seals.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"

namespace gbsp {
namespace {

const std::string kSource = GBSP_SOURCE_DIR;

std::string readText(const std::string& name) {
  std::ifstream in(kSource + "/tests/maps/" + name, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// `text` with the first line that is `from` replaced by `to` (the maps' comments quote keys too).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t line = text.find("\n" + from + "\n");
  const size_t at = line == std::string::npos ? line : line + 1;
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

CompileOutput compileText(const std::string& text) {
  Diagnostics diagnostics;
  CompileOptions options;
  options.verify = true;
  CompileOutput out = compileMap(parseQuakeMap(text, "faces.map", diagnostics), options, diagnostics);
  EXPECT_EQ(diagnostics.warningCount(), 0u);
  EXPECT_TRUE(out.verified()) << "the oracle found violations";
  return out;
}

// A face drawn (or hidden) at a point: its texture, the way it faces, whether it is drawn from
// both sides.
struct FaceAt {
  std::string material;
  Vec3 facing;
  bool bothSides = false;
};

bool contains(const Tree& tree, const Fragment& fragment, const Vec3& normal, const Vec3& p) {
  const Plane& plane = tree.planes[tree.nodes[fragment.node].plane];
  if (std::abs(plane.signedDistance(p)) > 1e-6) return false;
  int sign = 0;
  for (uint32_t k = 0; k < fragment.vertexCount; ++k) {
    const Vec3 a = tree.vertices[fragment.firstVertex + k];
    const Vec3 b = tree.vertices[fragment.firstVertex + (k + 1) % fragment.vertexCount];
    const double side = dot(cross(b - a, p - a), normal);
    if (std::abs(side) < 1e-9) continue;
    const int s = side > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

FaceAt faceOf(const Tree& tree, const Fragment& fragment, const Vec3& facing) {
  const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
  return {tree.materials.at(source.material), facing, (source.attributes & kDrawnBothSides) != 0};
}

std::vector<FaceAt> drawnAt(const Tree& tree, const Vec3& p) {
  std::vector<FaceAt> faces;
  for (const Node& node : tree.nodes) {
    const Vec3 normal = tree.planes[node.plane].normal;
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      const Fragment& fragment = tree.fragments[node.firstFragment + k];
      const Vec3 facing = k < node.sameCount ? normal : -normal;
      if (contains(tree, fragment, normal, p)) faces.push_back(faceOf(tree, fragment, facing));
    }
  }
  return faces;
}

std::string describe(const std::vector<FaceAt>& faces) {
  std::string text;
  for (const FaceAt& face : faces) {
    text += face.material + " facing (" + std::to_string(face.facing.x) + " " + std::to_string(face.facing.y) + " " +
            std::to_string(face.facing.z) + ")" + (face.bothSides ? " both sides" : "") + "; ";
  }
  return text;
}

std::vector<FaceAt> hiddenAt(const Tree& tree, const Vec3& p) {
  std::vector<FaceAt> faces;
  for (const HiddenFragment& hidden : tree.hiddenFragments) {
    const Vec3 normal = tree.planes[tree.nodes[hidden.fragment.node].plane].normal;
    if (contains(tree, hidden.fragment, normal, p))
      faces.push_back(faceOf(tree, hidden.fragment, hidden.opposite ? -normal : normal));
  }
  return faces;
}

Contents contentsAt(const Tree& tree, const Vec3& p) { return static_cast<Contents>(pointContents(tree, p).contents); }

bool sealed(const CompileOutput& out) { return out.world().seal.checked && !out.world().seal.leak.leaked; }

TEST(faceRules, touchingWaterBrushesDrawNoFaceBetweenThem) {
  const CompileOutput out = compileText(readText("liquid_csg.map"));
  const Tree& world = out.world().tree;
  EXPECT_TRUE(sealed(out));
  EXPECT_EQ(contentsAt(world, {-64, 0, 32}), Contents::Water);
  EXPECT_EQ(contentsAt(world, {64, 0, 32}), Contents::Water);
  // x = 0: *water_a's +x face and *water_b's -x face, both hidden.
  EXPECT_TRUE(drawnAt(world, {0, 0, 32}).empty());
  const std::vector<FaceAt> hidden = hiddenAt(world, {0, 0, 32});
  ASSERT_EQ(hidden.size(), 2u);
  EXPECT_NE(hidden[0].material, hidden[1].material);
}

TEST(faceRules, whereWaterMeetsLavaOnlyTheLavaFaceIsDrawnFromBothSides) {
  const CompileOutput out = compileText(readText("liquid_csg.map"));
  const Tree& world = out.world().tree;
  EXPECT_EQ(contentsAt(world, {160, 0, 32}), Contents::Lava);
  const std::vector<FaceAt> drawn = drawnAt(world, {128, 0, 32});
  ASSERT_EQ(drawn.size(), 1u);
  EXPECT_EQ(drawn[0].material, "*lava_c");
  EXPECT_EQ(drawn[0].facing.x, -1.0);  // into the water
  EXPECT_TRUE(drawn[0].bothSides);     // so seen from inside the lava too, with the lava's texture
  const std::vector<FaceAt> hidden = hiddenAt(world, {128, 0, 32});
  ASSERT_EQ(hidden.size(), 1u);
  EXPECT_EQ(hidden[0].material, "*water_b");
}

TEST(faceRules, liquidSurfacesAreDrawnFromBothSidesAndWhatIsUnderThemIsDrawn) {
  const CompileOutput out = compileText(readText("liquid_csg.map"));
  const Tree& world = out.world().tree;
  const std::vector<FaceAt> surface = drawnAt(world, {-64, 0, 64});
  ASSERT_EQ(surface.size(), 1u);
  EXPECT_EQ(surface[0].material, "*water_a");
  EXPECT_EQ(surface[0].facing.z, 1.0);
  EXPECT_TRUE(surface[0].bothSides);
  const std::vector<FaceAt> floor = drawnAt(world, {-64, 0, 0});
  ASSERT_EQ(floor.size(), 1u);  // the floor, seen through the water; the water's bottom is buried
  EXPECT_EQ(floor[0].material, "wall");
  EXPECT_FALSE(floor[0].bothSides);
}

TEST(faceRules, noClipFacesKeepsTheFacesWhereItsWaterBrushesMeet) {
  const std::string text = readText("liquid_csg.map");
  const CompileOutput kept = compileText(text);
  const std::vector<FaceAt> drawn = drawnAt(kept.world().tree, {0, 160, 32});
  ASSERT_EQ(drawn.size(), 2u);
  EXPECT_NE(drawn[0].material, drawn[1].material);
  EXPECT_EQ(drawn[0].facing.y, -drawn[1].facing.y);
  const CompileOutput clipped = compileText(replaced(text, "\"_noclipfaces\" \"1\"", "\"_noclipfaces\" \"0\""));
  EXPECT_TRUE(drawnAt(clipped.world().tree, {0, 160, 32}).empty())
      << describe(drawnAt(clipped.world().tree, {0, 160, 32}));
}

TEST(faceRules, noClipFacesKeepsTheFacesWhereABrushModelsBoxesTouch) {
  // tests/maps/buried_door.map: a func_door of two boxes touching at x = 80.
  const std::string text = readText("buried_door.map");
  const CompileOutput clipped = compileText(text);
  ASSERT_EQ(clipped.models.size(), 2u);
  EXPECT_EQ(clipped.models[1].tree.fragments.size(), 10u);
  const CompileOutput kept =
      compileText(replaced(text, "\"classname\" \"func_door\"", "\"classname\" \"func_door\"\n\"_noclipfaces\" \"1\""));
  EXPECT_EQ(kept.models[1].tree.fragments.size(), 12u);
}

TEST(faceRules, theLaterBrushWinsWhereCoplanarFacesOverlap) {
  const CompileOutput out = compileText(readText("brush_order.map"));
  const Tree& world = out.world().tree;
  const std::vector<FaceAt> overlap = drawnAt(world, {0, 0, 32});
  ASSERT_EQ(overlap.size(), 1u);
  EXPECT_EQ(overlap[0].material, "second");
  EXPECT_EQ(hiddenAt(world, {0, 0, 32}).size(), 1u);  // the first's top, covered
  const std::vector<FaceAt> alone = drawnAt(world, {-64, 0, 32});
  ASSERT_EQ(alone.size(), 1u);
  EXPECT_EQ(alone[0].material, "first");
}

TEST(faceRules, chopOrderGivesTheOverlapToTheHigherOrder) {
  const std::string text = readText("brush_order.map");
  const CompileOutput raised = compileText(replaced(text, "\"_chop_order\" \"0\"", "\"_chop_order\" \"1\""));
  const std::vector<FaceAt> overlap = drawnAt(raised.world().tree, {0, 0, 32});
  ASSERT_EQ(overlap.size(), 1u);
  EXPECT_EQ(overlap[0].material, "first") << describe(hiddenAt(raised.world().tree, {0, 0, 32}));
  // The old "_chop" "0" on the later group: it yields (chop order -1).
  const std::string secondGroup = "\"classname\" \"func_group\"\n{";
  const CompileOutput yielded =
      compileText(replaced(text, secondGroup, "\"classname\" \"func_group\"\n\"_chop\" \"0\"\n{"));
  const std::vector<FaceAt> yieldedOverlap = drawnAt(yielded.world().tree, {0, 0, 32});
  ASSERT_EQ(yieldedOverlap.size(), 1u);
  EXPECT_EQ(yieldedOverlap[0].material, "first");
}

TEST(faceRules, theLaterBrushWinsInABrushModel) {
  const CompileOutput out = compileText(readText("brush_order.map"));
  ASSERT_EQ(out.models.size(), 2u);
  const Tree& wall = out.models[1].tree;  // no origin: model and map coordinates agree
  const std::vector<FaceAt> overlap = drawnAt(wall, {0, 128, 32});
  ASSERT_EQ(overlap.size(), 1u);
  EXPECT_EQ(overlap[0].material, "wall_second");
  const CompileOutput raised = compileText(replaced(readText("brush_order.map"), "\"classname\" \"func_wall\"",
                                                    "\"classname\" \"func_wall\"\n\"_chop_order\" \"2\""));
  // One entity: its two brushes share the order, so the later still wins.
  const std::vector<FaceAt> same = drawnAt(raised.models[1].tree, {0, 128, 32});
  ASSERT_EQ(same.size(), 1u);
  EXPECT_EQ(same[0].material, "wall_second");
}

TEST(faceRules, mirrorInsideDrawsAModelsFacesFromBothSides) {
  const CompileOutput out = compileText(readText("mirror_inside.map"));
  ASSERT_EQ(out.models.size(), 3u);
  for (size_t m = 1; m < 3; ++m) {
    const Tree& tree = out.models[m].tree;
    ASSERT_EQ(tree.fragments.size(), 6u);
    for (const Fragment& fragment : tree.fragments) {
      const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
      EXPECT_EQ(tree.materials.at(source.material), m == 1 ? "glass_kept" : "glass_plain");
      EXPECT_EQ((source.attributes & kDrawnBothSides) != 0, m == 1) << "model " << m;
    }
  }
  // The world's walls are drawn from one side.
  for (const SourcePolygon& source : out.world().tree.sourcePolygons)
    EXPECT_EQ(source.attributes & kDrawnBothSides, 0u);
}

}  // namespace
}  // namespace gbsp
