// Joining the fill's pieces back (lib/gbsp/space/piece_merge.h): pieces that tile a convex
// region become one polygon of the same area, pieces whose union is not convex or that belong
// to different groups stay apart; on a shared level the fill with the joins draws fewer
// polygons covering the same area, its report's identity holds, the oracle finds nothing, and
// no two drawn pieces it leaves could still be joined.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/geom/polygon.h"
#include "gbsp/portals/portals.h"
#include "gbsp/space/fill.h"
#include "gbsp/space/piece_merge.h"
#include "gbsp/verify/verify.h"
#include "test_maps.h"

namespace gbsp {
namespace {

std::vector<Vertex> polygon(std::initializer_list<Vec3> points) {
  std::vector<Vertex> out;
  for (const Vec3& p : points) out.push_back({p, {0, 0, 1}, {p.x, p.y}});
  return out;
}

// Splits every piece by `plane` (the build's split), keeping both sides.
std::vector<std::vector<Vertex>> cutAll(const std::vector<std::vector<Vertex>>& pieces, const Plane& plane) {
  std::vector<std::vector<Vertex>> out;
  for (const std::vector<Vertex>& piece : pieces) {
    SplitResult parts = splitPolygon(piece, plane, 1e-9);
    if (parts.back.empty() || parts.front.empty()) {
      out.push_back(piece);
      continue;
    }
    out.push_back(std::move(parts.back));
    out.push_back(std::move(parts.front));
  }
  return out;
}

std::vector<MergedPiece> mergeAll(const std::vector<std::vector<Vertex>>& pieces, const std::vector<uint64_t>& groups) {
  std::vector<std::span<const Vertex>> spans(pieces.begin(), pieces.end());
  return mergeConvexPieces(spans, groups, 1e-9);
}

// Whether every corner turns left about +z (convex, counter-clockwise from above).
bool convexAboutZ(const std::vector<Vertex>& p) {
  for (size_t k = 0; k < p.size(); ++k) {
    const Vec3 a = p[k].position, b = p[(k + 1) % p.size()].position, c = p[(k + 2) % p.size()].position;
    if (cross(b - a, c - b).z <= 0.0) return false;
  }
  return true;
}

TEST(pieceMerge, aHexagonCutIntoPiecesAlongSeveralLinesJoinsBackIntoOne) {
  // A convex hexagon, cut by three lines into pieces that tile it (some meeting in
  // T-junctions, which join only once their neighbours have).
  const std::vector<Vertex> hexagon = polygon({{0, 0, 0}, {4, -1, 0}, {7, 1, 0}, {7, 4, 0}, {3, 6, 0}, {-1, 3, 0}});
  std::vector<std::vector<Vertex>> pieces{hexagon};
  pieces = cutAll(pieces, Plane{{1, 0, 0}, 2.5});
  pieces = cutAll(pieces, Plane{Vec3{std::sqrt(0.5), std::sqrt(0.5), 0}, 5.0});
  pieces = cutAll(pieces, Plane{{0, 1, 0}, 2.0});
  ASSERT_GE(pieces.size(), 5u);
  double pieceArea = 0.0;
  for (const std::vector<Vertex>& p : pieces) pieceArea += polygonArea(p);
  const std::vector<MergedPiece> merged = mergeAll(pieces, std::vector<uint64_t>(pieces.size(), 7));
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].joined.size(), pieces.size());
  EXPECT_EQ(merged[0].first, 0u);
  EXPECT_NEAR(polygonArea(merged[0].vertices), polygonArea(hexagon), 1e-9);
  EXPECT_NEAR(pieceArea, polygonArea(hexagon), 1e-9);
  // The collinear cut points are gone: the hexagon's six corners come back.
  EXPECT_EQ(merged[0].vertices.size(), 6u);
  EXPECT_TRUE(convexAboutZ(merged[0].vertices));
  // Attributes come along: each corner's uv is its position, as given.
  for (const Vertex& v : merged[0].vertices) {
    EXPECT_EQ(v.uv.u, v.position.x);
    EXPECT_EQ(v.uv.v, v.position.y);
  }
}

