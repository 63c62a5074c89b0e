// Coplanar triangle merging (lib/gbsp/mesh/merge_coplanar.h): the merged polygons are convex,
// planar, and cover exactly the area of their triangles; real Quake levels, triangulated,
// merge back to the polygon count of their polygon OBJ.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/geom/polygon.h"
#include "gbsp/geom/tolerance.h"
#include "gbsp/mesh/merge_coplanar.h"

namespace gbsp {
namespace {

Vertex at(double x, double y, double z, double u = 0, double v = 0) {
  return Vertex{Vec3{x, y, z}, Vec3{}, Vec2{u, v}};
}

Face triangle(const Vertex& a, const Vertex& b, const Vertex& c, uint32_t material = 0) {
  Face face;
  face.vertices = {a, b, c};
  face.material = material;
  return face;
}

// Fan triangulation of each face, starting the fan at corner `start` (mod n).
std::vector<Face> triangulate(const std::vector<Face>& faces, size_t start) {
  std::vector<Face> out;
  for (const Face& face : faces) {
    const size_t n = face.vertices.size();
    if (n == 3) {
      out.push_back(face);
      continue;
    }
    for (size_t i = 1; i + 1 < n; ++i) {
      Face t = face;
      t.vertices = {face.vertices[(start + i) % n], face.vertices[(start + i + 1) % n], face.vertices[start % n]};
      out.push_back(t);
    }
  }
  return out;
}

// Signed area of `polygon` projected along `normal` (positive when counter-clockwise).
double signedArea(const std::vector<Vertex>& polygon, const Vec3& normal) {
  return 0.5 * dot(newellVector(polygon), normal);
}

bool isConvex(const std::vector<Vertex>& polygon, const Vec3& normal, double epsilon) {
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = polygon[i].position;
    const Vec3& q = polygon[(i + 1) % n].position;
    const Vec3& r = polygon[(i + 2) % n].position;
    const double edge = length(q - p);
    if (edge > 0 && dot(cross(q - p, r - p), normal) / edge < -epsilon) return false;
  }
  return true;
}

// Whether point x lies inside convex polygon `polygon` (boundary included) in its plane.
bool contains(const std::vector<Vertex>& polygon, const Vec3& normal, const Vec3& x, double epsilon) {
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& p = polygon[i].position;
    const Vec3& q = polygon[(i + 1) % n].position;
    const double edge = length(q - p);
    if (edge > 0 && dot(cross(q - p, x - p), normal) / edge < -epsilon) return false;
  }
  return true;
}

// The properties every merge result must have, checked against its input triangles: every
// output polygon convex and planar; per plane and material the same total area; every
// triangle's centroid inside exactly one output polygon of its plane; every output vertex
// a vertex of the input.
void expectSameCoverage(const std::vector<Face>& triangles, const std::vector<Face>& merged, double epsilon) {
  std::map<std::pair<uint32_t, long long>, double> inputArea, outputArea;
  auto key = [](const Face& f) {
    const Vec3 n = polygonPlane(f.vertices)->normal;
    // Planes of the test inputs are axis-aligned or distinct enough: a coarse key suffices.
    return std::make_pair(f.material, std::llround(n.x * 1e6) * 7 + std::llround(n.y * 1e6) * 131 +
                                          std::llround(n.z * 1e6) * 1031 +
                                          std::llround(polygonPlane(f.vertices)->distance * 1e4) * 100003);
  };
  std::set<std::array<double, 3>> inputVertices;
  for (const Face& t : triangles) {
    ASSERT_TRUE(polygonPlane(t.vertices));
    inputArea[key(t)] += polygonArea(t.vertices);
    for (const Vertex& v : t.vertices) inputVertices.insert({v.position.x, v.position.y, v.position.z});
  }
  for (const Face& f : merged) {
    const auto plane = polygonPlane(f.vertices);
    ASSERT_TRUE(plane);
    EXPECT_LE(maxPlaneDeviation(f.vertices, *plane), 0.5 * epsilon) << "merged polygon is not planar";
    EXPECT_TRUE(isConvex(f.vertices, plane->normal, epsilon)) << "merged polygon is not convex";
    EXPECT_GT(signedArea(f.vertices, plane->normal), 0.0);
    outputArea[key(f)] += polygonArea(f.vertices);
    for (const Vertex& v : f.vertices) {
      EXPECT_TRUE(inputVertices.count({v.position.x, v.position.y, v.position.z})) << "merging invented a vertex";
    }
  }
  ASSERT_EQ(inputArea.size(), outputArea.size());
  for (const auto& [k, area] : inputArea) {
    ASSERT_TRUE(outputArea.count(k));
    EXPECT_NEAR(outputArea[k], area, 1e-9 * std::max(1.0, area));
  }
  for (const Face& t : triangles) {
    const Vec3 centroid = (t.vertices[0].position + t.vertices[1].position + t.vertices[2].position) * (1.0 / 3.0);
    const Vec3 normal = polygonPlane(t.vertices)->normal;
    int covering = 0;
    for (const Face& f : merged) {
      const auto plane = polygonPlane(f.vertices);
      if (f.material != t.material || dot(plane->normal, normal) < 0.999999 ||
          std::abs(plane->signedDistance(centroid)) > epsilon) {
        continue;
      }
      if (contains(f.vertices, plane->normal, centroid, epsilon)) ++covering;
    }
    EXPECT_EQ(covering, 1) << "a triangle's centroid is covered " << covering << " times";
  }
}

