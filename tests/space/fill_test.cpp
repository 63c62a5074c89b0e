// The outside fill and hidden-fragment removal (lib/gbsp/space/fill): what is removed faces only
// opaque or outside leaves (brute force on a room; a depth-buffer rendering from every entity
// of the shared levels shows no removed fragment), what is kept, the file round trip, and the
// oracle's hidden check catching a planted fault.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gbsp/bsp/traverse.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/model/contents.h"
#include "gbsp/portals/portals.h"
#include "gbsp/query/query.h"
#include "gbsp/space/fill.h"
#include "gbsp/verify/hidden_check.h"
#include "gbsp/verify/verify.h"
#include "raster.h"
#include "test_maps.h"

namespace gbsp {
namespace {

// A solid box (testing::boxBrush).
Brush boxBrush(const std::string& name, Vec3 lo, Vec3 hi) { return testing::boxBrush(name, lo, hi, 1); }

// A room 0..100 inside walls 10 thick, a pillar standing on its floor, and (when `entity`)
// a player start in the middle.
Map room(bool entity, int skipWall = -1) {
  Map map;
  map.sourceFile = "room";
  const Brush walls[6] = {
      boxBrush("floor", {-10, -10, -10}, {110, 110, 0}), boxBrush("ceiling", {-10, -10, 100}, {110, 110, 110}),
      boxBrush("west", {-10, -10, 0}, {0, 110, 100}),    boxBrush("east", {100, -10, 0}, {110, 110, 100}),
      boxBrush("south", {0, -10, 0}, {100, 0, 100}),     boxBrush("north", {0, 100, 0}, {100, 110, 100})};
  for (int i = 0; i < 6; ++i) {
    if (i != skipWall) map.brushes.push_back(walls[i]);
  }
  map.brushes.push_back(boxBrush("pillar", {20, 20, 0}, {30, 30, 60}));
  if (entity) {
    MapEntity start;
    start.keyValues = {{"classname", "info_player_start"}, {"origin", "60 60 40"}};
    start.origin = Vec3{60, 60, 40};
    map.entities.push_back(start);
  }
  return map;
}

CompileOutput compileRoom(const Map& map, bool fill = true) {
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.fill = fill;
  return compileMap(map, options, diagnostics);
}

Vec3 centroid(const Tree& tree, const Fragment& f) {
  Vec3 sum{0, 0, 0};
  for (uint32_t k = 0; k < f.vertexCount; ++k) sum = sum + tree.vertices[f.firstVertex + k];
  return sum * (1.0 / f.vertexCount);
}

// The direction a fragment faces: its node's plane normal, or the reverse.
Vec3 facingOf(const Tree& tree, const Fragment& f, bool opposite) {
  const Vec3 n = tree.planes[tree.nodes[f.node].plane].normal;
  return opposite ? -n : n;
}

// Brute force: a point in the room's air (inside 0..100 and not in the pillar).
bool inAir(const Vec3& p) {
  auto in = [](double v, double lo, double hi) { return v > lo && v < hi; };
  const bool room = in(p.x, 0, 100) && in(p.y, 0, 100) && in(p.z, 0, 100);
  const bool pillar = in(p.x, 20, 30) && in(p.y, 20, 30) && in(p.z, 0, 60);
  return room && !pillar;
}

// Points spread over a fragment (its vertices pulled a little towards the centroid, and the
// centroid), moved `offset` along the side it faces.
std::vector<Vec3> samplesInFront(const Tree& tree, const Fragment& f, bool opposite, double offset) {
  const Vec3 c = centroid(tree, f), facing = facingOf(tree, f, opposite);
  std::vector<Vec3> points{c + facing * offset};
  for (uint32_t k = 0; k < f.vertexCount; ++k) {
    const Vec3 v = tree.vertices[f.firstVertex + k];
    points.push_back(v + (c - v) * 0.05 + facing * offset);
  }
  return points;
}

TEST(fill, aSealedRoomKeepsWhatItsAirSeesAndDropsTheRest) {
  const CompileOutput out = compileRoom(room(true));
  const Tree& tree = out.world().tree;
  ASSERT_TRUE(out.world().seal.checked);
  ASSERT_FALSE(out.world().seal.leak.leaked);
  EXPECT_GT(out.world().fill.outsideLeaves, 0u);
  EXPECT_GT(out.world().fill.hiddenFacingOutside, 0u);
  EXPECT_EQ(out.world().fill.fragmentsAfter + out.world().fill.hiddenFacingOutside +
                out.world().fill.hiddenFacingOpaque + out.world().fill.hiddenCovered,
            out.world().fill.fragmentsBefore + out.world().fill.piecesAdded - out.world().fill.piecesMerged);
  EXPECT_EQ(tree.fragments.size() + tree.hiddenFragments.size(),
            out.world().fill.fragmentsBefore + out.world().fill.piecesAdded - out.world().fill.piecesMerged);
  // The walls behind the pillar are cut: the part the pillar covers is hidden, the rest drawn.
  EXPECT_GT(out.world().fill.fragmentsCut, 0u);
  // Every hidden fragment faces no air; every drawn fragment faces some air.
  for (const HiddenFragment& h : tree.hiddenFragments) {
    for (const Vec3& p : samplesInFront(tree, h.fragment, h.opposite, 0.01)) {
      EXPECT_FALSE(inAir(p)) << "a hidden fragment of source " << h.fragment.sourcePolygon << " faces the room";
    }
  }
  for (const Node& node : tree.nodes) {
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      const Fragment& f = tree.fragments[node.firstFragment + k];
      bool seen = false;
      for (const Vec3& p : samplesInFront(tree, f, k >= node.sameCount, 0.01)) seen = seen || inAir(p);
      EXPECT_TRUE(seen) << "a drawn fragment of source " << f.sourcePolygon << " faces no air";
    }
  }
  // The pillar's bottom lies on the floor: hidden, facing solid only.
  EXPECT_GT(out.world().fill.hiddenFacingOpaque, 0u);
  VerifyOptions options;
  const VerifyReport report = verifyTree(tree, options);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  EXPECT_EQ(report.hidden.tested, tree.hiddenFragments.size());
  EXPECT_TRUE(report.coverageChecked);
  EXPECT_EQ(report.area.violations, 0u);
}

TEST(fill, withoutAnEntityOrWithALeakOnlyBuriedFragmentsGo) {
  for (const Map& map : {room(false), room(true, 3)}) {
    const CompileOutput out = compileRoom(map);
    EXPECT_EQ(out.world().fill.outsideLeaves, 0u);
    EXPECT_EQ(out.world().fill.hiddenFacingOutside, 0u);
    EXPECT_GT(out.world().fill.hiddenFacingOpaque, 0u);
    for (const Leaf& leaf : out.world().tree.leaves) EXPECT_FALSE(leaf.outside);
    EXPECT_TRUE(verifyTree(out.world().tree).ok());
  }
  const CompileOutput kept = compileRoom(room(true), false);
  EXPECT_TRUE(kept.world().tree.hiddenFragments.empty());
  EXPECT_EQ(kept.world().fill.fragmentsBefore, 0u);  // the stage did not run
}

// The fill writes its new vertex table over the old one when the old one has room behind it
// (the build leaves it), else beside it: both give the same tables. The tree is reversed in
// memory first (each fragment's vertices moved to the mirror place), so the fragments read
// from before where they go, not only the hidden ones, are copied aside.
TEST(fill, theTableWrittenOverTheOldOneIsTheOneWrittenBesideIt) {
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.fill = false;
  options.tjunctions = false;
  const CompileOutput out = compileMap(room(true), options, diagnostics);
  const Model& world = out.world();
  ASSERT_TRUE(world.seal.checked && !world.seal.leak.leaked);
  const std::vector<uint8_t> outside = sealedOutside(world.tree, world.seal);
  auto reversed = [](Tree tree) {
    std::vector<Vec3> vertices(tree.vertices.size());
    std::vector<VertexAttributes> attributes(tree.vertexAttributes.size());
    size_t end = vertices.size();
    for (Fragment& f : tree.fragments) {
      end -= f.vertexCount;
      std::copy_n(tree.vertices.begin() + f.firstVertex, f.vertexCount, vertices.begin() + end);
      if (!attributes.empty()) {
        std::copy_n(tree.vertexAttributes.begin() + f.firstVertex, f.vertexCount, attributes.begin() + end);
      }
      f.firstVertex = static_cast<uint32_t>(end);
    }
    EXPECT_EQ(end, 0u);  // no hidden fragment yet: every vertex belongs to a drawn one
    tree.vertices = std::move(vertices);
    tree.vertexAttributes = std::move(attributes);
    return tree;
  };
  // The same with attributes beside the positions (a normal and a UV from each position), so
  // that both tables are written over and cut pieces interpolate them.
  Tree attributed = world.tree;
  ASSERT_FALSE(attributed.hasVertexAttributes());
  for (const Vec3& p : attributed.vertices) attributed.vertexAttributes.push_back({{p.y, p.z, 1.0}, {0.5 * p.x, -p.z}});
  for (const bool withAttributes : {false, true}) {
    for (const bool mirror : {false, true}) {
      const Tree& built = withAttributes ? attributed : world.tree;
      Tree beside = mirror ? reversed(built) : built;
      beside.vertices.shrink_to_fit();  // no room: the new table is written beside the old one
      beside.vertexAttributes.shrink_to_fit();
      Tree over = beside;
      over.vertices.reserve(over.vertices.size() * 3);  // room: it is written over the old one
      over.vertexAttributes.reserve(over.vertexAttributes.size() * 3);
      const FillReport a = fillAndHide(beside, outside);
      const Vec3* table = over.vertices.data();
      const VertexAttributes* attributeTable = over.vertexAttributes.data();
      const FillReport b = fillAndHide(over, outside);
      EXPECT_EQ(over.vertices.data(), table) << "the table was not written in place";
      EXPECT_EQ(over.vertexAttributes.data(), attributeTable) << "the attributes were not written in place";
      ASSERT_GT(a.fragmentsCut, 0u);
      ASSERT_GT(a.hiddenFacingOutside, 0u);
      EXPECT_EQ(a.fragmentsAfter, b.fragmentsAfter);
      EXPECT_EQ(beside.vertices, over.vertices) << "mirror " << mirror;
      EXPECT_EQ(beside.vertexAttributes, over.vertexAttributes) << "mirror " << mirror;
      EXPECT_EQ(over.vertexAttributes.size(), withAttributes ? over.vertices.size() : 0u);
      if (withAttributes) {
        // Every vertex kept its attributes: a cut point's lie on its edge's, the others are the
        // ones it was given (one per position, as above).
        size_t exact = 0;
        for (size_t k = 0; k < over.vertices.size(); ++k) {
          const Vec3& p = over.vertices[k];
          exact += over.vertexAttributes[k] == VertexAttributes{{p.y, p.z, 1.0}, {0.5 * p.x, -p.z}};
        }
        EXPECT_GT(exact, over.vertices.size() / 2);
      }
      ASSERT_EQ(beside.fragments.size(), over.fragments.size());
      for (size_t k = 0; k < beside.fragments.size(); ++k) {
        EXPECT_EQ(beside.fragments[k].firstVertex, over.fragments[k].firstVertex);
        EXPECT_EQ(beside.fragments[k].vertexCount, over.fragments[k].vertexCount);
        EXPECT_EQ(beside.fragments[k].sourcePolygon, over.fragments[k].sourcePolygon);
      }
      ASSERT_EQ(beside.hiddenFragments.size(), over.hiddenFragments.size());
      for (size_t k = 0; k < beside.hiddenFragments.size(); ++k) {
        EXPECT_EQ(beside.hiddenFragments[k].fragment.firstVertex, over.hiddenFragments[k].fragment.firstVertex);
      }
      EXPECT_TRUE(verifyTree(over).ok());
    }
  }
}

TEST(fill, hiddenFragmentsAndOutsideLeavesSurviveTheFile) {
  const CompileOutput out = compileRoom(room(true));
  ASSERT_FALSE(out.world().tree.hiddenFragments.empty());
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(out.world().tree), file).ok);
  EXPECT_EQ(file.version, kGbspVersion);
  ASSERT_EQ(file.tree.hiddenFragments.size(), out.world().tree.hiddenFragments.size());
  for (size_t i = 0; i < file.tree.hiddenFragments.size(); ++i) {
    const HiddenFragment &a = file.tree.hiddenFragments[i], &b = out.world().tree.hiddenFragments[i];
    EXPECT_EQ(a.fragment.firstVertex, b.fragment.firstVertex);
    EXPECT_EQ(a.fragment.node, b.fragment.node);
    EXPECT_EQ(a.opposite, b.opposite);
    EXPECT_EQ(a.facedOutside, b.facedOutside);
  }
  ASSERT_EQ(file.tree.leaves.size(), out.world().tree.leaves.size());
  for (size_t i = 0; i < file.tree.leaves.size(); ++i)
    EXPECT_EQ(file.tree.leaves[i].outside, out.world().tree.leaves[i].outside);
  EXPECT_TRUE(verifyTree(file.tree).ok());
  EXPECT_EQ(encodeGbsp(file.tree), encodeGbsp(out.world().tree));
}