TEST(pieceMerge, piecesWhoseUnionIsNotConvexStayApart) {
  // Two triangles sharing the edge (0,0)-(2,2) whose union is a dart (a dent at (2,2)).
  const std::vector<std::vector<Vertex>> dart{polygon({{0, 0, 0}, {3, 1, 0}, {2, 2, 0}}),
                                              polygon({{2, 2, 0}, {2.5, 3.5, 0}, {0, 0, 0}})};
  EXPECT_FALSE(joinConvexPolygons(dart[0], dart[1], 1e-9));
  EXPECT_EQ(mergeAll(dart, {1, 1}).size(), 2u);
  // An L of three unit squares: two of them join into a rectangle, the third stays.
  const std::vector<std::vector<Vertex>> ell{polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}),
                                             polygon({{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}),
                                             polygon({{0, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}})};
  const std::vector<MergedPiece> merged = mergeAll(ell, {1, 1, 1});
  ASSERT_EQ(merged.size(), 2u);
  double area = 0.0;
  for (const MergedPiece& m : merged) {
    EXPECT_TRUE(convexAboutZ(m.vertices));
    area += polygonArea(m.vertices);
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
  // Sharing only a part of an edge is not a full edge.
  const std::vector<Vertex> tall = polygon({{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0}});
  const std::vector<Vertex> half = polygon({{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}});
  EXPECT_FALSE(joinConvexPolygons(tall, half, 1e-9));
}

TEST(pieceMerge, piecesOfDifferentGroupsNeverJoin) {
  const std::vector<std::vector<Vertex>> halves{polygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}),
                                                polygon({{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}})};
  ASSERT_TRUE(joinConvexPolygons(halves[0], halves[1], 1e-9));
  EXPECT_EQ(mergeAll(halves, {1, 1}).size(), 1u);
  EXPECT_EQ(mergeAll(halves, {1, 2}).size(), 2u);
}

using testing::drawnArea;

TEST(pieceMerge, theFillOfASharedLevelDrawsFewerPiecesOverTheSameArea) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/qbspfeatures.map";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared levels";
  Diagnostics diagnostics;
  CompileOptions options;
  options.fill = false;
  options.vis = "none";
  const CompileOutput out = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  const std::vector<uint8_t> outside = sealedOutside(out.world().tree, out.world().seal);
  Tree cut = out.world().tree, joined = out.world().tree;
  const FillReport cutReport = fillAndHide(cut, outside, true, false);
  const FillReport report = fillAndHide(joined, outside, true, true);
  EXPECT_EQ(cutReport.piecesMerged, 0u);
  EXPECT_GT(report.piecesMerged, 0u);
  EXPECT_LT(joined.fragments.size(), cut.fragments.size());
  EXPECT_LE(joined.hiddenFragments.size(), cut.hiddenFragments.size());
  EXPECT_EQ(cut.fragments.size() + cut.hiddenFragments.size() - joined.fragments.size() - joined.hiddenFragments.size(),
            report.piecesMerged);
  EXPECT_EQ(report.fragmentsAfter + report.hiddenFacingOutside + report.hiddenFacingOpaque + report.hiddenCovered,
            report.fragmentsBefore + report.piecesAdded - report.piecesMerged);
  EXPECT_EQ(joined.fragments.size(), report.fragmentsAfter);
  // The same area is drawn (the joins only rearrange pieces).
  EXPECT_NEAR(drawnArea(joined), drawnArea(cut), 1e-6 * drawnArea(cut));
  const VerifyReport verified = verifyTree(joined);
  EXPECT_TRUE(verified.ok()) << formatVerifyReport(verified);
  // Nothing is left to join: no two drawn pieces of one source in one node part join.
  for (const Node& node : joined.nodes) {
    for (int side = 0; side < 2; ++side) {
      const uint32_t begin = node.firstFragment + (side ? node.sameCount : 0);
      const uint32_t end = begin + (side ? node.oppositeCount : node.sameCount);
      for (uint32_t a = begin; a < end; ++a) {
        for (uint32_t b = a + 1; b < end; ++b) {
          const Fragment &fa = joined.fragments[a], &fb = joined.fragments[b];
          if (fa.sourcePolygon != fb.sourcePolygon) continue;
          const std::vector<Vertex> va = joined.fragmentVertices(fa), vb = joined.fragmentVertices(fb);
          EXPECT_FALSE(joinConvexPolygons(va, vb, joined.epsilon)) << "fragments " << a << " and " << b;
        }
      }
    }
  }
}

}  // namespace
}  // namespace gbsp
