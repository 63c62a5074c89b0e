// Leaf cells (lib/gbsp/portals/cells.h) on the sample maps and the shared Quake levels: the
// cells tile the portal box (their volumes add up to it, and the hall's add up per contents
// to its brushes), their cross-sections at a height tile the box's cut, a point inside each
// section is in that leaf by the point query, and the floor plan (lib/gbsp/viz) draws one
// polygon per leaf the cut meets, filled and titled as its contents or its PVS row say.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/model/contents.h"
#include "gbsp/portals/cells.h"
#include "gbsp/query/query.h"
#include "gbsp/viz/viz.h"
#include "test_maps.h"

namespace gbsp {
namespace {

CompileOutput compileLevel(const std::string& path) {
  Diagnostics diagnostics;
  const Map map = readMapFile(path, InputOptions{}, diagnostics);
  CompileOptions options;
  options.vis = "fast";  // the cells and pictures, not the flow, are what these tests look at
  return compileMap(map, options, diagnostics);
}

// The sample .map files, then the shared Quake levels present.
std::vector<std::string> levelPaths() {
  std::vector<std::string> paths{testing::sourcePath("maps/hall.map"), testing::sourcePath("maps/door.map")};
  std::vector<std::string> shared;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(GBSP_QUAKE_MAPS, error)) {
    if (entry.path().extension() == ".map") shared.push_back(entry.path().string());
  }
  std::sort(shared.begin(), shared.end());
  paths.insert(paths.end(), shared.begin(), shared.end());
  return paths;
}

// Compiled once for all the tests of this file.
const std::vector<std::pair<std::string, CompileOutput>>& levels() {
  static const std::vector<std::pair<std::string, CompileOutput>> compiled = [] {
    std::vector<std::pair<std::string, CompileOutput>> out;
    for (const std::string& path : levelPaths()) out.emplace_back(path, compileLevel(path));
    return out;
  }();
  return compiled;
}

double boxVolume(const Box& box) { return (box.max.x - box.min.x) * (box.max.y - box.min.y) * (box.max.z - box.min.z); }

double epsilonOf(const Tree& tree) { return std::max(tree.epsilon, 1e-12); }

// Heights to cut at: seven spread over the box, and the heights of up to four horizontal node
// planes (floors and ceilings, where a cut runs along cell faces).
std::vector<double> cutHeights(const Tree& tree, const Box& box) {
  std::vector<double> heights;
  for (int k = 1; k <= 7; ++k) heights.push_back(box.min.z + (box.max.z - box.min.z) * (k + 0.137) / 8.0);
  std::set<double> planeSet;
  for (const Node& node : tree.nodes) {
    const Plane& plane = tree.planes[node.plane];
    if (std::fabs(plane.normal.z) == 1.0 && plane.normal.x == 0.0 && plane.normal.y == 0.0) {
      planeSet.insert(plane.distance / plane.normal.z);
    }
  }
  const std::vector<double> planes(planeSet.begin(), planeSet.end());
  std::set<size_t> picked;
  for (size_t i = 0; i < 4 && !planes.empty(); ++i) picked.insert(i * (planes.size() - 1) / 3);
  for (size_t i : picked) heights.push_back(planes[i]);
  return heights;
}

// The area centroid of a convex polygon in the plan, and whether it lies at least `margin`
// inside every edge (a sliver's centroid may round onto a neighbour).
bool interiorPoint(const std::vector<Vec3>& polygon, double margin, Vec3& point) {
  const double area = planArea(polygon);
  if (!(area > 0.0)) return false;
  double cx = 0.0, cy = 0.0;
  const Vec3& o = polygon[0];
  for (size_t i = 1; i + 1 < polygon.size(); ++i) {
    const Vec3 &a = polygon[i], &b = polygon[i + 1];
    const double t = 0.5 * ((a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x));
    cx += t * (o.x + a.x + b.x) / 3.0;
    cy += t * (o.y + a.y + b.y) / 3.0;
  }
  point = {cx / area, cy / area, polygon[0].z};
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3 &a = polygon[i], &b = polygon[(i + 1) % polygon.size()];
    const double edge = std::hypot(b.x - a.x, b.y - a.y);
    if (edge == 0.0) continue;
    const double distance = ((b.x - a.x) * (point.y - a.y) - (b.y - a.y) * (point.x - a.x)) / edge;
    if (distance < margin) return false;
  }
  return true;
}

