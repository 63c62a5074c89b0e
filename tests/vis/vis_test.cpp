// The potentially visible set (lib/gbsp/vis): every row holds its own leaf and the rows are
// symmetric, full mode is never looser than fast mode, a corridor with two turns hides its far
// end, the result is the same for any thread count, the Visibility lump round-trips and a
// damaged one is rejected, and the oracle's conservative check passes on the bundled and the
// shared levels and fails once a row loses a bit.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/verify/verify.h"
#include "gbsp/vis/vis.h"
#include "unit/test_maps.h"

namespace gbsp {
namespace {

// A solid box (testing::boxBrush).
Brush boxBrush(const std::string& name, Vec3 lo, Vec3 hi) {
  return testing::boxBrush(name, lo, hi, uint32_t(Contents::Solid));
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
// opening 40 wide between them), whose planes cut the legs into leaves. A line from the bottom leg west of
// the door to the top leg west of its door would stay west of x 210, inside the blocks
// between: the two ends cannot see each other.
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

struct Level {
  Tree tree;
  PortalGraph graph;
  std::vector<uint8_t> inside;
};

// The open leaves the outside does not reach (a sealed map's inside, without entities).
Level levelOf(const Map& map) {
  Diagnostics diagnostics;
  Level level;
  level.tree = compileMap(map, unmergedOptions(), diagnostics).tree;
  level.graph = buildPortals(level.tree);
  const std::vector<uint8_t> open = openLeaves(level.tree);
  const std::vector<uint8_t> outside = floodOutside(level.graph, open);
  level.inside.resize(open.size());
  for (size_t leaf = 0; leaf < open.size(); ++leaf) level.inside[leaf] = open[leaf] && !outside[leaf];
  return level;
}

// Full mode's work per passage is capped on the shared levels (tens of thousands of
// passages; docs/benchmarks.md), not on the small maps.
Visibility visOf(const Level& level, VisMode mode, uint32_t threads = 0, uint64_t steps = 0) {
  VisOptions options;
  options.mode = mode;
  options.epsilon = level.tree.epsilon;
  options.threads = threads;
  options.maxFlowSteps = steps;
  return computeVisibility(level.graph, level.inside, options);
}

void expectSymmetricAndSelfVisible(const Visibility& vis, const std::vector<uint8_t>& inside,
                                   const std::string& label) {
  ASSERT_EQ(vis.leafCount, inside.size()) << label;
  for (uint32_t a = 0; a < vis.leafCount; ++a) {
    ASSERT_EQ(vis.hasRow[a] != 0, inside[a] != 0) << label << " leaf " << a;
    if (inside[a]) EXPECT_TRUE(vis.visible(a, a)) << label << ": leaf " << a << " does not see itself";
    for (uint32_t b : vis.visibleLeaves(a)) {
      ASSERT_TRUE(vis.visible(b, a)) << label << ": " << a << " sees " << b << " but not the other way";
      ASSERT_TRUE(inside[b]) << label << ": " << a << " sees " << b << ", which is not inside";
    }
  }
}

void expectSubset(const Visibility& full, const Visibility& fast, const std::string& label) {
  ASSERT_EQ(full.rows.size(), fast.rows.size());
  for (size_t i = 0; i < full.rows.size(); ++i) {
    ASSERT_EQ(full.rows[i] & ~fast.rows[i], 0)
        << label << ": full mode sees a leaf fast mode does not (row byte " << i << ")";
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

TEST(computeVisibility, rowsAreSymmetricAndHoldTheirOwnLeaf) {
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
  ASSERT_TRUE(level.inside[a] && level.inside[c] && level.inside[corner])
      << "leaves " << level.tree.leaves.size() << ", inside " << std::count(level.inside.begin(), level.inside.end(), 1)
      << ", open " << [&] {
           const auto open = openLeaves(level.tree);
           return std::count(open.begin(), open.end(), 1);
         }();
  EXPECT_NE(a, c);
  EXPECT_FALSE(full.visible(a, c)) << "the bottom leg's west end sees the top leg's";
  EXPECT_FALSE(full.visible(c, a));
  // What is in plain sight stays visible: the bottom leg's corner from its west end.
  EXPECT_TRUE(full.visible(a, corner));
  EXPECT_LT(visibilityStats(full).averageVisible, double(visibilityStats(full).leavesWithVis));
}

TEST(computeVisibility, noneGivesNoRows) {
  const Level level = levelOf(corridor());
  EXPECT_TRUE(visOf(level, VisMode::None).empty());
  EXPECT_TRUE(visOf(level, VisMode::None).rows.empty());
}

TEST(computeVisibility, givesTheSameRowsForAnyThreadCount) {
  std::vector<Level> levels;
  levels.push_back(levelOf(corridor()));
  for (const std::string& path : testing::quakeMaps()) {
    if (path.find("qbspfeatures") != std::string::npos) {
      Diagnostics diagnostics;
      levels.push_back(levelOf(readMapFile(path, InputOptions{}, diagnostics)));
    }
  }
  for (const Level& level : levels) {
    for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
      const Visibility one = visOf(level, mode, 1, 256), two = visOf(level, mode, 2, 256);
      const Visibility four = visOf(level, mode, 4, 256);
      EXPECT_EQ(one.rows, two.rows);
      EXPECT_EQ(one.rows, four.rows);
    }
  }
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

TEST(visibilityLump, roundTripsTheRowsOfBothModes) {
  const Level level = levelOf(corridor());
  for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
    const Visibility vis = visOf(level, mode);
    const std::vector<uint8_t> bytes = encodeVisibilityLump(vis);
    Visibility back;
    std::string error;
    ASSERT_TRUE(decodeVisibilityLump(bytes, vis.leafCount, back, error)) << error;
    EXPECT_EQ(back.mode, mode);
    EXPECT_EQ(back.rows, vis.rows);
    EXPECT_EQ(back.hasRow, vis.hasRow);
    EXPECT_LT(bytes.size(), 8 + 4 * size_t(vis.leafCount) + vis.rows.size());
  }
}

// A lump whose first inside leaf's row is at data offset 0.
struct Damage {
  std::string what;
  std::vector<uint8_t> bytes;
  std::string expected;  // part of the message
};

TEST(visibilityLump, rejectsADamagedLumpWithAMessage) {
  const Level level = levelOf(corridor());
  const Visibility vis = visOf(level, VisMode::Full);
  const std::vector<uint8_t> good = encodeVisibilityLump(vis);
  uint32_t first = 0;
  while (!vis.hasRow[first]) ++first;
  const size_t firstOffset = 8 + 4 * size_t(first);
  const size_t data = 8 + 4 * size_t(vis.leafCount);
  std::vector<Damage> cases;
  cases.push_back({"truncated header", {good.begin(), good.begin() + 5}, "shorter than its 8-byte header"});
  cases.push_back({"truncated offsets", {good.begin(), good.begin() + 12}, "offset table"});
  cases.push_back({"truncated rows", {good.begin(), good.end() - 1}, ""});
  std::vector<uint8_t> mode = good;
  mode[4] = 7;
  cases.push_back({"unknown mode", mode, "unknown mode 7"});
  std::vector<uint8_t> offset = good;
  offset[firstOffset] = 0xF0, offset[firstOffset + 1] = 0xFF, offset[firstOffset + 2] = 0xFF;
  offset[firstOffset + 3] = 0x0F;
  cases.push_back({"offset past the data", offset, "starts past the end"});
  std::vector<uint8_t> run = good;
  run.resize(data);
  for (uint32_t leaf = 0; leaf < vis.leafCount; ++leaf) {
    const uint32_t at = vis.hasRow[leaf] ? 0u : kNoVisRow;
    for (int i = 0; i < 4; ++i) run[8 + 4 * size_t(leaf) + i] = uint8_t(at >> (8 * i));
  }
  run.push_back(0);
  run.push_back(0);
  cases.push_back({"a zero run of length 0", run, "a zero run of length 0"});
  std::vector<uint8_t> self = run;
  self.resize(data);
  compressRow(std::vector<uint8_t>(vis.rowBytes, 0), self);
  cases.push_back({"no own bit", self, "does not hold the leaf itself"});
  for (const Damage& damage : cases) {
    Visibility out;
    std::string error;
    EXPECT_FALSE(decodeVisibilityLump(damage.bytes, vis.leafCount, out, error)) << damage.what;
    EXPECT_NE(error.find(damage.expected), std::string::npos) << damage.what << ": " << error;
    EXPECT_TRUE(out.empty()) << damage.what;
  }
  Visibility out;
  std::string error;
  EXPECT_FALSE(decodeVisibilityLump(good, vis.leafCount + 1, out, error));
  EXPECT_NE(error.find("the tree has"), std::string::npos) << error;
  // Any single damaged byte: a clear answer either way, never a crash.
  std::mt19937 random(3);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> bytes = good;
    bytes[random() % bytes.size()] ^= uint8_t(1 + random() % 255);
    if (!decodeVisibilityLump(bytes, vis.leafCount, out, error)) {
      EXPECT_FALSE(error.empty());
    }
  }
}

TEST(visibilityCheck, passesOnTheCorridorAndFailsWhenARowLosesABit) {
  const Level level = levelOf(corridor());
  Visibility vis = visOf(level, VisMode::Full);
  const VerifyReport sound = visibilityCheck(level.tree, vis, 20000);
  ASSERT_TRUE(sound.visibilityChecked);
  EXPECT_GT(sound.visibility.tested, 1000u);
  EXPECT_EQ(sound.visibility.violations, 0u) << formatVerifyReport(sound);
  // The bottom leg's west end no longer sees its corner: segments along the leg say otherwise.
  const uint32_t a = pointContents(level.tree, {50, 50, 50}).leaf;
  const uint32_t corner = pointContents(level.tree, {350, 50, 50}).leaf;
  vis.clear(a, corner);
  vis.clear(corner, a);
  const VerifyReport planted = visibilityCheck(level.tree, vis, 20000);
  EXPECT_GT(planted.visibility.violations, 0u);
  EXPECT_EQ(planted.totalViolations, planted.visibility.violations);
  ASSERT_FALSE(planted.violations.empty());
  EXPECT_EQ(planted.violations[0].kind, ViolationKind::PvsMissing);
  EXPECT_NE(planted.violations[0].detail.find("is not in the PVS of leaf"), std::string::npos);
}

// The conservative check with the default number of pairs, in both modes.
void expectConservative(const Level& level, const std::string& label, uint64_t steps = 0) {
  for (VisMode mode : {VisMode::Fast, VisMode::Full}) {
    const Visibility vis = visOf(level, mode, 0, steps);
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
    Diagnostics diagnostics;
    const Level level = levelOf(readMapFile(path, InputOptions{}, diagnostics));
    if (std::count(level.inside.begin(), level.inside.end(), 1) == 0) continue;  // an open map has no inside
    expectConservative(level, path);
  }
}

TEST(visibilityCheck, findsNoViolationOnTheSharedLevels) {
  std::vector<std::string> levels = testing::quakeMaps();
  for (const std::string& obj : testing::quakeMaps()) {
    const std::string map = obj.substr(0, obj.size() - 4) + ".map";
    if (std::filesystem::exists(map)) levels.push_back(map);
  }
  if (levels.empty()) GTEST_SKIP() << "no shared levels";
  for (const std::string& path : levels) {
    Diagnostics diagnostics;
    const Level level = levelOf(readMapFile(path, InputOptions{}, diagnostics));
    expectConservative(level, path, 32);
    const Visibility full = visOf(level, VisMode::Full, 0, 32), fast = visOf(level, VisMode::Fast);
    expectSubset(full, fast, path);
  }
}

// The driver stores the PVS of a sealed level (the .map's entities seal it) and none for a
// level without entities.
TEST(compileDriver, storesTheVisibilityOfASealedLevelOnly) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/qbspfeatures.map";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared levels";
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  const CompileOutput sealed = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  ASSERT_TRUE(sealed.seal.checked && !sealed.seal.leak.leaked);
  EXPECT_EQ(sealed.visibility.mode, VisMode::Fast);  // the default
  bool stored = false;
  for (const ExtraLump& lump : sealed.lumps) stored |= lump.type == uint32_t(LumpType::Visibility);
  EXPECT_TRUE(stored);
  options.vis = "none";
  const CompileOutput none = compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
  EXPECT_TRUE(none.visibility.empty());
  for (const ExtraLump& lump : none.lumps) EXPECT_NE(lump.type, uint32_t(LumpType::Visibility));
  const CompileOutput open = compileMap(corridor(), unmergedOptions(), diagnostics);
  EXPECT_FALSE(open.seal.checked);
  EXPECT_TRUE(open.visibility.empty());
}

}  // namespace
}  // namespace gbsp