TEST(fill, aCutFragmentsPiecesTileItAndTheOracleFindsTwoThatOverlap) {
  const CompileOutput out = compileRoom(room(true));
  const Tree& tree = out.world().tree;
  ASSERT_GT(out.world().fill.fragmentsCut, 0u);
  // Some source has two drawn pieces at one node, and each piece faces air or nothing but
  // solid as a whole (checked by the test above); the oracle separates them by an edge line.
  const VerifyReport clean = verifyTree(tree);
  ASSERT_TRUE(clean.ok()) << formatVerifyReport(clean);
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> byPolygonAndNode;
  for (uint32_t f = 0; f < tree.fragments.size(); ++f)
    byPolygonAndNode[{tree.fragments[f].sourcePolygon, tree.fragments[f].node}].push_back(f);
  uint32_t piece = kNoIndex, other = kNoIndex;
  for (const auto& [key, list] : byPolygonAndNode) {
    if (list.size() >= 2) {
      piece = list[0];
      other = list[1];
      break;
    }
  }
  ASSERT_NE(piece, kNoIndex) << "no polygon has two drawn pieces at one node";
  // Planted: the first piece takes the second's outline, so the two cover the same ground.
  Tree planted = tree;
  const Fragment& b = tree.fragments[other];
  Fragment& a = planted.fragments[piece];
  a.firstVertex = b.firstVertex;
  a.vertexCount = b.vertexCount;
  const VerifyReport report = verifyTree(planted);
  EXPECT_GT(report.violationsByKind[size_t(ViolationKind::Overlap)], 0u) << formatVerifyReport(report);
}

