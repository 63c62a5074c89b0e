// The potentially visible set (lib/gbsp/vis): clusters (detail never splits one, a hint does),
// every row holds its own cluster and the rows are symmetric, full mode is never looser than
// fast mode, a corridor with two turns hides its far end, the result is the same for any thread
// count, the visibility lump round-trips (and the leaf rows of older files read as one cluster per leaf)
// and a damaged one is rejected, and the oracle's conservative check passes on the bundled and
// the shared levels and fails once a row loses a bit or a cluster loses its leaves.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/visibility_lump.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/verify.h"
#include "gbsp/vis/vis.h"
#include "unit/test_maps.h"

namespace gbsp {
namespace {

// decodeVisibilityLump, its message in `error`.
bool decodeLump(uint32_t type, std::span<const uint8_t> bytes, uint32_t leaves, Visibility& out, std::string& error) {
  const DecodeStatus status = decodeVisibilityLump(type, bytes, leaves, out);
  error = status.message;
  return status.ok;
}

// A solid box (testing::boxBrush).
Brush boxBrush(const std::string& name, Vec3 lo, Vec3 hi, Contents contents = Contents::Solid) {
  return testing::boxBrush(name, lo, hi, uint32_t(contents));
}

// A corridor 100 wide and high with two turns, seen from above:
//
//   y 500 +---------------------+
//         | C   top leg         |
//   y 400 +-----------+----+    |
//         |  block 2       |    |    the vertical leg jogs east by 20 at y 250
//   y 250 +---------+--+   |    |
//         |  block 1  |         |
//   y 100 +-----------+         |
//         | A   bottom leg      |
//   y   0 +---------------------+
//        x 0      300 320      400
//
// The bottom and the top leg each have a doorway at x 200..210 (a post at each side, the
// opening 40 wide between them), whose planes cut the legs into leaves. A line from the bottom
// leg west of the door to the top leg west of its door would stay west of x 210, inside the
// blocks between: the two ends cannot see each other.
Map corridor() {
  Map map;
  map.sourceFile = "corridor";
  map.brushes = {boxBrush("floor", {-10, -10, -10}, {410, 510, 0}),
                 boxBrush("ceiling", {-10, -10, 100}, {410, 510, 110}),
                 boxBrush("south", {-10, -10, 0}, {410, 0, 100}),
                 boxBrush("north", {-10, 500, 0}, {410, 510, 100}),
                 boxBrush("east", {400, 0, 0}, {410, 500, 100}),
                 boxBrush("west bottom", {-10, 0, 0}, {0, 100, 100}),
                 boxBrush("west top", {-10, 400, 0}, {0, 500, 100}),
                 boxBrush("block 1", {-10, 100, 0}, {300, 250, 100}),
                 boxBrush("block 2", {-10, 250, 0}, {320, 400, 100}),
                 boxBrush("door bottom south", {200, 0, 0}, {210, 30, 100}),
                 boxBrush("door bottom north", {200, 70, 0}, {210, 100, 100}),
                 boxBrush("door top south", {200, 400, 0}, {210, 430, 100}),
                 boxBrush("door top north", {200, 470, 0}, {210, 500, 100})};
  return map;
}

// A closed room 400 × 200 × 100 (x, y, z from 0) with `extra` brushes inside.
Map room(std::vector<Brush> extra) {
  Map map;
  map.sourceFile = "room";
  map.brushes = {
      boxBrush("floor", {-10, -10, -10}, {410, 210, 0}), boxBrush("ceiling", {-10, -10, 100}, {410, 210, 110}),
      boxBrush("south", {-10, -10, 0}, {410, 0, 100}),   boxBrush("north", {-10, 200, 0}, {410, 210, 100}),
      boxBrush("west", {-10, 0, 0}, {0, 200, 100}),      boxBrush("east", {400, 0, 0}, {410, 200, 100})};
  for (Brush& brush : extra) map.brushes.push_back(std::move(brush));
  return map;
}

struct Level {
  Tree tree;
  PortalGraph graph;
  std::vector<uint8_t> inside;
  VisInput input;
};

// The open leaves the outside does not reach (a sealed map's inside, without entities).
Level levelOf(const Map& map) {
  Diagnostics diagnostics;
  Level level;
  level.tree = compileMap(map, unmergedOptions(), diagnostics).world().tree;
  level.graph = buildPortals(level.tree);
  const std::vector<uint8_t> open = openLeaves(level.tree);
  const std::vector<uint8_t> outside = floodOutside(level.graph, open);
  level.inside.resize(open.size());
  for (size_t leaf = 0; leaf < open.size(); ++leaf) level.inside[leaf] = open[leaf] && !outside[leaf];
  level.input = visInput(level.tree, level.graph, level.inside);
  return level;
}

Level levelOfFile(const std::string& path) {
  Diagnostics diagnostics;
  return levelOf(readMapFile(path, InputOptions{}, diagnostics));
}

Visibility visOf(const Level& level, VisMode mode, uint32_t threads = 0, uint64_t limit = 0) {
  VisOptions options;
  options.mode = mode;
  options.epsilon = level.tree.epsilon;
  options.threads = threads;
  options.maxFlowSteps = limit;
  return computeVisibility(level.input, options);
}

// The .map sources of the shared levels (empty when the folder is absent).
std::vector<std::string> sharedMaps() {
  std::vector<std::string> maps;
  for (const std::string& obj : testing::quakeMaps()) {
    const std::string map = obj.substr(0, obj.size() - 4) + ".map";
    if (std::filesystem::exists(map)) maps.push_back(map);
  }
  return maps;
}

void expectSymmetricAndSelfVisible(const Visibility& vis, const std::vector<uint8_t>& inside,
                                   const std::string& label) {
  ASSERT_EQ(vis.leafCount, inside.size()) << label;
  for (uint32_t a = 0; a < vis.leafCount; ++a) {
    ASSERT_EQ(vis.hasRow(a), inside[a] != 0) << label << " leaf " << a;
  }
  for (uint32_t a = 0; a < vis.clusterCount; ++a) {
    EXPECT_TRUE(vis.clusterVisible(a, a)) << label << ": cluster " << a << " does not see itself";
    for (uint32_t b : vis.visibleClusters(a)) {
      ASSERT_LT(b, vis.clusterCount) << label;
      ASSERT_TRUE(vis.clusterVisible(b, a)) << label << ": " << a << " sees " << b << " but not the other way";
    }
  }
}

void expectSubset(const Visibility& full, const Visibility& fast, const std::string& label) {
  ASSERT_EQ(full.clusterCount, fast.clusterCount);
  for (uint32_t a = 0; a < full.clusterCount; ++a) {
    for (uint32_t b : full.visibleClusters(a)) {
      ASSERT_TRUE(fast.clusterVisible(a, b))
          << label << ": full mode has cluster " << a << " see " << b << ", fast mode does not";
    }
  }
}

// The oracle's conservative check alone.
VerifyReport visibilityCheck(const Tree& tree, const Visibility& vis, uint32_t pairs) {
  VerifyOptions options;
  options.visibility = &vis;
  options.visibilityPairs = pairs;
  options.traceSegments = 0;
  return verifyTree(tree, options);
}

// The lowest common ancestor of two leaves' slots: the node whose plane separates them.
uint32_t separatingNode(const Tree& tree, uint32_t a, uint32_t b) {
  auto path = [&](uint32_t leaf) {
    std::vector<uint32_t> nodes;
    for (uint32_t node = tree.leaves[leaf].node; node != kNoNode;) {
      nodes.push_back(node);
      // The parent: the node whose child is `node` (nodes are few in these tests).
      uint32_t parent = kNoNode;
      for (uint32_t n = 0; n < tree.nodes.size() && parent == kNoNode; ++n) {
        if (tree.nodes[n].back == node || tree.nodes[n].front == node) parent = n;
      }
      node = parent;
    }
    return nodes;
  };
  const std::vector<uint32_t> pa = path(a), pb = path(b);
  for (uint32_t node : pa) {
    if (std::find(pb.begin(), pb.end(), node) != pb.end()) return node;
  }
  return kNoNode;
}

TEST(clusterLeaves, detailNeverSplitsAClusterAndEveryStructuralCutDoes) {
  // A room with a detail pillar and a detail shelf: their faces cut the room's leaves, but two
  // leaves share a cluster exactly when the node that separates them is a detail cut.
  std::vector<Brush> extra = {boxBrush("pillar", {180, 80, 0}, {220, 120, 100}, Contents::Detail),
                              boxBrush("shelf", {300, 0, 40}, {400, 30, 50}, Contents::Detail),
                              boxBrush("wall", {100, 0, 0}, {110, 150, 100})};
  const Level level = levelOf(room(extra));
  const LeafClusters& clusters = level.input.clusters;
  const std::vector<uint8_t> structural = structuralNodes(level.tree);
  ASSERT_TRUE(clusters.anyShared()) << "the detail should leave several leaves in one cluster";
  uint32_t pairs = 0;
  for (uint32_t a = 0; a < level.tree.leaves.size(); ++a) {
    if (!level.inside[a]) {
      EXPECT_EQ(clusters.leafCluster[a], kNoCluster) << "leaf " << a;
      continue;
    }
    ASSERT_LT(clusters.leafCluster[a], clusters.count);
    for (uint32_t b = a + 1; b < level.tree.leaves.size(); ++b) {
      if (!level.inside[b]) continue;
      const uint32_t node = separatingNode(level.tree, a, b);
      ASSERT_NE(node, kNoNode);
      EXPECT_EQ(clusters.leafCluster[a] == clusters.leafCluster[b], !structural[node])
          << "leaves " << a << " and " << b << " are separated by node " << node;
      ++pairs;
    }
  }
  EXPECT_GT(pairs, 10u);
  // The structural wall splits the room: its two sides are different clusters.
  const uint32_t west = pointContents(level.tree, {50, 100, 50}).leaf;
  const uint32_t east = pointContents(level.tree, {350, 100, 50}).leaf;
  EXPECT_NE(clusters.leafCluster[west], clusters.leafCluster[east]);
  // Both sides of the pillar (one structural leaf around it) are one cluster.
  const uint32_t south = pointContents(level.tree, {200, 40, 50}).leaf;
  const uint32_t north = pointContents(level.tree, {200, 160, 50}).leaf;
  EXPECT_NE(south, north);
  EXPECT_EQ(clusters.leafCluster[south], clusters.leafCluster[north]);
}

TEST(clusterLeaves, aHintThatCutsARoomCutsItsCluster) {
  // A hint brush across the middle of the room (x 195..205): its faces are splitters, so the
  // room's two halves are two clusters; the hint fills nothing (its inside stays empty) and
  // none of its faces is drawn.
  const Level plain = levelOf(room({}));
  const Level hinted = levelOf(room({boxBrush("hint", {195, -10, -10}, {205, 210, 110}, Contents::Hint)}));
  auto clusterAt = [](const Level& level, Vec3 p) {
    return level.input.clusters.leafCluster[pointContents(level.tree, p).leaf];
  };
  EXPECT_EQ(clusterAt(plain, {50, 100, 50}), clusterAt(plain, {350, 100, 50}));
  EXPECT_NE(clusterAt(hinted, {50, 100, 50}), clusterAt(hinted, {350, 100, 50}));
  EXPECT_EQ(pointContents(hinted.tree, {200, 100, 50}).contents, uint32_t(Contents::Empty));
  EXPECT_NE(clusterAt(hinted, {200, 100, 50}), kNoCluster);
  for (const Fragment& f : hinted.tree.fragments) {
    const uint32_t brush = hinted.tree.sourcePolygons[f.sourcePolygon].brush;
    EXPECT_NE(hinted.tree.brushes[brush].contents, uint32_t(Contents::Hint)) << "a hint face is drawn";
  }
  // The halves still see each other: the hint blocks nothing.
  const Visibility vis = visOf(hinted, VisMode::Full);
  EXPECT_TRUE(vis.clusterVisible(clusterAt(hinted, {50, 100, 50}), clusterAt(hinted, {350, 100, 50})));
}

// A feature map compiled by the driver as bspc does (its entities seal it).
CompileOutput compileFeatureMap(const std::string& name, CompileOptions options = {}) {
  Diagnostics diagnostics;
  const std::string path = testing::sourcePath("tests/maps/" + name);
  return compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
}

TEST(clusterLeaves, aQuakeHintBrushSplitsByItsHintFaceOnly) {
  // tests/maps/hint_room.map: the hint face at x = 200 splits the room into two clusters; the
  // brush's skip faces (x = 199, and on the walls, floor and ceiling) are no node's plane.
  const CompileOutput out = compileFeatureMap("hint_room.map");
  ASSERT_TRUE(out.world().seal.checked && !out.world().seal.leak.leaked);
  const Visibility& vis = out.world().visibility;
  const uint32_t west = pointContents(out.world().tree, {100, 100, 50}).leaf;
  const uint32_t east = pointContents(out.world().tree, {300, 100, 50}).leaf;
  ASSERT_TRUE(vis.hasRow(west) && vis.hasRow(east));
  EXPECT_NE(vis.cluster(west), vis.cluster(east));
  EXPECT_TRUE(vis.visible(west, east));
  bool hintPlane = false;
  for (const Node& node : out.world().tree.nodes) {
    const Plane& plane = out.world().tree.planes[node.plane];
    hintPlane |= std::abs(plane.normal.x) == 1.0 && std::abs(plane.distance) == 200.0;
    EXPECT_FALSE(std::abs(plane.normal.x) == 1.0 && std::abs(plane.distance) == 199.0) << "a skip face splits";
  }
  EXPECT_TRUE(hintPlane);
  EXPECT_EQ(pointContents(out.world().tree, {199.5, 100, 50}).contents, uint32_t(Contents::Empty));
  // Without the hint brush the room is one cluster.
  Diagnostics diagnostics;
  Map map = readMapFile(testing::sourcePath("tests/maps/hint_room.map"), InputOptions{}, diagnostics);
  map.brushes.erase(std::remove_if(map.brushes.begin(), map.brushes.end(),
                                   [](const Brush& b) { return b.contents == uint32_t(Contents::Hint); }),
                    map.brushes.end());
  const CompileOutput plain = compileMap(std::move(map), CompileOptions{}, diagnostics);
  const Visibility& one = plain.world().visibility;
  EXPECT_EQ(one.cluster(pointContents(plain.world().tree, {100, 100, 50}).leaf),
            one.cluster(pointContents(plain.world().tree, {300, 100, 50}).leaf));
}

TEST(computeVisibility, rowsAreSymmetricAndHoldTheirOwnCluster) {
  const Level level = levelOf(corridor());
  for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
    const Visibility vis = visOf(level, mode);
    EXPECT_EQ(vis.mode, mode);
    expectSymmetricAndSelfVisible(vis, level.inside, std::string(visModeName(mode)));
  }
}

TEST(computeVisibility, fullModeSeesNoMoreThanFastMode) {
  const Level level = levelOf(corridor());
  const Visibility full = visOf(level, VisMode::Full), fast = visOf(level, VisMode::Fast);
  expectSubset(full, fast, "corridor");
  EXPECT_LT(visibilityStats(full).averageVisible, visibilityStats(fast).averageVisible + 1e-12);
}

TEST(computeVisibility, theCorridorsFarEndIsHiddenRoundTheCornersInFullMode) {
  const Level level = levelOf(corridor());
  const Visibility full = visOf(level, VisMode::Full);
  const uint32_t a = pointContents(level.tree, {50, 50, 50}).leaf;
  const uint32_t c = pointContents(level.tree, {50, 450, 50}).leaf;
  const uint32_t corner = pointContents(level.tree, {350, 50, 50}).leaf;
  ASSERT_TRUE(level.inside[a] && level.inside[c] && level.inside[corner]);
  EXPECT_NE(full.cluster(a), full.cluster(c));
  EXPECT_FALSE(full.visible(a, c)) << "the bottom leg's west end sees the top leg's";
  EXPECT_FALSE(full.visible(c, a));
  // What is in plain sight stays visible: the bottom leg's corner from its west end.
  EXPECT_TRUE(full.visible(a, corner));
  EXPECT_LT(visibilityStats(full).averageVisible, double(visibilityStats(full).leavesWithVis));
}

TEST(computeVisibility, noneGivesNoRows) {
  const Level level = levelOf(corridor());
  const Visibility none = visOf(level, VisMode::None);
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(none.compressed.empty());
}

TEST(computeVisibility, givesTheSameRowsForAnyThreadCount) {
  std::vector<Level> levels;
  levels.push_back(levelOf(corridor()));
  for (const std::string& path : sharedMaps()) {
    if (path.find("qbspfeatures") != std::string::npos) levels.push_back(levelOfFile(path));
  }
  for (const Level& level : levels) {
    for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
      const Visibility one = visOf(level, mode, 1), two = visOf(level, mode, 2), four = visOf(level, mode, 4);
      EXPECT_EQ(one.compressed, two.compressed);
      EXPECT_EQ(one.compressed, four.compressed);
      EXPECT_EQ(one.rowStart, four.rowStart);
    }
  }
}