TEST(mergeCoplanarFaces, twoTrianglesOfASquareBecomeOneQuad) {
  const std::vector<Face> triangles = {triangle(at(0, 0, 0), at(1, 0, 0), at(1, 1, 0)),
                                       triangle(at(0, 0, 0), at(1, 1, 0), at(0, 1, 0))};
  MergeReport report;
  const std::vector<Face> merged = mergeCoplanarFaces(triangles, 1e-9, &report);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].vertices.size(), 4u);
  EXPECT_EQ(report.inputTriangles, 2u);
  EXPECT_EQ(report.mergedPolygons, 1u);
  // Starts at the vertex met first in the input and keeps the winding.
  EXPECT_EQ(merged[0].vertices[0].position, (Vec3{0, 0, 0}));
  EXPECT_GT(newellVector(merged[0].vertices).z, 0.0);
  expectSameCoverage(triangles, merged, 1e-9);
}

TEST(mergeCoplanarFaces, lShapeBecomesConvexPiecesWithTheSameArea) {
  // Three unit squares in an L, each as two triangles: the union is not convex, so it must
  // come back as at least two convex polygons.
  std::vector<Face> triangles;
  for (auto [x, y] : {std::pair{0, 0}, std::pair{1, 0}, std::pair{0, 1}}) {
    triangles.push_back(triangle(at(x, y, 0), at(x + 1, y, 0), at(x + 1, y + 1, 0)));
    triangles.push_back(triangle(at(x, y, 0), at(x + 1, y + 1, 0), at(x, y + 1, 0)));
  }
  const std::vector<Face> merged = mergeCoplanarFaces(triangles, 1e-9);
  EXPECT_GE(merged.size(), 2u);
  EXPECT_LE(merged.size(), 3u);
  expectSameCoverage(triangles, merged, 1e-9);
}

TEST(mergeCoplanarFaces, keepsApartWhatMustNotMerge) {
  // Different materials.
  std::vector<Face> twoMaterials = {triangle(at(0, 0, 0), at(1, 0, 0), at(1, 1, 0), 0),
                                    triangle(at(0, 0, 0), at(1, 1, 0), at(0, 1, 0), 1)};
  EXPECT_EQ(mergeCoplanarFaces(twoMaterials, 1e-9).size(), 2u);
  // Bent along the shared edge.
  std::vector<Face> bent = {triangle(at(0, 0, 0), at(1, 0, 0), at(1, 1, 0)),
                            triangle(at(0, 0, 0), at(1, 1, 0), at(0, 1, 0.01))};
  EXPECT_EQ(mergeCoplanarFaces(bent, 1e-9).size(), 2u);
  // A texture mapping that no single affine map explains (the second triangle's far corner
  // has the wrong u).
  std::vector<Face> seam = {triangle(at(0, 0, 0, 0, 0), at(1, 0, 0, 1, 0), at(1, 1, 0, 1, 1)),
                            triangle(at(0, 0, 0, 0, 0), at(1, 1, 0, 1, 1), at(0, 1, 0, 0.5, 1))};
  for (Face& f : seam) f.attributes = kHasUv;
  EXPECT_EQ(mergeCoplanarFaces(seam, 1e-9).size(), 2u);
  // The same with a consistent mapping merges.
  seam[1].vertices[2].uv = Vec2{0, 1};
  EXPECT_EQ(mergeCoplanarFaces(seam, 1e-9).size(), 1u);
  // Polygons with more than three vertices pass through untouched.
  Face quad;
  quad.vertices = {at(0, 0, 0), at(1, 0, 0), at(1, 1, 0), at(0, 1, 0)};
  Face touching = triangle(at(1, 0, 0), at(2, 0, 0), at(1, 1, 0));
  MergeReport report;
  const std::vector<Face> kept = mergeCoplanarFaces({quad, touching}, 1e-9, &report);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].vertices, quad.vertices);
  EXPECT_EQ(report.otherFaces, 1u);
}