TEST(leafCells, volumesAddUpToTheBox) {
  for (const auto& [path, out] : levels()) {
    SCOPED_TRACE(path);
    const LeafCells cells = leafCells(out.world().portals);
    ASSERT_EQ(cells.cells.size(), out.world().tree.leaves.size());
    double total = 0.0;
    uint32_t nonEmpty = 0;
    for (const LeafCell& cell : cells.cells) {
      const double volume = cellVolume(cell);
      EXPECT_GE(volume, -1e-9 * boxVolume(cells.box));
      total += volume;
      nonEmpty += !cell.empty();
    }
    EXPECT_GT(nonEmpty, out.world().tree.leaves.size() * 9 / 10);
    EXPECT_NEAR(total, boxVolume(cells.box), 1e-7 * boxVolume(cells.box));
    std::printf("%s: %zu leaves, %u cells, volume %.6g of the box's %.6g (relative difference %.2g)\n", path.c_str(),
                cells.cells.size(), nonEmpty, total, boxVolume(cells.box),
                std::fabs(total - boxVolume(cells.box)) / boxVolume(cells.box));
  }
}

// leafVolumes reads the portal graph without making cells: bit for bit cellVolume of each cell;
// statsWithVolumes from the volumes the compile's cut summed gives exactly what it gives cutting
// the portals again (bspc --stats-json takes the compile's volumes).
TEST(leafCells, volumesFromTheGraphAreTheCellsVolumesExactly) {
  for (const auto& [path, output] : levels()) {
    SCOPED_TRACE(path);
    const Model& out = output.world();
    const LeafCells cells = leafCells(out.portals);
    const std::vector<double> volumes = leafVolumes(out.portals);
    ASSERT_EQ(volumes.size(), cells.cells.size());
    for (size_t leaf = 0; leaf < volumes.size(); ++leaf) EXPECT_EQ(volumes[leaf], cellVolume(cells.cells[leaf]));
    const Box box = portalBox(out.tree);  // the compile's graph is the final tree's own
    EXPECT_EQ(box.min, out.portals.box.min);
    EXPECT_EQ(box.max, out.portals.box.max);
    Box rebuiltBox, givenBox;
    const TreeStats rebuilt = statsWithVolumes(out.tree, 0, rebuiltBox);
    const TreeStats given = statsWithVolumes(out.tree, &out.portals, nullptr, 0, givenBox);
    Box volumesBox;
    PortalGraph emptied;
    emptied.box = out.portals.box;
    PortalOptions summed;
    summed.windings = false;
    summed.leafVolumes = true;
    const std::vector<double> streamed = buildPortals(out.tree, summed).volumes;
    const TreeStats fromVolumes = statsWithVolumes(out.tree, &emptied, &streamed, 0, volumesBox);
    EXPECT_EQ(volumesBox.min, rebuiltBox.min);
    EXPECT_EQ(fromVolumes.outsideVolume, rebuilt.outsideVolume);
    ASSERT_EQ(fromVolumes.leavesByContents.size(), rebuilt.leavesByContents.size());
    for (size_t c = 0; c < fromVolumes.leavesByContents.size(); ++c)
      EXPECT_EQ(fromVolumes.leavesByContents[c].volume, rebuilt.leavesByContents[c].volume);
    EXPECT_EQ(givenBox.min, rebuiltBox.min);
    EXPECT_EQ(givenBox.max, rebuiltBox.max);
    EXPECT_EQ(given.outsideVolume, rebuilt.outsideVolume);
    ASSERT_EQ(given.leavesByContents.size(), rebuilt.leavesByContents.size());
    for (size_t c = 0; c < given.leavesByContents.size(); ++c) {
      EXPECT_EQ(given.leavesByContents[c].leaves, rebuilt.leavesByContents[c].leaves);
      EXPECT_EQ(given.leavesByContents[c].volume, rebuilt.leavesByContents[c].volume);
    }
  }
}

