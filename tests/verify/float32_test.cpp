// Float32 input: levels and scenes rotated, moved to large coordinates, rounded to float32
// and fanned into triangles (what a glTF exporter writes), merged and compiled as bspc does,
// then checked by the exact oracle with the original polygons (area coverage included).
//
// CI runs GBSP_FLOAT32_SCENES scenes per generator (default 250, four generators: 1,000);
// the slow tier sets GBSP_FLOAT32_SCENES=2500 (10,000 scenes; docs/verify.md has the figures).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>

#include "float32_scenes.h"
#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/mesh/merge_coplanar.h"
#include "mapgen/level_generator.h"
#include "verify_helpers.h"

namespace gbsp {
namespace {

#ifndef GBSP_SCENE_SEED_DIVISOR
#define GBSP_SCENE_SEED_DIVISOR 1
#endif

uint64_t sceneCount() {
  const char* text = std::getenv("GBSP_FLOAT32_SCENES");
  const uint64_t count = text ? std::strtoull(text, nullptr, 10) : 250;
  return std::max<uint64_t>(1, count / GBSP_SCENE_SEED_DIVISOR);
}

struct Result {
  Tree tree;
  VerifyReport report;
  uint32_t polygons = 0;
};

// The path bspc takes: merge coplanar triangles, prepare, build; then the oracle with the
// prepared polygons.
Result compileAndVerify(Map map) {
  Map merged = mergeCoplanarTriangles(std::move(map));
  Diagnostics diagnostics;
  CompileOutput compiled = compileMap(merged, unmergedOptions(), diagnostics);
  Result result;
  result.report = verifyCompiled(merged, compiled.world().tree);
  result.polygons = uint32_t(compiled.world().tree.sourcePolygons.size());
  result.tree = std::move(compiled.world().tree);
  return result;
}

void runScenes(const char* name, const std::function<Map(uint64_t)>& generate) {
  const uint64_t seeds = sceneCount();
  uint64_t fragments = 0, violations = 0;
  for (uint64_t seed = 1; seed <= seeds; ++seed) {
    const Result result = compileAndVerify(generate(seed));
    ASSERT_TRUE(result.report.ok()) << name << " seed " << seed << "\n" << formatVerifyReport(result.report);
    ASSERT_TRUE(result.report.coverageChecked) << name << " seed " << seed;
    fragments += result.tree.fragments.size();
    violations += result.report.totalViolations;
  }
  EXPECT_GT(fragments, 4 * seeds) << name;  // real work, not empty maps
  ::testing::Test::RecordProperty(std::string(name) + "_scenes", std::to_string(seeds));
  ::testing::Test::RecordProperty(std::string(name) + "_fragments", std::to_string(fragments));
}

TEST(float32Scenes, roomsRotatedAndRounded) {
  runScenes("rooms", [](uint64_t seed) { return float32::exportLike(float32::rooms(seed), seed); });
}

TEST(float32Scenes, roomsWithNodeTransforms) {
  // Each brush placed by a node at its centre (what exporters write): the world coordinates
  // are no binary32 values, the map says they carry binary32 rounding (Map::float32Rounded).
  runScenes("rooms-nodes", [](uint64_t seed) {
    float32::ExportOptions options;
    options.nodeTransforms = true;
    return float32::exportLike(float32::rooms(seed), seed, options);
  });
}

TEST(float32Scenes, generatedLevelsRotatedAndRounded) {
  runScenes("levels", [](uint64_t seed) {
    mapgen::LevelOptions options;
    options.seed = seed;
    options.targetPolygons = 150;
    return float32::exportLike(mapgen::generateLevel(options), seed);
  });
}

TEST(float32Scenes, nearlyParallelPairs) {
  // Half at 1e-7 … 1e-4 rad, exported; half at the angles where the ON band is as wide as
  // the slab, rounded to float32 in place (so that they get the float32 tolerance).
  runScenes("pairs", [](uint64_t seed) {
    if (seed % 2 == 0) return float32::exportLike(float32::nearlyParallelPair(seed), seed);
    float32::ExportOptions options;
    options.rotate = false;
    options.translation = 0;
    return float32::exportLike(float32::nearlyParallelPair(seed, true), seed, options);
  });
}

TEST(float32Scenes, gridRoomsAndConvexMeshesRotatedAndRounded) {
  runScenes("grid+convex", [](uint64_t seed) {
    return float32::exportLike(seed % 2 ? scenes::gridRooms(seed) : scenes::convexMesh(seed, 3, 5), seed);
  });
}

// The reduced case of a Quake 2 level exported to glTF (../shared/maps/regress).
TEST(float32Regress, nearParallelSplitterTilesItsPolygons) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/../regress/near-parallel-splitter.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  Diagnostics diagnostics;
  const Result result = compileAndVerify(readMapFile(path, InputOptions{}, diagnostics));
  EXPECT_TRUE(result.report.ok()) << formatVerifyReport(result.report);
  EXPECT_TRUE(result.report.coverageChecked);
}

// The shared Quake levels as an exporter writes them: 0 violations, and the rotation changes
// the tree little (fragments within 15% of the level compiled as authored, triangles merged).
TEST(float32Levels, quakeLevelsRotatedAndRoundedVerifyAndKeepTheirSize) {
  const std::vector<std::string> levels = verifytest::objFiles(GBSP_QUAKE_MAPS, false);
  if (levels.empty()) GTEST_SKIP() << "no Quake levels at " << GBSP_QUAKE_MAPS;
  for (const std::string& level : levels) {
    Diagnostics diagnostics;
    const Map authored = readMapFile(level, InputOptions{}, diagnostics);
    const Result plain = compileAndVerify(authored);
    ASSERT_TRUE(plain.report.ok()) << level;
    for (uint64_t seed : {1u, 2u}) {
      const Result rotated = compileAndVerify(float32::exportLike(authored, seed));
      EXPECT_TRUE(rotated.report.ok()) << level << " seed " << seed << "\n" << formatVerifyReport(rotated.report);
      const double ratio = double(rotated.tree.fragments.size()) / double(plain.tree.fragments.size());
      EXPECT_LE(ratio, 1.15) << level << " seed " << seed << ": " << rotated.tree.fragments.size()
                             << " fragments rotated, " << plain.tree.fragments.size() << " as authored";
      EXPECT_LE(rotated.polygons, plain.polygons + plain.polygons / 20) << level << ": merging lost faces";
      std::printf("%s seed %llu: polygons %u -> %u, fragments %zu -> %zu (%.3f)\n", level.c_str(),
                  (unsigned long long)seed, plain.polygons, rotated.polygons, plain.tree.fragments.size(),
                  rotated.tree.fragments.size(), ratio);
    }
  }
}

// The point entities of a shared level (NAME.entities.json beside NAME.obj), as the map's own.
void addLevelEntities(const std::string& objPath, Map& map) {
  std::ifstream in(objPath.substr(0, objPath.size() - 4) + ".entities.json");
  std::string line;
  while (std::getline(in, line)) {
    const size_t c = line.find("\"classname\": \""), o = line.find("\"origin\": [");
    if (c == std::string::npos || o == std::string::npos) continue;
    MapEntity entity;
    const std::string classname = line.substr(c + 14, line.find('"', c + 14) - c - 14);
    Vec3 origin;
    std::sscanf(line.c_str() + o + 11, "%lf, %lf, %lf", &origin.x, &origin.y, &origin.z);
    entity.origin = origin;
    entity.keyValues = {{"classname", classname}};
    map.entities.push_back(std::move(entity));
  }
}

// The shared levels as an exporter writes them with node transforms (each brush a node at its
// centre, its positions binary32 relative to it), on the axes as authored (seed 0) and rotated
// and moved to 1e4 (seed 2), with their point entities, compiled as bspc does with
// --verify: 0 violations, and each level qbsp seals stays sealed. Without the float32
// tolerance (the world coordinates are no binary32 values, so only Map::float32Rounded tells)
// every rotated level leaked and some failed the oracle. q1_mountain leaks in qbsp too (a
// crack 0.05 to 0.3 units wide between its terrain brushes brush_2_85 and brush_2_302, at the
// scale of the float32 tolerance of a level at 1e4): as authored it seals here, rotated it need
// not.
TEST(float32Levels, quakeLevelsWithNodeTransformsSealAndVerify) {
  const std::vector<std::string> levels = verifytest::objFiles(GBSP_QUAKE_MAPS, false);
  if (levels.empty()) GTEST_SKIP() << "no Quake levels at " << GBSP_QUAKE_MAPS;
  for (const std::string& level : levels) {
    Diagnostics diagnostics;
    Map authored = readMapFile(level, InputOptions{}, diagnostics);
    addLevelEntities(level, authored);
    ASSERT_FALSE(authored.entities.empty()) << level;
    const bool crackedInQbsp = level.find("q1_mountain") != std::string::npos;
    for (uint64_t seed : {0u, 2u}) {
      float32::ExportOptions options;
      options.nodeTransforms = true;
      if (seed == 0) options.rotate = false, options.translation = 0;
      CompileOptions compile;
      compile.verify = true;
      compile.vis = "fast";  // the seal and the oracle's geometry checks are what is looked at
      Diagnostics quiet;
      const CompileOutput out = compileMap(float32::exportLike(authored, seed, options), compile, quiet);
      EXPECT_TRUE(out.world().seal.checked) << level;
      if (seed == 0 || !crackedInQbsp) {
        EXPECT_FALSE(out.world().seal.leak.leaked)
            << level << " seed " << seed << ": the void reaches "
            << (out.world().seal.leak.leaked ? out.world().seal.sources[out.world().seal.leak.source].name : "");
      }
      ASSERT_TRUE(out.world().verify.has_value());
      EXPECT_TRUE(out.world().verify->ok()) << level << " seed " << seed << "\n"
                                            << formatVerifyReport(*out.world().verify);
      EXPECT_GT(out.world().verify->boxTraces.tested, 0u) << level;
      std::printf("%s seed %llu: epsilon %g, %zu fragments, %s, %u inside leaves\n", level.c_str(),
                  (unsigned long long)seed, out.world().tree.epsilon, out.world().tree.fragments.size(),
                  out.world().seal.leak.leaked ? "leaks" : "sealed", out.world().seal.insideLeaves);
    }
  }
}

// Which binary32 values count as rounded (showsFloat32Rounding): a value using the low bits of
// its mantissa that is not a multiple of 1/8. Integers past 2^16 use those bits too and were
// once taken for rounding, widening the tolerance of a large integer level 2^18-fold.
TEST(float32Detection, integersAndTheEighthGridAreNeverTakenForRounding) {
  for (const float v : {65537.0f, 199999.0f, 1000001.0f, 16777215.0f, 100000.125f, 70000.375f, -524287.5f, 3.0f}) {
    EXPECT_FALSE(showsFloat32Rounding(v)) << v;
  }
  for (const float v : {0.1f, 1234.5678f, 70000.3f, -4096.123f, 3.0000002f}) EXPECT_TRUE(showsFloat32Rounding(v)) << v;
}

// A .map box at x = 1,000,000 with a 2-unit brush beside it (integer planes): the fine
// tolerance (1e-9 of the extent, 0.001 units), the small brush kept, 0 violations.
TEST(float32Detection, aLargeIntegerLevelKeepsTheFineTolerance) {
  auto box = [](int x0, int y0, int z0, int x1, int y1, int z1) {
    std::string out = "{\n";
    auto plane = [&](const std::string& a, const std::string& b, const std::string& c) {
      out += "( " + a + " ) ( " + b + " ) ( " + c + " ) wall 0 0 0 1 1\n";
    };
    const std::string X0 = std::to_string(x0), X1 = std::to_string(x1), Y0 = std::to_string(y0),
                      Y1 = std::to_string(y1), Z0 = std::to_string(z0), Z1 = std::to_string(z1);
    plane(X0 + " 0 0", X0 + " 1 0", X0 + " 0 1");
    plane(X1 + " 0 0", X1 + " 0 1", X1 + " 1 0");
    plane("0 " + Y0 + " 0", "0 " + Y0 + " 1", "1 " + Y0 + " 0");
    plane("0 " + Y1 + " 0", "1 " + Y1 + " 0", "0 " + Y1 + " 1");
    plane("0 0 " + Z0, "1 0 " + Z0, "0 1 " + Z0);
    plane("0 0 " + Z1, "0 1 " + Z1, "1 0 " + Z1);
    return out + "}\n";
  };
  const std::string text = "{\n\"classname\" \"worldspawn\"\n" + box(999936, -64, -64, 1000001, 64, 64) +
                           box(1000001, 0, 0, 1000003, 2, 2) + "}\n";
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(text, "far.map", diagnostics);
  ASSERT_EQ(map.brushes.size(), 2u);
  EXPECT_FALSE(hasFloat32RoundedCoordinates(map));
  EXPECT_NEAR(mapTolerance(map).distance, 1e-9 * 1000003, 1e-12);
  CompileOptions options;
  options.verify = true;
  const CompileOutput out = compileMap(map, options, diagnostics);
  EXPECT_EQ(out.world().droppedFaces, 0u);
  ASSERT_EQ(out.world().tree.brushes.size(), 2u);
  EXPECT_EQ(out.world().tree.brushes[1].sourcePolygonCount, 6u) << "the 2-unit brush";
  ASSERT_TRUE(out.world().verify.has_value());
  EXPECT_TRUE(out.world().verify->ok()) << formatVerifyReport(*out.world().verify);
}

// An OBJ of unit triangles out to x = 199,999 (integers): every triangle compiles.
TEST(float32Detection, unitTrianglesOutTo200000Compile) {
  std::string text;
  for (int k = 0; k < 200; ++k) {
    const int x = 999 + 1000 * k;  // the last at 199,999
    text += "o tri" + std::to_string(k) + "\nv " + std::to_string(x - 1) + " 0 0\nv " + std::to_string(x) + " 0 0\nv " +
            std::to_string(x - 1) + " 1 0\nf -3 -2 -1\n";
  }
  Diagnostics diagnostics;
  const Map map = parseObj(text, "triangles.obj", diagnostics);
  EXPECT_FALSE(hasFloat32RoundedCoordinates(map));
  const CompileOutput out = compileMap(map, CompileOptions{}, diagnostics);
  EXPECT_EQ(out.world().droppedFaces, 0u);
  EXPECT_EQ(out.world().tree.sourcePolygons.size(), 200u);
}

}  // namespace
}  // namespace gbsp