TEST(computeVisibility, aFlowPastItsLimitFallsBackToTheFastSets) {
  const Level level = levelOf(corridor());
  VisOptions options;
  options.mode = VisMode::Full;
  options.epsilon = level.tree.epsilon;
  options.maxFlowSteps = 1;
  VisReport report;
  const Visibility limited = computeVisibility(level.input, options, &report);
  EXPECT_TRUE(report.flowAbandoned);
  EXPECT_EQ(limited.compressed, visOf(level, VisMode::Fast).compressed);
  options.maxFlowSteps = 0;
  computeVisibility(level.input, options, &report);
  EXPECT_FALSE(report.flowAbandoned);
  EXPECT_GT(report.flowSteps, 1u);
}

// The might-see flood past its limit: every cluster sees every cluster, in both modes, the
// same for any thread count; below the limit the answer is the flood's.
TEST(computeVisibility, aFloodPastItsLimitMakesEveryClusterSeeEveryOther) {
  const Level level = levelOf(corridor());
  for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
    VisOptions options;
    options.mode = mode;
    options.epsilon = level.tree.epsilon;
    VisReport report;
    const Visibility normal = computeVisibility(level.input, options, &report);
    EXPECT_FALSE(report.floodAbandoned);
    ASSERT_GT(report.floodTests, 2u);
    const uint64_t tests = report.floodTests;
    options.maxFloodTests = tests;  // exactly the work it needs: not past the limit
    EXPECT_EQ(computeVisibility(level.input, options, &report).compressed, normal.compressed);
    EXPECT_FALSE(report.floodAbandoned);
    for (uint32_t threads : {1u, 2u}) {
      options.threads = threads;
      options.maxFloodTests = tests - 1;
      const Visibility limited = computeVisibility(level.input, options, &report);
      EXPECT_TRUE(report.floodAbandoned);
      ASSERT_EQ(limited.clusterCount, normal.clusterCount);
      for (uint32_t c = 0; c < limited.clusterCount; ++c) {
        EXPECT_EQ(limited.visibleClusters(c).size(), limited.clusterCount) << "cluster " << c;
      }
    }
  }
  // The corridor's rooms do not all see each other, so the flood's answer is not the fallback.
  const Visibility fast = visOf(level, VisMode::Fast);
  bool someHidden = false;
  for (uint32_t c = 0; c < fast.clusterCount; ++c) someHidden |= fast.visibleClusters(c).size() < fast.clusterCount;
  EXPECT_TRUE(someHidden);
}

