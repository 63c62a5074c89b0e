// Polygon classification and splitting (lib/gbsp/geom/polygon.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gbsp/geom/box.h"
#include "gbsp/geom/polygon.h"

namespace gbsp {
namespace {

Vertex vertex(double x, double y, double z, double u, double v) { return Vertex{{x, y, z}, {0, 0, 1}, {u, v}}; }

// The seed's figure 0.7: triangle A, B, C cut by a plane with A alone on the negative side.
TEST(splitPolygon, seedTriangleKeepsOrderAndInterpolatesAttributes) {
  const Vertex a = vertex(0, -1, 0, 0, 0);
  const Vertex b = vertex(1, 1, 0, 1, 0);
  const Vertex c = vertex(-1, 1, 0, 0, 1);
  const Plane plane{{0, 1, 0}, 0.0};  // y = 0, front is y > 0
  const std::vector<Vertex> triangle = {a, b, c};
  const SplitResult parts = splitPolygon(triangle, plane, 1e-9);
  ASSERT_EQ(parts.back.size(), 3u);   // p-: A, A2, A1
  ASSERT_EQ(parts.front.size(), 4u);  // p+: A2, B, C, A1
  const Vertex& a2 = parts.back[1];
  const Vertex& a1 = parts.back[2];
  EXPECT_EQ(parts.back[0], a);
  EXPECT_EQ(parts.front[0], a2);
  EXPECT_EQ(parts.front[1], b);
  EXPECT_EQ(parts.front[2], c);
  EXPECT_EQ(parts.front[3], a1);
  // A2 is halfway along AB, A1 halfway along CA: position and texture coordinate by the same t.
  EXPECT_DOUBLE_EQ(a2.position.x, 0.5);
  EXPECT_DOUBLE_EQ(a2.position.y, 0.0);
  EXPECT_DOUBLE_EQ(a2.uv.u, 0.5);
  EXPECT_DOUBLE_EQ(a2.uv.v, 0.0);
  EXPECT_DOUBLE_EQ(a1.position.x, -0.5);
  EXPECT_DOUBLE_EQ(a1.uv.u, 0.0);
  EXPECT_DOUBLE_EQ(a1.uv.v, 0.5);
  // Winding kept: both parts face the same way as the triangle.
  EXPECT_GT(newellVector(parts.back).z, 0.0);
  EXPECT_GT(newellVector(parts.front).z, 0.0);
  EXPECT_NEAR(polygonArea(parts.back) + polygonArea(parts.front), polygonArea(triangle), 1e-12);
}

TEST(splitPolygon, interpolatesNormalsWithTheSameParameter) {
  std::vector<Vertex> quad = {Vertex{{0, 0, 0}, {1, 0, 0}, {0, 0}}, Vertex{{4, 0, 0}, {0, 1, 0}, {1, 0}},
                              Vertex{{4, 4, 0}, {0, 1, 0}, {1, 1}}, Vertex{{0, 4, 0}, {1, 0, 0}, {0, 1}}};
  const SplitResult parts = splitPolygon(quad, Plane{{1, 0, 0}, 1.0}, 1e-9);  // x = 1: t = 0.25
  ASSERT_EQ(parts.back.size(), 4u);
  const Vertex& cut = parts.back[1];
  EXPECT_DOUBLE_EQ(cut.position.x, 1.0);
  EXPECT_DOUBLE_EQ(cut.normal.x, 0.75);
  EXPECT_DOUBLE_EQ(cut.normal.y, 0.25);
  EXPECT_DOUBLE_EQ(cut.uv.u, 0.25);
}

TEST(splitPolygon, sharedEdgeGivesBitIdenticalPoints) {
  const Vertex p{{0.1, 0.3, 0}, {}, {}};
  const Vertex q{{7.3, -2.9, 0.7}, {}, {}};
  const Plane plane{{0.6, 0.8, 0}, 0.77};
  EXPECT_EQ(edgeIntersection(p, q, plane).position, edgeIntersection(q, p, plane).position);
}

TEST(splitPolygon, verticesOnThePlaneGoToBothParts) {
  std::vector<Vertex> square = {vertex(-1, -1, 0, 0, 0), vertex(0, -1, 0, 0, 0), vertex(1, -1, 0, 0, 0),
                                vertex(1, 1, 0, 0, 0),   vertex(0, 1, 0, 0, 0),  vertex(-1, 1, 0, 0, 0)};
  const SplitResult parts = splitPolygon(square, Plane{{1, 0, 0}, 0.0}, 1e-9);
  EXPECT_EQ(parts.back.size(), 4u);
  EXPECT_EQ(parts.front.size(), 4u);
}

// Area of a part projected on z (counter-clockwise positive) and whether every vertex of it
// lies within epsilon on its side.
double areaZ(const std::vector<Vertex>& polygon) {
  double sum = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& a = polygon[i].position;
    const Vec3& b = polygon[(i + 1) % polygon.size()].position;
    sum += a.x * b.y - a.y * b.x;
  }
  return 0.5 * sum;
}

bool allOnSide(const std::vector<Vertex>& part, const Plane& plane, double epsilon, bool front) {
  for (const Vertex& v : part) {
    const double s = plane.signedDistance(v.position);
    if (front ? s < -epsilon : s > epsilon) return false;
  }
  return true;
}

// The reduced failure: a plane 1e-7 rad from a 16-gon, so that its band of epsilon holds
// several vertices on each side of the cut. The seed's rule (every ON vertex to both parts)
// makes the parts overlap; the parts must tile the polygon.
TEST(splitPolygon, nearlyParallelPlaneGivesPartsThatTileThePolygon) {
  std::vector<Vertex> polygon;
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16 + 0.1;
    polygon.push_back(vertex(10 * std::cos(a), 10 * std::sin(a), 0, 0, 0));
  }
  const double tilt = 1e-7, epsilon = 4e-7;  // band: |x| < 4 units
  const double len = std::sqrt(1 + tilt * tilt);
  const Plane plane{{tilt / len, 0, 1 / len}, 0.0};
  const SplitResult parts = splitPolygon(polygon, plane, epsilon);
  ASSERT_FALSE(parts.back.empty());
  ASSERT_FALSE(parts.front.empty());
  EXPECT_TRUE(parts.moreBack.empty() && parts.moreFront.empty());
  EXPECT_NEAR(areaZ(parts.back) + areaZ(parts.front), areaZ(polygon), 1e-9);
  EXPECT_TRUE(allOnSide(parts.back, plane, epsilon, false));
  EXPECT_TRUE(allOnSide(parts.front, plane, epsilon, true));
  // Exactly two vertices are shared (the chord's ends), none of them far into either side.
  size_t shared = 0;
  for (const Vertex& v : parts.back) shared += std::count(parts.front.begin(), parts.front.end(), v);
  EXPECT_EQ(shared, 2u);
}