TEST(mergeCoplanarFaces, triangulatedConvexPolygonMergesBackWhateverTheFanStart) {
  // A regular 12-gon (exact coordinates not needed: all corners lie in z = 0).
  Face polygon;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * M_PI * i / 12.0;
    polygon.vertices.push_back(at(std::cos(a) * 10, std::sin(a) * 10, 0));
  }
  for (size_t start = 0; start < 12; start += 5) {
    const std::vector<Face> triangles = triangulate({polygon}, start);
    const std::vector<Face> merged = mergeCoplanarFaces(triangles, 1e-8);
    ASSERT_EQ(merged.size(), 1u) << "fan start " << start;
    EXPECT_EQ(merged[0].vertices.size(), 12u);
    expectSameCoverage(triangles, merged, 1e-8);
  }
}

TEST(mergeCoplanarFaces, isDeterministic) {
  Face polygon;
  for (int i = 0; i < 8; ++i)
    polygon.vertices.push_back(at(std::cos(i * 0.7853981633974483), std::sin(i * 0.7853981633974483), 0));
  const std::vector<Face> triangles = triangulate({polygon}, 3);
  const std::vector<Face> a = mergeCoplanarFaces(triangles, 1e-9);
  const std::vector<Face> b = mergeCoplanarFaces(triangles, 1e-9);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].vertices, b[i].vertices);
}

// The real levels: triangulate every face in-process, merge, and compare with the polygon
// OBJ: within 1% of its face count, with the same area per brush.
class QuakeLevels : public ::testing::TestWithParam<const char*> {};

TEST_P(QuakeLevels, triangulatedLevelMergesBackToItsPolygonCount) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/" + GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  Diagnostics diagnostics;
  const Map polygons = readObjFile(path, diagnostics);
  Map triangles = polygons;
  size_t triangleCount = 0;
  for (size_t b = 0; b < triangles.brushes.size(); ++b) {
    triangles.brushes[b].faces = triangulate(polygons.brushes[b].faces, b % 3);
    triangleCount += triangles.brushes[b].faces.size();
  }
  MergeReport report;
  const Map merged = mergeCoplanarTriangles(triangles, &report);
  const size_t polygonCount = polygons.faceCount();
  const size_t mergedCount = merged.faceCount();
  std::printf("%s: %zu polygons, %zu triangles, %zu after merging (%+.3f%%)\n", GetParam(), polygonCount, triangleCount,
              mergedCount, 100.0 * (double(mergedCount) - double(polygonCount)) / double(polygonCount));
  EXPECT_EQ(report.inputTriangles + report.otherFaces, triangleCount);
  EXPECT_EQ(report.mergedPolygons + report.otherFaces, mergedCount);
  EXPECT_LE(std::abs(double(mergedCount) - double(polygonCount)), 0.01 * double(polygonCount));
  EXPECT_LT(mergedCount, triangleCount);

  double maxAbs = 0;
  for (const Brush& brush : polygons.brushes)
    for (const Face& f : brush.faces)
      for (const Vertex& v : f.vertices)
        maxAbs = std::max({maxAbs, std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)});
  const double epsilon = Tolerance::forExtent(maxAbs).distance;
  for (size_t b = 0; b < merged.brushes.size(); ++b) {
    SCOPED_TRACE(merged.brushes[b].name);
    std::vector<Face> brushTriangles;
    for (const Face& f : triangles.brushes[b].faces) {
      if (polygonPlane(f.vertices)) brushTriangles.push_back(f);
    }
    std::vector<Face> brushMerged;
    for (const Face& f : merged.brushes[b].faces) {
      if (polygonPlane(f.vertices)) brushMerged.push_back(f);
    }
    double areaIn = 0, areaOut = 0;
    for (const Face& f : brushTriangles) areaIn += polygonArea(f.vertices);
    for (const Face& f : brushMerged) areaOut += polygonArea(f.vertices);
    EXPECT_NEAR(areaOut, areaIn, 1e-9 * std::max(1.0, areaIn));
    if (b % 25 == 0) expectSameCoverage(brushTriangles, brushMerged, epsilon);
  }
}

INSTANTIATE_TEST_SUITE_P(real, QuakeLevels,
                         ::testing::Values("qbspfeatures.obj", "q1_mountain.obj", "retrojam1_ericw.obj"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace gbsp
