// Google Benchmark microbenchmarks of the build's inner operations: classify, split,
// choose, prepare, build and traverse, on generated levels. Benchmarks measure; they never decide
// pass or fail (CI runs them once on small sizes to keep them building and running).
#include <benchmark/benchmark.h>

#include "bench_common.h"
#include "gbsp/bsp/traverse.h"

namespace gbsp::bench {
namespace {

// The node polygons of a whole generated level (what the root node scores).
struct RootNode {
  PreparedInput input;
  std::vector<Vec3> positions;  // every polygon's, which the records view
  std::vector<NodePolygon> polygons;
  explicit RootNode(uint64_t count) : input(preparedLevel(count)) {
    size_t total = 0;
    for (const BuildPolygon& p : input.polygons) total += p.vertices.size();
    positions.reserve(total);
    for (const BuildPolygon& p : input.polygons) {
      const size_t first = positions.size();
      for (const Vertex& v : p.vertices) positions.push_back(v.position);
      polygons.push_back(makeNodePolygon(std::span<const Vec3>(positions).subspan(first, p.vertices.size()), nullptr,
                                         p.plane, p.source));
    }
  }
};

// Classification of every polygon of a level against one plane, vertex by vertex.
void classifyExact(benchmark::State& state) {
  const RootNode root(static_cast<uint64_t>(state.range(0)));
  const Plane& plane = root.input.planes[root.polygons[root.polygons.size() / 2].plane];
  const double epsilon = root.input.tolerance.distance;
  for (auto _ : state) {
    uint32_t spanning = 0;
    for (const NodePolygon& p : root.polygons)
      spanning += classifyPositions(positionsOf(p), plane, epsilon) == Classification::Spanning;
    benchmark::DoNotOptimize(spanning);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(root.polygons.size()));
}
BENCHMARK(classifyExact)->Arg(1000)->Arg(10000);

// The same with the bounding-box test first (what the chooser and the build use).
void classifyWithBox(benchmark::State& state) {
  const RootNode root(static_cast<uint64_t>(state.range(0)));
  const Plane& plane = root.input.planes[root.polygons[root.polygons.size() / 2].plane];
  const double epsilon = root.input.tolerance.distance;
  for (auto _ : state) {
    uint32_t spanning = 0;
    for (const NodePolygon& p : root.polygons)
      spanning += classifyNodePolygon(p, plane, epsilon) == Classification::Spanning;
    benchmark::DoNotOptimize(spanning);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(root.polygons.size()));
}
BENCHMARK(classifyWithBox)->Arg(1000)->Arg(10000);

// Splitting a quad through its middle.
void split(benchmark::State& state) {
  const std::vector<Vertex> quad{{{0, 0, 0}, {0, 0, 1}, {0, 0}},
                                 {{4, 0, 0}, {0, 0, 1}, {1, 0}},
                                 {{4, 4, 0}, {0, 0, 1}, {1, 1}},
                                 {{0, 4, 0}, {0, 0, 1}, {0, 1}}};
  const Plane plane{{1, 0, 0}, 1.5};
  for (auto _ : state) {
    SplitResult parts = splitPolygon(quad, plane, 1e-9);
    benchmark::DoNotOptimize(parts);
  }
}
BENCHMARK(split);

// One splitter choice at the root of a level.
template <typename Chooser>
void choose(benchmark::State& state) {
  const RootNode root(static_cast<uint64_t>(state.range(0)));
  const Chooser chooser;
  const std::vector<uint32_t> distinct = findDistinctPlanes(root.polygons);
  for (auto _ : state) {
    const size_t chosen = chooser.choose(
        ChooserInput{root.polygons, root.input.planes, root.input.tolerance.distance, SplitWeights{}, 0, distinct});
    benchmark::DoNotOptimize(chosen);
  }
  state.counters["planes"] = double(distinct.size());
}
BENCHMARK(choose<SampledChooser>)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(choose<ExhaustiveChooser>)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

// The whole build of a level; arguments: polygons, threads.
void build(benchmark::State& state) {
  const PreparedInput prepared = preparedLevel(static_cast<uint64_t>(state.range(0)));
  BuildOptions options;
  options.threads = static_cast<unsigned>(state.range(1));
  size_t fragments = 0;
  for (auto _ : state) {
    state.PauseTiming();
    PreparedInput input = prepared;
    state.ResumeTiming();
    const Tree tree = buildTree(std::move(input), options);
    fragments = tree.fragments.size();
    benchmark::DoNotOptimize(tree.nodes.data());
  }
  state.counters["fragments"] = double(fragments);
}
BENCHMARK(build)->Args({1000, 1})->Args({10000, 1})->Args({10000, 2})->Unit(benchmark::kMillisecond);

// Validation, repair and the plane table over a whole generated level; items are faces.
void prepare(benchmark::State& state) {
  const Map map = mapgen::generateLevel(mapgen::LevelOptions{1, static_cast<uint64_t>(state.range(0))});
  for (auto _ : state) {
    Diagnostics diagnostics;
    const PreparedInput input = prepareInput(map, diagnostics);
    benchmark::DoNotOptimize(input.polygons.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(map.faceCount()));
}
BENCHMARK(prepare)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// A full back-to-front order; items are nodes, so the rate is nodes per second.
void traverse(benchmark::State& state) {
  const Tree tree = buildTree(preparedLevel(static_cast<uint64_t>(state.range(0))), BuildOptions{});
  const std::vector<Vec3> eyes = eyePositions(tree);
  std::vector<uint32_t> order, scratch;
  size_t e = 0;
  for (auto _ : state) {
    order.clear();
    drawOrder(tree, eyes[e++ % eyes.size()], DrawOrder::BackToFront, order, scratch);
    benchmark::DoNotOptimize(order.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(tree.nodes.size()));
  state.counters["nodes"] = double(tree.nodes.size());
  state.counters["ns_per_node"] = benchmark::Counter(double(state.iterations()) * double(tree.nodes.size()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(traverse)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

// The same on the compact node array (planes inline).
void traverseCompact(benchmark::State& state) {
  const Tree tree = buildTree(preparedLevel(static_cast<uint64_t>(state.range(0))), BuildOptions{});
  const DrawTree draw = makeDrawTree(tree);
  const std::vector<Vec3> eyes = eyePositions(tree);
  std::vector<uint32_t> order, scratch;
  size_t e = 0;
  for (auto _ : state) {
    order.clear();
    drawOrder(draw, eyes[e++ % eyes.size()], DrawOrder::BackToFront, order, scratch);
    benchmark::DoNotOptimize(order.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(tree.nodes.size()));
  state.counters["nodes"] = double(tree.nodes.size());
  state.counters["ns_per_node"] = benchmark::Counter(double(state.iterations()) * double(tree.nodes.size()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(traverseCompact)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gbsp::bench

BENCHMARK_MAIN();
