// Quake brush classes and keys as qbsp's users check them (docs/quake-map.md, "Contents"):
// compile a small feature map of tests/maps/ and ask what qbsp's own tests ask: the contents
// at a point, whether a trace passes, whether a face is drawn at a point, whether two places
// see each other, whether the level seals. Each answer is what the class is documented to do.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/verify.h"
#include "gbsp/verify/vis_check.h"
#include "gbsp/vis/areas.h"
#include "unit/test_maps.h"

namespace gbsp {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

CompileOutput compileFeatureMap(const std::string& name, CompileOptions options = {}) {
  Diagnostics diagnostics;
  options.verify = true;
  const std::string path = testing::sourcePath("tests/maps/" + name);
  return compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
}

// Whether `point` lies on the convex fragment `f` (within 0.01), which faces `facing`.
bool fragmentHolds(const Tree& tree, const Fragment& f, const Vec3& facing, const Vec3& point) {
  if (f.vertexCount < 3) return false;
  const Vec3& a = tree.vertices[f.firstVertex];
  if (std::abs(dot(facing, point - a)) > 0.01) return false;
  for (uint32_t k = 0; k < f.vertexCount; ++k) {
    const Vec3& p = tree.vertices[f.firstVertex + k];
    const Vec3& q = tree.vertices[f.firstVertex + (k + 1) % f.vertexCount];
    if (dot(cross(q - p, point - p), facing) < -0.01 * length(q - p))
      return false;  // counter-clockwise seen from facing
  }
  return true;
}

// The contents of the brush whose face is drawn at `point` facing `facing` (an axis), if any.
std::optional<Contents> drawnAt(const Tree& tree, const Vec3& point, const Vec3& facing) {
  for (const Node& node : tree.nodes) {
    const Vec3 normal = tree.planes[node.plane].normal;
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      const Vec3 side = k < node.sameCount ? normal : -normal;
      if (dot(side, facing) < 0.999) continue;
      const Fragment& f = tree.fragments[node.firstFragment + k];
      if (!fragmentHolds(tree, f, facing, point)) continue;
      return static_cast<Contents>(tree.brushes[tree.sourcePolygons[f.sourcePolygon].brush].contents);
    }
  }
  return std::nullopt;
}

Contents contentsAt(const CompileOutput& out, const Vec3& point) {
  return static_cast<Contents>(pointContents(out.world().tree, point).contents);
}

const Vec3 kUp{0, 0, 1}, kEast{1, 0, 0}, kWest{-1, 0, 0}, kNorth{0, 1, 0};

void expectSealedAndVerified(const CompileOutput& out) {
  ASSERT_TRUE(out.world().seal.checked);
  EXPECT_FALSE(out.world().seal.leak.leaked);
  for (const Model& model : out.models) {
    ASSERT_TRUE(model.verify.has_value());
    EXPECT_EQ(model.verify->totalViolations, 0u);
  }
}

// tests/maps/detail_variants.map (its header says where each brush is).
TEST(detailVariants, illusionaryIsDrawnWithoutCollisionAndClipsNothing) {
  const CompileOutput out = compileFeatureMap("detail_variants.map");
  expectSealedAndVerified(out);
  EXPECT_EQ(contentsAt(out, {48, 48, 32}), Contents::Empty);
  EXPECT_EQ(contentsAt(out, {80, 80, 32}), Contents::Empty);    // where the two overlap
  EXPECT_EQ(contentsAt(out, {208, 112, 16}), Contents::Water);  // the one in the pool
  const TraceResult through = traceLine(out.world().tree, {10, 48, 32}, {150, 100, 32});
  EXPECT_FALSE(through.hit);
  EXPECT_EQ(through.fraction, 1.0);
  // Its faces are drawn, also those inside the other illusionary box and those under water.
  EXPECT_EQ(drawnAt(out.world().tree, {96, 80, 32}, kEast), Contents::DetailIllusionary);
  EXPECT_EQ(drawnAt(out.world().tree, {64, 80, 32}, kWest), Contents::DetailIllusionary);
  EXPECT_EQ(drawnAt(out.world().tree, {48, 48, 64}, kUp), Contents::DetailIllusionary);
  EXPECT_EQ(drawnAt(out.world().tree, {208, 128, 16}, kNorth), Contents::DetailIllusionary);
  // The floor under it is drawn.
  EXPECT_EQ(drawnAt(out.world().tree, {48, 48, 0}, kUp), Contents::Solid);
  EXPECT_EQ(drawnAt(out.world().tree, {80, 80, 0}, kUp), Contents::Solid);
}