// Whether a point of the plane z = `z` lies inside a drawn fragment facing up (by its edges).
uint32_t drawnUpFacingAt(const Tree& tree, double z, double x, double y) {
  uint32_t hits = 0;
  for (const Node& node : tree.nodes) {
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      const Fragment& f = tree.fragments[node.firstFragment + k];
      if (facingOf(tree, f, k >= node.sameCount).z < 0.5 || std::abs(centroid(tree, f).z - z) > 1e-9) continue;
      double sign = 0.0;
      bool inside = true;
      for (uint32_t e = 0; e < f.vertexCount && inside; ++e) {
        const Vec3 a = tree.vertices[f.firstVertex + e];
        const Vec3 b = tree.vertices[f.firstVertex + (e + 1) % f.vertexCount];
        const double c = (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
        if (sign == 0.0) sign = c > 0 ? 1.0 : -1.0;
        inside = c * sign > 0.0;
      }
      hits += inside;
    }
  }
  return hits;
}

TEST(fill, twoOverlappingCratesSharingATopDrawItOnce) {
  Map map = room(true);
  map.brushes.push_back(boxBrush("crate_a", {50, 50, 0}, {70, 70, 20}));
  map.brushes.push_back(boxBrush("crate_b", {60, 60, 0}, {80, 80, 20}));
  const CompileOutput out = compileRoom(map);
  const Tree& tree = out.world().tree;
  EXPECT_GT(out.world().fill.hiddenCovered, 0u);
  EXPECT_GT(out.world().fill.coplanarResolved, 0u);
  EXPECT_EQ(out.world().fill.fragmentsAfter + out.world().fill.hiddenFacingOutside +
                out.world().fill.hiddenFacingOpaque + out.world().fill.hiddenCovered,
            out.world().fill.fragmentsBefore + out.world().fill.piecesAdded - out.world().fill.piecesMerged);
  const VerifyReport report = verifyTree(tree);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  EXPECT_GT(report.coplanar.tested, 0u);
  EXPECT_GT(report.hiddenCovered, 0u);
  // Brute force over the tops (off the fragments' edges): exactly one drawn fragment at each
  // point of the union, none outside it.
  for (double x = 50.25; x < 80; x += 0.5) {
    for (double y = 50.25; y < 80; y += 0.5) {
      const bool inA = x < 70 && y<70, inB = x> 60 && y > 60;
      EXPECT_EQ(drawnUpFacingAt(tree, 20, x, y), (inA || inB) ? 1u : 0u) << x << " " << y;
    }
  }

  // Planted: the covered parts drawn again. The oracle finds the z-fight.
  Tree planted = tree;
  std::vector<HiddenFragment> stillHidden;
  std::vector<Fragment> fragments;
  std::vector<std::vector<HiddenFragment>> back(tree.nodes.size());
  for (const HiddenFragment& h : tree.hiddenFragments) {
    const Vec3 c = centroid(tree, h.fragment);
    if (!h.facedOutside && std::abs(c.z - 20) < 1e-9 && facingOf(tree, h.fragment, h.opposite).z > 0.5 && c.x > 55)
      back[h.fragment.node].push_back(h);
    else
      stillHidden.push_back(h);
  }
  size_t returned = 0;
  for (size_t n = 0; n < planted.nodes.size(); ++n) {
    Node& node = planted.nodes[n];
    const Node& old = tree.nodes[n];
    node.firstFragment = uint32_t(fragments.size());
    for (uint32_t k = 0; k < old.sameCount; ++k) fragments.push_back(tree.fragments[old.firstFragment + k]);
    for (const HiddenFragment& h : back[n]) {
      if (!h.opposite) fragments.push_back(h.fragment), ++node.sameCount, ++returned;
    }
    for (uint32_t k = 0; k < old.oppositeCount; ++k)
      fragments.push_back(tree.fragments[old.firstFragment + old.sameCount + k]);
    for (const HiddenFragment& h : back[n]) {
      if (h.opposite) fragments.push_back(h.fragment), ++node.oppositeCount, ++returned;
    }
  }
  planted.fragments = fragments;
  planted.hiddenFragments = stillHidden;
  ASSERT_GT(returned, 0u);
  const VerifyReport fault = verifyTree(planted);
  EXPECT_GT(fault.violationsByKind[size_t(ViolationKind::CoplanarOverlap)], 0u) << formatVerifyReport(fault);
}

