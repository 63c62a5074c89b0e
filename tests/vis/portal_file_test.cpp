// The portal file (lib/gbsp/vis/portal_file.h), read back by a reader written here the way
// Quake's vis reads it: PRT1 for a level without detail, PRT2 (clusters and their leaves)
// otherwise; the counts agree with the lines; every leaf of the file is in one cluster, the one
// the compiler gave it; and each portal's winding, taken as vis takes it (its plane from the
// first three points, (p0 − p1) × (p2 − p1)), faces the first cluster it names — probed with
// the tree's own point look-up a hair either side of the winding's centre.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "gbsp/query/query.h"
#include "gbsp/vis/portal_file.h"
#include "unit/test_maps.h"

namespace gbsp {
namespace {

struct PortalLine {
  uint32_t first = 0, second = 0;
  std::vector<Vec3> points;
};

struct PortalFile {
  std::string format;
  uint32_t leaves = 0, clusters = 0;
  std::vector<PortalLine> portals;
  std::vector<std::vector<uint32_t>> clusterLeaves;  // PRT2: the leaves of each cluster
};

// Reads the text as vis does; fails the test on anything malformed.
PortalFile readPortalFile(const std::string& text) {
  PortalFile file;
  std::istringstream in(text);
  in >> file.format >> file.leaves;
  EXPECT_TRUE(file.format == "PRT1" || file.format == "PRT2") << file.format;
  if (file.format == "PRT2") in >> file.clusters;
  uint32_t portals = 0;
  in >> portals;
  for (uint32_t i = 0; i < portals && in; ++i) {
    PortalLine line;
    uint32_t points = 0;
    in >> points >> line.first >> line.second;
    for (uint32_t k = 0; k < points; ++k) {
      char open = 0, close = 0;
      Vec3 p;
      in >> open >> p.x >> p.y >> p.z >> close;
      EXPECT_EQ(open, '(');
      EXPECT_EQ(close, ')');
      line.points.push_back(p);
    }
    EXPECT_GE(line.points.size(), 3u);
    file.portals.push_back(std::move(line));
  }
  EXPECT_EQ(file.portals.size(), portals);
  if (file.format == "PRT2") {
    for (uint32_t c = 0; c < file.clusters; ++c) {
      std::vector<uint32_t> leaves;
      for (long leaf; in >> leaf && leaf != -1;) leaves.push_back(uint32_t(leaf));
      file.clusterLeaves.push_back(std::move(leaves));
    }
  }
  std::string rest;
  in >> rest;
  EXPECT_TRUE(rest.empty()) << "text after the last record: " << rest;
  return file;
}

// The checks of the file comment on one compiled level; returns the portals probed.
uint32_t expectReadableTheWayVisReadsIt(const CompileOutput& out, const std::string& label) {
  const LeafClusters& clusters = out.world().visInput.clusters;
  const PortalFile file = readPortalFile(formatPortalFile(out.world().visInput));
  EXPECT_EQ(file.format, clusters.anyShared() ? "PRT2" : "PRT1") << label;
  EXPECT_EQ(file.leaves, clusters.leavesInClusters) << label;
  const uint32_t units = file.format == "PRT2" ? file.clusters : file.leaves;
  EXPECT_EQ(units, clusters.count) << label;
  // The file's leaf numbers: the leaves with a cluster, in tree order.
  std::vector<uint32_t> fileLeafCluster;
  for (uint32_t c : clusters.leafCluster) {
    if (c != kNoCluster) fileLeafCluster.push_back(c);
  }
  if (file.format == "PRT2") {
    std::vector<int> seen(file.leaves, 0);
    for (uint32_t c = 0; c < file.clusterLeaves.size(); ++c) {
      EXPECT_FALSE(file.clusterLeaves[c].empty()) << label << ": cluster " << c;
      for (uint32_t leaf : file.clusterLeaves[c]) {
        if (leaf >= file.leaves) {
          ADD_FAILURE() << label << ": leaf " << leaf << " of " << file.leaves;
          continue;
        }
        ++seen[leaf];
        EXPECT_EQ(fileLeafCluster[leaf], c) << label << ": leaf " << leaf;
      }
    }
    for (uint32_t leaf = 0; leaf < file.leaves; ++leaf) EXPECT_EQ(seen[leaf], 1) << label << ": leaf " << leaf;
  }
  uint32_t probed = 0, undecided = 0;
  for (const PortalLine& portal : file.portals) {
    EXPECT_LT(portal.first, units);
    EXPECT_LT(portal.second, units);
    EXPECT_NE(portal.first, portal.second);
    const std::vector<Vec3>& w = portal.points;
    Vec3 normal = cross(w[0] - w[1], w[2] - w[1]);
    normal = normal * (1.0 / length(normal));
    Vec3 centre{0, 0, 0};
    for (const Vec3& p : w) centre = centre + p;
    centre = centre * (1.0 / double(w.size()));
    const double hair = 1e-3;
    const uint32_t ahead = pointContents(out.world().tree, centre + normal * hair).leaf;
    const uint32_t behind = pointContents(out.world().tree, centre - normal * hair).leaf;
    const uint32_t aheadCluster = clusters.leafCluster[ahead], behindCluster = clusters.leafCluster[behind];
    if (aheadCluster == kNoCluster || behindCluster == kNoCluster) {
      ++undecided;  // the centre of a portal on detail's edge
      continue;
    }
    ++probed;
    EXPECT_EQ(aheadCluster, portal.first) << label << ": the winding's plane faces cluster " << aheadCluster;
    EXPECT_EQ(behindCluster, portal.second) << label;
  }
  EXPECT_LE(undecided, probed / 20 + 1) << label << ": " << undecided << " portals not probed";
  return probed;
}

CompileOutput compileFile(const std::string& path) {
  Diagnostics diagnostics;
  CompileOptions options;
  options.vis = "none";  // the portal file needs only the clusters
  return compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
}

TEST(formatPortalFile, writesPrt1ForALevelWithoutDetailTheWayVisReadsIt) {
  const CompileOutput out = compileFile(testing::sourcePath("tests/maps/two_rooms.map"));
  ASSERT_GT(out.world().visInput.clusters.count, 1u);
  ASSERT_FALSE(out.world().visInput.clusters.anyShared());
  EXPECT_GT(expectReadableTheWayVisReadsIt(out, "two_rooms.map"), 0u);
}

TEST(formatPortalFile, writesPrt2ForALevelWithDetailTheWayVisReadsIt) {
  const CompileOutput out = compileFile(testing::sourcePath("tests/maps/detail_rooms.map"));
  ASSERT_TRUE(out.world().visInput.clusters.anyShared());
  EXPECT_GT(expectReadableTheWayVisReadsIt(out, "detail_rooms.map"), 0u);
}

TEST(formatPortalFile, theSharedLevelsAreReadableTheWayVisReadsThem) {
  bool any = false;
  for (const std::string& obj : testing::quakeMaps()) {
    const std::string map = obj.substr(0, obj.size() - 4) + ".map";
    if (!std::filesystem::exists(map)) continue;
    const CompileOutput out = compileFile(map);
    if (out.world().visInput.clusters.count == 0) continue;  // a leaking level has no portal file
    any = true;
    EXPECT_GT(expectReadableTheWayVisReadsIt(out, map), out.world().visInput.portals.portals.size() * 9 / 10) << map;
  }
  if (!any) GTEST_SKIP() << "no shared levels";
}

TEST(formatPortalFile, startsEachWindingAtItsBestConditionedCorner) {
  // vis takes the plane from the first three points: they must not be (nearly) collinear, even
  // where a hull keeps a corner almost on the line of its neighbours.
  const CompileOutput out = compileFile(testing::sourcePath("tests/maps/detail_rooms.map"));
  const PortalFile file = readPortalFile(formatPortalFile(out.world().visInput));
  for (const PortalLine& portal : file.portals) {
    const std::vector<Vec3>& w = portal.points;
    const double first = length(cross(w[0] - w[1], w[2] - w[1]));
    for (size_t i = 0; i < w.size(); ++i) {
      const double other = length(cross(w[i] - w[(i + 1) % w.size()], w[(i + 2) % w.size()] - w[(i + 1) % w.size()]));
      EXPECT_GE(first, other);
    }
  }
}

}  // namespace
}  // namespace gbsp
