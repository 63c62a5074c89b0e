// Point contents, line trace and box trace on one compiled level (docs/benchmarks.md):
// GBSP_QUERY_MAP names it; by default the largest shared Quake level, or a generated
// 10,000-polygon level when the shared folder is absent. Each iteration answers one query;
// the queries cycle through 4096 fixed pseudo-random ones in the level's box. Also the cost of
// assigning the leaf contents (a compile stage) and of building the box trace's hulls.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/query/query.h"
#include "gbsp/space/leaves.h"
#include "mapgen/level_generator.h"

namespace {

using namespace gbsp;

struct Level {
  Tree tree;
  BoxHulls hulls;
  std::vector<Vec3> points;
  std::vector<std::pair<Vec3, Vec3>> segments;
};

const Level& level() {
  static const Level instance = [] {
    Level l;
    Diagnostics diagnostics;
    std::string path = std::getenv("GBSP_QUERY_MAP") ? std::getenv("GBSP_QUERY_MAP")
                                                     : std::string(GBSP_QUAKE_MAPS) + "/retrojam1_ericw.obj";
    Map map;
    if (std::filesystem::exists(path)) {
      map = readMapFile(path, InputOptions{}, diagnostics);
    } else {
      path = "generated level of 10000 polygons";
      map = mapgen::generateLevel(mapgen::LevelOptions{1, 10000});
    }
    l.tree = compileMap(map, unmergedOptions(), diagnostics).world().tree;
    l.hulls = buildBoxHulls(l.tree);
    std::fprintf(stderr, "query benchmarks on %s: %zu nodes, %zu leaves, %zu bevel planes\n", path.c_str(),
                 l.tree.nodes.size(), l.tree.leaves.size(), l.hulls.planes.size());
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& p : l.tree.vertices) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    std::mt19937_64 random(42);
    auto unit = [&] { return double(random() >> 11) * 0x1p-53; };
    auto point = [&] {
      return Vec3{lo.x + (hi.x - lo.x) * unit(), lo.y + (hi.y - lo.y) * unit(), lo.z + (hi.z - lo.z) * unit()};
    };
    for (int k = 0; k < 4096; ++k) {
      l.points.push_back(point());
      // A 256-unit move in a random direction: the length of a few frames of a fast player.
      const Vec3 start = point();
      Vec3 direction{unit() - 0.5, unit() - 0.5, unit() - 0.5};
      direction = direction * (256.0 / std::max(length(direction), 1e-9));
      l.segments.push_back({start, start + direction});
    }
    return l;
  }();
  return instance;
}

void pointContentsQuery(benchmark::State& state) {
  const Level& l = level();
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pointContents(l.tree, l.points[k]));
    k = (k + 1) & 4095;
  }
}
BENCHMARK(pointContentsQuery);

void lineTrace(benchmark::State& state) {
  const Level& l = level();
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(traceLine(l.tree, l.segments[k].first, l.segments[k].second));
    k = (k + 1) & 4095;
  }
}
BENCHMARK(lineTrace);

void boxTrace(benchmark::State& state) {
  const Level& l = level();
  const Vec3 mins{-16, -16, -24}, maxs{16, 16, 32};  // Quake's player box
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(traceBox(l.tree, l.hulls, mins, maxs, l.segments[k].first, l.segments[k].second));
    k = (k + 1) & 4095;
  }
}
BENCHMARK(boxTrace);

// The same boxes through the grown cells alone (no bevel planes: not exact near the outer
// edges and corners of solids), for the cost of the bevels.
void boxTraceWithoutBevels(benchmark::State& state) {
  const Level& l = level();
  const BoxHulls none;
  const Vec3 mins{-16, -16, -24}, maxs{16, 16, 32};
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(traceBox(l.tree, none, mins, maxs, l.segments[k].first, l.segments[k].second));
    k = (k + 1) & 4095;
  }
}
BENCHMARK(boxTraceWithoutBevels);

// The compile stage that gives the leaves their contents (lib/gbsp/space/leaves.h), whole level.
void leafContents(benchmark::State& state) {
  Tree tree = level().tree;
  for (auto _ : state) benchmark::DoNotOptimize(assignLeafContents(tree));
}
BENCHMARK(leafContents)->Unit(benchmark::kMillisecond);

// Building the box trace's hulls (once per tree a program box-traces), whole level.
void boxHulls(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(buildBoxHulls(level().tree));
}
BENCHMARK(boxHulls)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