TEST(detailVariants, wallIsSolidAndHidesOnlyWhatItCoversWholly) {
  const CompileOutput out = compileFeatureMap("detail_variants.map");
  expectSealedAndVerified(out);
  EXPECT_EQ(contentsAt(out, {332, 48, 32}), Contents::DetailWall);
  const TraceResult hit = traceLine(out.world().tree, {332, 150, 32}, {332, 30, 32});
  EXPECT_TRUE(hit.hit);
  EXPECT_NEAR(hit.hitFraction, (150.0 - 64.0) / 120.0, 1e-9);
  // The south wall's face it stands against is drawn, behind it too: not cut along it.
  EXPECT_EQ(drawnAt(out.world().tree, {332, 0, 32}, kNorth), Contents::Solid);
  EXPECT_EQ(drawnAt(out.world().tree, {350, 0, 48}, kNorth), Contents::Solid);
  // The floor under it, which reaches beyond it, is drawn there too.
  EXPECT_EQ(drawnAt(out.world().tree, {350, 40, 0}, kUp), Contents::Solid);
  // The small world box it covers wholly is hidden.
  EXPECT_EQ(drawnAt(out.world().tree, {328, 24, 16}, kUp), std::nullopt);
  EXPECT_EQ(drawnAt(out.world().tree, {336, 24, 8}, kEast), std::nullopt);
  // Its own faces are drawn where they face the room.
  EXPECT_EQ(drawnAt(out.world().tree, {332, 64, 32}, kNorth), Contents::DetailWall);
}

TEST(detailVariants, fenceIsSolidHidesNothingAndLetsVisThrough) {
  const CompileOutput out = compileFeatureMap("detail_variants.map");
  expectSealedAndVerified(out);
  EXPECT_EQ(contentsAt(out, {488, 128, 48}), Contents::DetailFence);
  EXPECT_TRUE(traceLine(out.world().tree, {470, 128, 48}, {510, 128, 48}).hit);
  // The doorway's jamb, wholly inside the fence, is still drawn.
  EXPECT_EQ(drawnAt(out.world().tree, {488, 96, 48}, kNorth), Contents::Solid);
  EXPECT_EQ(drawnAt(out.world().tree, {488, 128, 0}, kUp), Contents::Solid);
  // The rooms on either side see each other through it.
  const Visibility& vis = out.world().visibility;
  const uint32_t west = pointContents(out.world().tree, {300, 200, 64}).leaf;
  const uint32_t east = pointContents(out.world().tree, {600, 128, 64}).leaf;
  ASSERT_TRUE(vis.hasRow(west) && vis.hasRow(east));
  EXPECT_NE(vis.cluster(west), vis.cluster(east));
  EXPECT_TRUE(vis.visible(west, east));
}

TEST(detailVariants, plainDetailInTheirPlaceIsOpaqueAndCollides) {
  // The same map with every variant read as plain func_detail: the differences above are the
  // variants' (the doorway blocks vis, the jamb and the floor under the boxes are hidden).
  Diagnostics diagnostics;
  Map map = readMapFile(testing::sourcePath("tests/maps/detail_variants.map"), InputOptions{}, diagnostics);
  for (Brush& brush : map.brushes) {
    const Contents c = static_cast<Contents>(brush.contents);
    if (c == Contents::DetailIllusionary || c == Contents::DetailWall || c == Contents::DetailFence)
      brush.contents = uint32_t(Contents::Detail);
  }
  const CompileOutput out = compileMap(std::move(map), CompileOptions{}, diagnostics);
  EXPECT_EQ(contentsAt(out, {48, 48, 32}), Contents::Detail);
  EXPECT_EQ(drawnAt(out.world().tree, {96, 80, 32}, kEast), std::nullopt);
  EXPECT_EQ(drawnAt(out.world().tree, {48, 48, 0}, kUp), std::nullopt);
  EXPECT_EQ(drawnAt(out.world().tree, {332, 0, 32}, kNorth), std::nullopt);
  EXPECT_EQ(drawnAt(out.world().tree, {488, 96, 48}, kNorth), std::nullopt);
  const Visibility& vis = out.world().visibility;
  EXPECT_FALSE(vis.visible(pointContents(out.world().tree, {300, 200, 64}).leaf,
                           pointContents(out.world().tree, {600, 128, 64}).leaf));
}