TEST(visibilityLump, compressesZeroRunsAndExpandsBack) {
  std::mt19937 random(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> row(1 + random() % 700);
    for (uint8_t& byte : row) byte = random() % 4 == 0 ? uint8_t(random()) : 0;
    std::vector<uint8_t> compressed, expanded;
    compressRow(row, compressed);
    size_t used = 0;
    std::string error;
    ASSERT_TRUE(expandRow(compressed, uint32_t(row.size()), expanded, used, error)) << error;
    EXPECT_EQ(expanded, row);
    EXPECT_EQ(used, compressed.size());
  }
  // 600 zero bytes: runs of 255, 255 and 90.
  std::vector<uint8_t> compressed;
  compressRow(std::vector<uint8_t>(600, 0), compressed);
  EXPECT_EQ(compressed, (std::vector<uint8_t>{0, 255, 0, 255, 0, 90}));
}

TEST(visibilityLump, answersEachPairFromTheCompressedRows) {
  const Level level = levelOf(corridor());
  const Visibility vis = visOf(level, VisMode::Full);
  std::vector<uint8_t> bits;
  for (uint32_t a = 0; a < vis.clusterCount; ++a) {
    vis.expandClusterRow(a, bits);
    for (uint32_t b = 0; b < vis.clusterCount; ++b) {
      EXPECT_EQ(vis.clusterVisible(a, b), (bits[b / 8] >> (b % 8) & 1) != 0) << a << " " << b;
    }
  }
  EXPECT_FALSE(vis.clusterVisible(vis.clusterCount, 0));
  EXPECT_FALSE(vis.visible(0xFFFFFFFFu, 0));
}

