// Submodels (lib/gbsp/compile/models.h, docs/quake-map.md): brush entities become models of their
// own with "model" "*N", built around their origin brush; the models lump round-trips and a
// damaged one is refused with a message; the shared levels compile every model cleanly.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"

namespace gbsp {
namespace {

const std::string kSource = GBSP_SOURCE_DIR;
const std::string kQuakeMaps = GBSP_QUAKE_MAPS;

Map readDoorMap(Diagnostics& diagnostics) {
  return readMapFile(kSource + "/maps/door.map", InputOptions{}, diagnostics);
}

CompileOutput compileDoorMap(bool verify = false, unsigned threads = 0) {
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.verify = verify;
  options.threads = threads;
  CompileOutput out = compileMap(readDoorMap(diagnostics), options, diagnostics);
  EXPECT_EQ(diagnostics.warningCount(), 0u);
  return out;
}

const entity::Entity* findEntity(const entity::EntityLump& lump, const std::string& classname) {
  for (const entity::Entity& e : lump.entities) {
    if (e.classname == classname) return &e;
  }
  return nullptr;
}

std::string keyValue(const entity::Entity& e, const std::string& key) {
  for (const auto& [k, v] : e.keys) {
    if (k == key) return v;
  }
  return "(none)";
}

uint32_t contentsAt(const Tree& tree, const Vec3& p) { return pointContents(tree, p).contents; }

TEST(submodels, doorWithOriginBrushBecomesModelOneBuiltAroundTheBrushCentre) {
  const CompileOutput out = compileDoorMap();
  ASSERT_EQ(out.models.size(), 3u);  // the world, the door, the trigger; func_group and func_detail stay in the world
  EXPECT_EQ(out.models[0].index, 0u);
  EXPECT_EQ(out.models[0].classname, "worldspawn");
  const Model& door = out.models[1];
  EXPECT_EQ(door.index, 1u);
  EXPECT_EQ(door.classname, "func_door");
  // The origin brush spans (64, -8, 88)-(80, 8, 104): its centre.
  EXPECT_EQ(door.origin.x, 72.0);
  EXPECT_EQ(door.origin.y, 0.0);
  EXPECT_EQ(door.origin.z, 96.0);
  // The door's brushes (the door and its origin brush) are the model's, none is the world's.
  ASSERT_EQ(door.tree.brushes.size(), 2u);
  for (const BrushRecord& brush : out.world().tree.brushes) {
    EXPECT_EQ(brush.name.find("func_door"), std::string::npos) << brush.name;
    EXPECT_EQ(brush.name.find("trigger_once"), std::string::npos) << brush.name;
  }
  EXPECT_EQ(out.world().tree.brushes.size(), 8u);  // six walls, the func_group pillar, the func_detail crate
  // The origin brush gives no fragment: the door box's six faces are all the model has.
  EXPECT_EQ(door.tree.fragments.size(), 6u);
  EXPECT_EQ(door.tree.brushes[1].contents, uint32_t(Contents::Origin));
  EXPECT_EQ(door.tree.brushes[1].sourcePolygonCount, 0u);
  // Stored relative to the origin: the door box (64..80, -32..32, 0..96) is at (-8..8, ..., -96..0).
  for (const Vec3& p : door.tree.vertices) {
    EXPECT_GE(p.x, -8.0);
    EXPECT_LE(p.x, 8.0);
    EXPECT_GE(p.z, -96.0);
    EXPECT_LE(p.z, 0.0);
  }

  // The door's entity names its model and has the origin brush's centre as its origin.
  const entity::Entity* entity = findEntity(out.entities, "func_door");
  ASSERT_NE(entity, nullptr);
  EXPECT_EQ(keyValue(*entity, "model"), "*1");
  EXPECT_EQ(keyValue(*entity, "origin"), "72 0 96");
  EXPECT_EQ(keyValue(*entity, "_note"), "kept");
  EXPECT_EQ(entity->origin, (std::array<double, 3>{72.0, 0.0, 96.0}));
  EXPECT_EQ(door.entity, uint32_t(entity - out.entities.entities.data()));
  const entity::Entity* trigger = findEntity(out.entities, "trigger_once");
  ASSERT_NE(trigger, nullptr);
  EXPECT_EQ(keyValue(*trigger, "model"), "*2");
  EXPECT_EQ(keyValue(*findEntity(out.entities, "func_group"), "model"), "(none)");
  EXPECT_EQ(out.entities.entities.size(), 6u);  // the player start, worldspawn and four brush entities

  // Inside the door: solid in model 1 (its own coordinates), empty in the world.
  const Vec3 inDoor{72.0, 0.0, 48.0};
  EXPECT_EQ(contentsAt(door.tree, inDoor - door.origin), uint32_t(Contents::Solid));
  EXPECT_EQ(contentsAt(out.world().tree, inDoor), uint32_t(Contents::Empty));
  // The pillar (func_group) and the crate (func_detail) are the world's.
  EXPECT_EQ(contentsAt(out.world().tree, Vec3{-184.0, -184.0, 64.0}), uint32_t(Contents::Solid));
  EXPECT_EQ(contentsAt(out.world().tree, Vec3{176.0, 176.0, 16.0}), uint32_t(Contents::Detail));
  EXPECT_EQ(contentsAt(door.tree, Vec3{-184.0, -184.0, 64.0} - door.origin), uint32_t(Contents::Empty));
}

// A trigger's faces are never drawn, but they split its model's space: the brush's inside is
// a trigger leaf (the touch volume), the rest empty.
TEST(submodels, triggerModelsBrushIsATriggerLeafAndDrawsNothing) {
  const CompileOutput out = compileDoorMap();
  ASSERT_EQ(out.models.size(), 3u);
  const Model& trigger = out.models[2];
  EXPECT_EQ(trigger.classname, "trigger_once");
  ASSERT_EQ(trigger.tree.brushes.size(), 1u);
  EXPECT_EQ(trigger.tree.brushes[0].contents, uint32_t(Contents::Trigger));
  EXPECT_TRUE(trigger.tree.fragments.empty()) << "nothing of a trigger is drawn";
  EXPECT_EQ(trigger.tree.hiddenFragments.size(), 6u);
  EXPECT_EQ(pointContents(trigger.tree, Vec3{0, 0, 32}).contents, uint32_t(Contents::Trigger));
  EXPECT_EQ(pointContents(trigger.tree, Vec3{0, 0, 80}).contents, uint32_t(Contents::Empty));
  EXPECT_EQ(pointContents(trigger.tree, Vec3{100, 0, 32}).contents, uint32_t(Contents::Empty));
}

// A door of two boxes touching at x = 80 (tests/maps/buried_door.map): its submodel runs the
// fill as the world does, so the two faces on x = 80, each buried in the other box, are
// hidden, its ten outer faces drawn, and the oracle finds no violation in either tree.
TEST(submodels, facesBuriedInsideABrushEntityAreHiddenAndTheOracleAgrees) {
  Diagnostics diagnostics;
  CompileOptions options;  // bspc's defaults: merging, fill, T-junctions
  options.verify = true;
  const CompileOutput out = compileMap(
      readMapFile(kSource + "/tests/maps/buried_door.map", InputOptions{}, diagnostics), options, diagnostics);
  EXPECT_EQ(diagnostics.warningCount(), 0u);
  ASSERT_EQ(out.models.size(), 2u);
  const Model& door = out.models[1];
  EXPECT_EQ(door.classname, "func_door");
  ASSERT_EQ(door.tree.brushes.size(), 2u);
  EXPECT_EQ(door.tree.fragments.size(), 10u);
  ASSERT_EQ(door.tree.hiddenFragments.size(), 2u);
  EXPECT_EQ(door.fill.hiddenFacingOpaque, 2u);
  EXPECT_EQ(door.fill.outsideLeaves, 0u);  // a submodel has no outside
  // Both hidden fragments lie on the plane the boxes share, x = 80 (the door has no origin:
  // its model is in map coordinates).
  for (const HiddenFragment& hidden : door.tree.hiddenFragments) {
    const Fragment& fragment = hidden.fragment;
    for (uint32_t i = 0; i < fragment.vertexCount; ++i) {
      EXPECT_EQ(door.tree.vertices[fragment.firstVertex + i].x, 80.0);
    }
  }
  for (const Model& model : out.models) {
    ASSERT_TRUE(model.verify.has_value()) << model.index;
    EXPECT_EQ(model.verify->totalViolations, 0u) << model.index << "\n" << formatVerifyReport(*model.verify);
  }
  EXPECT_TRUE(out.verified());
}

TEST(submodels, modelsLumpRoundTripsEveryModelTree) {
  const CompileOutput out = compileDoorMap();
  const std::vector<uint8_t> bytes = encodeGbsp(out.world().tree, out.lumps);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  ASSERT_TRUE(status.ok) << status.message;
  ASSERT_EQ(file.models.size() + 1, out.models.size());  // the world is the file's tree
  for (size_t k = 0; k < file.models.size(); ++k) {
    EXPECT_EQ(file.models[k].entity, out.models[k + 1].entity);
    EXPECT_EQ(file.models[k].origin.z, out.models[k + 1].origin.z);
    EXPECT_EQ(encodeGbsp(file.models[k].tree), encodeGbsp(out.models[k + 1].tree)) << "model " << k + 1;
  }
  // Every lump decodes (the entity lump, the models), so the file re-encodes to the same bytes.
  EXPECT_EQ(encodeGbsp(file), bytes);
}

TEST(submodels, everyModelVerifiesAndTheBytesDoNotDependOnThreads) {
  const CompileOutput one = compileDoorMap(true, 1);
  ASSERT_TRUE(one.world().verify.has_value());
  for (const Model& model : one.models) {
    ASSERT_TRUE(model.verify.has_value()) << model.index;
    EXPECT_EQ(model.verify->totalViolations, 0u) << model.index;
  }
  EXPECT_TRUE(one.verified());
  const CompileOutput two = compileDoorMap(false, 2);
  EXPECT_EQ(encodeGbsp(one.world().tree, one.lumps), encodeGbsp(two.world().tree, two.lumps));
}

TEST(submodels, objAndWorldOnlyMapsHaveNoModelsLump) {
  Diagnostics diagnostics;
  const CompileOutput obj =
      compileMap(readMapFile(kSource + "/maps/hall.obj", InputOptions{}, diagnostics), unmergedOptions(), diagnostics);
  EXPECT_EQ(obj.models.size(), 1u);  // the world alone
  for (const ExtraLump& lump : obj.lumps) EXPECT_NE(lump.type, uint32_t(LumpType::Models));
  const std::string text = R"({
"classname" "worldspawn"
{
( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1
( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) a 0 0 0 1 1
( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) a 0 0 0 1 1
( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) a 0 0 0 1 1
( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) a 0 0 0 1 1
( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) a 0 0 0 1 1
}
}
{
"classname" "func_detail_wall"
{
( 100 0 0 ) ( 100 1 0 ) ( 100 0 1 ) a 0 0 0 1 1
( 164 0 0 ) ( 164 0 1 ) ( 164 1 0 ) a 0 0 0 1 1
( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) a 0 0 0 1 1
( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) a 0 0 0 1 1
( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) a 0 0 0 1 1
( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) a 0 0 0 1 1
}
}
)";
  const CompileOutput world = compileMap(parseQuakeMap(text, "w.map", diagnostics), unmergedOptions(), diagnostics);
  EXPECT_EQ(world.models.size(), 1u);
  EXPECT_EQ(world.world().tree.brushes.size(), 2u);
}

TEST(submodels, brushEntityOriginThatIsNotThreeNumbersIsAnErrorNamingTheEntity) {
  const std::string text = R"({
"classname" "worldspawn"
}
{
"classname" "func_wall"
"origin" "1 2"
{
( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1
( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) a 0 0 0 1 1
( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) a 0 0 0 1 1
( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) a 0 0 0 1 1
( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) a 0 0 0 1 1
( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) a 0 0 0 1 1
}
}
)";
  Diagnostics diagnostics;
  Map map = parseQuakeMap(text, "bad_origin.map", diagnostics);
  try {
    takeSubmodels(map);
    FAIL() << "no error";
  } catch (const Error& error) {
    const std::string message = error.diagnostic().format();
    EXPECT_NE(message.find("bad_origin.map"), std::string::npos) << message;
    EXPECT_NE(message.find("entity 1"), std::string::npos) << message;
    EXPECT_NE(message.find("\"1 2\" is not three numbers"), std::string::npos) << message;
  }
}