// tests/maps/quake2_contents.map (its header says which box has which flags).
TEST(quake2Contents, theStrongestContentBitDecidesAndTheOthersAreKept) {
  const CompileOutput out = compileFeatureMap("quake2_contents.map");
  expectSealedAndVerified(out);
  EXPECT_EQ(contentsAt(out, {64, 128, 16}), Contents::Lava);          // lava + player clip
  EXPECT_EQ(contentsAt(out, {160, 128, 16}), Contents::Lava);         // lava + water
  EXPECT_EQ(contentsAt(out, {256, 128, 16}), Contents::DetailFence);  // CONTENTS_WINDOW
  EXPECT_EQ(contentsAt(out, {352, 128, 16}), Contents::DetailFence);  // solid with SURF_TRANS33
  EXPECT_EQ(contentsAt(out, {448, 128, 16}), Contents::Mist);
  EXPECT_EQ(contentsAt(out, {544, 128, 16}), Contents::Solid);  // an unknown bit decides nothing
  EXPECT_EQ(contentsAt(out, {640, 128, 16}), Contents::Water);  // SURF_TRANS66 on a liquid: still water
  // Mist is drawn and not solid; a window is solid and hides nothing (the floor under it is drawn).
  EXPECT_FALSE(traceLine(out.world().tree, {448, 40, 16}, {448, 200, 16}).hit);
  EXPECT_TRUE(traceLine(out.world().tree, {256, 40, 16}, {256, 200, 16}).hit);
  EXPECT_EQ(drawnAt(out.world().tree, {448, 160, 16}, kNorth), Contents::Mist);
  EXPECT_EQ(drawnAt(out.world().tree, {256, 128, 0}, kUp), Contents::Solid);
  EXPECT_EQ(drawnAt(out.world().tree, {256, 160, 16}, kNorth), Contents::DetailFence);
  // The bits as written are kept on the brush, the ones that decided nothing too.
  Diagnostics diagnostics;
  const Map map = readMapFile(testing::sourcePath("tests/maps/quake2_contents.map"), InputOptions{}, diagnostics);
  std::vector<uint32_t> bits;
  for (const Brush& brush : map.brushes) bits.push_back(brush.quake2Contents);
  EXPECT_NE(std::find(bits.begin(), bits.end(), kQuake2ContentsLava | kQuake2ContentsPlayerClip), bits.end());
  EXPECT_NE(std::find(bits.begin(), bits.end(), kQuake2ContentsLava | kQuake2ContentsWater), bits.end());
  EXPECT_NE(std::find(bits.begin(), bits.end(), kQuake2ContentsSolid | 0x80000u), bits.end());
}

TEST(quake2Contents, theStrongestBitWinsAndATranslucentSolidIsAWindow) {
  std::vector<FaceContentsSource> face(1);
  face[0].hasQuake2Flags = true;
  auto kind = [&](uint32_t contentFlags, uint32_t surfaceFlags) {
    face[0].contentFlags = contentFlags;
    face[0].surfaceFlags = surfaceFlags;
    return decideContents(face, "worldspawn");
  };
  EXPECT_EQ(kind(kQuake2ContentsLava | kQuake2ContentsPlayerClip, 0), Contents::Lava);
  EXPECT_EQ(kind(kQuake2ContentsSlime | kQuake2ContentsWater, 0), Contents::Slime);
  EXPECT_EQ(kind(kQuake2ContentsWindow, 0), Contents::DetailFence);
  EXPECT_EQ(kind(kQuake2ContentsSolid, kQuake2SurfaceTrans66), Contents::DetailFence);
  EXPECT_EQ(kind(kQuake2ContentsSolid, kQuake2SurfaceAlphaTest), Contents::DetailFence);
  EXPECT_EQ(kind(kQuake2ContentsSolid | kQuake2ContentsDetail, 0), Contents::Detail);
  EXPECT_EQ(kind(kQuake2ContentsMist, kQuake2SurfaceTrans33), Contents::Mist);
  EXPECT_EQ(kind(kQuake2ContentsPlayerClip, 0), Contents::Clip);
  EXPECT_EQ(kind(kQuake2ContentsOrigin | kQuake2ContentsLava, 0), Contents::Origin);
  EXPECT_EQ(kind(0x80000u, 0), Contents::Solid);  // no bit the rule knows: the texture name decides
}