TEST(visibilityLump, roundTripsTheRowsOfBothModes) {
  const Level level = levelOf(corridor());
  for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
    const Visibility vis = visOf(level, mode);
    const std::vector<uint8_t> bytes = encodeVisibilityLump(vis);
    Visibility back;
    std::string error;
    ASSERT_TRUE(decodeLump(kClusterVisibilityLump, bytes, vis.leafCount, back, error)) << error;
    EXPECT_EQ(back.mode, mode);
    EXPECT_EQ(back.clusterCount, vis.clusterCount);
    EXPECT_EQ(back.leafCluster, vis.leafCluster);
    EXPECT_EQ(back.compressed, vis.compressed);
    EXPECT_EQ(encodeVisibilityLump(back), bytes);
  }
}

// The leaf rows' lump of older files (type 18): leaf count, mode, an offset per leaf, rows over the leaves.
std::vector<uint8_t> leafRowLump(uint32_t leaves, const std::vector<std::vector<uint32_t>>& rows) {
  ByteWriter out;
  out.u32(leaves);
  out.u32(uint32_t(VisMode::Full));
  std::vector<uint8_t> data;
  std::vector<uint32_t> offsets(leaves, kNoVisRow);
  for (uint32_t leaf = 0; leaf < leaves; ++leaf) {
    if (rows[leaf].empty()) continue;
    std::vector<uint8_t> row((leaves + 7) / 8, 0);
    for (uint32_t b : rows[leaf]) row[b / 8] |= uint8_t(1u << (b % 8));
    offsets[leaf] = uint32_t(data.size());
    compressRow(row, data);
  }
  for (uint32_t offset : offsets) out.u32(offset);
  out.bytes(data);
  return out.take();
}