// A cut without windings (PortalOptions::windings false, what the compile asks for when no
// stage reads them) gives the same portals, planes, cells and leaf lists as one with them, and
// the volumes it sums as each portal settles are those of the cells (cellVolume, leafVolumes)
// to rounding: the cut adds each leaf's pyramids in the order its portals settle, about a
// corner of its first settled winding, then moves the apex to the mean of the corners where
// cellVolume puts it, so the sums differ by rounding of terms each at most the cell's diameter
// times a face's area. The bound is 1e-14 of that (the shared levels stay below 5e-17); the
// apex left at the corner puts a leaf of q1_mountain (a cell left not quite closed by a thin
// piece the cut dropped) 2.8e-10 of its volume off, a thousand times the bound.
TEST(leafCells, aCutWithoutWindingsHasTheSamePortalsAndSumsTheCellsVolumes) {
  for (const auto& [path, output] : levels()) {
    SCOPED_TRACE(path);
    const Tree& tree = output.world().tree;
    PortalOptions withOptions, withoutOptions;
    withOptions.leafVolumes = true;
    withoutOptions.windings = false;
    withoutOptions.leafVolumes = true;
    const PortalGraph with = buildPortals(tree, withOptions);
    const PortalGraph without = buildPortals(tree, withoutOptions);
    EXPECT_TRUE(with.hasWindings);
    EXPECT_FALSE(without.hasWindings);
    EXPECT_TRUE(without.points.empty());
    EXPECT_EQ(without.box.min, with.box.min);
    EXPECT_EQ(without.box.max, with.box.max);
    ASSERT_EQ(without.portals.size(), with.portals.size());
    for (size_t id = 0; id < with.portals.size(); ++id) {
      const Portal &a = with.portals[id], &b = without.portals[id];
      ASSERT_EQ(b.node, a.node) << "portal " << id;
      ASSERT_EQ(b.cells, a.cells) << "portal " << id;
      ASSERT_EQ(b.plane, a.plane) << "portal " << id;
      ASSERT_EQ(b.pointCount, 0u);
    }
    ASSERT_EQ(without.planes.size(), with.planes.size());
    for (size_t k = 0; k < with.planes.size(); ++k) {
      EXPECT_EQ(without.planes[k].normal, with.planes[k].normal);
      EXPECT_EQ(without.planes[k].distance, with.planes[k].distance);
    }
    EXPECT_EQ(without.leafPortalStart, with.leafPortalStart);
    EXPECT_EQ(without.leafPortalList, with.leafPortalList);
    // The same sums with or without the windings kept, and the cells' volumes to rounding.
    EXPECT_EQ(without.volumes, with.volumes);
    const LeafCells cells = leafCells(with);
    const std::vector<double> exact = leafVolumes(with);
    ASSERT_EQ(with.volumes.size(), exact.size());
    double worst = 0.0;
    for (size_t leaf = 0; leaf < exact.size(); ++leaf) {
      const LeafCell& cell = cells.cells[leaf];
      double area = 0.0;
      for (const CellFace& face : cell.faces) {
        Vec3 areaVector;
        for (size_t i = 1; i + 1 < face.polygon.size(); ++i)
          areaVector = areaVector + cross(face.polygon[i] - face.polygon[0], face.polygon[i + 1] - face.polygon[0]);
        area += 0.5 * length(areaVector);
      }
      const double scale = length(cell.max - cell.min) * area;
      const double difference = std::fabs(with.volumes[leaf] - exact[leaf]);
      ASSERT_LE(difference, 1e-14 * scale)
          << "leaf " << leaf << ": " << with.volumes[leaf] << " against " << exact[leaf];
      if (scale > 0.0) worst = std::max(worst, difference / scale);
    }
    std::printf("%s: %zu leaves, largest difference %.3g of diameter × area\n", path.c_str(), exact.size(), worst);
  }
}

TEST(leafCells, theHallsVolumesPerContentsAreItsBrushes) {
  const CompileOutput out = compileLevel(testing::sourcePath("maps/hall.map"));
  ASSERT_FALSE(out.world().seal.leak.leaked);
  const LeafCells cells = leafCells(out.world().portals);
  std::map<std::string, double> volume;
  double outside = 0.0;
  for (size_t leaf = 0; leaf < cells.cells.size(); ++leaf) {
    const Leaf& record = out.world().tree.leaves[leaf];
    const double v = cellVolume(cells.cells[leaf]);
    volume[std::string(contentsName(record.contents))] += v;
    if (record.outside) outside += v;
  }
  // maps/hall.map: the shell spans 544 × 416 × 224, the room inside it 512 × 384 × 192, two
  // pillars 32 × 32 × 192 stand in it and the pool is 112 × 112 × 32 of water.
  const double shell = 544.0 * 416 * 224, room = 512.0 * 384 * 192, pillars = 2 * 32.0 * 32 * 192;
  const double pool = 112.0 * 112 * 32;
  EXPECT_NEAR(volume["solid"], shell - room + pillars, 1e-3);
  EXPECT_NEAR(volume["water"], pool, 1e-3);
  EXPECT_NEAR(volume["empty"] - outside, room - pillars - pool, 1e-3);
  EXPECT_NEAR(outside, boxVolume(cells.box) - shell, 1e-3);
}