// tests/maps/halflife_liquids.map.
TEST(halfLifeLiquids, bangTexturesAreLiquidsAndCurrentsKeepTheirDirection) {
  const CompileOutput out = compileFeatureMap("halflife_liquids.map");
  expectSealedAndVerified(out);
  EXPECT_EQ(contentsAt(out, {96, 128, 24}), Contents::Water);
  EXPECT_EQ(contentsAt(out, {288, 128, 24}), Contents::Water);  // !cur_90
  EXPECT_EQ(contentsAt(out, {432, 128, 24}), Contents::Slime);
  EXPECT_EQ(contentsAt(out, {192, 128, 24}), Contents::Empty);
  // The current's direction is read from the material the file keeps for the surface.
  const Tree& tree = out.world().tree;
  std::optional<Contents> surface = drawnAt(tree, {288, 128, 48}, kUp);
  EXPECT_EQ(surface, Contents::Water);
  std::optional<std::array<int, 3>> current;
  for (const Fragment& f : tree.fragments) {
    const SourcePolygon& s = tree.sourcePolygons[f.sourcePolygon];
    if (fragmentHolds(tree, f, kUp, {288, 128, 48}) && s.material < tree.materials.size())
      current = waterCurrent(tree.materials[s.material]);
  }
  EXPECT_EQ(current, (std::array<int, 3>{0, 1, 0}));
  EXPECT_EQ(waterCurrent("!cur_0"), (std::array<int, 3>{1, 0, 0}));
  EXPECT_EQ(waterCurrent("!CUR_270"), (std::array<int, 3>{0, -1, 0}));
  EXPECT_EQ(waterCurrent("valve/!cur_dwn"), (std::array<int, 3>{0, 0, -1}));
  EXPECT_EQ(waterCurrent("!cur_up"), (std::array<int, 3>{0, 0, 1}));
  EXPECT_EQ(waterCurrent("!waterblue"), std::nullopt);
  EXPECT_EQ(waterCurrent("*cur_90"), std::nullopt);
}

// tests/maps/special_entities.map (its header says where each entity is).
const Model* modelOf(const CompileOutput& out, const std::string& classname, uint32_t nth = 0) {
  for (const Model& model : out.models) {
    if (model.classname == classname && nth-- == 0) return &model;
  }
  return nullptr;
}

TEST(specialEntities, aQuake1FuncWallOfWaterIsSolidUnlessBmodelContents) {
  const CompileOutput out = compileFeatureMap("special_entities.map");
  expectSealedAndVerified(out);
  const Model* wall = modelOf(out, "func_wall");
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(pointContents(wall->tree, {64, 64, 32}).contents, uint32_t(Contents::Solid));
  EXPECT_TRUE(traceLine(wall->tree, {0, 64, 32}, {128, 64, 32}).hit);
  EXPECT_EQ(drawnAt(wall->tree, {96, 64, 32}, kEast), Contents::Solid);  // drawn, from outside only
  CompileOptions options;
  options.bmodelContents = true;
  const CompileOutput kept = compileFeatureMap("special_entities.map", options);
  const Model* water = modelOf(kept, "func_wall");
  ASSERT_NE(water, nullptr);
  EXPECT_EQ(pointContents(water->tree, {64, 64, 32}).contents, uint32_t(Contents::Water));
  EXPECT_FALSE(traceLine(water->tree, {0, 64, 32}, {128, 64, 32}).hit);
}

TEST(specialEntities, hullsWithoutThePointHullIsNotDrawnButCollides) {
  const CompileOutput out = compileFeatureMap("special_entities.map");
  const Model* hidden = modelOf(out, "func_wall", 1);
  const Model* drawn = modelOf(out, "func_wall", 2);
  ASSERT_NE(hidden, nullptr);
  ASSERT_NE(drawn, nullptr);
  EXPECT_TRUE(hidden->tree.fragments.empty());
  EXPECT_EQ(pointContents(hidden->tree, {192, 64, 32}).contents, uint32_t(Contents::Clip));
  EXPECT_TRUE(traceLine(hidden->tree, {128, 64, 32}, {256, 64, 32}).hit);
  EXPECT_EQ(drawnAt(drawn->tree, {352, 64, 32}, kEast), Contents::Solid);
  EXPECT_EQ(pointContents(drawn->tree, {320, 64, 32}).contents, uint32_t(Contents::Solid));
}

