// The glTF, GLB and Draco versions of the maps in maps/gltf/ compile to the same tree as the
// same triangles read from OBJ: the same counts and the same drawing orders.
#include <gtest/gtest.h>

#include <cmath>

#include "gbsp/bsp/traverse.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/gltf/gltf_reader.h"
#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/mesh/merge_coplanar.h"

namespace gbsp {
namespace {

const std::string kMaps = std::string(GBSP_SOURCE_DIR) + "/maps/gltf/";

Map read(const std::string& name) {
  Diagnostics diagnostics;
  const std::string path = kMaps + name;
  Map map = name.ends_with(".obj") ? readObjFile(path, diagnostics) : readGltfFile(path, GltfOptions{}, diagnostics);
  EXPECT_EQ(diagnostics.warningCount(), 0u) << name;
  return map;
}

CompileOutput compile(const Map& map) {
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.threads = 1;
  return compileMap(mergeCoplanarTriangles(map), options, diagnostics);
}

// Eyes spread over and around the map's bounding box.
std::vector<Vec3> eyes(const Tree& tree) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : tree.vertices) {
    lo = Vec3{std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = Vec3{std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  std::vector<Vec3> out;
  for (double fx : {-0.1, 0.31, 0.77, 1.1})
    for (double fy : {-0.1, 0.43, 1.1})
      for (double fz : {0.27, 0.61}) {
        out.push_back(Vec3{lo.x + (hi.x - lo.x) * fx, lo.y + (hi.y - lo.y) * fy, lo.z + (hi.z - lo.z) * fz});
      }
  return out;
}

void expectSameMapGeometry(const Map& expected, const Map& actual, const std::string& label) {
  ASSERT_EQ(expected.brushes.size(), actual.brushes.size()) << label;
  for (size_t b = 0; b < expected.brushes.size(); ++b) {
    EXPECT_EQ(expected.brushes[b].name, actual.brushes[b].name) << label;
    ASSERT_EQ(expected.brushes[b].faces.size(), actual.brushes[b].faces.size()) << label << " brush " << b;
    for (size_t f = 0; f < expected.brushes[b].faces.size(); ++f) {
      const Face& e = expected.brushes[b].faces[f];
      const Face& a = actual.brushes[b].faces[f];
      ASSERT_EQ(e.vertices.size(), a.vertices.size());
      for (size_t v = 0; v < e.vertices.size(); ++v) {
        EXPECT_EQ(e.vertices[v].position, a.vertices[v].position) << label << " brush " << b << " face " << f;
      }
      EXPECT_EQ(expected.materials.at(e.material), actual.materials.at(a.material));
    }
  }
}

void expectSameTree(const CompileOutput& expected, const CompileOutput& actual, const std::string& label) {
  EXPECT_EQ(expected.world().tree.nodes.size(), actual.world().tree.nodes.size()) << label;
  EXPECT_EQ(expected.world().tree.fragments.size(), actual.world().tree.fragments.size()) << label;
  EXPECT_EQ(expected.world().tree.sourcePolygons.size(), actual.world().tree.sourcePolygons.size()) << label;
  EXPECT_EQ(expected.world().tree.planes.size(), actual.world().tree.planes.size()) << label;
  EXPECT_EQ(expected.world().build.splits, actual.world().build.splits) << label;
  EXPECT_EQ(expected.world().build.maxDepth, actual.world().build.maxDepth) << label;
  for (const Vec3& eye : eyes(expected.world().tree)) {
    EXPECT_EQ(drawOrder(expected.world().tree, eye), drawOrder(actual.world().tree, eye))
        << label << " eye " << eye.x << "," << eye.y << "," << eye.z;
  }
}

class GltfMaps : public ::testing::TestWithParam<const char*> {};

TEST_P(GltfMaps, gltfGlbAndDracoGiveTheTreeOfTheSameTrianglesFromObj) {
  const std::string stem = GetParam();
  const Map obj = read(stem + ".tri.obj");
  const CompileOutput reference = compile(obj);
  ASSERT_FALSE(reference.world().tree.empty());
  for (const std::string suffix : {".gltf", ".glb", ".draco.glb"}) {
    SCOPED_TRACE(stem + suffix);
    const Map map = read(stem + suffix);
    expectSameMapGeometry(obj, map, stem + suffix);
    expectSameTree(reference, compile(map), stem + suffix);
  }
}

TEST_P(GltfMaps, mergingReducesThePolygonsBeforePartitioning) {
  const std::string stem = GetParam();
  const Map map = read(stem + ".glb");
  MergeReport report;
  const Map merged = mergeCoplanarTriangles(map, &report);
  EXPECT_EQ(report.inputTriangles, map.faceCount());
  // Every face of these maps is a convex quad, written as two triangles.
  EXPECT_EQ(report.mergedPolygons * 2, report.inputTriangles);
  EXPECT_EQ(merged.faceCount(), report.mergedPolygons);
}

TEST_P(GltfMaps, lossyDracoQuantizationMovesVerticesByAtMostHalfAStep) {
  // Draco's usual 11-bit positions over each primitive's bounding box: a vertex moves by up
  // to half a grid step (extent / 2047 / 2). docs/gltf.md describes what that does to a map.
  const std::string stem = GetParam();
  const Map exact = read(stem + ".glb");
  const Map lossy = read(stem + ".draco-lossy.glb");
  ASSERT_EQ(exact.brushes.size(), lossy.brushes.size());
  double worst = 0.0;
  for (size_t b = 0; b < exact.brushes.size(); ++b) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Face& f : exact.brushes[b].faces)
      for (const Vertex& v : f.vertices) {
        lo = Vec3{std::min(lo.x, v.position.x), std::min(lo.y, v.position.y), std::min(lo.z, v.position.z)};
        hi = Vec3{std::max(hi.x, v.position.x), std::max(hi.y, v.position.y), std::max(hi.z, v.position.z)};
      }
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    ASSERT_EQ(exact.brushes[b].faces.size(), lossy.brushes[b].faces.size());
    for (size_t f = 0; f < exact.brushes[b].faces.size(); ++f) {
      for (size_t v = 0; v < 3; ++v) {
        const double moved =
            length(exact.brushes[b].faces[f].vertices[v].position - lossy.brushes[b].faces[f].vertices[v].position);
        worst = std::max(worst, moved);
        EXPECT_LE(moved, std::sqrt(3.0) * 0.5 * extent / 2047.0 * 1.0001);
      }
    }
  }
  std::printf("%s: lossy Draco moves vertices by up to %.6g units\n", stem.c_str(), worst);
  EXPECT_GT(worst, 0.0) << "the lossy version is expected to be lossy";
}

INSTANTIATE_TEST_SUITE_P(maps, GltfMaps, ::testing::Values("hall", "seed_example"));

}  // namespace
}  // namespace gbsp