TEST(cellSection, sectionsAtAHeightTileTheBoxesCut) {
  for (const auto& [path, out] : levels()) {
    SCOPED_TRACE(path);
    const LeafCells cells = leafCells(out.world().portals);
    const double cutArea = (cells.box.max.x - cells.box.min.x) * (cells.box.max.y - cells.box.min.y);
    for (double z : cutHeights(out.world().tree, cells.box)) {
      SCOPED_TRACE("z = " + std::to_string(z));
      double area = 0.0;
      for (const LeafCell& cell : cells.cells) {
        const std::vector<Vec3> section = cellSection(cell, z, epsilonOf(out.world().tree));
        if (section.empty()) continue;
        const double a = planArea(section);
        EXPECT_GT(a, 0.0) << "a section not counter-clockwise from above";
        for (const Vec3& p : section) EXPECT_EQ(p.z, z);
        area += a;
      }
      EXPECT_NEAR(area, cutArea, 1e-7 * cutArea);
    }
  }
}

TEST(cellSection, aPointInsideEachSectionIsInItsLeaf) {
  for (const auto& [path, out] : levels()) {
    SCOPED_TRACE(path);
    const LeafCells cells = leafCells(out.world().portals);
    const double size = length(cells.box.max - cells.box.min);
    uint32_t sections = 0, checked = 0;
    for (double z : cutHeights(out.world().tree, cells.box)) {
      for (uint32_t leaf = 0; leaf < cells.cells.size(); ++leaf) {
        const std::vector<Vec3> section = cellSection(cells.cells[leaf], z, epsilonOf(out.world().tree));
        if (section.empty()) continue;
        ++sections;
        Vec3 point;
        if (!interiorPoint(section, 1e-7 * size, point)) continue;
        ++checked;
        EXPECT_EQ(pointContents(out.world().tree, point).leaf, leaf)
            << "(" << point.x << ", " << point.y << ", " << point.z << ")";
      }
    }
    EXPECT_GT(sections, 0u);
    EXPECT_GE(checked, sections * 9 / 10) << "too many slivers";
  }
}

struct DrawnLeaf {
  uint32_t leaf = 0;
  std::string contents, fill, title;
  long visible = -1;  // data-visible, -1 when absent
};

std::vector<DrawnLeaf> drawnLeaves(const std::string& svg) {
  static const std::regex polygon(
      "<polygon data-leaf=\"(\\d+)\" data-contents=\"([a-z_]+)\"(?: data-visible=\"(\\d+)\")? points=\"[^\"]*\" "
      "fill=\"([^\"]+)\"><title>([^<]*)</title>");
  std::vector<DrawnLeaf> drawn;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), polygon); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    drawn.push_back({uint32_t(std::stoul(m[1])), m[2], m[4], m[5], m[3].matched ? std::stol(m[3]) : -1});
  }
  return drawn;
}

// The plan area of a picture: the level's bounds (data-level-bounds) with the 5% margin.
Box planRect(const std::string& svg) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(svg, m, std::regex("data-level-bounds=\"([^ ]+) ([^ ]+) ([^ ]+) ([^\"]+)\"")));
  const double minX = std::stod(m[1]), minY = std::stod(m[2]), maxX = std::stod(m[3]), maxY = std::stod(m[4]);
  const double margin = 0.05 * std::max(maxX - minX, maxY - minY);
  return Box{{minX - margin, minY - margin, 0}, {maxX + margin, maxY + margin, 0}};
}