// Sides that alternate (a non-planar polygon against a plane it nearly contains): the
// projected distances decide, or the fan does; either way the parts tile the polygon.
TEST(splitPolygon, alternatingSidesStillTile) {
  const double epsilon = 1e-9;
  std::vector<Vertex> polygon = {vertex(-1, -1, 3e-9, 0, 0), vertex(1, -1, -3e-9, 0, 0), vertex(1, 1, 3e-9, 0, 0),
                                 vertex(-1, 1, -3e-9, 0, 0)};
  const Plane plane{{0, 0, 1}, 0.0};
  const SplitResult parts = splitPolygon(polygon, plane, epsilon);
  EXPECT_EQ(parts.reclassified, 1u);
  double total = areaZ(parts.back) + areaZ(parts.front);
  for (const auto& part : parts.moreBack) {
    total += areaZ(part);
    EXPECT_TRUE(allOnSide(part, plane, epsilon, false));
  }
  for (const auto& part : parts.moreFront) {
    total += areaZ(part);
    EXPECT_TRUE(allOnSide(part, plane, epsilon, true));
  }
  EXPECT_NEAR(total, areaZ(polygon), 1e-12);
  EXPECT_TRUE(allOnSide(parts.back, plane, epsilon, false));
  EXPECT_TRUE(allOnSide(parts.front, plane, epsilon, true));
}