TEST(visibilityLump, readsTheLeafRowsOfOlderFilesAsOneClusterPerLeaf) {
  // Leaves 0 and 3 are solid; 1 sees 2, 2 sees 1 and 4, 4 sees 2.
  const std::vector<uint8_t> bytes = leafRowLump(5, {{}, {1, 2}, {1, 2, 4}, {}, {2, 4}});
  Visibility vis;
  std::string error;
  ASSERT_TRUE(decodeLump(kLeafVisibilityLump, bytes, 5, vis, error)) << error;
  EXPECT_EQ(vis.clusterCount, 3u);
  EXPECT_EQ(vis.leafCluster, (std::vector<uint32_t>{kNoCluster, 0, 1, kNoCluster, 2}));
  EXPECT_TRUE(vis.visible(1, 2));
  EXPECT_TRUE(vis.visible(2, 4));
  EXPECT_FALSE(vis.visible(1, 4));
  EXPECT_FALSE(vis.visible(0, 1));
  EXPECT_EQ(vis.visibleLeaves(2), (std::vector<uint32_t>{1, 2, 4}));
  // A row naming a leaf without one is refused, as before.
  EXPECT_FALSE(decodeLump(kLeafVisibilityLump, leafRowLump(5, {{}, {1, 3}, {2}, {}, {4}}), 5, vis, error));
  EXPECT_NE(error.find("which has no row"), std::string::npos) << error;
}