TEST(partitionSvg, drawsOneLeafPolygonPerLeafTheCutMeets) {
  for (const auto& [path, out] : levels()) {
    SCOPED_TRACE(path);
    const LeafCells cells = leafCells(out.world().portals);
    SvgOptions options;
    options.leaves = SvgLeaves::Contents;
    options.planes = false;
    // A height through the cells' interiors, not on a vertex: the cut meets a leaf when its
    // cell reaches above and below it.
    options.cutHeight = cells.box.min.z + (cells.box.max.z - cells.box.min.z) * 0.4142;
    const std::string svg = partitionSvg(out.world().tree, options);
    const Box plan = planRect(svg);
    std::set<uint32_t> expected;
    for (uint32_t leaf = 0; leaf < cells.cells.size(); ++leaf) {
      const LeafCell& cell = cells.cells[leaf];
      if (cell.empty() || !(cell.min.z < options.cutHeight && cell.max.z > options.cutHeight)) continue;
      // Cells wholly in the box's margin beyond the plan area are not drawn.
      if (cell.max.x <= plan.min.x || cell.min.x >= plan.max.x || cell.max.y <= plan.min.y ||
          cell.min.y >= plan.max.y) {
        continue;
      }
      expected.insert(leaf);
    }
    const std::vector<DrawnLeaf> drawn = drawnLeaves(svg);
    std::set<uint32_t> got;
    std::map<std::string, std::string> fillOf;  // per contents name
    for (const DrawnLeaf& d : drawn) {
      EXPECT_TRUE(got.insert(d.leaf).second) << "leaf " << d.leaf << " drawn twice";
      ASSERT_LT(d.leaf, out.world().tree.leaves.size());
      const Leaf& record = out.world().tree.leaves[d.leaf];
      EXPECT_EQ(d.contents, contentsName(record.contents));
      EXPECT_EQ(d.title.rfind("leaf " + std::to_string(d.leaf) + ": " + d.contents, 0), 0u) << d.title;
      if (record.outside) {
        EXPECT_EQ(d.fill, "url(#outside-hatch)");
        EXPECT_NE(d.title.find("outside"), std::string::npos);
        continue;
      }
      // One colour per contents, and the legend names it.
      auto [it, fresh] = fillOf.emplace(d.contents, d.fill);
      EXPECT_EQ(it->second, d.fill) << d.contents << " has two fills";
      if (fresh) {
        const std::string legend = "fill=\"" + d.fill + "\" stroke=\"#808080\"";
        const size_t at = svg.find(legend, svg.find("<g id=\"legend\""));
        ASSERT_NE(at, std::string::npos) << "no legend swatch for " << d.contents;
        EXPECT_NE(svg.find(">" + d.contents + "</text>", at), std::string::npos);
      }
    }
    EXPECT_EQ(got.size(), drawn.size());
    EXPECT_EQ(got, expected);
  }
}

TEST(partitionSvg, visibleCountsFollowThePvsRows) {
  for (const auto& [path, out] : levels()) {
    if (out.world().visibility.empty()) continue;
    SCOPED_TRACE(path);
    SvgOptions options;
    options.leaves = SvgLeaves::Visible;
    options.visibleCounts.assign(out.world().tree.leaves.size(), kNoVisibleCount);
    for (uint32_t leaf = 0; leaf < out.world().tree.leaves.size(); ++leaf) {
      if (out.world().visibility.hasRow(leaf)) options.visibleCounts[leaf] = out.world().visibility.visibleCount(leaf);
    }
    const std::string svg = partitionSvg(out.world().tree, options);
    // The legend's classes: first and last count, and their swatch's fill.
    static const std::regex classRegex("<g data-visible-class=\"(\\d+) (\\d+)\">\n<rect [^>]* fill=\"(#[0-9a-f]{6})\"");
    std::vector<std::tuple<long, long, std::string>> classes;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), classRegex); it != std::sregex_iterator(); ++it) {
      classes.emplace_back(std::stol((*it)[1]), std::stol((*it)[2]), (*it)[3]);
    }
    ASSERT_FALSE(classes.empty());
    uint32_t withRow = 0;
    for (const DrawnLeaf& d : drawnLeaves(svg)) {
      if (!out.world().visibility.hasRow(d.leaf)) {
        EXPECT_EQ(d.fill, "none") << "leaf " << d.leaf;
        EXPECT_EQ(d.visible, -1);
        continue;
      }
      ++withRow;
      const long count = long(out.world().visibility.visibleLeaves(d.leaf).size());
      EXPECT_EQ(d.visible, count) << "leaf " << d.leaf;
      EXPECT_NE(d.title.find("sees " + std::to_string(count) + " lea"), std::string::npos) << d.title;
      const auto in = std::find_if(classes.begin(), classes.end(),
                                   [&](const auto& c) { return std::get<0>(c) <= count && count <= std::get<1>(c); });
      ASSERT_NE(in, classes.end()) << "no legend class holds " << count;
      EXPECT_EQ(d.fill, std::get<2>(*in)) << "leaf " << d.leaf << " sees " << count;
    }
    EXPECT_GT(withRow, 0u);
  }
}

}  // namespace
}  // namespace gbsp