// Whether some node holding only detail polygons has a structural polygon below it (detail
// cut the structure).
bool detailCutsStructure(const Tree& tree) {
  const Tree whole = verify_hidden::withHiddenFragments(tree);
  auto isDetail = [&](const Fragment& f) {
    return whole.brushes[whole.sourcePolygons[f.sourcePolygon].brush].contents == uint32_t(Contents::Detail);
  };
  std::vector<uint8_t> detailNode(whole.nodes.size(), 0);
  for (size_t n = 0; n < whole.nodes.size(); ++n) {
    const Node& node = whole.nodes[n];
    bool all = node.fragmentCount() > 0;
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) all = all && isDetail(whole.fragments[node.firstFragment + k]);
    detailNode[n] = all;
  }
  // Pre-order: a node's parent comes first; mark nodes below a detail node.
  std::vector<uint8_t> below(whole.nodes.size(), 0);
  for (size_t n = 0; n < whole.nodes.size(); ++n) {
    const Node& node = whole.nodes[n];
    for (uint32_t child : {node.back, node.front}) {
      if (!isLeaf(child) && child < whole.nodes.size()) below[child] = below[n] || detailNode[n];
    }
  }
  for (size_t n = 0; n < whole.nodes.size(); ++n) {
    if (!below[n]) continue;
    const Node& node = whole.nodes[n];
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      if (!isDetail(whole.fragments[node.firstFragment + k])) return true;
    }
  }
  return false;
}