struct Damage {
  std::string what;
  std::vector<uint8_t> bytes;
  std::string expected;  // part of the message
};

void putU32(std::vector<uint8_t>& bytes, size_t at, uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = uint8_t(value >> (8 * i));
}

TEST(visibilityLump, rejectsADamagedLumpWithAMessage) {
  const Level level = levelOf(corridor());
  const Visibility vis = visOf(level, VisMode::Full);
  const std::vector<uint8_t> good = encodeVisibilityLump(vis);
  const size_t leafTable = 12, offsetTable = 12 + 4 * size_t(vis.leafCount);
  const size_t data = offsetTable + 4 * size_t(vis.clusterCount);
  uint32_t firstInside = 0;
  while (!vis.hasRow(firstInside)) ++firstInside;
  std::vector<Damage> cases;
  cases.push_back({"truncated header", {good.begin(), good.begin() + 9}, "shorter than its 12-byte header"});
  cases.push_back({"truncated tables", {good.begin(), good.begin() + 16}, "run past"});
  cases.push_back({"truncated rows", {good.begin(), good.end() - 1}, ""});
  std::vector<uint8_t> mode = good;
  mode[4] = 7;
  cases.push_back({"unknown mode", mode, "unknown mode 7"});
  std::vector<uint8_t> many = good;
  putU32(many, 8, vis.leafCount + 1);
  cases.push_back({"more clusters than leaves", many, "more than the tree's"});
  std::vector<uint8_t> cluster = good;
  putU32(cluster, leafTable + 4 * size_t(firstInside), vis.clusterCount);
  cases.push_back({"a cluster out of range", cluster, "names cluster"});
  std::vector<uint8_t> empty = good;
  for (uint32_t leaf = 0; leaf < vis.leafCount; ++leaf) {
    if (vis.cluster(leaf) == 0) putU32(empty, leafTable + 4 * size_t(leaf), 1);
  }
  cases.push_back({"a cluster without leaves", empty, "cluster 0 holds no leaf"});
  std::vector<uint8_t> offset = good;
  putU32(offset, offsetTable, 0x0FFFFFF0u);
  cases.push_back({"offset past the data", offset, "starts past the end"});
  std::vector<uint8_t> run(good.begin(), good.begin() + data);
  for (uint32_t c = 0; c < vis.clusterCount; ++c) putU32(run, offsetTable + 4 * size_t(c), 0);
  run.push_back(0);
  run.push_back(0);
  cases.push_back({"a zero run of length 0", run, "a zero run of length 0"});
  std::vector<uint8_t> self(good.begin(), good.begin() + data);
  for (uint32_t c = 0; c < vis.clusterCount; ++c) putU32(self, offsetTable + 4 * size_t(c), 0);
  compressRow(std::vector<uint8_t>(vis.rowBytes(), 0), self);
  cases.push_back({"no own bit", self, "does not hold the cluster itself"});
  for (const Damage& damage : cases) {
    Visibility out;
    std::string error;
    EXPECT_FALSE(decodeLump(kClusterVisibilityLump, damage.bytes, vis.leafCount, out, error)) << damage.what;
    EXPECT_NE(error.find(damage.expected), std::string::npos) << damage.what << ": " << error;
    EXPECT_TRUE(out.empty()) << damage.what;
  }
  Visibility out;
  std::string error;
  EXPECT_FALSE(decodeLump(kClusterVisibilityLump, good, vis.leafCount + 1, out, error));
  EXPECT_NE(error.find("the tree has"), std::string::npos) << error;
  // Any single damaged byte: a clear answer either way, never a crash.
  std::mt19937 random(3);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> bytes = good;
    bytes[random() % bytes.size()] ^= uint8_t(1 + random() % 255);
    if (!decodeLump(kClusterVisibilityLump, bytes, vis.leafCount, out, error)) {
      EXPECT_FALSE(error.empty());
    } else {
      for (uint32_t a = 0; a < out.clusterCount; ++a) (void)out.visibleClusters(a);
    }
  }
}

