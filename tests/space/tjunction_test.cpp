// T-junction repair (lib/gbsp/space/tjunctions): the stage on hand-made fragments, and a check
// that trusts nothing of it: the drawn fragments of the bundled maps and the shared levels,
// rendered from inside eyes by a watertight rasterizer (tests/unit/coverage_raster.h), cover
// every pixel through which a trace from the eye runs into solid. The same rendering without
// the stage finds the cracks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <span>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "coverage_raster.h"
#include "gbsp/bsp/stats.h"
#include "gbsp/bsp/traverse.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/space/fill.h"
#include "gbsp/verify/clip2d.h"
#include "gbsp/verify/verify.h"
#include "test_maps.h"

namespace gbsp {
namespace {

// What the renderings of one level found.
struct CrackCount {
  uint32_t eyes = 0;         // eyes in open space (see below)
  uint32_t eyesSkipped = 0;  // entity origins in solid or in the void outside a sealed level
  uint64_t pixels = 0;
  uint64_t uncovered = 0;   // pixels no drawn fragment covers
  uint64_t cracks = 0;      // of those, pixels whose ray runs into solid: something should be drawn there
  uint64_t voidPixels = 0;  // uncovered pixels whose ray leaves the level (an open level's sky)
  uint32_t eyesWithCracks = 0;
};

// The entity origins of a level: those of its entity lump, or, for an OBJ form, of the
// NAME.entities.json beside it (point entities with "origin": [x, y, z]).
std::vector<Vec3> entityOrigins(const std::string& path, const CompileOutput& out) {
  std::vector<Vec3> origins;
  for (const LeakSource& source : leakSources(out.entities)) origins.push_back(source.origin);
  if (!origins.empty()) return origins;
  std::filesystem::path json = path;
  json.replace_extension(".entities.json");
  std::ifstream in(json);
  if (!in) return origins;
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::regex origin(R"re("origin":\s*\[\s*([-0-9.eE+]+)\s*,\s*([-0-9.eE+]+)\s*,\s*([-0-9.eE+]+)\s*\])re");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), origin); it != std::sregex_iterator(); ++it) {
    origins.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3])});
  }
  return origins;
}

// An eye a little above each entity's origin (items and monsters stand on the floor, often
// with their origin in its plane) and off the axial planes through it, in open space: the eye
// and points a quarter unit around it lie in leaves that can be seen into (not solid, not the
// void outside a sealed level). Lights inside walls see nothing a player would.
std::vector<Vec3> openEyes(const Tree& tree, const std::vector<Vec3>& origins, uint32_t& skipped) {
  std::vector<Vec3> eyes;
  for (const Vec3& origin : origins) {
    const Vec3 eye = origin + Vec3{0.0137, 0.0219, 2.5031};
    bool open = true;
    for (const Vec3& offset : {Vec3{0, 0, 0}, Vec3{0.25, 0, 0}, Vec3{-0.25, 0, 0}, Vec3{0, 0.25, 0}, Vec3{0, -0.25, 0},
                               Vec3{0, 0, 0.25}, Vec3{0, 0, -0.25}})
      open = open && leafSeeThrough(tree.leaves[pointContents(tree, eye + offset).leaf]);
    if (open)
      eyes.push_back(eye);
    else
      ++skipped;
  }
  return eyes;
}

// What a trace through a pixel runs into: solid brushes of any kind that are drawn (solid,
// detail and its wall and fence, sky). Clip brushes are never drawn; liquids are seen through.
constexpr uint32_t kDrawnSolidMask = contentsBit(Contents::Solid) | contentsBit(Contents::Detail) |
                                     contentsBit(Contents::DetailWall) | contentsBit(Contents::DetailFence) |
                                     contentsBit(Contents::Sky);

// The six views of each eye are a cube turned off the axes: looking along an axis, the edges
// of an axis-aligned level run straight across the screen or straight up it and round alike
// whatever their corners; turned, they run at every angle, as they do in a game.
constexpr double kViewYaw = 0.3927;    // 22.5°
constexpr double kViewPitch = 0.2094;  // 12°

