// bspc and bspinfo end to end, on the bundled maps and the Quake levels.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "raster.h"
#include "test_maps.h"

namespace gbsp {
namespace {

struct Run {
  int exitCode = -1;
  std::string out;
};

Run run(const std::string& command) {
  Run result;
  FILE* pipe = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (!pipe) return result;
  char buffer[1 << 16];
  size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) result.out.append(buffer, got);
  const int status = ::pclose(pipe);
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

class ToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("gbsp_cli_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// Rebuilds the fragments of a JSON drawing order as a tree-less table for the raster check.
Tree treeFromDrawOrderJson(const nlohmann::json& j, std::vector<uint32_t>& order) {
  Tree tree;
  for (const auto& polygon : j["polygons"]) {
    std::vector<Vertex> vertices;
    for (const auto& p : polygon["vertices"]) vertices.push_back(Vertex{{p[0], p[1], p[2]}, {}, {}});
    const std::optional<Plane> plane = polygonPlane(vertices);
    if (!plane) continue;
    Fragment fragment;
    fragment.firstVertex = uint32_t(tree.vertices.size());
    fragment.vertexCount = uint32_t(vertices.size());
    fragment.sourcePolygon = uint32_t(tree.sourcePolygons.size());
    tree.sourcePolygons.push_back(SourcePolygon{0, 0, uint32_t(tree.planes.size()), 0});
    tree.planes.push_back(*plane);
    for (const Vertex& v : vertices) tree.vertices.push_back(v.position);
    order.push_back(uint32_t(tree.fragments.size()));
    tree.fragments.push_back(fragment);
  }
  return tree;
}

void compileAndCheck(const std::string& map, const std::filesystem::path& dir, const std::vector<Vec3>& eyes) {
  const std::string out = (dir / "map.gbsp").string();
  ASSERT_EQ(run(std::string(BSPC_PATH) + " -q " + quote(map) + " -o " + quote(out)).exitCode, 0);
  const Run stats = run(std::string(BSPINFO_PATH) + " --json " + quote(out));
  ASSERT_EQ(stats.exitCode, 0);
  const nlohmann::json s = nlohmann::json::parse(stats.out);
  EXPECT_EQ(s["schema_version"], 2);
  const uint32_t fragments = s["fragments"];
  // Every polygon not lost has a piece, drawn or hidden (bspc removes the hidden ones from the draw order).
  EXPECT_GE(fragments + s["hidden_fragments"].get<uint32_t>(),
            s["input_polygons"].get<uint32_t>() - s["polygons_lost"].get<uint32_t>());
  for (const Vec3& eye : eyes) {
    const std::string eyeText = testing::formatEye(eye);
    const Run text = run(std::string(BSPINFO_PATH) + " " + quote(out) + " --draw-order=" + eyeText);
    ASSERT_EQ(text.exitCode, 0);
    EXPECT_EQ(size_t(std::count(text.out.begin(), text.out.end(), '\n')), size_t(fragments));
    const Run json = run(std::string(BSPINFO_PATH) + " --json " + quote(out) + " --draw-order=" + eyeText);
    ASSERT_EQ(json.exitCode, 0);
    std::vector<uint32_t> order;
    const Tree tree = treeFromDrawOrderJson(nlohmann::json::parse(json.out), order);
    EXPECT_EQ(order.size(), size_t(fragments));
    // Look at the map's centre from the eye: the painter's picture must match the depth buffer.
    Vec3 centre;
    for (const Vec3& p : tree.vertices) centre = centre + p;
    centre = centre * (1.0 / double(tree.vertices.size()));
    const testing::Camera camera = testing::Camera::lookingAt(eye, centre, 64);
    const testing::RasterComparison r = testing::compareDrawOrder(tree, order, camera);
    EXPECT_GT(r.pixelsCovered, 0u);
    EXPECT_EQ(r.mismatches, 0u) << map << " from " << eyeText;
  }
}

TEST_F(ToolsTest, bundledMapsCompileAndGiveValidDrawOrders) {
  compileAndCheck(testing::sourcePath("maps/seed_example.obj"), dir_, {{0, 2, 0.5}, {5, -5, 3}});
  compileAndCheck(testing::sourcePath("maps/hall.obj"), dir_, {{0, -4, 2}, {-6, 4, 3}});
}

TEST_F(ToolsTest, quakeLevelsCompileAndGiveValidDrawOrders) {
  const std::vector<std::string> maps = testing::quakeMaps();
  if (maps.empty()) GTEST_SKIP() << "no Quake levels at " << GBSP_QUAKE_MAPS;
  for (const std::string& map : maps) {
    SCOPED_TRACE(map);
    // The info_player_start of each level is a natural eye inside it; two more from its entities file.
    std::vector<Vec3> eyes;
    std::ifstream entities(map.substr(0, map.size() - 4) + ".entities.json");
    if (entities) {
      const nlohmann::json list = nlohmann::json::parse(entities);
      for (const auto& entity : list) {
        if (eyes.size() >= 3) break;
        if (entity.contains("origin"))
          eyes.push_back(Vec3{entity["origin"][0], entity["origin"][1], entity["origin"][2]});
      }
    }
    if (eyes.empty()) eyes.push_back(Vec3{1, 2, 3});
    compileAndCheck(map, dir_, eyes);
  }
}

TEST_F(ToolsTest, drawOrderNeedsThreeNumbers) {
  const std::string out = (dir_ / "map.gbsp").string();
  ASSERT_EQ(
      run(std::string(BSPC_PATH) + " -q " + quote(testing::sourcePath("maps/hall.obj")) + " -o " + quote(out)).exitCode,
      0);
  EXPECT_EQ(run(std::string(BSPINFO_PATH) + " " + quote(out) + " --draw-order 1,2").exitCode, 2);
  EXPECT_EQ(run(std::string(BSPINFO_PATH) + " " + quote(out) + " --draw-order 1,2,x").exitCode, 2);
  EXPECT_EQ(run(std::string(BSPINFO_PATH) + " " + quote(out) + " --draw-order 1,2,3,4").exitCode, 2);
}

}  // namespace
}  // namespace gbsp
