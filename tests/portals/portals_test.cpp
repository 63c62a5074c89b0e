// Portals tile every leaf's boundary (each leaf's portals close around it, and the leaves'
// volumes add up to the box), the flood and the leak check on rooms with and without a
// hole, and the pointfile text read back (the portal file: tests/vis/portal_file_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "gbsp/model/contents.h"
#include "gbsp/portals/portals.h"
#include "gbsp/vis/portal_file.h"
#include "unit/test_maps.h"
#include "verify/float32_scenes.h"

namespace gbsp {
namespace {

using testing::boxBrush;  // contents empty: the tests below decide what seals

// A room 0..100 on each axis inside walls 10 thick; `skipWall` leaves out one wall (-1: none).
Map room(int skipWall = -1) {
  Map map;
  map.sourceFile = "room";
  const Brush walls[6] = {
      boxBrush("floor", {-10, -10, -10}, {110, 110, 0}), boxBrush("ceiling", {-10, -10, 100}, {110, 110, 110}),
      boxBrush("west", {-10, -10, 0}, {0, 110, 100}),    boxBrush("east", {100, -10, 0}, {110, 110, 100}),
      boxBrush("south", {0, -10, 0}, {100, 0, 100}),     boxBrush("north", {0, 100, 0}, {100, 110, 100})};
  for (int i = 0; i < 6; ++i) {
    if (i != skipWall) map.brushes.push_back(walls[i]);
  }
  return map;
}

Tree compile(const Map& map) {
  Diagnostics diagnostics;
  return compileMap(map, unmergedOptions(), diagnostics).world().tree;
}

// Signed area vector of a winding (parallel to its plane's normal when wound counter-clockwise about it).
Vec3 areaVector(std::span<const Vec3> w) {
  Vec3 sum{0, 0, 0};
  for (size_t i = 0; i < w.size(); ++i) sum = sum + cross(w[i], w[(i + 1) % w.size()]);
  return sum * 0.5;
}

// The point inside a leaf: the mean of its portals' points (its cell is convex and they bound it).
Vec3 leafPoint(const PortalGraph& graph, uint32_t leaf) {
  Vec3 sum{0, 0, 0};
  size_t count = 0;
  for (uint32_t id : graph.leafPortals(leaf)) {
    for (const Vec3& p : graph.winding(id)) sum = sum + p, ++count;
  }
  return sum * (1.0 / double(count));
}

// Brute force, from the map's brushes: whether `p` lies inside any brush (each brush convex).
bool insideAnyBrush(const Map& map, const Vec3& p) {
  for (const Brush& brush : map.brushes) {
    bool inside = true;
    for (const Face& face : brush.faces) {
      const auto plane = polygonPlane(face.vertices);
      if (plane && plane->signedDistance(p) > -1e-9) inside = false;
    }
    if (inside) return true;
  }
  return false;
}

std::vector<uint8_t> bruteForceOpenLeaves(const Map& map, const PortalGraph& graph) {
  std::vector<uint8_t> open(graph.leafCount());
  for (uint32_t leaf = 0; leaf < open.size(); ++leaf) open[leaf] = !insideAnyBrush(map, leafPoint(graph, leaf));
  return open;
}

// Every leaf is closed by its portals (their outward area vectors sum to zero) and the
// leaves' volumes add up to the box's.
void expectPortalsTileTheBox(const Tree& tree, const std::string& label) {
  const PortalGraph graph = buildPortals(tree);
  const Vec3 size = graph.box.max - graph.box.min;
  const double boxVolume = size.x * size.y * size.z;
  double volume = 0.0;
  size_t open = 0;
  // Slivers (leaves a splitter cut off within rounding of another plane) have almost no
  // area or volume: the closure and volume checks allow rounding at the scene's scale.
  const double extent = length(size);
  const double areaNoise = 1e-9 * extent * extent, volumeNoise = 1e-9 * extent * extent * extent;
  for (uint32_t leaf = 0; leaf < tree.leaves.size(); ++leaf) {
    Vec3 closure{0, 0, 0};
    double areas = 0.0, leafVolume = 0.0;
    ASSERT_GE(graph.leafPortals(leaf).size(), 4u) << label << " leaf " << leaf;
    for (uint32_t id : graph.leafPortals(leaf)) {
      const Portal& portal = graph.portals[id];
      ASSERT_TRUE(portal.cells[0] == leaf || portal.cells[1] == leaf);
      const Vec3 area = areaVector(graph.winding(portal)) * (portal.cells[0] == leaf ? 1.0 : -1.0);  // outward
      closure = closure + area;
      areas += length(area);
      leafVolume += dot(graph.winding(portal)[0], area) / 3.0;
    }
    EXPECT_LE(length(closure), 1e-6 * areas + areaNoise)
        << label << ": leaf " << leaf << " is not closed by its portals";
    EXPECT_GT(leafVolume, -volumeNoise) << label << " leaf " << leaf;
    volume += leafVolume;
    ++open;
  }
  EXPECT_NEAR(volume, boxVolume, 1e-7 * boxVolume) << label << ": the leaves do not fill the box";
  EXPECT_EQ(open, tree.leaves.size());
}

TEST(buildPortals, tileEveryLeafOfTheRoomAndTheBundledMaps) {
  expectPortalsTileTheBox(compile(room()), "room");
  for (const std::string& path : testing::bundledObjMaps()) expectPortalsTileTheBox(testing::compileFile(path), path);
}

TEST(buildPortals, tileEveryLeafOfTheSharedLevels) {
  const auto levels = testing::quakeMaps();
  if (levels.empty()) GTEST_SKIP() << "no shared levels";
  for (const std::string& path : levels) expectPortalsTileTheBox(testing::compileFile(path), path);
}

// The graph's tables: the windings tile the point table (each once, none overlapping), the leaf
// lists run in order through the index table, and each portal is in the list of each leaf it
// borders, once, and in no other.
void expectConsistentTables(const Tree& tree, const PortalGraph& graph, const std::string& label) {
  ASSERT_EQ(graph.leafCount(), tree.leaves.size()) << label;
  ASSERT_EQ(graph.leafPortalStart.front(), 0u) << label;
  ASSERT_EQ(graph.leafPortalStart.back(), graph.leafPortalList.size()) << label;
  ASSERT_TRUE(std::is_sorted(graph.leafPortalStart.begin(), graph.leafPortalStart.end())) << label;
  std::vector<std::pair<uint32_t, uint32_t>> spans;
  for (const Portal& portal : graph.portals) {
    ASSERT_GE(portal.pointCount, 3u) << label;
    spans.push_back({portal.firstPoint, portal.pointCount});
  }
  std::sort(spans.begin(), spans.end());
  size_t next = 0;
  for (const auto& [first, count] : spans) {
    ASSERT_EQ(first, next) << label;
    next += count;
  }
  EXPECT_EQ(next, graph.points.size()) << label;
  std::vector<uint32_t> listed(graph.portals.size(), 0);
  for (uint32_t leaf = 0; leaf < graph.leafCount(); ++leaf) {
    std::set<uint32_t> seen;
    for (uint32_t id : graph.leafPortals(leaf)) {
      ASSERT_LT(id, graph.portals.size()) << label;
      EXPECT_TRUE(seen.insert(id).second) << label << " leaf " << leaf << " lists portal " << id << " twice";
      const Portal& portal = graph.portals[id];
      EXPECT_TRUE(portal.cells[0] == leaf || portal.cells[1] == leaf) << label << " leaf " << leaf;
      ++listed[id];
    }
  }
  for (uint32_t id = 0; id < graph.portals.size(); ++id) {
    const Portal& portal = graph.portals[id];
    const uint32_t sides = (portal.cells[0] != kOutsideCell ? 1u : 0u) + (portal.cells[1] != kOutsideCell ? 1u : 0u);
    EXPECT_EQ(listed[id], sides) << label << " portal " << id;
  }
}

TEST(buildPortals, tablesHoldEachWindingOnceAndEachPortalInTheListsOfItsLeaves) {
  const Tree tree = compile(room());
  expectConsistentTables(tree, buildPortals(tree), "room");
  const auto levels = testing::quakeMaps();
  if (levels.empty()) GTEST_SKIP() << "no shared levels";
  const Tree level = testing::compileFile(levels.front());
  expectConsistentTables(level, buildPortals(level), levels.front());
}

TEST(findLeak, aClosedRoomDoesNotLeakAndItsInsideIsNotReached) {
  const Map map = room();
  const Tree tree = compile(map);
  const PortalGraph graph = buildPortals(tree);
  const std::vector<uint8_t> open = bruteForceOpenLeaves(map, graph);
  const LeakSource player{"info_player_start", {50, 50, 50}};
  const LeakReport report = findLeak(tree, graph, open, {&player, 1});
  EXPECT_FALSE(report.leaked);
  const std::vector<uint8_t> reached = floodOutside(graph, open);
  const uint32_t inside = leafAt(tree, graph.box, player.origin);
  ASSERT_NE(inside, kOutsideCell);
  EXPECT_TRUE(open[inside]);
  EXPECT_FALSE(reached[inside]);
  // Some leaf beyond the walls is reached.
  EXPECT_TRUE(reached[leafAt(tree, graph.box, Vec3{50, 50, 115})]);
}

TEST(findLeak, aRoomWithoutItsNorthWallLeaksAlongAPathToTheOutside) {
  const Map map = room(5);
  const Tree tree = compile(map);
  const PortalGraph graph = buildPortals(tree);
  const std::vector<uint8_t> open = bruteForceOpenLeaves(map, graph);
  const LeakSource sources[] = {{"light", {50, 50, 115}} /* above the ceiling: outside the room */,
                                {"info_player_start", {50, 50, 50}}};
  const LeakReport report = findLeak(tree, graph, open, sources);
  ASSERT_TRUE(report.leaked);
  EXPECT_EQ(report.source, 0u);  // the first source the void reaches
  ASSERT_GE(report.path.size(), 2u);
  EXPECT_EQ(report.path.front().z, 115.0);
  EXPECT_FALSE(graph.box.contains(report.path.back())) << "the path ends outside the bounds";
  // The player start alone leaks too: its path leaves through the missing wall (y > 100).
  const LeakReport player = findLeak(tree, graph, open, {&sources[1], 1});
  ASSERT_TRUE(player.leaked);
  bool throughNorth = false;
  for (const Vec3& p : player.path) throughNorth |= p.y >= 100.0 && p.z > 0.0 && p.z < 100.0;
  EXPECT_TRUE(throughNorth);
  // No step of the path passes through a wall: every segment's midpoint is outside the brushes.
  for (size_t i = 1; i < player.path.size(); ++i) {
    const Vec3 mid = (player.path[i - 1] + player.path[i]) * 0.5;
    EXPECT_FALSE(insideAnyBrush(map, mid)) << "segment " << i;
  }
}

TEST(formatPointfile, writesOnePointALineAtMostTheSpacingApart) {
  const std::vector<Vec3> path = {{0, 0, 0}, {0, 0, 20}, {30, 0, 20}};
  std::istringstream in(formatPointfile(path, 8.0));
  std::vector<Vec3> points;
  for (Vec3 p; in >> p.x >> p.y >> p.z;) points.push_back(p);
  ASSERT_GE(points.size(), 3u);
  EXPECT_EQ(points.front().z, 0.0);
  EXPECT_EQ(points.back().x, 30.0);
  for (size_t i = 1; i < points.size(); ++i) EXPECT_LE(length(points[i] - points[i - 1]), 8.0 + 1e-9);
}

}  // namespace
}  // namespace gbsp