// Six views from each eye; every uncovered pixel is traced from the eye through its centre.
CrackCount countCracks(const Tree& tree, const std::vector<Vec3>& eyes, int width, int height,
                       const std::string& label = {}) {
  CrackCount count;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : tree.vertices) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double reach = 2.0 * length(hi - lo) + 1.0;
  const std::vector<uint32_t> drawn = testing::allFragments(tree);
  for (const Vec3& eye : eyes) {
    ++count.eyes;
    uint64_t eyeCracks = 0;
    for (int direction = 0; direction < 6; ++direction) {
      const testing::CoverageView view =
          testing::CoverageView::cube(eye, direction, width, height, kViewYaw, kViewPitch);
      const std::vector<uint8_t> covered = testing::renderCoverage(tree, drawn, view);
      count.pixels += covered.size();
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          if (covered[size_t(y) * width + x]) continue;
          ++count.uncovered;
          const Vec3 ray = view.pixelRay(x, y);
          const TraceResult trace = traceLine(tree, eye, eye + ray * (reach / length(ray)), kDrawnSolidMask);
          if (trace.hit && !trace.startSolid) {
            ++count.cracks;
            ++eyeCracks;
            if (std::getenv("GBSP_TJUNC_DEBUG")) {
              const Vec3 at = eye + (eye + ray * (reach / length(ray)) - eye) * trace.hitFraction;
              std::fprintf(stderr, "%s: crack from (%g %g %g) view %d pixel %d,%d at (%.4f %.4f %.4f)\n", label.c_str(),
                           eye.x, eye.y, eye.z, direction, x, y, at.x, at.y, at.z);
            }
          } else {
            ++count.voidPixels;
          }
        }
      }
    }
    count.eyesWithCracks += eyeCracks > 0;
  }
  return count;
}

struct LevelRun {
  CompileOutput out;
  std::vector<Vec3> eyes;
  uint32_t skipped = 0;
};

// Eyes for a map without entities: the points of a 4 × 4 × 4 lattice inside its box that lie
// in open space (as openEyes decides).
std::vector<Vec3> latticeEyes(const Tree& tree, uint32_t& skipped) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : tree.vertices) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  std::vector<Vec3> points;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        points.push_back(lo + Vec3{(hi.x - lo.x) * (i + 0.5) / 4, (hi.y - lo.y) * (j + 0.5) / 4,
                                   (hi.z - lo.z) * (k + 0.5) / 4 - 2.5031});
  return openEyes(tree, points, skipped);
}

LevelRun compileLevel(const std::string& path, bool tjunctions, const std::string& manifest = {}) {
  Context context;
  CompileInput input;
  input.map = readMapFile(path, InputOptions{}, context.diagnostics());
  if (!manifest.empty()) input.manifestFile = manifest, input.manifestText = readFileText(manifest);
  CompileOptions options;
  options.tjunctions = tjunctions;
  options.vis = "none";  // the fragments do not depend on it
  LevelRun run;
  run.out = compile(context, std::move(input), options);
  const std::vector<Vec3> origins = entityOrigins(path, run.out);
  run.eyes = origins.empty() ? latticeEyes(run.out.world().tree, run.skipped)
                             : openEyes(run.out.world().tree, origins, run.skipped);
  return run;
}

std::vector<std::string> sharedLevels() {
  std::vector<std::string> levels;
  for (const char* name : {"hl_basic.map", "q2_liquids.map", "qbspfeatures.map", "q1_mountain.map",
                           "retrojam1_ericw.map", "qbspfeatures.obj", "q1_mountain.obj", "retrojam1_ericw.obj"}) {
    const std::string path = std::string(GBSP_QUAKE_MAPS) + "/" + name;
    if (std::filesystem::exists(path)) levels.push_back(path);
  }
  return levels;
}