TEST(fill, detailBrushesCutOnlyWhatTheStructureLeaves) {
  Map map = room(true);
  // A detail column in the middle of the room, and a structural crate beside it.
  map.brushes.push_back(testing::boxBrush("column", {40, 40, 0}, {45, 45, 100}, uint32_t(Contents::Detail)));
  map.brushes.push_back(boxBrush("crate", {70, 20, 0}, {80, 30, 10}));
  const CompileOutput out = compileRoom(map);
  ASSERT_TRUE(verifyTree(out.world().tree).ok());
  EXPECT_FALSE(detailCutsStructure(out.world().tree));
  // Planted: the same room built with the column structural, then called detail: its planes
  // now sit above structural faces, and the check sees it.
  Map solid = map;
  solid.brushes[solid.brushes.size() - 2].contents = uint32_t(Contents::Solid);
  CompileOutput planted = compileRoom(solid);
  for (BrushRecord& brush : planted.world().tree.brushes) {
    if (brush.name == "column") brush.contents = uint32_t(Contents::Detail);
  }
  EXPECT_TRUE(detailCutsStructure(planted.world().tree));
}

TEST(fill, theOracleFindsADrawnFragmentMarkedHidden) {
  CompileOutput out = compileRoom(room(true));
  Tree& tree = out.world().tree;
  // Hide the drawn fragments of the floor's top (they face the room's air).
  Tree planted = tree;
  std::vector<Fragment> kept;
  size_t moved = 0;
  for (Node& node : planted.nodes) {
    const uint32_t first = node.firstFragment, same = node.sameCount, count = node.fragmentCount();
    node.firstFragment = uint32_t(kept.size());
    node.sameCount = node.oppositeCount = 0;
    for (uint32_t k = 0; k < count; ++k) {
      const Fragment& f = tree.fragments[first + k];
      const Vec3 c = centroid(tree, f);
      if (c.z == 0.0 && facingOf(tree, f, k >= same).z > 0.5) {
        planted.hiddenFragments.push_back({f, k >= same, false});
        ++moved;
        continue;
      }
      kept.push_back(f);
      ++(k < same ? node.sameCount : node.oppositeCount);
    }
  }
  planted.fragments = kept;
  std::stable_sort(planted.hiddenFragments.begin(), planted.hiddenFragments.end(),
                   [](const HiddenFragment& a, const HiddenFragment& b) { return a.fragment.node < b.fragment.node; });
  ASSERT_GT(moved, 0u);
  const VerifyReport report = verifyTree(planted);
  EXPECT_EQ(report.violationsByKind[size_t(ViolationKind::HiddenVisible)], moved);
  EXPECT_EQ(report.area.violations, 0u);  // the tiling still holds: only the facing is wrong

  // And the depth-buffer check from the player start sees the hole.
  const Tree whole = verify_hidden::withHiddenFragments(planted);
  std::map<uint32_t, uint32_t> index;
  for (uint32_t f = 0; f < whole.fragments.size(); ++f) index[whole.fragments[f].firstVertex] = f;
  std::vector<uint32_t> order;
  for (uint32_t f : drawOrder(planted, {60, 60, 40})) order.push_back(index.at(planted.fragments[f].firstVertex));
  const auto camera = testing::Camera::lookingAt({60, 60, 40}, {60, 60, 0}, 64);
  EXPECT_GT(testing::compareDrawOrder(whole, order, camera).mismatches, 100u);
}

