// Convex partition (ear clipping + Hertel–Mehlhorn): the pieces are convex, use only the
// outline's vertices, and cover the outline exactly (every sample point inside the outline
// is inside exactly one piece, no point outside is in any).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gbsp/bsp/convex_partition.h"

namespace gbsp {
namespace {

std::vector<Vertex> outline2d(const std::vector<std::pair<double, double>>& points, double z = 0.0) {
  std::vector<Vertex> out;
  for (auto [x, y] : points) out.push_back(Vertex{{x, y, z}, {}, {}});
  return out;
}

double cross2(const Vec3& o, const Vec3& a, const Vec3& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Even-odd point-in-polygon test in the xy plane.
bool insideOutline(const std::vector<Vertex>& outline, double x, double y) {
  bool inside = false;
  for (size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
    const Vec3& a = outline[i].position;
    const Vec3& b = outline[j].position;
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

// Strictly inside a convex counter-clockwise piece, by more than `margin`.
int pieceContains(const std::vector<Vertex>& outline, const std::vector<uint32_t>& piece, double x, double y,
                  double margin) {
  const Vec3 p{x, y, 0};
  bool onBoundary = false;
  for (size_t k = 0; k < piece.size(); ++k) {
    const Vec3& a = outline[piece[k]].position;
    const Vec3& b = outline[piece[(k + 1) % piece.size()]].position;
    const double d = cross2(a, b, p) / std::hypot(b.x - a.x, b.y - a.y);
    if (d < -margin) return 0;
    if (d <= margin) onBoundary = true;
  }
  return onBoundary ? -1 : 1;  // -1: too close to an edge to say
}

double pieceArea(const std::vector<Vertex>& outline, const std::vector<uint32_t>& piece) {
  std::vector<Vertex> vertices;
  for (uint32_t i : piece) vertices.push_back(outline[i]);
  return polygonArea(vertices);
}

// Checks convexity, the area sum and the cover by sampling.
void expectExactConvexCover(const std::vector<Vertex>& outline, const ConvexPartition& partition, uint32_t seed) {
  ASSERT_EQ(partition.status, PartitionStatus::Ok);
  ASSERT_FALSE(partition.pieces.empty());
  const Vec3 up{0, 0, 1};
  double area = 0.0;
  for (const std::vector<uint32_t>& piece : partition.pieces) {
    ASSERT_GE(piece.size(), 3u);
    std::vector<Vertex> vertices;
    for (uint32_t i : piece) {
      ASSERT_LT(i, outline.size());
      vertices.push_back(outline[i]);
    }
    EXPECT_TRUE(outlineIsConvex(vertices, up, 1e-9));
    EXPECT_GT(newellVector(vertices).z, 0.0) << "a piece lost the winding";
    area += pieceArea(outline, piece);
  }
  EXPECT_NEAR(area, polygonArea(outline), 1e-9 * std::max(1.0, polygonArea(outline)));
  EXPECT_LE(partition.pieces.size(), outline.size() - 2);

  double minX = 1e300, minY = 1e300, maxX = -1e300, maxY = -1e300;
  for (const Vertex& v : outline) {
    minX = std::min(minX, v.position.x), maxX = std::max(maxX, v.position.x);
    minY = std::min(minY, v.position.y), maxY = std::max(maxY, v.position.y);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(minX, maxX), uy(minY, maxY);
  int inside = 0;
  for (int s = 0; s < 600; ++s) {
    const double x = ux(rng), y = uy(rng);
    int containing = 0;
    bool unsure = false;
    for (const std::vector<uint32_t>& piece : partition.pieces) {
      const int c = pieceContains(outline, piece, x, y, 1e-7);
      if (c < 0) unsure = true;
      containing += c > 0;
    }
    if (unsure) continue;
    if (insideOutline(outline, x, y)) {
      ++inside;
      EXPECT_EQ(containing, 1) << "point (" << x << ", " << y << ") inside the outline";
    } else {
      EXPECT_EQ(containing, 0) << "point (" << x << ", " << y << ") outside the outline";
    }
  }
  EXPECT_GT(inside, 0);
}

TEST(partitionConvex, lShapeGivesTwoPieces) {
  const auto outline = outline2d({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  const ConvexPartition partition = partitionConvex(outline, Vec3{0, 0, 1}, 1e-9, false);
  EXPECT_EQ(partition.pieces.size(), 2u);
  expectExactConvexCover(outline, partition, 1);
}

TEST(partitionConvex, combGivesOnePiecePerToothAndFewMore) {
  // Three teeth on a base: at least 3 convex pieces are needed, Hertel–Mehlhorn may use up
  // to 4 times the optimum; this outline's diagonals allow 4.
  const auto outline =
      outline2d({{0, 0}, {5, 0}, {5, 3}, {4, 3}, {4, 1}, {3, 1}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}});
  const ConvexPartition partition = partitionConvex(outline, Vec3{0, 0, 1}, 1e-9, false);
  EXPECT_GE(partition.pieces.size(), 3u);
  EXPECT_LE(partition.pieces.size(), 4u);
  expectExactConvexCover(outline, partition, 2);
}

TEST(partitionConvex, convexOutlineStaysOnePiece) {
  std::vector<std::pair<double, double>> points;
  for (int i = 0; i < 12; ++i) points.emplace_back(std::cos(i * M_PI / 6), std::sin(i * M_PI / 6));
  const auto outline = outline2d(points);
  const ConvexPartition partition = partitionConvex(outline, Vec3{0, 0, 1}, 1e-9, false);
  EXPECT_EQ(partition.pieces.size(), 1u);
  expectExactConvexCover(outline, partition, 3);
}

TEST(partitionConvex, randomStarShapedOutlinesAreCoveredExactly) {
  for (uint32_t seed = 1; seed <= 100; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> count(4, 40);
    std::uniform_real_distribution<double> radius(0.2, 10.0);
    const int n = count(rng);
    std::vector<std::pair<double, double>> points;
    for (int i = 0; i < n; ++i) {
      const double r = radius(rng), a = 2 * M_PI * i / n;
      points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    const auto outline = outline2d(points);
    expectExactConvexCover(outline, partitionConvex(outline, Vec3{0, 0, 1}, 1e-9, false), seed);
  }
}

TEST(partitionConvex, outlineSeenFromBelowIsPartitionedInItsOwnWinding) {
  // The L shape wound clockwise in xy is counter-clockwise seen from -z.
  auto outline = outline2d({{0, 0}, {0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}});
  const ConvexPartition partition = partitionConvex(outline, Vec3{0, 0, -1}, 1e-9, false);
  ASSERT_EQ(partition.status, PartitionStatus::Ok);
  EXPECT_EQ(partition.pieces.size(), 2u);
  double area = 0;
  for (const auto& piece : partition.pieces) {
    std::vector<Vertex> vertices;
    for (uint32_t i : piece) vertices.push_back(outline[i]);
    EXPECT_LT(newellVector(vertices).z, 0.0);
    area += polygonArea(vertices);
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(partitionConvex, selfIntersectingOutlineIsReported) {
  const auto outline = outline2d({{0, 0}, {4, 0}, {4, 4}, {0, 4}, {2, -2}});
  EXPECT_FALSE(outlineIsSimple(outline, Vec3{0, 0, 1}));
  EXPECT_EQ(partitionConvex(outline, Vec3{0, 0, 1}, 1e-9, false).status, PartitionStatus::SelfIntersecting);
}

TEST(partitionConvex, nonPlanarPiecesArePlanar) {
  // A strip folded along its middle: no merge may cross the fold.
  std::vector<Vertex> outline = {Vertex{{0, 0, 0}, {}, {}},   Vertex{{1, 0, 0}, {}, {}}, Vertex{{2, 0, 0.5}, {}, {}},
                                 Vertex{{2, 1, 0.5}, {}, {}}, Vertex{{1, 1, 0}, {}, {}}, Vertex{{0, 1, 0}, {}, {}}};
  const std::optional<Plane> plane = polygonPlane(outline);
  ASSERT_TRUE(plane);
  const ConvexPartition partition = partitionConvex(outline, plane->normal, 1e-9, true);
  ASSERT_EQ(partition.status, PartitionStatus::Ok);
  EXPECT_EQ(partition.pieces.size(), 2u);
  for (const auto& piece : partition.pieces) {
    std::vector<Vertex> vertices;
    for (uint32_t i : piece) vertices.push_back(outline[i]);
    const std::optional<Plane> own = polygonPlane(vertices);
    ASSERT_TRUE(own);
    EXPECT_LE(maxPlaneDeviation(vertices, *own), 0.5e-9);
  }
}

}  // namespace
}  // namespace gbsp