void printCount(const std::string& path, bool tjunctions, const CrackCount& c, const CompileOutput& out) {
  std::fprintf(stderr,
               "%s%s: %u eyes (%u skipped), %llu pixels, %llu uncovered: %llu cracks (from %u eyes), %llu void; "
               "%llu vertices added to %u fragments\n",
               std::filesystem::path(path).filename().c_str(), tjunctions ? "" : " --no-tjunc", c.eyes, c.eyesSkipped,
               (unsigned long long)c.pixels, (unsigned long long)c.uncovered, (unsigned long long)c.cracks,
               c.eyesWithCracks, (unsigned long long)c.voidPixels,
               (unsigned long long)out.world().tjunctions.verticesAdded, out.world().tjunctions.fragmentsTouched);
}

// The resolution of the views: 120 × 90 unless GBSP_TJUNC_WIDTH says otherwise (the height is
// three quarters of it).
int viewWidth() {
  const char* width = std::getenv("GBSP_TJUNC_WIDTH");
  return width ? std::max(8, std::atoi(width)) : 120;
}

CrackCount renderLevel(const std::string& path, bool tjunctions, const std::string& manifest = {}) {
  const LevelRun run = compileLevel(path, tjunctions, manifest);
  const int width = viewWidth();
  CrackCount c = countCracks(run.out.world().tree, run.eyes, width, width * 3 / 4, path);
  c.eyesSkipped = run.skipped;
  printCount(path, tjunctions, c, run.out);
  return c;
}

TEST(tjunctions, noEntityEyeOfASharedLevelSeesACrack) {
  const std::vector<std::string> levels = sharedLevels();
  if (levels.empty()) GTEST_SKIP() << "no shared levels in " << GBSP_QUAKE_MAPS;
  for (const std::string& path : levels) {
    SCOPED_TRACE(path);
    const CrackCount c = renderLevel(path, true);
    EXPECT_GT(c.eyes, 0u);
    EXPECT_GT(c.pixels, 0u);
    EXPECT_EQ(c.cracks, 0u) << "pixels where a trace from an eye runs into solid and no fragment is drawn";
  }
}

TEST(tjunctions, withoutTheStageTheSameRenderingFindsCracks) {
  const std::vector<std::string> levels = sharedLevels();
  if (levels.empty()) GTEST_SKIP() << "no shared levels in " << GBSP_QUAKE_MAPS;
  uint64_t cracks = 0;
  for (const std::string& path : levels) {
    const uint64_t found = renderLevel(path, false).cracks;
    cracks += found;
    // The largest level, in both forms, has cracks seen from several of its entities.
    if (std::filesystem::path(path).stem() == "retrojam1_ericw") EXPECT_GT(found, 0u) << path;
  }
  EXPECT_GT(cracks, 0u) << "--no-tjunc: the rendering finds no crack on any shared level";
}

TEST(tjunctions, noEyeOfABundledMapSeesACrack) {
  const std::string maps = testing::sourcePath("maps");
  const std::pair<std::string, std::string> bundled[] = {
      {maps + "/hall.map", ""},      {maps + "/door.map", ""},
      {maps + "/hall.obj", ""},      {maps + "/knights/knights.obj", maps + "/knights/knights.ents.json"},
      {maps + "/gltf/hall.glb", ""}, {maps + "/gltf/hall.draco-lossy.glb", ""}};
  for (const auto& [path, manifest] : bundled) {
    SCOPED_TRACE(path);
    const CrackCount c = renderLevel(path, true, manifest);
    EXPECT_GT(c.eyes, 0u);
    EXPECT_EQ(c.cracks, 0u);
  }
}

// --- the rasterizer ---------------------------------------------------------------------