TEST(visibilityLump, holdsOnlyTheCompressedRowsInMemory) {
  // A lump claiming 200,000 leaves in one cluster decodes to its own size, not 5 GB of bits.
  const uint32_t leaves = 200000;
  ByteWriter out;
  out.u32(leaves);
  out.u32(uint32_t(VisMode::Fast));
  out.u32(1);
  for (uint32_t leaf = 0; leaf < leaves; ++leaf) out.u32(0);
  out.u32(0);
  out.u8(1);
  const std::vector<uint8_t> bytes = out.take();
  Visibility vis;
  std::string error;
  ASSERT_TRUE(decodeLump(kClusterVisibilityLump, bytes, leaves, vis, error)) << error;
  EXPECT_EQ(vis.compressed.size(), 1u);
  EXPECT_TRUE(vis.visible(17, 199999));
}

TEST(visibilityCheck, passesOnTheCorridorAndFailsWhenARowLosesABit) {
  const Level level = levelOf(corridor());
  Visibility vis = visOf(level, VisMode::Full);
  const VerifyReport sound = visibilityCheck(level.tree, vis, 20000);
  ASSERT_TRUE(sound.visibilityChecked);
  EXPECT_GT(sound.visibility.tested, 1000u);
  EXPECT_EQ(sound.visibility.violations, 0u) << formatVerifyReport(sound);
  // The bottom leg's west end no longer sees its corner: segments along the leg say otherwise.
  const uint32_t a = vis.cluster(pointContents(level.tree, {50, 50, 50}).leaf);
  const uint32_t corner = vis.cluster(pointContents(level.tree, {350, 50, 50}).leaf);
  std::vector<uint8_t> dense;
  for (uint32_t c = 0; c < vis.clusterCount; ++c) {
    std::vector<uint8_t> bits;
    vis.expandClusterRow(c, bits);
    if (c == a) bits[corner / 8] &= uint8_t(~(1u << (corner % 8)));
    if (c == corner) bits[a / 8] &= uint8_t(~(1u << (a % 8)));
    dense.insert(dense.end(), bits.begin(), bits.end());
  }
  vis.setRows(dense);
  const VerifyReport planted = visibilityCheck(level.tree, vis, 20000);
  EXPECT_GT(planted.visibility.violations, 0u);
  EXPECT_EQ(planted.totalViolations, planted.visibility.violations);
  ASSERT_FALSE(planted.violations.empty());
  EXPECT_EQ(planted.violations[0].kind, ViolationKind::PvsMissing);
  EXPECT_NE(planted.violations[0].detail.find("is not in the PVS of leaf"), std::string::npos);
}