// From every entity of a level, six views: the drawn fragments in draw order give the same
// picture as a depth buffer over the drawn and the hidden fragments together (those of the
// brushes that are never drawn, clip and trigger, left out: no one is to see them).
void expectNothingVisibleRemoved(const std::string& path, size_t maxEntities) {
  Diagnostics diagnostics;
  const Map map = readMapFile(path, InputOptions{}, diagnostics);
  CompileOptions options;
  options.vis = "none";  // the fill is what is looked at
  const CompileOutput out = compileMap(map, options, diagnostics);
  const Tree& tree = out.world().tree;
  Tree drawable = tree;
  std::erase_if(drawable.hiddenFragments, [&](const HiddenFragment& h) {
    const uint32_t brush = tree.sourcePolygons[h.fragment.sourcePolygon].brush;
    return contentsNeverDrawn(static_cast<Contents>(tree.brushes[brush].contents));
  });
  const Tree whole = verify_hidden::withHiddenFragments(drawable);
  std::map<uint32_t, uint32_t> index;
  for (uint32_t f = 0; f < whole.fragments.size(); ++f) index[whole.fragments[f].firstVertex] = f;
  const std::vector<LeakSource> sources = leakSources(out.entities);
  ASSERT_FALSE(sources.empty()) << path;
  const Vec3 directions[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  testing::RasterComparison total;
  size_t eyes = 0;
  for (size_t s = 0; s < sources.size() && eyes < maxEntities; s += 1 + sources.size() / maxEntities) {
    // Items and monsters stand on the floor (their origin often in its plane): the eye is
    // a little above. Entities inside brushes (lights in a wall) see nothing a player would.
    // An eye on a brush's surface (a torch's origin on the edge of a detail brush) would look
    // into the brush: the eye and the points a little around it must all be in open leaves.
    const Vec3 eye = sources[s].origin + Vec3{0, 0, 2.5};
    bool open = true;
    for (const Vec3& offset : {Vec3{0, 0, 0}, Vec3{0.25, 0, 0}, Vec3{-0.25, 0, 0}, Vec3{0, 0.25, 0}, Vec3{0, -0.25, 0},
                               Vec3{0, 0, 0.25}, Vec3{0, 0, -0.25}})
      open = open && leafSeeThrough(tree.leaves[pointContents(tree, eye + offset).leaf]);
    if (!open) continue;
    ++eyes;
    std::vector<uint32_t> order;
    for (uint32_t f : drawOrder(tree, eye)) order.push_back(index.at(tree.fragments[f].firstVertex));
    for (const Vec3& d : directions) {
      const auto r = testing::compareDrawOrder(whole, order, testing::Camera::lookingAt(eye, eye + d * 100.0, 48));
      total.pixelsCovered += r.pixelsCovered;
      total.mismatches += r.mismatches;
      if (r.mismatches && std::getenv("GBSP_FILL_DEBUG")) {
        std::fprintf(stderr, "eye %s dir %g %g %g: %llu\n", sources[s].name.c_str(), d.x, d.y, d.z,
                     (unsigned long long)r.mismatches);
      }
    }
  }
  EXPECT_GT(eyes, 0u) << path;
  EXPECT_GT(total.pixelsCovered, 0u) << path;
  EXPECT_EQ(total.mismatches, 0u) << path << ": a removed fragment is the nearest surface from an entity";
  EXPECT_GT(tree.hiddenFragments.size(), 0u) << path;
}

TEST(fill, noEntityOfASharedLevelSeesARemovedFragment) {
  bool any = false;
  for (const char* name : {"qbspfeatures.map", "q1_mountain.map", "retrojam1_ericw.map", "q2_liquids.map"}) {
    const std::string path = std::string(GBSP_QUAKE_MAPS) + "/" + name;
    if (!std::filesystem::exists(path)) continue;
    any = true;
    SCOPED_TRACE(path);
    expectNothingVisibleRemoved(path, 40);
  }
  if (!any) GTEST_SKIP() << "no shared levels";
}

}  // namespace
}  // namespace gbsp