// ---- a damaged models lump ---------------------------------------------------------

void putU32(std::vector<uint8_t>& bytes, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = uint8_t(v >> (8 * i));
}

// The door map's file with its models lump replaced by `lump` (the encoder writes its checksum).
std::string decodeWithModelsLump(const std::vector<uint8_t>& lump) {
  static const CompileOutput out = compileDoorMap();
  std::vector<ExtraLump> extra;
  for (const ExtraLump& e : out.lumps) {
    if (e.type == uint32_t(LumpType::Models))
      extra.push_back(ExtraLump{e.type, 1, lump});
    else
      extra.push_back(e);
  }
  GbspFile file;
  const DecodeStatus status = decodeGbsp(encodeGbsp(out.world().tree, extra), file);
  return status.ok ? std::string("(decoded)") : status.message;
}

std::vector<uint8_t> goodModelsLump() {
  const CompileOutput out = compileDoorMap();
  for (const ExtraLump& lump : out.lumps) {
    if (lump.type == uint32_t(LumpType::Models)) return lump.bytes;
  }
  return {};
}

TEST(submodels, damagedModelsLumpIsADecodeErrorNamingTheLumpAndModel) {
  const std::vector<uint8_t> good = goodModelsLump();
  EXPECT_EQ(decodeWithModelsLump(good), "(decoded)");

  EXPECT_NE(decodeWithModelsLump({1, 0, 0}).find("lump models is 3 bytes, shorter than its 8-byte header"),
            std::string::npos);
  std::vector<uint8_t> many = good;
  putU32(many, 0, 1000000);
  EXPECT_NE(decodeWithModelsLump(many).find("lump models lists 1000000 models"), std::string::npos)
      << decodeWithModelsLump(many);
  std::vector<uint8_t> reserved = good;
  reserved[12] = 1;  // model 1's reserved field
  EXPECT_NE(decodeWithModelsLump(reserved).find("model 1: reserved field is not zero"), std::string::npos);
  std::vector<uint8_t> longTree = good;
  putU32(longTree, 8 + 32, 0x7FFFFFF0);  // model 1's tree size
  EXPECT_NE(decodeWithModelsLump(longTree).find("model 1: its tree of 2147483632 bytes runs past the lump's end"),
            std::string::npos);
  std::vector<uint8_t> badMagic = good;
  badMagic[8 + 40] = 'X';  // model 1's tree starts after its 40-byte record
  EXPECT_NE(decodeWithModelsLump(badMagic).find("lump models, model 1: not a .gbsp file"), std::string::npos)
      << decodeWithModelsLump(badMagic);
  std::vector<uint8_t> trailing = good;
  trailing.resize(trailing.size() + 8, 0);
  EXPECT_NE(decodeWithModelsLump(trailing).find("8 bytes after its last model"), std::string::npos);
  std::vector<uint8_t> truncated(good.begin(), good.begin() + static_cast<ptrdiff_t>(good.size() / 2));
  EXPECT_NE(decodeWithModelsLump(truncated).find("lump models, model"), std::string::npos)
      << decodeWithModelsLump(truncated);
  // Every single flipped byte of the lump is either decoded or refused with a message: never a crash.
  for (size_t i = 0; i < good.size(); i += 7) {
    std::vector<uint8_t> flipped = good;
    flipped[i] ^= 0x5A;
    EXPECT_FALSE(decodeWithModelsLump(flipped).empty()) << i;
  }
}