// A closed 100-unit cube seen from inside: four walls and a ceiling, and a floor in three
// pieces: the west half, and the east half cut at y = 37.3. With `shared`, the west half and
// the walls carry the corners of the east pieces on their edges (every edge shared by two
// fragments with the same two corners); without, the east pieces' corners are T-junctions.
Tree cubeRoom(bool shared) {
  Tree tree;
  auto add = [&](std::vector<Vec3> corners) {
    Fragment f;
    f.firstVertex = static_cast<uint32_t>(tree.vertices.size());
    f.vertexCount = static_cast<uint32_t>(corners.size());
    for (const Vec3& p : corners) tree.vertices.push_back(p);
    tree.fragments.push_back(f);
  };
  const double l = 100, m = 50, y = 37.3;
  add({{0, 0, l}, {l, 0, l}, {l, l, l}, {0, l, l}});
  add({{0, 0, 0}, {0, l, 0}, {0, l, l}, {0, 0, l}});
  if (shared) {
    add({{l, 0, 0}, {l, y, 0}, {l, l, 0}, {l, l, l}, {l, 0, l}});
    add({{0, 0, 0}, {m, 0, 0}, {l, 0, 0}, {l, 0, l}, {0, 0, l}});
    add({{0, l, 0}, {m, l, 0}, {l, l, 0}, {l, l, l}, {0, l, l}});
    add({{0, 0, 0}, {m, 0, 0}, {m, y, 0}, {m, l, 0}, {0, l, 0}});
  } else {
    add({{l, 0, 0}, {l, l, 0}, {l, l, l}, {l, 0, l}});
    add({{0, 0, 0}, {l, 0, 0}, {l, 0, l}, {0, 0, l}});
    add({{0, l, 0}, {l, l, 0}, {l, l, l}, {0, l, l}});
    add({{0, 0, 0}, {m, 0, 0}, {m, l, 0}, {0, l, 0}});
  }
  add({{m, 0, 0}, {l, 0, 0}, {l, y, 0}, {m, y, 0}});
  add({{m, y, 0}, {l, y, 0}, {l, l, 0}, {m, l, 0}});
  return tree;
}

uint64_t uncoveredFromInside(const Tree& tree) {
  uint64_t uncovered = 0;
  for (int e = 0; e < 100; ++e) {
    const Vec3 eye{20 + e * 0.3137, 30 + e * 0.2171, 10 + e * 0.1};
    for (int d = 0; d < 6; ++d) {
      const auto view = testing::CoverageView::cube(eye, d, 120, 90, kViewYaw, kViewPitch);
      for (uint8_t c : testing::renderCoverage(tree, testing::allFragments(tree), view)) uncovered += !c;
    }
  }
  return uncovered;
}

TEST(coverageRaster, fragmentsSharingTheirEdgesCoverEveryPixelAndTJunctionsLeaveSome) {
  EXPECT_EQ(uncoveredFromInside(cubeRoom(true)), 0u);
  EXPECT_GT(uncoveredFromInside(cubeRoom(false)), 0u);
}

// --- the stage on compiled maps ---------------------------------------------------------