TEST(specialEntities, rotateObjectIsBuiltAroundItsInfoRotate) {
  const CompileOutput out = compileFeatureMap("special_entities.map");
  const Model* rotating = modelOf(out, "rotate_object");
  ASSERT_NE(rotating, nullptr);
  EXPECT_EQ(rotating->origin, (Vec3{416, 192, 48}));
  // Its brush is stored around that origin: the centre of the box is the model's (0, 0, 0).
  EXPECT_EQ(pointContents(rotating->tree, {0, 0, 0}).contents, uint32_t(Contents::Solid));
  EXPECT_EQ(pointContents(rotating->tree, {416, 192, 48}).contents, uint32_t(Contents::Empty));
  EXPECT_EQ(drawnAt(rotating->tree, {32, 0, 0}, kEast), Contents::Solid);
  // Without a target naming an entity with an origin it stays where its brushes are, with a warning.
  std::string text = readText(testing::sourcePath("tests/maps/special_entities.map"));
  text.replace(text.find("\"target\" \"pivot\""), 16, "\"target\" \"nobody\"");
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(text, "special.map", diagnostics);
  ASSERT_EQ(diagnostics.list().size(), 1u);
  EXPECT_NE(diagnostics.list()[0].message.find("info_rotate"), std::string::npos);
  for (const MapEntity& entity : map.entities) {
    if (entity.find("classname") && *entity.find("classname") == "rotate_object") EXPECT_FALSE(entity.origin);
  }
}

// tests/maps/visblocker.map: the doorway between the two rooms is a visblocker.
TEST(specialEntities, illusionaryVisblockerIsWalkedThroughButBlocksVis) {
  const CompileOutput out = compileFeatureMap("visblocker.map");
  expectSealedAndVerified(out);
  ASSERT_EQ(out.models.size(), 1u);  // it merges into the world
  EXPECT_EQ(contentsAt(out, {488, 128, 48}), Contents::IllusionaryVisblocker);
  EXPECT_FALSE(traceLine(out.world().tree, {400, 128, 48}, {560, 128, 48}).hit);
  // Its faces and the doorway's jambs are drawn.
  EXPECT_EQ(drawnAt(out.world().tree, {480, 128, 48}, kWest), Contents::IllusionaryVisblocker);
  EXPECT_EQ(drawnAt(out.world().tree, {488, 96, 48}, kNorth), Contents::Solid);
  const Visibility& vis = out.world().visibility;
  const uint32_t west = pointContents(out.world().tree, {300, 200, 64}).leaf;
  const uint32_t east = pointContents(out.world().tree, {600, 128, 64}).leaf;
  ASSERT_TRUE(vis.hasRow(west) && vis.hasRow(east));
  EXPECT_FALSE(vis.visible(west, east));
  // An empty doorway lets them see each other.
  Diagnostics diagnostics;
  Map map = readMapFile(testing::sourcePath("tests/maps/visblocker.map"), InputOptions{}, diagnostics);
  std::erase_if(map.brushes, [](const Brush& b) { return b.contents == uint32_t(Contents::IllusionaryVisblocker); });
  const CompileOutput open = compileMap(std::move(map), CompileOptions{}, diagnostics);
  EXPECT_TRUE(open.world().visibility.visible(pointContents(open.world().tree, {300, 200, 64}).leaf,
                                              pointContents(open.world().tree, {600, 128, 64}).leaf));
}