// ---- the shared levels -------------------------------------------------------------

bool haveQuakeMaps() { return std::filesystem::exists(kQuakeMaps + "/retrojam1_ericw.map"); }

// The models a level's brushes form (takeSubmodels): for each, its entity, classname, origin and
// brush names in order.
struct ModelShape {
  uint32_t entity = kNoEntity;
  std::string classname;
  Vec3 origin;
  std::vector<std::string> brushes;
};

std::vector<ModelShape> modelShapes(const std::string& path, size_t& worldBrushes) {
  Diagnostics diagnostics;
  Map map = readMapFile(path, InputOptions{}, diagnostics);
  std::vector<ModelShape> shapes;
  for (const ModelInput& input : takeSubmodels(map)) {
    ModelShape shape{input.sourceEntity, input.classname, input.origin, {}};
    for (const Brush& brush : input.map.brushes) shape.brushes.push_back(brush.name);
    shapes.push_back(std::move(shape));
  }
  worldBrushes = map.brushes.size();
  return shapes;
}

// An OBJ level whose objects are named after their "# entity N" comments (brush_N_B_classname)
// has the models of its .map: the same entities, classnames and brushes, in the same order,
// and an origin brush's centre as the origin (qbspfeatures' rotate_object).
TEST(submodelsSharedLevels, objLevelsGiveTheModelsOfTheirMap) {
  if (!haveQuakeMaps()) GTEST_SKIP() << "no " << kQuakeMaps;
  for (const auto& [level, count] :
       {std::pair<std::string, size_t>{"retrojam1_ericw", 27}, {"qbspfeatures", 2}, {"q1_mountain", 0}}) {
    size_t mapWorld = 0, objWorld = 0;
    const std::vector<ModelShape> fromMap = modelShapes(kQuakeMaps + "/" + level + ".map", mapWorld);
    const std::vector<ModelShape> fromObj = modelShapes(kQuakeMaps + "/" + level + ".obj", objWorld);
    EXPECT_EQ(fromMap.size(), count) << level;
    ASSERT_EQ(fromObj.size(), fromMap.size()) << level;
    EXPECT_EQ(objWorld, mapWorld) << level;
    for (size_t m = 0; m < fromMap.size(); ++m) {
      EXPECT_EQ(fromObj[m].entity, fromMap[m].entity) << level << " model " << m + 1;
      EXPECT_EQ(fromObj[m].classname, fromMap[m].classname) << level << " model " << m + 1;
      EXPECT_EQ(fromObj[m].brushes, fromMap[m].brushes) << level << " model " << m + 1;
      EXPECT_LE(length(fromObj[m].origin - fromMap[m].origin), 1e-3) << level << " model " << m + 1;
    }
  }
}