TEST(visibilityCheck, failsWhenAnInsideLeafHasNoCluster) {
  // The sealed, filled hall with its visibility lump's clusters taken away: every visible query
  // would say no, and the oracle must say so rather than test nothing.
  Diagnostics diagnostics;
  CompileOptions options;
  const std::string path = testing::sourcePath("maps/hall.map");
  CompileOutput out = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  ASSERT_FALSE(out.world().visibility.empty());
  const VerifyReport sound = visibilityCheck(out.world().tree, out.world().visibility, 2000);
  EXPECT_EQ(sound.visibility.violations, 0u) << formatVerifyReport(sound);
  Visibility none = out.world().visibility;
  none.clusterCount = 0;
  none.leafCluster.assign(none.leafCount, kNoCluster);
  none.setRows({});
  const VerifyReport planted = visibilityCheck(out.world().tree, none, 2000);
  EXPECT_GT(planted.visibility.violations, 0u);
  ASSERT_FALSE(planted.violations.empty());
  EXPECT_NE(planted.violations[0].detail.find("has no PVS cluster"), std::string::npos) << planted.violations[0].detail;
  // Every other inside leaf without its cluster while the rest keep theirs: such a leaf sees
  // leaves with clusters, so it is no pocket kept unfilled (--no-fill-unreached).
  Visibility half = out.world().visibility;
  bool take = false;
  for (uint32_t leaf = 0; leaf < half.leafCount; ++leaf) {
    if (!half.hasRow(leaf)) continue;
    if (take) half.leafCluster[leaf] = kNoCluster;
    take = !take;
  }
  const VerifyReport halfMissing = visibilityCheck(out.world().tree, half, 2000);
  EXPECT_GT(halfMissing.visibility.violations, 0u);
  ASSERT_FALSE(halfMissing.violations.empty());
  EXPECT_NE(halfMissing.violations[0].detail.find("has no PVS cluster: the segment from it"), std::string::npos)
      << halfMissing.violations[0].detail;
}

// The conservative check with the default number of pairs, in full mode, and fast mode holding
// all of full mode (so it is conservative too).
void expectConservative(const Level& level, const std::string& label) {
  const Visibility fast = visOf(level, VisMode::Fast);
  expectSymmetricAndSelfVisible(fast, level.inside, label);
  for (VisMode mode : {VisMode::Full}) {
    const Visibility vis = visOf(level, mode);
    expectSubset(vis, fast, label);
    expectSymmetricAndSelfVisible(vis, level.inside, label);
    const VerifyReport report = visibilityCheck(level.tree, vis, VerifyOptions{}.visibilityPairs);
    ASSERT_TRUE(report.visibilityChecked) << label;
    EXPECT_GT(report.visibility.tested, 0u) << label;
    EXPECT_EQ(report.visibility.violations, 0u) << label << " " << visModeName(mode) << "\n"
                                                << formatVerifyReport(report);
  }
}

TEST(visibilityCheck, findsNoViolationOnTheBundledMaps) {
  expectConservative(levelOf(corridor()), "corridor");
  for (const std::string& path : testing::bundledObjMaps()) {
    const Level level = levelOfFile(path);
    if (std::count(level.inside.begin(), level.inside.end(), 1) == 0) continue;  // an open map has no inside
    expectConservative(level, path);
  }
}

TEST(visibilityCheck, findsNoViolationOnTheSharedLevels) {
  const std::vector<std::string> levels = sharedMaps();
  if (levels.empty()) GTEST_SKIP() << "no shared levels";
  for (const std::string& path : levels) {
    const Level level = levelOfFile(path);
    if (level.input.clusters.count == 0) continue;  // an open level has no inside
    expectConservative(level, path);
  }
}

// The driver stores the PVS of a sealed level (the .map's entities seal it), the full flow's by
// default, and none for a level without entities.
TEST(compileDriver, storesTheVisibilityOfASealedLevelOnly) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/qbspfeatures.map";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared levels";
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  const CompileOutput sealed = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  ASSERT_TRUE(sealed.world().seal.checked && !sealed.world().seal.leak.leaked);
  EXPECT_EQ(sealed.world().visibility.mode, VisMode::Full);  // the default
  EXPECT_GT(sealed.world().visInput.clusters.count, 0u);
  bool stored = false;
  for (const ExtraLump& lump : sealed.lumps) stored |= lump.type == uint32_t(LumpType::ClusterVisibility);
  EXPECT_TRUE(stored);
  options.vis = "none";
  const CompileOutput none = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  EXPECT_TRUE(none.world().visibility.empty());
  EXPECT_EQ(none.world().visInput.clusters.count,
            sealed.world().visInput.clusters.count);  // the portal file still has them
  for (const ExtraLump& lump : none.lumps) EXPECT_NE(lump.type, uint32_t(LumpType::ClusterVisibility));
  const CompileOutput open = compileMap(corridor(), unmergedOptions(), diagnostics);
  EXPECT_FALSE(open.world().seal.checked);
  EXPECT_TRUE(open.world().visibility.empty());
}

}  // namespace
}  // namespace gbsp
