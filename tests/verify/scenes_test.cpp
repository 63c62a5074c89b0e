// Generated robustness scenes: thousands of seeds, each compiled in-process and verified
// with the original polygons (area coverage included). 0 violations for every one.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "scenes.h"
#include "verify_helpers.h"

namespace gbsp {
namespace {

#ifndef GBSP_SCENE_SEED_DIVISOR
#define GBSP_SCENE_SEED_DIVISOR 1
#endif

struct Totals {
  uint64_t scenes = 0, fragments = 0, classifications = 0, disagreements = 0, signDisagreements = 0;
};

void runScenes(const char* name, const std::function<Map(uint64_t)>& generate, uint64_t seeds, uint64_t first = 1) {
  Totals totals;
  seeds = std::max<uint64_t>(1, seeds / GBSP_SCENE_SEED_DIVISOR);
  for (uint64_t seed = first; seed < first + seeds; ++seed) {
    const verifytest::Compiled compiled = verifytest::compile(generate(seed));
    const VerifyReport report = verifyCompiled(compiled.map, compiled.tree);
    ASSERT_TRUE(report.ok()) << name << " seed " << seed << "\n" << formatVerifyReport(report);
    ASSERT_TRUE(report.coverageChecked);
    ++totals.scenes;
    totals.fragments += compiled.tree.fragments.size();
    totals.classifications += report.classifications;
    totals.disagreements += report.classificationDisagreements;
    totals.signDisagreements += report.signDisagreements;
  }
  // Each generator must produce real work (a generator yielding empty maps would pass trivially).
  EXPECT_GT(totals.fragments, 4 * totals.scenes) << name;
  ::testing::Test::RecordProperty(std::string(name) + "_classifications", std::to_string(totals.classifications));
  ::testing::Test::RecordProperty(std::string(name) + "_disagreements", std::to_string(totals.disagreements));
  ::testing::Test::RecordProperty(std::string(name) + "_sign_disagreements", std::to_string(totals.signDisagreements));
}

TEST(verifyScenes, randomPolygonSoups) { runScenes("soup", scenes::randomSoup, 800); }
TEST(verifyScenes, integerGridRooms) { runScenes("grid", scenes::gridRooms, 800); }
TEST(verifyScenes, nearlyCoplanarSlivers) { runScenes("slivers", scenes::nearlyCoplanarSlivers, 600); }
TEST(verifyScenes, coordinatesNearOneMillion) { runScenes("far", scenes::farFromOrigin, 600); }
TEST(verifyScenes, featuresNearTenThousandth) { runScenes("tiny", scenes::tinyFeatures, 600); }
TEST(verifyScenes, tJunctions) { runScenes("tjunction", scenes::tJunctions, 600); }
TEST(verifyScenes, convexMeshes) {
  runScenes(
      "convex", [](uint64_t seed) { return scenes::convexMesh(seed); }, 300);
}

// A few deep chains: convex polyhedra with a few hundred faces.
TEST(verifyScenes, deepConvexChains) {
  runScenes(
      "deep", [](uint64_t seed) { return scenes::convexMesh(seed, 12, 14); }, 3);
  const verifytest::Compiled compiled = verifytest::compile(scenes::convexMesh(1, 12, 14));
  EXPECT_GT(compiled.tree.nodes.size(), 250u);
}

}  // namespace
}  // namespace gbsp