TEST(specialEntities, theOraclesSightStopsAtAVisblockerSoOnlyAPvsThatSeesThroughItPasses) {
  const CompileOutput out = compileFeatureMap("visblocker.map");
  const Tree& tree = out.world().tree;
  const Visibility& vis = out.world().visibility;
  ASSERT_FALSE(vis.empty());
  // The oracle's sight (kSightMask) stops in the visblocker's leaves: the PVS, which hides the
  // rooms from each other there, passes, and some pairs are blocked only by the visblocker.
  verify_vis::Output kept;
  verify_vis::checkVisibility(tree, vis, 4000, 7, kept);
  ASSERT_TRUE(kept.ran);
  EXPECT_EQ(kept.pairs.violations, 0u);
  verify_vis::Output traced;  // sight as a trace sees it (collision only): through the visblocker
  verify_vis::checkVisibility(tree, vis, 4000, 7, traced, kTraceSolidMask);
  ASSERT_TRUE(traced.ran);
  EXPECT_GT(traced.pairs.violations, 0u);  // the pairs across the doorway, which this PVS hides
  EXPECT_GT(kept.pairsBlocked, traced.pairsBlocked);
  // And a PVS that ignores the visblocker (its doorway open) is what sight through it demands.
  Diagnostics diagnostics;
  Map map = readMapFile(testing::sourcePath("tests/maps/visblocker.map"), InputOptions{}, diagnostics);
  for (Brush& b : map.brushes) {
    if (b.contents == uint32_t(Contents::IllusionaryVisblocker)) b.contents = uint32_t(Contents::DetailIllusionary);
  }
  const CompileOutput open = compileMap(std::move(map), CompileOptions{}, diagnostics);
  verify_vis::Output through;
  verify_vis::checkVisibility(open.world().tree, open.world().visibility, 4000, 7, through, kTraceSolidMask);
  EXPECT_EQ(through.pairs.violations, 0u);
}

// maps/areaportal.map: two rooms, a func_areaportal (and a func_door) in the doorway.
uint32_t areaAt(const CompileOutput& out, const Vec3& point) {
  return out.world().areas.areaOfLeaf(pointContents(out.world().tree, point).leaf);
}

TEST(areas, anAreaportalInADoorwaySplitsTwoRoomsIntoTwoAreasItJoins) {
  const CompileOutput out = compileFeatureMap("../../maps/areaportal.map");
  expectSealedAndVerified(out);
  ASSERT_EQ(out.models.size(), 2u);  // the world (with the areaportal) and the door
  const Areas& areas = out.world().areas;
  EXPECT_EQ(areas.count, 2u);
  const uint32_t west = areaAt(out, {128, 128, 64}), east = areaAt(out, {448, 128, 64});
  EXPECT_NE(west, kNoArea);
  EXPECT_NE(east, kNoArea);
  EXPECT_NE(west, east);
  EXPECT_EQ(areaAt(out, {40, 40, 120}), west);  // a corner of the same room
  EXPECT_EQ(contentsAt(out, {288, 128, 48}), Contents::AreaPortal);
  EXPECT_EQ(areaAt(out, {288, 128, 48}), kNoArea);
  EXPECT_FALSE(traceLine(out.world().tree, {128, 128, 48}, {448, 128, 48}).hit);  // the world's doorway is open
  ASSERT_EQ(areas.portals.size(), 1u);
  EXPECT_EQ(areas.portals[0], (std::array<uint32_t, 2>{std::min(west, east), std::max(west, east)}));
  // The entity keeps its place in the lump with "style" "1", its portal number.
  bool styled = false;
  for (const entity::Entity& e : out.entities.entities) {
    if (e.classname != "func_areaportal") continue;
    for (const auto& [key, value] : e.keys) styled = styled || (key == "style" && value == "1");
  }
  EXPECT_TRUE(styled);
  // The areas lump and the brush content bits lump read back as compiled.
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(out.world().tree, out.lumps), file).ok);
  EXPECT_EQ(file.areas, areas);
  ASSERT_EQ(file.brushQuake2Contents.size(), file.tree.brushes.size());
  EXPECT_EQ(quake2ContentsAt(file.tree, {288, 128, 48}, file.tree.epsilon), kQuake2ContentsAreaPortal);
}

TEST(areas, withoutTheAreaportalTheRoomsAreOneArea) {
  Diagnostics diagnostics;
  Map map = readMapFile(testing::sourcePath("maps/areaportal.map"), InputOptions{}, diagnostics);
  std::erase_if(map.brushes, [](const Brush& b) { return b.contents == uint32_t(Contents::AreaPortal); });
  CompileOptions options;
  options.verify = true;
  const CompileOutput out = compileMap(std::move(map), options, diagnostics);
  expectSealedAndVerified(out);
  EXPECT_EQ(out.world().areas.count, 1u);
  EXPECT_EQ(areaAt(out, {128, 128, 64}), 1u);
  EXPECT_EQ(areaAt(out, {448, 128, 64}), 1u);
  ASSERT_EQ(out.world().areas.portals.size(), 1u);  // the entity is still numbered, but joins nothing
  EXPECT_EQ(out.world().areas.portals[0], (std::array<uint32_t, 2>{kNoArea, kNoArea}));
}