namespace gbsp {
namespace {

// The point entities of a shared level (NAME.entities.json beside it).
std::vector<LeakSource> levelEntities(const std::string& objPath) {
  std::vector<LeakSource> sources;
  std::string jsonPath = objPath.substr(0, objPath.size() - 4) + ".entities.json";
  std::ifstream in(jsonPath);
  std::string line;
  while (std::getline(in, line)) {
    const size_t c = line.find("\"classname\": \""), o = line.find("\"origin\": [");
    if (c == std::string::npos || o == std::string::npos) continue;
    LeakSource s;
    s.name = line.substr(c + 14, line.find('"', c + 14) - c - 14);
    std::sscanf(line.c_str() + o + 11, "%lf, %lf, %lf", &s.origin.x, &s.origin.y, &s.origin.z);
    sources.push_back(s);
  }
  return sources;
}

// The sealing brushes of a map's world (solid and sky, skip filling as solid; the others let
// the flood through). A brush entity that is a model of its own (a func_door) seals nothing.
Map sealingBrushes(const Map& map) {
  std::set<uint32_t> submodelEntities;
  for (const MapEntity& entity : map.entities) {
    const std::string* classname = entity.find("classname");
    if (!entity.brushes.empty() && classname && !mergesIntoWorld(*classname)) submodelEntities.insert(entity.number);
  }
  Map sealing;
  for (const Brush& b : map.brushes) {
    if (b.entity != kNoEntity && submodelEntities.count(b.entity)) continue;
    const Contents c = filledContents(brushContents(map, b));
    if (c == Contents::Solid || c == Contents::Sky) sealing.brushes.push_back(b);
  }
  return sealing;
}

LeakReport leakOf(const Map& map, const std::vector<LeakSource>& sources, PortalGraph* graphOut = nullptr) {
  const Tree tree = compile(map);
  PortalGraph graph = buildPortals(tree);
  const LeakReport report = findLeak(tree, graph, bruteForceOpenLeaves(sealingBrushes(map), graph), sources);
  if (graphOut) *graphOut = std::move(graph);
  return report;
}

TEST(findLeak, theSharedLevelsAreSealed) {
  const auto levels = testing::quakeMaps();
  if (levels.empty()) GTEST_SKIP() << "no shared levels";
  for (const std::string& path : levels) {
    Diagnostics diagnostics;
    const Map map = readMapFile(path, InputOptions{}, diagnostics);
    const auto sources = levelEntities(path);
    ASSERT_FALSE(sources.empty()) << path;
    const LeakReport report = leakOf(map, sources);
    EXPECT_FALSE(report.leaked) << path << ": the void reaches " << sources[report.source].name;
    // The same with the library's leaf contents (lib/gbsp/space), which must agree with the
    // brute force on every leaf that has volume.
    const Tree tree = compile(map);
    const PortalGraph graph = buildPortals(tree);
    const std::vector<uint8_t> open = openLeaves(tree);
    EXPECT_FALSE(findLeak(tree, graph, open, sources).leaked) << path;
    const std::vector<uint8_t> brute = bruteForceOpenLeaves(sealingBrushes(map), graph);
    size_t disagreements = 0;
    for (size_t leaf = 0; leaf < open.size(); ++leaf) disagreements += open[leaf] != brute[leaf];
    EXPECT_EQ(disagreements, 0u) << path;
  }
}

TEST(findLeak, aSharedLevelLeaksWhenAnOuterBrushIsDeleted) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/qbspfeatures.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared levels";
  Diagnostics diagnostics;
  const Map map = readMapFile(path, InputOptions{}, diagnostics);
  const auto sources = levelEntities(path);
  size_t leaking = 0;
  for (size_t removed = 0; removed < map.brushes.size(); ++removed) {
    Map holed = map;
    holed.brushes.erase(holed.brushes.begin() + long(removed));
    PortalGraph graph;
    const LeakReport report = leakOf(holed, sources, &graph);
    if (!report.leaked) continue;
    ++leaking;
    ASSERT_GE(report.path.size(), 3u);
    EXPECT_EQ(report.path.front(), sources[report.source].origin);
    EXPECT_FALSE(graph.box.contains(report.path.back()));
    const Map sealing = sealingBrushes(holed);
    for (size_t i = 1; i + 1 < report.path.size(); ++i) {
      EXPECT_FALSE(insideAnyBrush(sealing, (report.path[i - 1] + report.path[i]) * 0.5))
          << "without " << map.brushes[removed].name << ": step " << i << " passes through a wall";
    }
  }
  // Some brushes are outer walls, most are not.
  EXPECT_GT(leaking, 0u);
  EXPECT_LT(leaking, map.brushes.size() / 2);
}

// The room with solid walls (the leaves' contents, as bspc sees them), and the seal check the
// driver runs on it.
SealCheck sealOf(Map map, std::vector<LeakSource> sources) {
  for (Brush& brush : map.brushes) {
    if (brush.contents == 0) brush.contents = uint32_t(Contents::Solid);
  }
  const Tree tree = compile(map);
  return checkSeal(tree, buildPortals(tree), std::move(sources));
}

TEST(checkSeal, aPlayerStartOutsideAClosedRoomLeaks) {
  // Beyond the bounds: the level has no inside at all; the point file is a line from the
  // entity 16 units on into the void, away from the level (east here).
  SealCheck beyond = sealOf(room(), {{"info_player_start", {500, 50, 50}}});
  ASSERT_TRUE(beyond.leak.leaked);
  ASSERT_EQ(beyond.leak.path.size(), 2u);
  EXPECT_EQ(beyond.leak.path.front(), (Vec3{500, 50, 50}));
  EXPECT_EQ(beyond.leak.path.back(), (Vec3{516, 50, 50}));
  EXPECT_FALSE(beyond.checked && !beyond.leak.leaked);
  EXPECT_EQ(std::count(beyond.inside.begin(), beyond.inside.end(), 1), 0);
  // Within the bounds (a pillar far east widens them), in the void beside the room: a path
  // from its leaf to beyond the bounds.
  Map wide = room();
  wide.brushes.push_back(boxBrush("pillar", {300, 0, 0}, {310, 10, 100}));
  SealCheck within = sealOf(wide, {{"info_player_start", {200, 50, 50}}});
  ASSERT_TRUE(within.leak.leaked);
  ASSERT_GE(within.leak.path.size(), 3u);
  EXPECT_EQ(within.leak.path.front(), (Vec3{200, 50, 50}));
  EXPECT_TRUE(within.strays.empty());
}

TEST(checkSeal, aStrayEntityBeyondTheBoundsOfASealedRoomIsNotALeak) {
  const SealCheck check =
      sealOf(room(), {{"info_player_start", {50, 50, 50}}, {"light", {5000, 50, 50}}, {"info_null", {50, 50, -900}}});
  EXPECT_TRUE(check.checked);
  EXPECT_FALSE(check.leak.leaked);
  EXPECT_EQ(check.strays, (std::vector<uint32_t>{1, 2}));
  // In the void within the bounds (between the room and a pillar far east), an entity still
  // leaks.
  Map wide = room();
  wide.brushes.push_back(boxBrush("pillar", {300, 0, 0}, {310, 10, 100}));
  const SealCheck leaking = sealOf(wide, {{"info_player_start", {50, 50, 50}}, {"light", {200, 50, 50}}});
  ASSERT_TRUE(leaking.leak.leaked);
  EXPECT_EQ(leaking.leak.source, 1u);
}

TEST(checkSeal, aGapClosedOnlyByADetailBrushLeaks) {
  Map map = room(5);  // no north wall
  Brush detail = boxBrush("detail_wall", {0, 100, 0}, {100, 110, 100});
  detail.contents = uint32_t(Contents::Detail);
  map.brushes.push_back(detail);
  const SealCheck check = sealOf(map, {{"info_player_start", {50, 50, 50}}});
  ASSERT_TRUE(check.leak.leaked);
  bool throughDetail = false;
  for (size_t i = 1; i < check.leak.path.size(); ++i) {
    const Vec3 mid = (check.leak.path[i - 1] + check.leak.path[i]) * 0.5;
    throughDetail |= mid.y > 100.0 && mid.y < 110.0 && mid.z > 0.0 && mid.z < 100.0;
  }
  EXPECT_TRUE(throughDetail) << "the path leaves through the detail brush";
  // The same brush solid seals the room.
  map.brushes.back().contents = uint32_t(Contents::Solid);
  EXPECT_FALSE(sealOf(map, {{"info_player_start", {50, 50, 50}}}).leak.leaked);
}

// A generated level (float32::rooms: a grid of closed rooms sharing their walls, floors and
// ceilings, with pillars, steps and ramps) with solid brushes, and a point inside its first
// room, up by its west and south walls under the ceiling.
Map solidLevel(uint64_t seed, Vec3& insideRoom) {
  Map map = float32::rooms(seed);
  double ceiling = 1e300;
  for (Brush& brush : map.brushes) {
    brush.contents = uint32_t(Contents::Solid);
    if (brush.name != "room0_0_ceiling") continue;
    for (const Face& face : brush.faces) {
      for (const Vertex& v : face.vertices) ceiling = std::min(ceiling, v.position.z);
    }
  }
  insideRoom = Vec3{20, 20, ceiling - 8};
  return map;
}

Vec3 faceCentroid(const Face& face) {
  Vec3 sum{0, 0, 0};
  for (const Vertex& v : face.vertices) sum = sum + v.position;
  return sum * (1.0 / double(face.vertices.size()));
}

TEST(checkSeal, anEntityOnAnyFacePlaneOfAGeneratedLevelIsNotALeak) {
  // An entity at the middle of every face of every brush: on the plane (within rounding) of
  // every wall's outer face, of every inner face and of every face pressed against another.
  // The one on an outer face stands on the wall's side (qbsp's rule), so the level stays
  // sealed; by the front-side point rule alone many of them would be in the void.
  for (uint64_t seed : {1u, 2u, 3u}) {
    Vec3 player;
    const Map map = solidLevel(seed, player);
    const Tree tree = compile(map);
    const PortalGraph graph = buildPortals(tree);
    std::vector<LeakSource> sources{{"info_player_start", player}};
    for (const Brush& brush : map.brushes) {
      for (const Face& face : brush.faces) sources.push_back({"light on " + brush.name, faceCentroid(face)});
    }
    const SealCheck alone = checkSeal(tree, graph, {sources[0]});
    ASSERT_TRUE(alone.checked) << "seed " << seed;
    ASSERT_FALSE(alone.leak.leaked) << "seed " << seed << ": the generated level is sealed";
    const std::vector<uint8_t> open = openLeaves(tree);
    const std::vector<uint8_t> reached = floodOutside(graph, open);
    size_t inTheVoidByTheFrontRule = 0;
    for (size_t s = 1; s < sources.size(); ++s) {
      const uint32_t leaf = leafAt(tree, graph.box, sources[s].origin);
      inTheVoidByTheFrontRule += leaf != kOutsideCell && open[leaf] && reached[leaf];
    }
    EXPECT_GT(inTheVoidByTheFrontRule, 10u) << "seed " << seed << ": the test puts entities on outer faces";
    const SealCheck all = checkSeal(tree, graph, sources);
    EXPECT_TRUE(all.checked);
    EXPECT_FALSE(all.leak.leaked) << "seed " << seed << ": the void reaches " << all.sources[all.leak.source].name;
    EXPECT_GT(all.sourcesInWalls, 0u);
    // The entities on inner faces stand in the rooms: the first room is inside either way, and
    // with them the other rooms too, which no entity reached before (unreached pockets).
    for (size_t leaf = 0; leaf < alone.inside.size(); ++leaf) {
      if (alone.inside[leaf]) EXPECT_TRUE(all.inside[leaf]) << "seed " << seed << " leaf " << leaf;
      if (alone.unreached[leaf]) EXPECT_TRUE(all.inside[leaf] || all.unreached[leaf]);
    }
    EXPECT_EQ(all.unreachedLeaves + all.insideLeaves, alone.unreachedLeaves + alone.insideLeaves);
  }
}

TEST(checkSeal, anEntityOnAWallsPlaneBeyondTheWallIsALeak) {
  // On the plane x = 110 of the east wall's outer face, but north of every brush (in the
  // void the bounds' margin leaves): no sealing leaf is near it, so it leaks.
  Map wide = room();
  wide.brushes.push_back(boxBrush("pillar", {300, 0, 0}, {310, 10, 100}));
  const SealCheck onWall = sealOf(wide, {{"info_player_start", {50, 50, 50}}, {"light", {110, 50, 50}}});
  EXPECT_FALSE(onWall.leak.leaked);
  EXPECT_EQ(onWall.sourcesInWalls, 1u);
  const SealCheck beside = sealOf(wide, {{"info_player_start", {50, 50, 50}}, {"light", {110, 114, 50}}});
  ASSERT_TRUE(beside.leak.leaked);
  EXPECT_EQ(beside.leak.source, 1u);
  // On the inner face's plane (x = 100) it stands in the room.
  const SealCheck inner = sealOf(wide, {{"light", {100, 50, 50}}});
  EXPECT_TRUE(inner.checked);
  EXPECT_FALSE(inner.leak.leaked);
  EXPECT_EQ(inner.sourcesInWalls, 0u);
  EXPECT_GT(inner.insideLeaves, 0u);
}

TEST(checkSeal, anUnreachedSealedRoomIsNeitherInsideNorOutside) {
  // Two closed rooms; the only entity is in the first. The second is a sealed pocket no
  // entity reaches: unreached, filled like the outside unless asked to keep it.
  Map map = room();
  for (Brush brush : room().brushes) {
    for (Face& face : brush.faces) {
      for (Vertex& v : face.vertices) v.position.x += 300;
    }
    brush.name += "_2";
    map.brushes.push_back(brush);
  }
  const SealCheck check = sealOf(map, {{"info_player_start", {50, 50, 50}}});
  ASSERT_TRUE(check.checked);
  ASSERT_FALSE(check.leak.leaked);
  EXPECT_GT(check.insideLeaves, 0u);
  EXPECT_GT(check.unreachedLeaves, 0u);
  for (size_t leaf = 0; leaf < check.inside.size(); ++leaf) EXPECT_FALSE(check.inside[leaf] && check.unreached[leaf]);
  for (Brush& brush : map.brushes) brush.contents = uint32_t(Contents::Solid);
  const Tree tree = compile(map);
  const PortalGraph graph = buildPortals(tree);
  const SealCheck seal = checkSeal(tree, graph, {{"info_player_start", {50, 50, 50}}});
  const uint32_t first = leafAt(tree, graph.box, {50, 50, 50}), second = leafAt(tree, graph.box, {350, 50, 50});
  EXPECT_TRUE(seal.inside[first]);
  EXPECT_FALSE(seal.unreached[first]);
  EXPECT_FALSE(seal.inside[second]);
  EXPECT_TRUE(seal.unreached[second]);
  EXPECT_TRUE(sealedOutside(tree, seal)[second]);
  EXPECT_FALSE(sealedOutside(tree, seal, false)[second]);
  EXPECT_FALSE(sealedOutside(tree, seal)[first]);
  // The portal file covers the inside only: the first room's leaves.
  std::istringstream prt(formatPortalFile(visInput(tree, graph, seal.inside)));
  std::string magic;
  uint32_t leaves = 0;
  prt >> magic >> leaves;
  EXPECT_EQ(leaves, seal.insideLeaves);
}

TEST(checkSeal, entitiesOnlyOnTheFloorOfARoomOpenToTheVoidLeak) {
  // No entity stands in open space the outside does not reach: the ones on a wall's plane are
  // then decided on their open side, else a level whose entities all stand on the floor (the
  // origin of a Quake item is its bottom) would never be checked.
  const SealCheck open = sealOf(room(1), {{"item_shells", {50, 50, 0}}, {"item_health", {20, 20, 0}}});
  ASSERT_TRUE(open.leak.leaked);
  EXPECT_EQ(open.leak.source, 0u);
  ASSERT_GE(open.leak.path.size(), 3u);
  EXPECT_EQ(open.leak.path.front(), (Vec3{50, 50, 0}));
  // The same room closed: they stand in it.
  const SealCheck closed = sealOf(room(), {{"item_shells", {50, 50, 0}}, {"item_health", {20, 20, 0}}});
  EXPECT_TRUE(closed.checked);
  EXPECT_FALSE(closed.leak.leaked);
  EXPECT_EQ(closed.sourcesInWalls, 0u);
  EXPECT_GT(closed.insideLeaves, 0u);
}

TEST(checkSeal, entitiesAllInWallsCheckNothing) {
  const SealCheck check = sealOf(room(), {{"light", {-5, 50, 50}}, {"light", {50, 50, 105}}});
  EXPECT_FALSE(check.checked);
  EXPECT_FALSE(check.leak.leaked);
  EXPECT_EQ(check.sourcesInWalls, 2u);
  EXPECT_EQ(check.insideLeaves, 0u);
}

}  // namespace
}  // namespace gbsp
