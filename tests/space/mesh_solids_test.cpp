// Closed non-convex meshes as solids (docs/queries.md, "Which brushes are solid"): an L-shaped
// block, a square ring with a hole, a bumpy triangle-mesh "statue" and an L whose long wall is
// one quad against two short ones (T-junctions), against a brute-force inside test of their
// own (the generalized winding number: the faces' solid angles over 4π) at random points and
// along random segments; an open mesh and an inward-facing one stay surfaces only; the oracle
// verifies the trees with 0 violations and finds a leaf planted with the wrong contents.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/space/leaves.h"
#include "gbsp/verify/verify.h"
#include "scenes.h"
#include "test_maps.h"

namespace gbsp {
namespace {

using Triangle = std::array<Vec3, 3>;

Brush meshBrush(const std::string& name, const std::vector<Vec3>& points,
                const std::vector<std::vector<uint32_t>>& faces, Contents contents = Contents::Solid) {
  Brush brush;
  brush.name = name;
  brush.contents = uint32_t(contents);
  for (const std::vector<uint32_t>& loop : faces) {
    Face face;
    for (uint32_t i : loop) {
      Vertex v;
      v.position = points[i];
      face.vertices.push_back(v);
    }
    brush.faces.push_back(std::move(face));
  }
  return brush;
}

// The outward unit-square faces of a set of unit voxels (x, y, z integers), vertices shared,
// moved by `origin`: every boundary face of a voxel that has no neighbour there.
Brush voxelBrush(const std::string& name, const std::set<std::tuple<int, int, int>>& voxels, const Vec3& origin,
                 Contents contents = Contents::Solid) {
  std::vector<Vec3> points;
  std::vector<std::vector<uint32_t>> faces;
  std::map<std::tuple<int, int, int>, uint32_t> index;
  auto vertex = [&](int x, int y, int z) {
    auto [it, added] = index.try_emplace({x, y, z}, static_cast<uint32_t>(points.size()));
    if (added) points.push_back(origin + Vec3{double(x), double(y), double(z)});
    return it->second;
  };
  for (const auto& [x, y, z] : voxels) {
    auto empty = [&](int dx, int dy, int dz) { return !voxels.count({x + dx, y + dy, z + dz}); };
    // Counter-clockwise seen from outside.
    if (empty(-1, 0, 0))
      faces.push_back({vertex(x, y, z), vertex(x, y, z + 1), vertex(x, y + 1, z + 1), vertex(x, y + 1, z)});
    if (empty(1, 0, 0))
      faces.push_back(
          {vertex(x + 1, y, z), vertex(x + 1, y + 1, z), vertex(x + 1, y + 1, z + 1), vertex(x + 1, y, z + 1)});
    if (empty(0, -1, 0))
      faces.push_back({vertex(x, y, z), vertex(x + 1, y, z), vertex(x + 1, y, z + 1), vertex(x, y, z + 1)});
    if (empty(0, 1, 0))
      faces.push_back(
          {vertex(x, y + 1, z), vertex(x, y + 1, z + 1), vertex(x + 1, y + 1, z + 1), vertex(x + 1, y + 1, z)});
    if (empty(0, 0, -1))
      faces.push_back({vertex(x, y, z), vertex(x, y + 1, z), vertex(x + 1, y + 1, z), vertex(x + 1, y, z)});
    if (empty(0, 0, 1))
      faces.push_back(
          {vertex(x, y, z + 1), vertex(x + 1, y, z + 1), vertex(x + 1, y + 1, z + 1), vertex(x, y + 1, z + 1)});
  }
  return meshBrush(name, points, faces, contents);
}

// An L of three voxels, two high.
Brush lShape(const Vec3& origin, Contents contents = Contents::Solid) {
  return voxelBrush("L", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, origin, contents);
}

// A square ring: 3×3 voxels without the middle one.
Brush ring(const Vec3& origin, Contents contents = Contents::Solid) {
  std::set<std::tuple<int, int, int>> voxels;
  for (int x = 0; x < 3; ++x) {
    for (int y = 0; y < 3; ++y) {
      if (x != 1 || y != 1) voxels.insert({x, y, 0});
    }
  }
  return voxelBrush("ring", voxels, origin, contents);
}

// A bumpy sphere of triangles (radius 1 ± 0.35 in a pattern of lobes): closed, non-convex.
Brush statue(const Vec3& center, double scale, int rings = 10, int segments = 16) {
  std::vector<Vec3> points;
  auto at = [&](double theta, double phi) {
    const double r = scale * (1.0 + 0.35 * std::sin(3.0 * phi) * std::sin(2.0 * theta));
    return center + Vec3{r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi), r * std::cos(theta)};
  };
  const double pi = std::acos(-1.0);
  points.push_back(center + Vec3{0, 0, scale});  // north pole
  for (int i = 1; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) points.push_back(at(pi * i / rings, 2.0 * pi * j / segments));
  }
  points.push_back(center - Vec3{0, 0, scale});  // south pole
  const uint32_t south = static_cast<uint32_t>(points.size() - 1);
  auto ringVertex = [&](int i, int j) { return static_cast<uint32_t>(1 + (i - 1) * segments + (j % segments)); };
  std::vector<std::vector<uint32_t>> faces;
  for (int j = 0; j < segments; ++j) faces.push_back({0, ringVertex(1, j), ringVertex(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      faces.push_back({ringVertex(i, j), ringVertex(i + 1, j), ringVertex(i + 1, j + 1)});
      faces.push_back({ringVertex(i, j), ringVertex(i + 1, j + 1), ringVertex(i, j + 1)});
    }
  }
  for (int j = 0; j < segments; ++j) faces.push_back({south, ringVertex(rings - 1, j + 1), ringVertex(rings - 1, j)});
  return meshBrush("statue", points, faces);
}

// The L of lShape with its south wall (y = 0, x from 0 to 2) as one quad per storey: its top
// and bottom edges meet the two unit squares above and below them (T-junctions).
Brush lShapeWithLongWall(const Vec3& origin) {
  Brush brush = lShape(origin);
  std::vector<Face> kept;
  for (const Face& face : brush.faces) {
    bool south = true;
    for (const Vertex& v : face.vertices) south &= v.position.y == origin.y;
    if (!south) kept.push_back(face);
  }
  for (int z = 0; z < 2; ++z) {
    Face wall;
    for (const Vec3& p :
         {Vec3{0, 0, double(z)}, Vec3{2, 0, double(z)}, Vec3{2, 0, double(z + 1)}, Vec3{0, 0, double(z + 1)}}) {
      Vertex v;
      v.position = origin + p;
      wall.vertices.push_back(v);
    }
    kept.push_back(wall);
  }
  brush.faces = kept;
  return brush;
}

// Every face's corners moved apart by up to `amount` on each axis (pseudo-random), as a glTF
// exporter writing each triangle's own rounded copies of its corners would: only welding
// within the tolerance closes the surface again.
Brush jittered(Brush brush, double amount, uint64_t seed) {
  scenes::Random random(seed);
  for (Face& face : brush.faces) {
    for (Vertex& v : face.vertices) {
      v.position = v.position + Vec3{random.uniform(-amount, amount), random.uniform(-amount, amount),
                                     random.uniform(-amount, amount)};
    }
  }
  return brush;
}

Brush reversed(Brush brush) {
  for (Face& face : brush.faces) std::reverse(face.vertices.begin(), face.vertices.end());
  return brush;
}

// A closed room [0,12]^3 inside walls one unit thick, holding `extra`.
Map roomWith(std::vector<Brush> extra) {
  std::vector<Brush> brushes = {
      scenes::box("floor", {-1, -1, -1}, {13, 13, 0}), scenes::box("ceiling", {-1, -1, 12}, {13, 13, 13}),
      scenes::box("west", {-1, -1, 0}, {0, 13, 12}),   scenes::box("east", {12, -1, 0}, {13, 13, 12}),
      scenes::box("south", {0, -1, 0}, {12, 0, 12}),   scenes::box("north", {0, 12, 0}, {12, 13, 12})};
  for (Brush& b : brushes) b.contents = uint32_t(Contents::Solid);
  for (Brush& b : extra) brushes.push_back(std::move(b));
  return scenes::mapOf(std::move(brushes));
}

Tree compileMapOf(const Map& map) {
  Diagnostics diagnostics;
  return compileMap(map, unmergedOptions(), diagnostics).world().tree;
}

// --- brute force: generalized winding numbers of the input faces ----------------------------

struct BruteSolid {
  std::vector<Triangle> triangles;
  uint32_t contents;
};

std::vector<BruteSolid> bruteSolids(const std::vector<Brush>& brushes) {
  std::vector<BruteSolid> out;
  for (const Brush& brush : brushes) {
    BruteSolid solid{{}, brush.contents};
    for (const Face& face : brush.faces) {
      for (size_t i = 1; i + 1 < face.vertices.size(); ++i) {
        solid.triangles.push_back(
            {face.vertices[0].position, face.vertices[i].position, face.vertices[i + 1].position});
      }
    }
    out.push_back(std::move(solid));
  }
  return out;
}

// The solid angle of triangle t seen from p over 4π (Van Oosterom and Strackee), summed.
double windingNumber(const std::vector<Triangle>& triangles, const Vec3& p) {
  double sum = 0.0;
  for (const Triangle& t : triangles) {
    const Vec3 a = t[0] - p, b = t[1] - p, c = t[2] - p;
    const double la = length(a), lb = length(b), lc = length(c);
    const double numerator = dot(a, cross(b, c));
    const double denominator = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    sum += 2.0 * std::atan2(numerator, denominator);
  }
  return sum / (4.0 * std::acos(-1.0));
}

// The distance from p to triangle t (the closest point by regions, after Ericson).
double distanceToTriangle(const Vec3& p, const Triangle& t) {
  const Vec3 ab = t[1] - t[0], ac = t[2] - t[0], ap = p - t[0];
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return length(ap);
  const Vec3 bp = p - t[1];
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return length(bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return length(ap - ab * (d1 / (d1 - d3)));
  const Vec3 cp = p - t[2];
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return length(cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return length(ap - ac * (d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return length(bp - (t[2] - t[1]) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
  const double denominator = 1.0 / (va + vb + vc);
  return length(ap - ab * (vb * denominator) - ac * (vc * denominator));
}

// The strongest contents of the solids winding around p (at least once); false when p lies
// within `tolerance` of a face.
bool bruteContents(const std::vector<BruteSolid>& solids, const Vec3& p, double tolerance, uint32_t& contents) {
  int best = contentsStrength(Contents::Empty);
  contents = uint32_t(Contents::Empty);
  for (const BruteSolid& solid : solids) {
    for (const Triangle& t : solid.triangles) {
      if (distanceToTriangle(p, t) <= tolerance) return false;
    }
    if (windingNumber(solid.triangles, p) < 0.5) continue;
    const int strength = contentsStrength(static_cast<Contents>(solid.contents));
    if (strength > best) best = strength, contents = solid.contents;
  }
  return true;
}

struct Agreement {
  uint32_t tested = 0, agreed = 0, inMesh = 0;
};

// Random points in the box lo..hi: the tree's point contents against the brute force.
Agreement randomPoints(const Tree& tree, const std::vector<BruteSolid>& solids, const std::vector<BruteSolid>& meshes,
                       const Vec3& lo, const Vec3& hi, uint32_t count, uint64_t seed) {
  scenes::Random random(seed);
  Agreement a;
  for (uint32_t k = 0; k < count; ++k) {
    const Vec3 p{random.uniform(lo.x, hi.x), random.uniform(lo.y, hi.y), random.uniform(lo.z, hi.z)};
    uint32_t expected = 0, mesh = 0;
    if (!bruteContents(solids, p, 1e-6, expected)) continue;
    ++a.tested;
    if (bruteContents(meshes, p, 1e-6, mesh) && mesh != uint32_t(Contents::Empty)) ++a.inMesh;
    const uint32_t got = pointContents(tree, p).contents;
    if (got == expected)
      ++a.agreed;
    else
      ADD_FAILURE() << "point (" << p.x << ", " << p.y << ", " << p.z << ") is " << contentsName(got)
                    << " in the tree, " << contentsName(expected) << " by brute force";
  }
  return a;
}

// Random segments: the tree's first hit against the brute force (the segment's crossings with
// every face, the winding number between consecutive ones). Segments with two crossings closer
// than `tolerance`, or one within it of an end, are skipped.
uint32_t randomTraces(const Tree& tree, const std::vector<BruteSolid>& solids, const Vec3& lo, const Vec3& hi,
                      uint32_t count, uint64_t seed) {
  scenes::Random random(seed);
  const double tolerance = 1e-6;
  uint32_t compared = 0;
  for (uint32_t k = 0; k < count; ++k) {
    const Vec3 a{random.uniform(lo.x, hi.x), random.uniform(lo.y, hi.y), random.uniform(lo.z, hi.z)};
    const Vec3 b{random.uniform(lo.x, hi.x), random.uniform(lo.y, hi.y), random.uniform(lo.z, hi.z)};
    const Vec3 d = b - a;
    std::vector<double> breaks{0.0, 1.0};
    for (const BruteSolid& solid : solids) {
      for (const Triangle& t : solid.triangles) {
        // Möller–Trumbore.
        const Vec3 e1 = t[1] - t[0], e2 = t[2] - t[0], h = cross(d, e2);
        const double det = dot(e1, h);
        if (std::abs(det) < 1e-14) continue;
        const Vec3 s = a - t[0];
        const double u = dot(s, h) / det;
        const Vec3 q = cross(s, e1);
        const double v = dot(d, q) / det, w = dot(e2, q) / det;
        if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9 || w < 0.0 || w > 1.0) continue;
        breaks.push_back(w);
      }
    }
    std::sort(breaks.begin(), breaks.end());
    bool ambiguous = false;
    for (size_t i = 0; i + 1 < breaks.size(); ++i) ambiguous |= (breaks[i + 1] - breaks[i]) * length(d) < tolerance;
    if (ambiguous) continue;
    bool startSolid = false, hit = false;
    double firstHit = 2.0;
    bool previous = false;
    for (size_t i = 0; i + 1 < breaks.size(); ++i) {
      uint32_t contents = 0;
      const Vec3 mid = a + d * (0.5 * (breaks[i] + breaks[i + 1]));
      if (!bruteContents(solids, mid, 0.0, contents)) ADD_FAILURE() << "a midpoint on a face";
      const bool solid = (kTraceSolidMask & contentsBit(static_cast<Contents>(contents))) != 0;
      if (i == 0) startSolid = solid;
      if (i > 0 && solid && !previous && !hit) hit = true, firstHit = breaks[i];
      previous = solid;
    }
    const TraceResult trace = traceLine(tree, a, b);
    ++compared;
    EXPECT_EQ(trace.startSolid, startSolid) << "segment " << k;
    EXPECT_EQ(trace.hit, hit) << "segment " << k;
    if (hit && trace.hit) {
      EXPECT_NEAR(trace.hitFraction, firstHit, 1e-9) << "segment " << k;
    }
  }
  return compared;
}

struct Scene {
  std::string name;
  std::vector<Brush> meshes;
};

std::vector<Scene> scenesWithMeshes() {
  return {
      {"L", {lShape({2.25, 3.5, 1.125})}},
      {"ring", {ring({4.5, 4.25, 6.75})}},
      {"statue", {statue({6.1, 5.9, 5.7}, 3.3)}},
      {"long wall", {lShapeWithLongWall({3.125, 2.75, 4.5})}},
      {"statue of unwelded corners", {jittered(statue({6.1, 5.9, 5.7}, 3.3), 1e-9, 3)}},
      {"together",
       {lShape({1.5, 1.5, 1.5}), ring({7.25, 1.5, 2.0}, Contents::Water), statue({6.0, 7.0, 7.5}, 2.6),
        scenes::box("crate", {2.0, 8.0, 2.0}, {4.5, 10.5, 4.5})}},
  };
}

TEST(meshSolids, closedNonConvexMeshesFillTheLeavesTheyHoldAndTracesStopAtThem) {
  for (const Scene& scene : scenesWithMeshes()) {
    std::vector<Brush> meshes = scene.meshes;
    for (Brush& b : meshes) {
      if (b.contents == uint32_t(Contents::Empty)) b.contents = uint32_t(Contents::Solid);
    }
    const Map map = roomWith(meshes);
    Tree tree = compileMapOf(map);
    const LeafContentsReport leaves = assignLeafContents(tree);
    EXPECT_EQ(leaves.surfaceBrushes, 0u) << scene.name;
    EXPECT_GE(leaves.meshBrushes, 1u) << scene.name;
    const std::vector<BruteSolid> solids = bruteSolids(map.brushes), meshSolids = bruteSolids(meshes);
    // Points and segments near the meshes: their box, grown by a unit (within the room).
    Vec3 lo{12, 12, 12}, hi{0, 0, 0};
    for (const Brush& b : meshes) {
      for (const Face& f : b.faces) {
        for (const Vertex& v : f.vertices) {
          lo = {std::min(lo.x, v.position.x - 1), std::min(lo.y, v.position.y - 1), std::min(lo.z, v.position.z - 1)};
          hi = {std::max(hi.x, v.position.x + 1), std::max(hi.y, v.position.y + 1), std::max(hi.z, v.position.z + 1)};
        }
      }
    }
    lo = {std::max(lo.x, 0.0), std::max(lo.y, 0.0), std::max(lo.z, 0.0)};
    hi = {std::min(hi.x, 12.0), std::min(hi.y, 12.0), std::min(hi.z, 12.0)};
    const Agreement a = randomPoints(tree, solids, meshSolids, lo, hi, 3000, 11);
    EXPECT_EQ(a.agreed, a.tested) << scene.name;
    EXPECT_GE(a.tested, 2900u) << scene.name;
    EXPECT_GE(a.inMesh, 200u) << scene.name << ": too few points inside the meshes";
    EXPECT_GE(randomTraces(tree, solids, lo, hi, 300, 5), 250u) << scene.name;
    const VerifyReport report = verifyTree(tree);
    EXPECT_TRUE(report.ok()) << scene.name << "\n" << formatVerifyReport(report);
    EXPECT_EQ(report.leafContents.tested + report.leavesUncertified, tree.leaves.size());
    EXPECT_LE(report.leavesUncertified, tree.leaves.size() / 100) << scene.name;
    EXPECT_GE(report.traces.tested, 200u) << scene.name;
    std::printf("%s: %u/%u points agree (%u in a mesh); %zu leaves, %llu checked by the oracle, %u uncertified\n",
                scene.name.c_str(), a.agreed, a.tested, a.inMesh, tree.leaves.size(),
                static_cast<unsigned long long>(report.leafContents.tested), report.leavesUncertified);
  }
}

TEST(meshSolids, theRingsHoleAndTheLsNotchAreEmpty) {
  const Tree tree = compileMapOf(roomWith({lShape({2, 2, 2}), ring({6, 6, 6})}));
  auto at = [&](const Vec3& p) { return std::string(contentsName(pointContents(tree, p).contents)); };
  EXPECT_EQ(at({2.5, 2.5, 2.5}), "solid");
  EXPECT_EQ(at({3.5, 2.5, 3.5}), "solid");
  EXPECT_EQ(at({3.5, 3.5, 2.5}), "empty");  // the notch of the L
  EXPECT_EQ(at({6.5, 6.5, 6.5}), "solid");
  EXPECT_EQ(at({8.5, 8.5, 6.5}), "solid");
  EXPECT_EQ(at({7.5, 7.5, 6.5}), "empty");                                   // the ring's hole
  const TraceResult down = traceLine(tree, {7.5, 7.5, 11}, {7.5, 7.5, -1});  // through the hole to the floor
  EXPECT_TRUE(down.hit);
  EXPECT_NEAR(down.hitFraction, 11.0 / 12.0, 1e-12);
  const TraceResult across = traceLine(tree, {5, 7.5, 6.5}, {10, 7.5, 6.5});  // into the ring's side
  EXPECT_TRUE(across.hit);
  EXPECT_NEAR(across.hitFraction, 0.2, 1e-12);
}

TEST(meshSolids, openAndInwardMeshesStaySurfaces) {
  Brush open = statue({6, 6, 6}, 3);
  open.faces.erase(open.faces.begin() + 20, open.faces.begin() + 23);  // three triangles missing
  Diagnostics diagnostics;
  Tree tree = compileMap(roomWith({open, reversed(lShape({2, 2, 2}))}), unmergedOptions(), diagnostics).world().tree;
  uint32_t inwardWarnings = 0, openWarnings = 0;
  for (const Diagnostic& d : diagnostics.list()) {
    inwardWarnings += d.message.find("brush faces inward") != std::string::npos;
    openWarnings += d.message.find("brush is not closed") != std::string::npos;
  }
  EXPECT_EQ(inwardWarnings, 1u);
  EXPECT_EQ(openWarnings, 1u);
  const LeafContentsReport report = assignLeafContents(tree);
  EXPECT_EQ(report.surfaceBrushes, 2u);
  EXPECT_EQ(report.invertedBrushes, 1u);
  EXPECT_EQ(report.meshBrushes, 0u);
  EXPECT_EQ(report.solidBrushes, 6u);  // the walls
  EXPECT_EQ(std::string(contentsName(pointContents(tree, {6, 6, 6}).contents)), "empty");
  EXPECT_EQ(std::string(contentsName(pointContents(tree, {2.5, 2.5, 2.5}).contents)), "empty");
  EXPECT_EQ(std::string(contentsName(pointContents(tree, {-0.5, 6, 6}).contents)), "solid");
  const VerifyReport verify = verifyTree(tree);
  EXPECT_TRUE(verify.ok()) << formatVerifyReport(verify);
}

// Hidden-face removal follows from the leaf contents: the L's bottom, sunk into the floor, and a
// crate wholly inside the L face only solid, so they are removed; the L's top faces the air.
TEST(meshSolids, buriedMeshFacesAndWhatTheMeshHoldsAreHidden) {
  Map map = roomWith({lShape({2, 2, -0.5}), scenes::box("crate", {2.25, 2.25, 0.75}, {2.75, 2.75, 1.25})});
  map.brushes.back().contents = uint32_t(Contents::Solid);
  MapEntity start;
  start.keyValues = {{"classname", "info_player_start"}, {"origin", "9 9 9"}};
  start.origin = Vec3{9, 9, 9};
  map.entities.push_back(start);
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.fill = true;
  const CompileOutput out = compileMap(map, options, diagnostics);
  const Tree& tree = out.world().tree;
  EXPECT_EQ(out.world().leaves.meshBrushes, 1u);
  auto brushName = [&](const Fragment& f) { return tree.brushes[tree.sourcePolygons[f.sourcePolygon].brush].name; };
  auto centroidZ = [&](const Fragment& f) {
    double z = 0.0;
    for (uint32_t k = 0; k < f.vertexCount; ++k) z += tree.vertices[f.firstVertex + k].z;
    return z / f.vertexCount;
  };
  auto area = [&](const Fragment& f) {
    Vec3 sum;
    const Vec3 a = tree.vertices[f.firstVertex];
    for (uint32_t k = 1; k + 1 < f.vertexCount; ++k)
      sum = sum + cross(tree.vertices[f.firstVertex + k] - a, tree.vertices[f.firstVertex + k + 1] - a);
    return 0.5 * length(sum);
  };
  double drawnTop = 0.0;
  uint32_t hiddenBottom = 0, hiddenCrate = 0;
  for (const Fragment& f : tree.fragments) {
    EXPECT_NE(brushName(f), "crate") << "a fragment of the crate inside the L is drawn";
    if (brushName(f) == "L") {
      EXPECT_GT(centroidZ(f), -0.5) << "a fragment of the L's buried bottom is drawn";
      if (centroidZ(f) == 1.5) drawnTop += area(f);
    }
  }
  for (const HiddenFragment& h : tree.hiddenFragments) {
    hiddenCrate += brushName(h.fragment) == "crate";
    hiddenBottom += brushName(h.fragment) == "L" && centroidZ(h.fragment) == -0.5;
  }
  EXPECT_NEAR(drawnTop, 3.0, 1e-9);  // the top of the L, three unit squares, is drawn whole
  EXPECT_GE(hiddenBottom, 3u);
  EXPECT_GE(hiddenCrate, 6u);
  const VerifyReport report = verifyTree(tree);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  EXPECT_EQ(report.hidden.tested, tree.hiddenFragments.size());
}

// Turns a brush about its vertex mean by the rotation that takes +z to `axis` (Rodrigues).
Brush rotated(Brush brush, Vec3 axis) {
  axis = axis * (1.0 / length(axis));
  const Vec3 z{0, 0, 1};
  Vec3 k = cross(z, axis);
  const double sine = length(k), cosine = dot(z, axis);
  if (sine > 0.0) k = k * (1.0 / sine);
  Vec3 mean;
  size_t count = 0;
  for (const Face& f : brush.faces) {
    for (const Vertex& v : f.vertices) mean = mean + v.position, ++count;
  }
  mean = mean * (1.0 / double(count));
  for (Face& f : brush.faces) {
    for (Vertex& v : f.vertices) {
      const Vec3 p = v.position - mean;
      v.position = mean + p * cosine + cross(k, p) * sine + k * (dot(k, p) * (1.0 - cosine));
    }
  }
  return brush;
}

// Whether every edge of the brush's faces (by position) is run once each way.
bool edgeManifold(const Brush& brush) {
  std::map<std::pair<std::tuple<double, double, double>, std::tuple<double, double, double>>, int> edges;
  auto key = [](const Vec3& p) { return std::make_tuple(p.x, p.y, p.z); };
  for (const Face& f : brush.faces) {
    for (size_t i = 0; i < f.vertices.size(); ++i) {
      ++edges[{key(f.vertices[i].position), key(f.vertices[(i + 1) % f.vertices.size()].position)}];
    }
  }
  for (const auto& [edge, n] : edges) {
    const auto reverse = edges.find({edge.second, edge.first});
    if (n != 1 || reverse == edges.end() || reverse->second != 1) return false;
  }
  return true;
}

// Random voxel blobs (any shape: holes, several parts, parts touching along an edge, which is
// not a manifold), turned to a random axis: the tree and the oracle agree on every one, and
// where the blob is a closed manifold, the points agree with its winding number.
TEST(meshSolids, randomTurnedVoxelBlobsVerifyAndAgreeWithTheirWindingNumber) {
  scenes::Random random(17);
  uint32_t solids = 0, surfaces = 0;
  for (int seed = 0; seed < 40; ++seed) {
    // Grown from the middle voxel of a 3×3×3 block, face neighbour by face neighbour.
    std::set<std::tuple<int, int, int>> voxels{{1, 1, 1}};
    const int count = random.integer(3, 14);
    while (static_cast<int>(voxels.size()) < count) {
      auto it = voxels.begin();
      std::advance(it, random.integer(0, static_cast<int>(voxels.size()) - 1));
      auto [x, y, z] = *it;
      const int axis = random.integer(0, 2), step = random.integer(0, 1) ? 1 : -1;
      (axis == 0 ? x : axis == 1 ? y : z) += step;
      if (x >= 0 && x <= 2 && y >= 0 && y <= 2 && z >= 0 && z <= 2) voxels.insert({x, y, z});
    }
    Brush blob = voxelBrush("blob", voxels, {4.6, 4.3, 4.1});
    const bool manifold = edgeManifold(blob);
    blob = rotated(blob, {random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(0.2, 1)});
    const Map map = roomWith({blob});
    Tree tree = compileMapOf(map);
    const LeafContentsReport report = assignLeafContents(tree);
    EXPECT_EQ(report.meshBrushes, manifold ? 1u : 0u) << "seed " << seed;
    (manifold ? solids : surfaces) += 1;
    const VerifyReport verify = verifyTree(tree);
    EXPECT_TRUE(verify.ok()) << "seed " << seed << "\n" << formatVerifyReport(verify);
    EXPECT_LE(verify.leavesUncertified, tree.leaves.size() / 50) << "seed " << seed;
    if (!manifold) continue;
    const std::vector<BruteSolid> all = bruteSolids(map.brushes), mesh = bruteSolids({blob});
    const Agreement a = randomPoints(tree, all, mesh, {2, 2, 2}, {10, 10, 10}, 400, seed);
    EXPECT_EQ(a.agreed, a.tested) << "seed " << seed;
    EXPECT_GT(a.inMesh, 0u) << "seed " << seed;
  }
  EXPECT_GT(solids, 5u);
  std::printf("%u closed blobs, %u not manifold\n", solids, surfaces);
}

// Every leaf inside the L made empty: the oracle reports each one.
TEST(meshSolids, theOracleFindsALeafOfTheLPlantedEmpty) {
  Tree tree = compileMapOf(roomWith({lShape({2.25, 3.5, 1.125})}));
  uint32_t planted = 0;
  std::set<uint32_t> inside;  // the leaves holding the L's voxel centres
  for (const Vec3& centre : {Vec3{2.75, 4.0, 1.625}, Vec3{3.75, 4.0, 2.625}, Vec3{2.75, 5.0, 2.625}}) {
    inside.insert(pointContents(tree, centre).leaf);
  }
  for (uint32_t leaf : inside) {
    ASSERT_EQ(tree.leaves[leaf].contents, uint32_t(Contents::Solid));
    tree.leaves[leaf].contents = uint32_t(Contents::Empty);
    ++planted;
  }
  const VerifyReport report = verifyTree(tree);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.violationsByKind[size_t(ViolationKind::LeafContents)], planted) << formatVerifyReport(report);
}

// The ring's leaves made water (outside the trace mask, right in nothing else): the traces
// through the ring no longer stop where the oracle's crossings say they must.
TEST(meshSolids, theOracleFindsTracesThroughARingMadeWater) {
  Tree tree = compileMapOf(roomWith({ring({3, 3, 5})}));
  VerifyOptions options;
  options.traceSegments = 512;
  ASSERT_TRUE(verifyTree(tree, options).ok());
  uint32_t changed = 0;
  // The leaves holding the ring's eight voxel centres.
  std::set<uint32_t> ringLeaves;
  for (int x = 0; x < 3; ++x) {
    for (int y = 0; y < 3; ++y) {
      if (x != 1 || y != 1) ringLeaves.insert(pointContents(tree, {3.5 + x, 3.5 + y, 5.5}).leaf);
    }
  }
  for (uint32_t leaf : ringLeaves) tree.leaves[leaf].contents = uint32_t(Contents::Water), ++changed;
  const VerifyReport report = verifyTree(tree, options);
  EXPECT_EQ(report.violationsByKind[size_t(ViolationKind::LeafContents)], changed) << formatVerifyReport(report);
  EXPECT_GT(report.violationsByKind[size_t(ViolationKind::TraceMismatch)], 0u) << formatVerifyReport(report);
}

}  // namespace
}  // namespace gbsp
