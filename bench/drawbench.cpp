// gbsp_drawbench FILE.gbsp [ROUNDS]: times full back-to-front orders of a compiled tree from
// a lattice of eyes and prints the median time per node, for the compact node array
// (DrawTree: nsPerNode, sortsPerSecond) and for the walk on the tree as decoded
// (walkNsPerNode). Measures; never passes or fails.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <utility>

#include "bench_common.h"
#include "gbsp/bsp/traverse.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/io/file_io.h"

int main(int argc, char** argv) {
  using namespace gbsp;
  if (argc < 2) {
    fmt::print(stderr, "usage: gbsp_drawbench FILE.gbsp [ROUNDS]\n");
    return 2;
  }
  const int rounds = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  GbspFile file;
  const DecodeStatus status = decodeGbsp(readFileBytes(argv[1]), file);
  if (!status.ok) {
    fmt::print(stderr, "gbsp_drawbench: {}: {}\n", argv[1], status.message);
    return 3;
  }
  const Tree& tree = file.tree;
  if (tree.nodes.empty()) {
    fmt::print(stderr, "gbsp_drawbench: {}: empty tree\n", argv[1]);
    return 3;
  }
  const std::vector<Vec3> eyes = bench::eyePositions(tree);
  const DrawTree draw = makeDrawTree(tree);
  std::vector<uint32_t> order, scratch;
  order.reserve(tree.fragments.size());
  // Each sample: one full order per eye; enough repetitions to last about 20 ms.
  const size_t repeat = std::max<size_t>(1, 2'000'000 / (tree.nodes.size() * eyes.size()));
  // CPU time of this thread too: on a shared machine it is the steadier number.
  auto threadSeconds = [] {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
  };
  size_t checksum = 0;
  // Median wall and CPU nanoseconds per node of `orderFor(eye)` over the rounds.
  auto measure = [&](auto orderFor) {
    std::vector<double> samples, cpuSamples;
    for (int r = 0; r < rounds; ++r) {
      const double cpuStart = threadSeconds();
      const auto start = std::chrono::steady_clock::now();
      for (size_t k = 0; k < repeat; ++k) {
        for (const Vec3& eye : eyes) {
          order.clear();
          orderFor(eye);
          checksum += order.size();
        }
      }
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double visits = double(repeat * eyes.size() * tree.nodes.size());
      samples.push_back(seconds * 1e9 / visits);
      cpuSamples.push_back((threadSeconds() - cpuStart) * 1e9 / visits);
    }
    std::sort(samples.begin(), samples.end());
    std::sort(cpuSamples.begin(), cpuSamples.end());
    return std::pair{samples[samples.size() / 2], cpuSamples[cpuSamples.size() / 2]};
  };
  // The compact node array (two branch-free sweeps), then the walk on the tree as decoded.
  const auto [sweep, sweepCpu] =
      measure([&](const Vec3& eye) { drawOrder(draw, eye, DrawOrder::BackToFront, order, scratch); });
  const auto [walk, walkCpu] =
      measure([&](const Vec3& eye) { drawOrder(tree, eye, DrawOrder::BackToFront, order, scratch); });
  fmt::print(
      "{{\"nodes\": {}, \"fragments\": {}, \"nsPerNode\": {:.2f}, \"cpuNsPerNode\": {:.2f}, \"sortsPerSecond\": "
      "{:.0f}, "
      "\"walkNsPerNode\": {:.2f}, \"walkCpuNsPerNode\": {:.2f}, \"check\": {}}}\n",
      tree.nodes.size(), tree.fragments.size(), sweep, sweepCpu, 1e9 / (sweep * double(tree.nodes.size())), walk,
      walkCpu, checksum % 7);
  return 0;
}