namespace gbsp {
namespace {

using testing::drawnArea;

// A clip brush in the room, across the pillar and against the floor: it blocks traces and
// boxes, draws nothing, and cuts only cells without a drawn face: below a node on a clip
// plane there is no drawn fragment, and the drawn area is the room's without it.
TEST(fill, aClipBrushBlocksTracesAndChangesNothingDrawn) {
  const CompileOutput plain = compileRoom(room(true));
  Map map = room(true);
  Brush clip = testing::boxBrush("clip", {15, 15, 0}, {45, 45, 70}, 1);
  clip.contents = uint32_t(Contents::Clip);
  map.brushes.push_back(clip);
  const CompileOutput out = compileRoom(map);
  const Tree& tree = out.world().tree;
  EXPECT_EQ(contentsName(pointContents(tree, {40, 40, 30}).contents), "clip");
  EXPECT_EQ(contentsName(pointContents(tree, {25, 25, 30}).contents), "solid");  // the pillar wins
  const TraceResult line = traceLine(tree, {60, 60, 30}, {0, 0, 30});
  ASSERT_TRUE(line.hit);
  EXPECT_EQ(contentsName(line.contents), "clip");
  EXPECT_NEAR(line.hitFraction, 15.0 / 60.0, 1e-12);  // x = y = 45
  const TraceResult box = traceBox(tree, buildBoxHulls(tree), {-2, -2, -2}, {2, 2, 2}, {60, 60, 30}, {0, 0, 30});
  ASSERT_TRUE(box.hit);
  EXPECT_NEAR(box.hitFraction, 13.0 / 60.0, 1e-12);  // x = y = 47
  // Nothing of the clip brush is drawn, and the drawn fragments are those without it.
  const uint32_t clipBrush = static_cast<uint32_t>(map.brushes.size() - 1);
  uint32_t clipHidden = 0;
  for (const Fragment& f : tree.fragments) EXPECT_NE(tree.sourcePolygons[f.sourcePolygon].brush, clipBrush);
  for (const HiddenFragment& h : tree.hiddenFragments)
    clipHidden += tree.sourcePolygons[h.fragment.sourcePolygon].brush == clipBrush;
  EXPECT_GE(clipHidden, 5u);
  EXPECT_NEAR(drawnArea(tree), drawnArea(plain.world().tree), 1e-9 * drawnArea(plain.world().tree));
  std::vector<uint8_t> clipNode(tree.nodes.size(), 1);  // every fragment at the node is the clip's
  for (const Fragment& f : tree.fragments) clipNode[f.node] = 0;
  for (const HiddenFragment& h : tree.hiddenFragments)
    clipNode[h.fragment.node] &= tree.sourcePolygons[h.fragment.sourcePolygon].brush == clipBrush;
  std::vector<uint8_t> drawnBelow(tree.nodes.size(), 0);  // pre-order: children after parents
  for (const Fragment& f : tree.fragments) drawnBelow[f.node] = 1;
  for (size_t n = tree.nodes.size(); n-- > 0;) {
    for (const uint32_t c : {tree.nodes[n].back, tree.nodes[n].front})
      if (!isLeaf(c)) drawnBelow[n] |= drawnBelow[c];
  }
  uint32_t clipNodes = 0;
  for (size_t n = 0; n < tree.nodes.size(); ++n) {
    if (!clipNode[n]) continue;
    ++clipNodes;
    EXPECT_FALSE(drawnBelow[n]) << "node " << n << " on a clip plane has a drawn fragment below it";
  }
  EXPECT_GE(clipNodes, 1u);
  // The oracle: the clip fragments are placed as every fragment is, and nothing else hides.
  const VerifyReport report = verifyTree(tree);
  EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  EXPECT_EQ(report.hiddenNeverDrawn, clipHidden);
}

// The room, and a second closed room 300 units east that no entity is in: a sealed pocket
// nothing reaches. qbsp fills it like the void; so does bspc unless --no-fill-unreached.
TEST(fill, aSealedRoomNoEntityReachesIsFilledLikeTheOutside) {
  Map map = room(true);
  const size_t firstRoom = map.brushes.size();
  for (size_t b = 0; b < firstRoom; ++b) {
    Brush brush = map.brushes[b];
    for (Face& face : brush.faces) {
      for (Vertex& v : face.vertices) v.position.x += 300;
    }
    brush.name += "_east";
    map.brushes.push_back(brush);
  }
  auto compile = [&](bool fillUnreached) {
    Diagnostics diagnostics;
    CompileOptions options = unmergedOptions();
    options.fill = true;
    options.fillUnreached = fillUnreached;
    options.verify = true;
    options.vis = "fast";
    return compileMap(map, options, diagnostics);
  };
  const CompileOutput filled = compile(true), kept = compile(false);
  for (const CompileOutput* out : {&filled, &kept}) {
    ASSERT_TRUE(out->world().seal.checked);
    ASSERT_FALSE(out->world().seal.leak.leaked);
    EXPECT_GT(out->world().seal.unreachedLeaves, 0u);
    ASSERT_TRUE(out->world().verify.has_value());
    EXPECT_TRUE(out->world().verify->ok()) << formatVerifyReport(*out->world().verify);
  }
  const Tree& tree = filled.world().tree;
  // The east room's air is outside; its faces are hidden; the west room is drawn as alone.
  const uint32_t east = pointContents(tree, {360, 60, 40}).leaf, west = pointContents(tree, {60, 60, 40}).leaf;
  EXPECT_TRUE(tree.leaves[east].outside);
  EXPECT_FALSE(tree.leaves[west].outside);
  EXPECT_EQ(filled.world().fill.outsideLeaves, filled.world().seal.outsideLeaves + filled.world().seal.unreachedLeaves);
  auto drawnEast = [](const Tree& t) {
    double area = 0.0;
    for (const Fragment& f : t.fragments) {
      if (centroid(t, f).x > 200) area += polygonArea(t.fragmentVertices(f));
    }
    return area;
  };
  EXPECT_EQ(drawnEast(tree), 0.0);
  const CompileOutput alone = compileRoom(room(true));
  EXPECT_NEAR(drawnArea(tree), drawnArea(alone.world().tree), 1e-9 * drawnArea(alone.world().tree));
  // The PVS has rows for the inside only.
  ASSERT_FALSE(filled.world().visibility.empty());
  EXPECT_TRUE(filled.world().visibility.hasRow(west));
  EXPECT_FALSE(filled.world().visibility.hasRow(east));
  for (size_t leaf = 0; leaf < tree.leaves.size(); ++leaf)
    EXPECT_EQ(filled.world().visibility.hasRow(uint32_t(leaf)), filled.world().seal.inside[leaf] != 0)
        << "leaf " << leaf;
  // Kept: the east room is drawn as the west one is, flagged neither outside nor inside.
  EXPECT_FALSE(kept.world().tree.leaves[pointContents(kept.world().tree, {360, 60, 40}).leaf].outside);
  EXPECT_FALSE(kept.world().seal.inside[pointContents(kept.world().tree, {360, 60, 40}).leaf]);
  EXPECT_NEAR(drawnEast(kept.world().tree), drawnArea(alone.world().tree), 1e-9 * drawnArea(alone.world().tree));
}

// A room whose six walls are skip brushes (qbsp: solid, never drawn): it seals, its walls are
// solid leaves that stop traces, nothing of them is drawn, and the pillar in it is.
TEST(fill, aSkipWalledRoomSealsBlocksAndDrawsNothingOfItsWalls) {
  Map map = room(true);
  for (Brush& brush : map.brushes) {
    if (brush.name != "pillar") brush.contents = uint32_t(Contents::Skip);
  }
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.fill = true;
  options.verify = true;
  const CompileOutput out = compileMap(map, options, diagnostics);
  ASSERT_TRUE(out.world().seal.checked);
  EXPECT_FALSE(out.world().seal.leak.leaked);
  EXPECT_GT(out.world().seal.insideLeaves, 0u);
  const Tree& tree = out.world().tree;
  EXPECT_EQ(contentsName(pointContents(tree, {-5, 50, 50}).contents), "solid");
  EXPECT_EQ(contentsName(pointContents(tree, {50, 50, 105}).contents), "solid");
  const TraceResult line = traceLine(tree, {60, 60, 40}, {200, 60, 40});
  ASSERT_TRUE(line.hit);
  EXPECT_NEAR(line.hitFraction, 40.0 / 140.0, 1e-12);  // the east wall at x = 100
  const uint32_t pillar = static_cast<uint32_t>(map.brushes.size() - 1);
  size_t pillarDrawn = 0;
  for (const Fragment& f : tree.fragments) {
    EXPECT_EQ(tree.sourcePolygons[f.sourcePolygon].brush, pillar) << "a skip wall's fragment is drawn";
    pillarDrawn += tree.sourcePolygons[f.sourcePolygon].brush == pillar;
  }
  EXPECT_GE(pillarDrawn, 5u);  // its four sides and its top
  ASSERT_TRUE(out.world().verify.has_value());
  EXPECT_TRUE(out.world().verify->ok()) << formatVerifyReport(*out.world().verify);
  // Without its entity the room is not checked, and a map of skip brushes alone compiles to
  // a level with nothing drawn.
  Map walls = room(false);
  walls.brushes.pop_back();
  for (Brush& brush : walls.brushes) brush.contents = uint32_t(Contents::Skip);
  const CompileOutput empty = compileMap(walls, options, diagnostics);
  EXPECT_TRUE(empty.world().tree.fragments.empty());
  EXPECT_FALSE(empty.world().tree.hiddenFragments.empty());
  EXPECT_EQ(contentsName(pointContents(empty.world().tree, {-5, 50, 50}).contents), "solid");
  ASSERT_TRUE(empty.world().verify.has_value());
  EXPECT_TRUE(empty.world().verify->ok()) << formatVerifyReport(*empty.world().verify);
}

}  // namespace
}  // namespace gbsp