TEST(submodelsSharedLevels, retrojam1HasOneModelPerBrushEntityAndAll351Entities) {
  if (!haveQuakeMaps()) GTEST_SKIP() << "no " << kQuakeMaps;
  Diagnostics diagnostics;
  const Map map = readMapFile(kQuakeMaps + "/retrojam1_ericw.map", InputOptions{}, diagnostics);
  std::set<uint32_t> brushEntities;
  for (const Brush& brush : map.brushes) {
    if (!mergesIntoWorld(brush.group)) brushEntities.insert(brush.entity);
  }
  EXPECT_EQ(brushEntities.size(), 27u);  // 16 doors, 6 buttons, 3 triggers, a func_plat, a func_wall
  CompileOptions options;
  options.vis = "fast";  // the models are what is looked at
  options.verify = true;
  const CompileOutput out = compileMap(map, options, diagnostics);
  EXPECT_EQ(out.models.size(), brushEntities.size() + 1);  // the world first
  EXPECT_EQ(out.entities.entities.size(), 351u);
  ASSERT_TRUE(out.world().verify.has_value());
  EXPECT_EQ(out.world().verify->totalViolations, 0u);
  std::set<std::string> named;
  for (const Model& model : out.models) {
    ASSERT_TRUE(model.verify.has_value());
    EXPECT_EQ(model.verify->totalViolations, 0u) << "model " << model.index;
    if (model.index == 0) continue;  // the world: worldspawn, not named
    ASSERT_LT(model.entity, out.entities.entities.size());
    const entity::Entity& e = out.entities.entities[model.entity];
    EXPECT_EQ(e.classname, model.classname);
    EXPECT_EQ(keyValue(e, "model"), "*" + std::to_string(model.index));
    named.insert(keyValue(e, "model"));
  }
  EXPECT_EQ(named.size(), out.models.size() - 1);
  for (const BrushRecord& brush : out.world().tree.brushes) {
    for (const char* moved : {"func_door", "func_button", "func_plat", "func_wall", "trigger_"}) {
      EXPECT_EQ(brush.name.find(moved), std::string::npos) << brush.name;
    }
  }
  EXPECT_FALSE(out.world().seal.leak.leaked);
}

}  // namespace
}  // namespace gbsp
