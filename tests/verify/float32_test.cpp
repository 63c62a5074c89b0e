// Float32 input: levels and scenes rotated, moved to large coordinates, rounded to float32
// and fanned into triangles (what a glTF exporter writes), merged and compiled as bspc does,
// then checked by the exact oracle with the original polygons (area coverage included).
//
// CI runs GBSP_FLOAT32_SCENES scenes per generator (default 250, four generators: 1,000);
// the slow tier sets GBSP_FLOAT32_SCENES=2500 (10,000 scenes; docs/verify.md has the figures).
#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>

#include "float32_scenes.h"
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
  result.report = verifyCompiled(merged, compiled.tree);
  result.polygons = uint32_t(compiled.tree.sourcePolygons.size());
  result.tree = std::move(compiled.tree);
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

}  // namespace
}  // namespace gbsp