// A brute force of what the stage promises: no drawn position lies within epsilon of a drawn
// fragment's edge, strictly between its ends, without being a vertex of that fragment.
uint64_t cornersInsideEdges(const Tree& tree) {
  std::vector<Vec3> positions;
  for (const Fragment& f : tree.fragments)
    for (uint32_t k = 0; k < f.vertexCount; ++k) positions.push_back(tree.vertices[f.firstVertex + k]);
  std::sort(positions.begin(), positions.end(),
            [](const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
  positions.erase(std::unique(positions.begin(), positions.end()), positions.end());
  uint64_t found = 0;
  const double eps = tree.epsilon;
  for (const Fragment& f : tree.fragments) {
    const std::span<const Vec3> polygon = tree.positions(f);
    for (size_t e = 0; e < polygon.size(); ++e) {
      const Vec3 a = polygon[e], b = polygon[(e + 1) % polygon.size()];
      const Vec3 d = b - a;
      const double length2 = dot(d, d);
      for (const Vec3& p : positions) {
        const double t = dot(p - a, d) / length2;
        if (!(t > 0.0 && t < 1.0)) continue;
        const Vec3 off = p - a - d * t;
        if (dot(off, off) > eps * eps) continue;
        bool own = false;
        for (const Vec3& v : polygon) own = own || v == p;
        found += !own;
      }
    }
  }
  return found;
}

CompileOutput compileWith(const std::string& path, bool tjunctions, uint32_t threads = 0) {
  Diagnostics diagnostics;
  CompileOptions options;
  options.tjunctions = tjunctions;
  options.threads = threads;
  options.vis = "none";  // the fragments do not depend on it
  return compileMap(readMapFile(path, InputOptions{}, diagnostics), options, diagnostics);
}

// Small maps the brute force can afford: the bundled ones and the small shared levels.
std::vector<std::string> smallMaps() {
  std::vector<std::string> maps{testing::sourcePath("maps/hall.map"), testing::sourcePath("maps/door.map"),
                                testing::sourcePath("maps/hall.obj"),
                                testing::sourcePath("maps/gltf/hall.draco-lossy.glb")};
  for (const char* name : {"q2_liquids.map", "qbspfeatures.map", "hl_basic.map"}) {
    const std::string path = std::string(GBSP_QUAKE_MAPS) + "/" + name;
    if (std::filesystem::exists(path)) maps.push_back(path);
  }
  return maps;
}

TEST(tjunctions, everyDrawnCornerOnADrawnEdgeIsAVertexOfThatEdge) {
  uint64_t before = 0;
  for (const std::string& path : smallMaps()) {
    SCOPED_TRACE(path);
    const CompileOutput out = compileWith(path, true);
    EXPECT_EQ(out.world().tjunctions.candidatesRejected, 0u);
    EXPECT_EQ(cornersInsideEdges(out.world().tree), 0u);
    for (const Model& model : out.models) EXPECT_EQ(cornersInsideEdges(model.tree), 0u) << model.classname;
    // The brute force finds them when the stage does not run.
    before += cornersInsideEdges(compileWith(path, false).world().tree);
  }
  EXPECT_GT(before, 0u);
}

// The position of `p` along a → b, and its distance from the line.
std::pair<double, double> alongAndOff(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 d = b - a;
  const double t = dot(p - a, d) / dot(d, d);
  return {t, length(p - a - d * t)};
}

TEST(tjunctions, addedVerticesLieOnTheEdgesTheyJoinAndNothingElseChanges) {
  for (const std::string& path : smallMaps()) {
    SCOPED_TRACE(path);
    const CompileOutput plain = compileWith(path, false), out = compileWith(path, true);
    const Tree &a = plain.world().tree, &b = out.world().tree;
    const double eps = b.epsilon, weld = 1e-3 * eps;
    ASSERT_EQ(a.fragments.size(), b.fragments.size());
    ASSERT_EQ(a.hiddenFragments.size(), b.hiddenFragments.size());
    uint64_t added = 0;
    uint32_t touched = 0;
    for (size_t f = 0; f < a.fragments.size(); ++f) {
      const Fragment &fa = a.fragments[f], &fb = b.fragments[f];
      EXPECT_EQ(fa.sourcePolygon, fb.sourcePolygon);
      EXPECT_EQ(fa.node, fb.node);
      ASSERT_GE(fb.vertexCount, fa.vertexCount);
      added += fb.vertexCount - fa.vertexCount;
      touched += fb.vertexCount > fa.vertexCount;
      // The old corners in order (each where it was, or welded a thousandth of epsilon away),
      // and between two of them only positions on the edge they bound, in order along it, with
      // the attributes interpolated there.
      size_t k = 0;
      for (uint32_t i = 0; i < fa.vertexCount; ++i) {
        const Vertex corner = a.vertex(fa.firstVertex + i);
        const Vertex next = a.vertex(fa.firstVertex + (i + 1) % fa.vertexCount);
        ASSERT_LT(k, fb.vertexCount);
        const Vertex kept = b.vertex(fb.firstVertex + k);
        EXPECT_LE(length(kept.position - corner.position), weld);
        EXPECT_EQ(kept.uv, corner.uv);
        EXPECT_EQ(kept.normal, corner.normal);
        double last = 0.0;
        for (++k; k < fb.vertexCount &&
                  (i + 1 == fa.vertexCount || length(b.vertices[fb.firstVertex + k] - next.position) > weld);
             ++k) {
          const Vertex inserted = b.vertex(fb.firstVertex + k);
          const auto [t, off] = alongAndOff(corner.position, next.position, inserted.position);
          EXPECT_GT(t, 0.0);
          EXPECT_LT(t, 1.0);
          EXPECT_GE(t, last);
          last = t;
          EXPECT_LE(off, eps);
          const Vec2 uv = lerp(corner.uv, next.uv, t);
          EXPECT_NEAR(inserted.uv.u, uv.u, 1e-6 * (1.0 + std::abs(uv.u)));
          EXPECT_NEAR(inserted.uv.v, uv.v, 1e-6 * (1.0 + std::abs(uv.v)));
        }
      }
      EXPECT_EQ(k, fb.vertexCount);
    }
    EXPECT_EQ(added, out.world().tjunctions.verticesAdded);
    EXPECT_EQ(touched, out.world().tjunctions.fragmentsTouched);
    EXPECT_EQ(computeStats(b).edgeVertices, added);
    EXPECT_EQ(computeStats(b).fragmentsWithEdgeVertices, touched);
    EXPECT_EQ(computeStats(a).edgeVertices, 0u);
    EXPECT_NEAR(testing::drawnArea(b), testing::drawnArea(a), 1e-9 * testing::drawnArea(a));
    // Hidden fragments are not touched; the draw order is the same.
    for (size_t h = 0; h < a.hiddenFragments.size(); ++h) {
      const Fragment &ha = a.hiddenFragments[h].fragment, &hb = b.hiddenFragments[h].fragment;
      ASSERT_EQ(ha.vertexCount, hb.vertexCount);
      for (uint32_t k = 0; k < ha.vertexCount; ++k)
        EXPECT_EQ(a.vertex(ha.firstVertex + k), b.vertex(hb.firstVertex + k));
    }
    for (const Vec3& eye : {Vec3{0.5, 0.25, 10.125}, Vec3{-100.5, 37.25, 30}, Vec3{1000, -1000, 500}})
      EXPECT_EQ(drawOrder(a, eye), drawOrder(b, eye));
    const VerifyReport report = verifyTree(b);
    EXPECT_TRUE(report.ok()) << formatVerifyReport(report);
  }
}

TEST(tjunctions, theOutputIsTheSameForAnyThreadCount) {
  std::string path = std::string(GBSP_QUAKE_MAPS) + "/retrojam1_ericw.map";
  if (!std::filesystem::exists(path)) path = testing::sourcePath("maps/hall.map");
  const CompileOutput one = compileWith(path, true, 1);
  ASSERT_GT(one.world().tjunctions.verticesAdded, 0u);
  for (uint32_t threads : {2u, 3u, 8u}) {
    const CompileOutput many = compileWith(path, true, threads);
    EXPECT_EQ(encodeGbsp(many.world().tree), encodeGbsp(one.world().tree)) << threads << " threads";
    EXPECT_EQ(many.world().tjunctions.verticesAdded, one.world().tjunctions.verticesAdded);
    EXPECT_EQ(many.world().tjunctions.verticesWelded, one.world().tjunctions.verticesWelded);
  }
}

// --- the oracle on repaired fragments ---------------------------------------------------

// A sealed room 0..100 with a pillar and two crates whose tops overlap in one plane (the fill
// hides the weaker top's covered part), and a player start.
Map crateRoom() {
  Map map;
  map.sourceFile = "crates";
  auto solid = [](const std::string& name, Vec3 lo, Vec3 hi) { return testing::boxBrush(name, lo, hi, 1); };
  for (const Brush& b :
       {solid("floor", {-10, -10, -10}, {110, 110, 0}), solid("ceiling", {-10, -10, 100}, {110, 110, 110}),
        solid("west", {-10, -10, 0}, {0, 110, 100}), solid("east", {100, -10, 0}, {110, 110, 100}),
        solid("south", {0, -10, 0}, {100, 0, 100}), solid("north", {0, 100, 0}, {100, 110, 100}),
        solid("pillar", {20, 20, 0}, {30, 30, 60}), solid("crate_a", {50, 50, 0}, {70, 70, 20}),
        solid("crate_b", {60, 60, 0}, {80, 80, 20})})
    map.brushes.push_back(b);
  MapEntity start;
  start.keyValues = {{"classname", "info_player_start"}, {"origin", "40 70 40"}};
  start.origin = Vec3{40, 70, 40};
  map.entities.push_back(start);
  return map;
}

CompileOutput compileCrates(bool tjunctions) {
  Diagnostics diagnostics;
  CompileOptions options = unmergedOptions();
  options.fill = true;
  options.tjunctions = tjunctions;
  return compileMap(crateRoom(), options, diagnostics);
}

TEST(tjunctions, theOracleStillFindsFaultsOnRepairedFragments) {
  const CompileOutput out = compileCrates(true);
  const CompileOutput plain = compileCrates(false);
  const Tree& tree = out.world().tree;
  ASSERT_GT(out.world().tjunctions.verticesAdded, 0u);
  ASSERT_GT(out.world().fill.hiddenCovered, 0u);
  const VerifyReport clean = verifyTree(tree);
  ASSERT_TRUE(clean.ok()) << formatVerifyReport(clean);
  EXPECT_GT(clean.hiddenCovered, 0u);
  // Some cover of a hidden piece carries added vertices (so the corners rule is at work).
  bool coverRepaired = false;
  for (const HiddenFragment& h : tree.hiddenFragments) {
    const Node& node = tree.nodes[h.fragment.node];
    for (uint32_t f = node.firstFragment; f < node.firstFragment + node.fragmentCount(); ++f)
      coverRepaired = coverRepaired || tree.fragments[f].vertexCount > plain.world().tree.fragments[f].vertexCount;
  }
  EXPECT_TRUE(coverRepaired);

  // Planted: an added vertex moved off its node's plane by 100 epsilon.
  {
    Tree planted = tree;
    bool moved = false;
    for (size_t f = 0; f < tree.fragments.size() && !moved; ++f) {
      if (tree.fragments[f].vertexCount == plain.world().tree.fragments[f].vertexCount) continue;
      const Fragment& fragment = tree.fragments[f];
      for (uint32_t k = 0; k < fragment.vertexCount && !moved; ++k) {
        const Vec3 p = tree.vertices[fragment.firstVertex + k];
        bool old = false;
        const Fragment& before = plain.world().tree.fragments[f];
        for (uint32_t i = 0; i < before.vertexCount; ++i)
          old = old || plain.world().tree.vertices[before.firstVertex + i] == p;
        if (old) continue;
        planted.vertices[fragment.firstVertex + k] =
            p + tree.planes[tree.nodes[fragment.node].plane].normal * (100 * tree.epsilon);
        moved = true;
      }
    }
    ASSERT_TRUE(moved);
    const VerifyReport report = verifyTree(planted);
    EXPECT_GT(report.violationsByKind[size_t(ViolationKind::OffPlane)], 0u) << formatVerifyReport(report);
  }
  // Planted: every covered piece grown about its centre, each corner moved out by 10 epsilon,
  // past its cover's edge.
  {
    Tree planted = tree;
    uint32_t grown = 0;
    for (const HiddenFragment& h : tree.hiddenFragments) {
      const Fragment& f = h.fragment;
      Vec3 centre{0, 0, 0};
      for (uint32_t k = 0; k < f.vertexCount; ++k) centre = centre + tree.vertices[f.firstVertex + k];
      centre = centre * (1.0 / f.vertexCount);
      const Vec3 n = tree.planes[tree.nodes[f.node].plane].normal;
      const bool up = (h.opposite ? -n.z : n.z) > 0.5;
      if (h.facedOutside || !up || centre.z != 20.0) continue;  // a crate's top hidden under the other's
      ++grown;
      for (uint32_t k = 0; k < f.vertexCount; ++k) {
        Vec3& p = planted.vertices[f.firstVertex + k];
        p = p + (p - centre) * (10 * tree.epsilon / length(p - centre));
      }
    }
    ASSERT_GT(grown, 0u);
    const VerifyReport report = verifyTree(planted);
    EXPECT_GT(report.violationsByKind[size_t(ViolationKind::HiddenVisible)], 0u) << formatVerifyReport(report);
  }
  // Planted: the covered pieces drawn again beside their repaired covers: a z-fight.
  {
    Tree planted = tree;
    std::vector<Fragment> fragments;
    std::vector<HiddenFragment> hidden;
    for (size_t n = 0; n < tree.nodes.size(); ++n) {
      Node& node = planted.nodes[n];
      const Node& old = tree.nodes[n];
      node.firstFragment = static_cast<uint32_t>(fragments.size());
      for (int side = 0; side < 2; ++side) {
        const uint32_t begin = old.firstFragment + (side ? old.sameCount : 0);
        const uint32_t count = side ? old.oppositeCount : old.sameCount;
        for (uint32_t k = 0; k < count; ++k) fragments.push_back(tree.fragments[begin + k]);
        uint32_t back = 0;
        for (const HiddenFragment& h : tree.hiddenFragments) {
          if (h.fragment.node != n || h.opposite != (side == 1) || h.facedOutside) continue;
          Fragment f = h.fragment;
          fragments.push_back(f);
          ++back;
        }
        (side ? node.oppositeCount : node.sameCount) = count + back;
      }
    }
    for (const HiddenFragment& h : tree.hiddenFragments) {
      if (h.facedOutside) hidden.push_back(h);
    }
    planted.fragments = fragments;
    planted.hiddenFragments = hidden;
    const VerifyReport report = verifyTree(planted);
    EXPECT_GT(report.violationsByKind[size_t(ViolationKind::CoplanarOverlap)], 0u) << formatVerifyReport(report);
  }
}

// --- corners --------------------------------------------------------------------------

TEST(polygonCorners, aVertexOnAnEdgeIsNoCornerAndOneOffItIs) {
  const double eps = 1e-6;
  const std::vector<Vec3> square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_EQ(polygonCorners(square, eps), (std::vector<uint32_t>{0, 1, 2, 3}));
  // On the edge 0 → 1, within epsilon of it (either side): not a corner.
  for (double off : {0.0, 0.5e-6, -1e-6}) {
    const std::vector<Vec3> on{{0, 0, 0}, {0.3, off, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    EXPECT_EQ(polygonCorners(on, eps), (std::vector<uint32_t>{0, 2, 3, 4})) << off;
  }
  // Ten epsilon off the edge: a corner.
  const std::vector<Vec3> bulge{{0, 0, 0}, {0.3, -1e-5, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_EQ(polygonCorners(bulge, eps).size(), 5u);
  // A corner where the outline runs straight on is no corner either: the square with its
  // edge 0 → 1 run on to 1.5 is a quadrilateral.
  const std::vector<Vec3> straight{{0, 0, 0}, {1, 0, 0}, {1.5, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  EXPECT_EQ(polygonCorners(straight, eps), (std::vector<uint32_t>{0, 2, 3, 4}));
  // A sliver thinner than epsilon keeps three.
  const std::vector<Vec3> sliver{{0, 0, 0}, {1, 1e-9, 0}, {2, 0, 0}, {1, -1e-9, 0}};
  EXPECT_EQ(polygonCorners(sliver, eps).size(), 3u);
}

TEST(polygonCorners, theOracleFindsTheSameCornersAsTheStage) {
  std::vector<std::string> maps = smallMaps();
  const std::string retrojam = std::string(GBSP_QUAKE_MAPS) + "/retrojam1_ericw.map";
  if (std::filesystem::exists(retrojam)) maps.push_back(retrojam);
  for (const std::string& path : maps) {
    const Tree tree = compileWith(path, true).world().tree;
    uint64_t onEdges = 0;
    for (const Fragment& f : tree.fragments) {
      const std::span<const Vec3> polygon = tree.positions(f);
      std::vector<Vec3> positions(polygon.begin(), polygon.end());
      std::vector<Vec3> stage;
      for (uint32_t k : polygonCorners(positions, tree.epsilon)) stage.push_back(positions[k]);
      std::vector<Vec3> oracle;
      for (const Vec3& v : verify_clip::cornersOf(polygon, tree.epsilon)) oracle.push_back(v);
      EXPECT_EQ(stage, oracle) << path;
      onEdges += polygon.size() - stage.size();
    }
    EXPECT_EQ(onEdges, computeStats(tree).edgeVertices) << path;
  }
}

}  // namespace
}  // namespace gbsp