TEST(classifyPolygon, reportsAllFourCases) {
  std::vector<Vertex> tri = {vertex(0, 0, 1, 0, 0), vertex(1, 0, 1, 0, 0), vertex(0, 1, 1, 0, 0)};
  EXPECT_EQ(classifyPolygon(tri, Plane{{0, 0, 1}, 0.0}, 1e-9), Classification::Front);
  EXPECT_EQ(classifyPolygon(tri, Plane{{0, 0, 1}, 2.0}, 1e-9), Classification::Back);
  EXPECT_EQ(classifyPolygon(tri, Plane{{0, 0, 1}, 1.0}, 1e-9), Classification::Coincident);
  EXPECT_EQ(classifyPolygon(tri, Plane{{1, 0, 0}, 0.5}, 1e-9), Classification::Spanning);
  // Within epsilon counts as on the plane.
  EXPECT_EQ(classifyPolygon(tri, Plane{{0, 0, 1}, 1.0 + 1e-12}, 1e-9), Classification::Coincident);
}

}  // namespace
// The positions-only cut that portals and leaf cells use.
double area(const std::vector<Vec3>& points) {
  Vec3 sum{0, 0, 0};
  for (size_t i = 0; i < points.size(); ++i) sum = sum + cross(points[i], points[(i + 1) % points.size()]);
  return 0.5 * length(sum);
}

TEST(splitConvexPoints, cutsASquareIntoPartsThatAddUpAndReportsEachWholeCase) {
  const std::vector<Vec3> square = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
  std::vector<Vec3> back, front, on;
  EXPECT_EQ(splitConvexPoints(square, Plane{{1, 0, 0}, 1.0}, 1e-9, back, front, &on), Classification::Spanning);
  EXPECT_DOUBLE_EQ(area(back), 4.0);
  EXPECT_DOUBLE_EQ(area(front), 12.0);
  EXPECT_EQ(on.size(), 2u);  // the two crossing points
  for (const Vec3& p : on) EXPECT_EQ(p.x, 1.0);
  // Through two corners: they are on the plane and go to both parts.
  on.clear();
  const double s = std::sqrt(0.5);
  EXPECT_EQ(splitConvexPoints(square, Plane{{s, -s, 0}, 0.0}, 1e-9, back, front, &on), Classification::Spanning);
  EXPECT_EQ(back.size(), 3u);
  EXPECT_EQ(front.size(), 3u);
  EXPECT_EQ(on.size(), 2u);
  // Wholly on one side, or on the plane itself.
  EXPECT_EQ(splitConvexPoints(square, Plane{{1, 0, 0}, 5.0}, 1e-9, back, front), Classification::Back);
  EXPECT_EQ(back, square);
  EXPECT_TRUE(front.empty());
  EXPECT_EQ(splitConvexPoints(square, Plane{{1, 0, 0}, 0.0}, 1e-9, back, front), Classification::Front);
  EXPECT_EQ(front, square);
  EXPECT_EQ(splitConvexPoints(square, Plane{{0, 0, 1}, 0.0}, 1e-9, back, front), Classification::Coincident);
  EXPECT_TRUE(back.empty() && front.empty());
}

// The one box (lib/gbsp/geom/box.h): grown from none() point by point, inclusive corners, and
// overlap with a margin on both boxes' sides.
TEST(geomBox, growsFromNoneAndTestsOverlapAndContainment) {
  Box box;  // Box{} holds nothing, as Box::none()
  EXPECT_TRUE(box.empty());
  EXPECT_TRUE(Box::none().empty());
  EXPECT_FALSE(box.contains(Vec3{}));
  box.extend(Vec3{1, 2, 3});
  EXPECT_FALSE(box.empty());
  box.extend(Vec3{-1, 4, 0});
  EXPECT_EQ(box.min, (Vec3{-1, 2, 0}));
  EXPECT_EQ(box.max, (Vec3{1, 4, 3}));
  EXPECT_TRUE(box.contains(Vec3{1, 4, 3}));  // corners are inside
  EXPECT_FALSE(box.contains(Vec3{1, 4, 3.5}));
  Box other = Box::none();
  other.extend(Box::none());  // an empty box adds nothing
  EXPECT_TRUE(other.empty());
  other.extend(Box{{1.5, 2, 0}, {2, 3, 1}});
  EXPECT_FALSE(box.overlaps(other));
  EXPECT_FALSE(other.overlaps(box, 0.4));
  EXPECT_TRUE(box.overlaps(other, 0.5));  // 0.5 apart along x: touching with the margin
  EXPECT_TRUE(other.overlaps(box, 0.5));
  EXPECT_TRUE(box.overlaps(box));
}

}  // namespace gbsp
