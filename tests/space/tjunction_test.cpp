// T-junction repair (lib/gbsp/space/tjunctions): the stage on hand-made fragments, and a check
// that trusts nothing of it: the drawn fragments of the bundled maps and the shared levels,
// rendered from inside eyes by a watertight rasterizer (tests/unit/coverage_raster.h), cover
// every pixel through which a trace from the eye runs into solid. The same rendering without
// the stage finds the cracks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "coverage_raster.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/space/fill.h"
#include "gbsp/verify/verify.h"
#include "test_maps.h"

namespace gbsp {
namespace {

// What the renderings of one level found.
struct CrackCount {
  uint32_t eyes = 0;        // eyes in open space (see below)
  uint32_t eyesSkipped = 0;  // entity origins in solid or in the void outside a sealed level
  uint64_t pixels = 0;
  uint64_t uncovered = 0;  // pixels no drawn fragment covers
  uint64_t cracks = 0;     // of those, pixels whose ray runs into solid: something should be drawn there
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
    for (const Vec3& offset : {Vec3{0, 0, 0}, Vec3{0.25, 0, 0}, Vec3{-0.25, 0, 0}, Vec3{0, 0.25, 0},
                               Vec3{0, -0.25, 0}, Vec3{0, 0, 0.25}, Vec3{0, 0, -0.25}})
      open = open && leafSeeThrough(tree.leaves[pointContents(tree, eye + offset).leaf]);
    if (open)
      eyes.push_back(eye);
    else
      ++skipped;
  }
  return eyes;
}

// What a trace through a pixel runs into: solid brushes of any kind that are drawn (solid,
// detail, sky). Clip brushes are never drawn; liquids are seen through.
constexpr uint32_t kDrawnSolidMask =
    contentsBit(Contents::Solid) | contentsBit(Contents::Detail) | contentsBit(Contents::Sky);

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
  for (const Vertex& v : tree.vertices) {
    lo = {std::min(lo.x, v.position.x), std::min(lo.y, v.position.y), std::min(lo.z, v.position.z)};
    hi = {std::max(hi.x, v.position.x), std::max(hi.y, v.position.y), std::max(hi.z, v.position.z)};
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
              std::fprintf(stderr, "%s: crack from (%g %g %g) view %d pixel %d,%d at (%.4f %.4f %.4f)\n",
                           label.c_str(), eye.x, eye.y, eye.z, direction, x, y, at.x, at.y, at.z);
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
  for (const Vertex& v : tree.vertices) {
    lo = {std::min(lo.x, v.position.x), std::min(lo.y, v.position.y), std::min(lo.z, v.position.z)};
    hi = {std::max(hi.x, v.position.x), std::max(hi.y, v.position.y), std::max(hi.z, v.position.z)};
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
  LevelRun run;
  run.out = compile(context, std::move(input), options);
  const std::vector<Vec3> origins = entityOrigins(path, run.out);
  run.eyes = origins.empty() ? latticeEyes(run.out.tree, run.skipped) : openEyes(run.out.tree, origins, run.skipped);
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
               c.eyesWithCracks, (unsigned long long)c.voidPixels, (unsigned long long)out.tjunctions.verticesAdded,
               out.tjunctions.fragmentsTouched);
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
  CrackCount c = countCracks(run.out.tree, run.eyes, width, width * 3 / 4, path);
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
  for (const std::string& path : levels) cracks += renderLevel(path, false).cracks;
  EXPECT_GT(cracks, 0u) << "--no-tjunc: the rendering finds no crack on any shared level";
  const std::string retrojam = std::string(GBSP_QUAKE_MAPS) + "/retrojam1_ericw.map";
  if (std::filesystem::exists(retrojam)) {
    const LevelRun run = compileLevel(retrojam, false);
    EXPECT_GT(countCracks(run.out.tree, run.eyes, 120, 90).cracks, 0u) << retrojam;
  }
}

TEST(tjunctions, noEyeOfABundledMapSeesACrack) {
  const std::string maps = testing::sourcePath("maps");
  const std::pair<std::string, std::string> bundled[] = {{maps + "/hall.map", ""},
                                                         {maps + "/door.map", ""},
                                                         {maps + "/hall.obj", ""},
                                                         {maps + "/knights/knights.obj", maps + "/knights/knights.ents.json"},
                                                         {maps + "/gltf/hall.glb", ""},
                                                         {maps + "/gltf/hall.draco-lossy.glb", ""}};
  for (const auto& [path, manifest] : bundled) {
    SCOPED_TRACE(path);
    const CrackCount c = renderLevel(path, true, manifest);
    EXPECT_GT(c.eyes, 0u);
    EXPECT_EQ(c.cracks, 0u);
  }
}

}  // namespace
}  // namespace gbsp