TEST(areas, aQuake1LevelWithoutAreaportalsHasNoAreas) {
  const CompileOutput out = compileFeatureMap("visblocker.map");
  EXPECT_TRUE(out.world().areas.empty());
  for (const ExtraLump& lump : out.lumps) {
    EXPECT_NE(lump.type, uint32_t(LumpType::Areas));
    EXPECT_NE(lump.type, uint32_t(LumpType::BrushQuake2Contents));
  }
}

TEST(areas, anAreaportalTouchingThreeAreasOrOneIsWarnedAtItsEntity) {
  Diagnostics diagnostics;
  const std::string path = testing::sourcePath("tests/maps/areaportal_faults.map");
  CompileOptions options;
  options.verify = true;
  const CompileOutput out = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  expectSealedAndVerified(out);
  const Areas& areas = out.world().areas;
  EXPECT_EQ(areas.count, 3u);
  ASSERT_EQ(areas.portals.size(), 2u);
  EXPECT_EQ(areas.portals[0], (std::array<uint32_t, 2>{1, 2}));  // the first two of 1, 2, 3
  const uint32_t eastRoom = areaAt(out, {700, 200, 64});
  EXPECT_EQ(areas.portals[1], (std::array<uint32_t, 2>{eastRoom, kNoArea}));
  const Diagnostic* many = nullptr;
  const Diagnostic* one = nullptr;
  const Diagnostic* brushes = nullptr;
  for (const Diagnostic& d : diagnostics.list()) {
    if (d.message.find("areaportal 1 (func_areaportal) touches more than two areas (1, 2, 3)") == 0) many = &d;
    if (d.message.find("areaportal 2 (func_areaportal) touches only area " + std::to_string(eastRoom)) == 0) one = &d;
    if (d.message.find("func_areaportal has 2 brushes") == 0) brushes = &d;
  }
  ASSERT_NE(many, nullptr);
  ASSERT_NE(one, nullptr);
  ASSERT_NE(brushes, nullptr);
  EXPECT_EQ(many->file, path);
  EXPECT_EQ(one->file, path);
  const std::string text = readText(path);
  auto lineOf = [&](size_t nth) {  // the line of the nth func_areaportal's "{"
    size_t at = 0;
    for (size_t k = 0; k <= nth; ++k) at = text.find("\"func_areaportal\"", at + 1);
    return uint32_t(std::count(text.begin(), text.begin() + long(at), '\n'));  // the line above it
  };
  EXPECT_EQ(many->line, lineOf(0));
  EXPECT_EQ(one->line, lineOf(1));
  EXPECT_EQ(many->place, "entity 1");
  EXPECT_EQ(one->place, "entity 2");
}

TEST(quake2Contents, rawContentBitsAreStoredPerBrushAndReadBackAtAPoint) {
  const CompileOutput out = compileFeatureMap("quake2_contents.map");
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(out.world().tree, out.lumps), file).ok);
  ASSERT_EQ(file.brushQuake2Contents.size(), file.tree.brushes.size());
  for (size_t b = 0; b < file.tree.brushes.size(); ++b)
    EXPECT_EQ(file.tree.brushes[b].quake2Contents, out.world().tree.brushes[b].quake2Contents);
  // x 512: solid with an unknown bit (1 | 0x80000); x 32: lava + player clip.
  EXPECT_EQ(quake2ContentsAt(file.tree, {544, 128, 16}, file.tree.epsilon), 0x80001u);
  EXPECT_EQ(quake2ContentsAt(file.tree, {64, 128, 16}, file.tree.epsilon), 0x10008u);
  EXPECT_EQ(quake2ContentsAt(file.tree, {300, 40, 64}, file.tree.epsilon), 0u);  // open air
  // A Quake 2 level gets its areas: one sealed room, one area.
  EXPECT_EQ(file.areas.count, 1u);
}

}  // namespace
}  // namespace gbsp
