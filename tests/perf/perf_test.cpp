// The scalable build keeps the seed's meaning: the exhaustive chooser builds the very tree of
// a plain reference implementation of the seed's algorithm, the sampled chooser is that
// chooser on small inputs and close to it on large ones, early exit never changes a score
// that matters, and the output does not depend on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "gbsp/bsp/build.h"
#include "gbsp/bsp/traverse.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/model/contents.h"
#include "mapgen/level_generator.h"
#include "reference_score.h"

namespace gbsp {
namespace {

using testing::countSplits;
using testing::splitScore;

PreparedInput prepareLevel(uint64_t polygons, uint64_t seed = 1) {
  Diagnostics diagnostics;
  return prepareInput(mapgen::generateLevel(mapgen::LevelOptions{seed, polygons}), diagnostics);
}

PreparedInput prepareFile(const std::string& path) {
  Diagnostics diagnostics;
  return prepareInput(readMapFile(path, InputOptions{}, diagnostics), diagnostics);
}

std::string quakeMap(const std::string& name) {
  const std::string path = std::string(GBSP_QUAKE_MAPS) + "/" + name;
  return std::filesystem::exists(path) ? path : std::string();
}

Tree build(PreparedInput input, const SplitterChooser& chooser, unsigned threads, BuildReport* report = nullptr) {
  BuildOptions options;
  options.chooser = &chooser;
  options.threads = threads;
  return buildTree(std::move(input), options, report);
}

// The seed's BSPTSimplu with alege_splitter exactly as the foundation wrote them: every
// distinct plane scored by |back − front| + 3·spanning with vertex-by-vertex classification,
// no bounding boxes, no early exit, ties to the earliest polygon; one thread.
Tree referenceBuild(PreparedInput input) {
  const PlaneTable& planes = input.planes;
  const double epsilon = input.tolerance.distance;
  auto classify = [&](const BuildPolygon& polygon, uint32_t planeId) {
    return PlaneTable::coplanar(polygon.plane, planeId) ? Classification::Coincident
                                                        : classifyPolygon(polygon.vertices, planes[planeId], epsilon);
  };
  // A node's candidates are the planes of its polygons of the lowest split tier it holds
  // (structure, then detail, then the never-drawn brushes: contentsSplitTier).
  auto tierOf = [&](const BuildPolygon& polygon) {
    return contentsSplitTier(static_cast<Contents>(input.brushes[input.sources[polygon.source].brush].contents));
  };
  auto choose = [&](const std::vector<BuildPolygon>& polygons) {
    size_t best = 0;
    double bestScore = std::numeric_limits<double>::infinity();
    std::set<uint32_t> seen;
    int tier = 2;
    for (const BuildPolygon& p : polygons) tier = std::min(tier, tierOf(p));
    for (size_t i = 0; i < polygons.size(); ++i) {
      if (tierOf(polygons[i]) != tier) continue;
      if (!seen.insert(polygons[i].plane >> 1).second) continue;
      int back = 0, front = 0, spanning = 0;
      for (const BuildPolygon& other : polygons) {
        switch (classify(other, polygons[i].plane)) {
          case Classification::Back:
            ++back;
            break;
          case Classification::Front:
            ++front;
            break;
          case Classification::Spanning:
            ++spanning;
            break;
          case Classification::Coincident:
            break;
        }
      }
      const double score = std::abs(back - front) + 3.0 * spanning;
      if (score < bestScore) {
        bestScore = score;
        best = i;
      }
    }
    return best;
  };
  struct Task {
    std::vector<BuildPolygon> polygons;
    uint32_t parent;
    bool front;
  };
  Tree tree;
  std::vector<Task> stack{{std::move(input.polygons), kNoNode, false}};
  while (!stack.empty()) {
    Task task = std::move(stack.back());
    stack.pop_back();
    const uint32_t index = uint32_t(tree.nodes.size());
    if (task.parent != kNoNode) (task.front ? tree.nodes[task.parent].front : tree.nodes[task.parent].back) = index;
    const uint32_t splitter = task.polygons[choose(task.polygons)].plane;
    std::vector<BuildPolygon> same, opposite, back, front;
    for (BuildPolygon& polygon : task.polygons) {
      switch (classify(polygon, splitter)) {
        case Classification::Coincident:
          (dot(planes[polygon.plane].normal, planes[splitter].normal) > 0 ? same : opposite).push_back(polygon);
          break;
        case Classification::Back:
          back.push_back(polygon);
          break;
        case Classification::Front:
          front.push_back(polygon);
          break;
        case Classification::Spanning: {
          SplitResult parts = splitPolygon(polygon.vertices, planes[splitter], epsilon);
          if (!parts.back.empty()) back.push_back({parts.back, polygon.plane, polygon.source});
          if (!parts.front.empty()) front.push_back({parts.front, polygon.plane, polygon.source});
          break;
        }
      }
    }
    Node node;
    node.plane = splitter;
    node.firstFragment = uint32_t(tree.fragments.size());
    node.sameCount = uint32_t(same.size());
    node.oppositeCount = uint32_t(opposite.size());
    for (auto* list : {&same, &opposite}) {
      for (const BuildPolygon& polygon : *list) {
        tree.fragments.push_back(
            Fragment{uint32_t(tree.vertices.size()), uint32_t(polygon.vertices.size()), polygon.source, index});
        for (const Vertex& v : polygon.vertices) {
          tree.vertices.push_back(v.position);
          tree.vertexAttributes.push_back({v.normal, v.uv});
        }
      }
    }
    tree.nodes.push_back(node);
    if (!front.empty()) stack.push_back({std::move(front), index, true});
    if (!back.empty()) stack.push_back({std::move(back), index, false});
  }
  // Never-drawn brushes' fragments leave the draw ranges, as buildTree does (the brush and
  // source tables only as far as hideNeverDrawn reads them).
  for (const auto& source : input.sources) tree.sourcePolygons.push_back(SourcePolygon{source.brush});
  for (const auto& brush : input.brushes) {
    BrushRecord record;
    record.contents = brush.contents;
    tree.brushes.push_back(record);
  }
  // The attribute table exists only when some vertex has attributes, as buildTree keeps it.
  if (std::none_of(tree.vertexAttributes.begin(), tree.vertexAttributes.end(),
                   [](const VertexAttributes& a) { return hasAttributes(a); }))
    tree.vertexAttributes.clear();
  hideNeverDrawn(tree);
  attachLeaves(tree);  // the leaf numbering buildTree gives (pre-order)
  return tree;
}

void expectSameTree(const Tree& expected, const Tree& actual) {
  ASSERT_EQ(expected.nodes.size(), actual.nodes.size());
  ASSERT_EQ(expected.fragments.size(), actual.fragments.size());
  for (size_t i = 0; i < expected.nodes.size(); ++i) {
    const Node &a = expected.nodes[i], &b = actual.nodes[i];
    ASSERT_EQ(a.plane, b.plane) << "node " << i;
    ASSERT_EQ(a.back, b.back) << "node " << i;
    ASSERT_EQ(a.front, b.front) << "node " << i;
    ASSERT_EQ(a.firstFragment, b.firstFragment) << "node " << i;
    ASSERT_EQ(a.sameCount, b.sameCount) << "node " << i;
    ASSERT_EQ(a.oppositeCount, b.oppositeCount) << "node " << i;
  }
  for (size_t i = 0; i < expected.fragments.size(); ++i) {
    ASSERT_EQ(expected.fragments[i].sourcePolygon, actual.fragments[i].sourcePolygon) << "fragment " << i;
    ASSERT_EQ(expected.fragments[i].node, actual.fragments[i].node) << "fragment " << i;
    ASSERT_EQ(expected.fragments[i].vertexCount, actual.fragments[i].vertexCount) << "fragment " << i;
  }
  EXPECT_TRUE(expected.vertices == actual.vertices);
  EXPECT_TRUE(expected.vertexAttributes == actual.vertexAttributes);
  ASSERT_EQ(expected.hiddenFragments.size(), actual.hiddenFragments.size());
  for (size_t i = 0; i < expected.hiddenFragments.size(); ++i) {
    ASSERT_EQ(expected.hiddenFragments[i].fragment.node, actual.hiddenFragments[i].fragment.node) << "hidden " << i;
    ASSERT_EQ(expected.hiddenFragments[i].fragment.firstVertex, actual.hiddenFragments[i].fragment.firstVertex);
  }
}

TEST(exhaustiveChooser, buildsTheSameTreeAsThePlainSeedAlgorithm) {
  std::vector<PreparedInput> inputs;
  inputs.push_back(prepareLevel(1500));
  inputs.push_back(prepareFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj"));
  if (const std::string q = quakeMap("qbspfeatures.obj"); !q.empty()) inputs.push_back(prepareFile(q));
  for (PreparedInput& input : inputs) {
    const Tree expected = referenceBuild(input);
    const Tree actual = build(std::move(input), ExhaustiveChooser{}, 2);
    expectSameTree(expected, actual);
  }
}

TEST(sampledChooser, isTheExhaustiveChooserOnSmallInputs) {
  // Every node of these maps has at most 256 distinct planes: sampling never starts.
  for (const char* name : {"maps/hall.obj", "maps/seed_example.obj"}) {
    const PreparedInput input = prepareFile(std::string(GBSP_SOURCE_DIR) + "/" + name);
    ASSERT_LE(input.planes.size() / 2, SampledChooserConfig{}.exhaustiveBelow);
    expectSameTree(build(input, ExhaustiveChooser{}, 1), build(input, SampledChooser{}, 1));
  }
  // The default chooser (BuildOptions::chooser null) is the sampled one.
  const PreparedInput input = prepareLevel(400);
  ASSERT_LE(input.planes.size() / 2, SampledChooserConfig{}.exhaustiveBelow);
  expectSameTree(build(input, ExhaustiveChooser{}, 1), buildTree(PreparedInput(input), BuildOptions{}));
}

// The input's polygons as the build's node records, over one table of their positions
// (`positions`, which must outlive them).
std::vector<NodePolygon> nodePolygons(const PreparedInput& input, std::vector<Vec3>& positions) {
  size_t count = 0;
  for (const BuildPolygon& p : input.polygons) count += p.vertices.size();
  positions.clear();
  positions.reserve(count);
  std::vector<NodePolygon> polygons;
  for (const BuildPolygon& p : input.polygons) {
    const size_t first = positions.size();
    for (const Vertex& v : p.vertices) positions.push_back(v.position);
    polygons.push_back(makeNodePolygon(std::span<const Vec3>(positions).subspan(first, p.vertices.size()), nullptr,
                                       p.plane, p.source));
  }
  return polygons;
}

// The exhaustive chooser's classification count at the root of `input`.
uint64_t rootExhaustiveWork(const PreparedInput& input) {
  std::vector<Vec3> positions;
  const std::vector<NodePolygon> polygons = nodePolygons(input, positions);
  return uint64_t(findDistinctPlanes(polygons).size()) * polygons.size();
}

TEST(sampledChooser, isTheExhaustiveChooserWhereTheWorkIsAffordable) {
  // More distinct planes than exhaustiveBelow, but few enough polygons that every node's
  // exhaustive scoring fits exhaustiveWork: the same tree, byte for byte.
  std::vector<PreparedInput> inputs;
  inputs.push_back(prepareLevel(1500));
  if (const std::string q = quakeMap("q1_mountain.obj"); !q.empty()) inputs.push_back(prepareFile(q));
  for (const PreparedInput& input : inputs) {
    ASSERT_GT(input.planes.size() / 2, SampledChooserConfig{}.exhaustiveBelow);
    ASSERT_LE(rootExhaustiveWork(input), SampledChooserConfig{}.exhaustiveWork);
    BuildReport exhaustive, sampled;
    expectSameTree(build(input, ExhaustiveChooser{}, 2, &exhaustive), build(input, SampledChooser{}, 2, &sampled));
    EXPECT_EQ(sampled.maxDepth, exhaustive.maxDepth);
  }
}

TEST(sampledChooser, staysCloseToTheExhaustiveChooser) {
  const PreparedInput input = prepareLevel(6000);
  ASSERT_GT(rootExhaustiveWork(input), SampledChooserConfig{}.exhaustiveWork);  // sampling does start
  BuildReport exhaustive, sampled;
  const Tree reference = build(input, ExhaustiveChooser{}, 2, &exhaustive);
  const Tree fast = build(input, SampledChooser{}, 2, &sampled);
  EXPECT_LE(double(fast.fragments.size()), 1.10 * double(reference.fragments.size()));
  EXPECT_LE(double(sampled.maxDepth), 1.25 * double(exhaustive.maxDepth));
  // A baseline that scores nothing is clearly worse: the bound above means something.
  const Tree first = build(input, FirstPolygonChooser{}, 2);
  EXPECT_GT(double(first.fragments.size()), 1.10 * double(reference.fragments.size()));
}

TEST(sampledChooser, scoresAtMostKCandidatesAtALargeNode) {
  const PreparedInput input = prepareLevel(3000);
  std::vector<Vec3> positions;
  const std::vector<NodePolygon> polygons = nodePolygons(input, positions);
  const std::vector<uint32_t> distinct = findDistinctPlanes(polygons);
  ASSERT_GT(distinct.size(), 8u);
  // With K = 1 the only candidate is the first distinct plane: the node's first polygon.
  const SampledChooser one(SampledChooserConfig{1, 0, 0});
  EXPECT_EQ(one.choose(ChooserInput{polygons, input.planes, input.tolerance.distance, {}, 0, distinct}), 0u);
  // With K = 4 the choice is the best of the four evenly spaced planes.
  const SampledChooser four(SampledChooserConfig{4, 0, 0});
  const size_t chosen = four.choose(ChooserInput{polygons, input.planes, input.tolerance.distance, {}, 0, distinct});
  std::vector<uint32_t> sample;
  for (size_t j = 0; j < 4; ++j) sample.push_back(distinct[j * distinct.size() / 4]);
  EXPECT_NE(std::find(sample.begin(), sample.end(), chosen), sample.end());
  double best = std::numeric_limits<double>::infinity();
  for (uint32_t index : sample) {
    best =
        std::min(best, splitScore(countSplits(polygons, polygons[index].plane, input.planes, input.tolerance.distance),
                                  SplitWeights{}));
  }
  EXPECT_EQ(
      splitScore(countSplits(polygons, polygons[chosen].plane, input.planes, input.tolerance.distance), SplitWeights{}),
      best);
}

TEST(sampledChooser, scoresAgainstAnEvenlySpacedSubsetOnHugeNodes) {
  const PreparedInput input = prepareLevel(3000);
  std::vector<Vec3> positions;
  const std::vector<NodePolygon> polygons = nodePolygons(input, positions);
  const std::vector<uint32_t> distinct = findDistinctPlanes(polygons);
  const uint32_t k = 16, subset = 500;
  const SampledChooser chooser(SampledChooserConfig{k, 0, 0, subset});
  const size_t chosen = chooser.choose(ChooserInput{polygons, input.planes, input.tolerance.distance, {}, 0, distinct});
  std::vector<NodePolygon> scored;
  for (size_t j = 0; j < subset; ++j) scored.push_back(polygons[j * polygons.size() / subset]);
  // The expected choice: the first of the K candidates with the lowest score on the subset.
  size_t expected = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < k; ++j) {
    const uint32_t index = distinct[j * distinct.size() / k];
    const double score =
        splitScore(countSplits(scored, polygons[index].plane, input.planes, input.tolerance.distance), SplitWeights{});
    if (score < best) {
      best = score;
      expected = index;
    }
  }
  EXPECT_EQ(chosen, expected);
}

TEST(scorePlane, earlyExitOnlyWhenTheScoreReachesTheCutoff) {
  const PreparedInput input = prepareLevel(2000);
  std::vector<Vec3> positions;
  const std::vector<NodePolygon> polygons = nodePolygons(input, positions);
  const double epsilon = input.tolerance.distance;
  for (const SplitWeights weights : {SplitWeights{}, SplitWeights{0.5, 2.0, 0.25, 3.0}}) {
    int exits = 0;
    for (size_t i = 0; i < polygons.size(); i += 37) {
      const uint32_t plane = polygons[i].plane;
      const double exact =
          scorePlane(polygons, plane, input.planes, epsilon, weights, std::numeric_limits<double>::infinity());
      EXPECT_EQ(exact, splitScore(countSplits(polygons, plane, input.planes, epsilon),
                                  isAxialPlane(input.planes[plane]), weights));
      for (const double cutoff : {exact - 50.0, exact - 0.5, exact, exact + 0.5, exact + 50.0}) {
        const double score = scorePlane(polygons, plane, input.planes, epsilon, weights, cutoff);
        if (score == std::numeric_limits<double>::infinity()) {
          EXPECT_GE(exact, cutoff);
          ++exits;
        } else {
          EXPECT_EQ(score, exact);
        }
      }
    }
    EXPECT_GT(exits, 0);  // the early exit does happen
  }
}

TEST(classifyNodePolygon, agreesWithVertexByVertexClassification) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-100.0, 100.0);
  const double epsilon = 1e-7;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<Vertex> triangle(3);
    for (Vertex& v : triangle) v.position = {coordinate(random), coordinate(random), coordinate(random)};
    Vec3 normal{coordinate(random), coordinate(random), coordinate(random)};
    if (trial % 3 == 0) normal = {0, 0, 1};  // axial planes
    normal = normal * (1.0 / length(normal));
    // Planes through a vertex, or very close to it, exercise the ON band.
    const double offsets[] = {0.0, epsilon * 0.5, epsilon * 1.5, epsilon * 2.5, -epsilon * 2.5, 3.0};
    const Plane plane{normal, dot(normal, triangle[trial % 3].position) + offsets[trial % 6]};
    const std::vector<Vec3> corners{triangle[0].position, triangle[1].position, triangle[2].position};
    const NodePolygon polygon = makeNodePolygon(corners, nullptr, 0, 0);
    ASSERT_EQ(classifyNodePolygon(polygon, plane, epsilon), classifyPolygon(triangle, plane, epsilon)) << trial;
  }
}

TEST(parallelBuild, sameBytesForEveryThreadCount) {
  // Large enough for many parallel tasks (nodes above 1024 polygons spawn their children).
  const PreparedInput input = prepareLevel(12000, 3);
  const std::vector<uint8_t> single = encodeGbsp(build(input, SampledChooser{}, 1));
  for (unsigned threads : {2u, 3u, 8u}) {
    EXPECT_TRUE(single == encodeGbsp(build(input, SampledChooser{}, threads))) << threads << " threads";
  }
  EXPECT_TRUE(encodeGbsp(build(input, ExhaustiveChooser{}, 1)) == encodeGbsp(build(input, ExhaustiveChooser{}, 4)));
}

TEST(parallelBuild, reportsTheSameCountsForEveryThreadCount) {
  const PreparedInput input = prepareLevel(8000, 5);
  BuildReport one, many;
  build(input, SampledChooser{}, 1, &one);
  build(input, SampledChooser{}, 4, &many);
  EXPECT_EQ(one.splits, many.splits);
  EXPECT_EQ(one.droppedSlivers, many.droppedSlivers);
  EXPECT_EQ(one.maxDepth, many.maxDepth);
  EXPECT_GT(one.splits, 0u);
}

TEST(parallelBuild, everyNodePlaneIsThePlaneOfOneOfItsPolygons) {
  const PreparedInput input = prepareLevel(10000, 2);
  const Tree tree = build(input, SampledChooser{}, 2);
  size_t fragmentsSeen = 0;
  for (uint32_t n = 0; n < tree.nodes.size(); ++n) {
    const Node& node = tree.nodes[n];
    // The splitter's own polygon faces the same way as the node's plane.
    ASSERT_GE(node.sameCount, 1u) << "node " << n;
    for (uint32_t f = node.firstFragment; f < node.firstFragment + node.fragmentCount(); ++f) {
      const uint32_t plane = tree.sourcePolygons[tree.fragments[f].sourcePolygon].plane;
      ASSERT_TRUE(PlaneTable::coplanar(plane, node.plane)) << "node " << n;
      ASSERT_EQ(plane == node.plane, f < node.firstFragment + node.sameCount) << "node " << n;
      ASSERT_EQ(tree.fragments[f].node, n);
      ++fragmentsSeen;
    }
    // Pre-order: the back child, when present, follows its parent.
    if (!isLeaf(node.back)) {
      ASSERT_EQ(node.back, n + 1);
    }
    if (!isLeaf(node.front)) {
      ASSERT_GT(node.front, n);
    }
  }
  EXPECT_EQ(fragmentsSeen, tree.fragments.size());
}

// The seed's RenderSimpleBSPTree, recursive, as the reference for the iterative walk. Back
// to front: far subtree, the node's fragments facing away from the eye, those facing it, the
// near subtree. Front to back: near subtree, facing the eye, facing away, far subtree (each
// group of fragments in stored order).
void referenceOrder(const Tree& tree, uint32_t n, const Vec3& eye, bool backToFront, std::vector<uint32_t>& out) {
  if (isLeaf(n)) return;
  const Node& node = tree.nodes[n];
  const bool inFront = tree.planes[node.plane].signedDistance(eye) > 0.0;
  const uint32_t far = inFront ? node.back : node.front, near = inFront ? node.front : node.back;
  const uint32_t same = node.firstFragment, opposite = same + node.sameCount, end = opposite + node.oppositeCount;
  // The fragments facing away from the eye: the opposite-facing ones when it is in front.
  const uint32_t awayBegin = inFront ? opposite : same, awayEnd = inFront ? end : opposite;
  const uint32_t towardBegin = inFront ? same : opposite, towardEnd = inFront ? opposite : end;
  referenceOrder(tree, backToFront ? far : near, eye, backToFront, out);
  for (uint32_t f = backToFront ? awayBegin : towardBegin; f < (backToFront ? awayEnd : towardEnd); ++f)
    out.push_back(f);
  for (uint32_t f = backToFront ? towardBegin : awayBegin; f < (backToFront ? towardEnd : awayEnd); ++f)
    out.push_back(f);
  referenceOrder(tree, backToFront ? near : far, eye, backToFront, out);
}

TEST(drawOrder, matchesTheRecursiveSeedWalk) {
  const Tree tree = build(prepareLevel(3000, 4), SampledChooser{}, 2);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> coordinate(-200.0, 3000.0);
  for (int k = 0; k < 20; ++k) {
    const Vec3 eye{coordinate(random), coordinate(random), coordinate(random) * 0.1};
    std::vector<uint32_t> backToFront, frontToBack;
    referenceOrder(tree, 0, eye, true, backToFront);
    referenceOrder(tree, 0, eye, false, frontToBack);
    EXPECT_EQ(drawOrder(tree, eye), backToFront);
    EXPECT_EQ(drawOrder(tree, eye, DrawOrder::FrontToBack), frontToBack);
  }
  // An eye exactly on a node's plane counts as behind it (strictly in front means > 0).
  const Plane& rootPlane = tree.planes[tree.nodes[0].plane];
  const Vec3 onPlane = rootPlane.normal * rootPlane.distance;
  ASSERT_EQ(rootPlane.signedDistance(onPlane), 0.0);
  std::vector<uint32_t> expected;
  referenceOrder(tree, 0, onPlane, true, expected);
  EXPECT_EQ(drawOrder(tree, onPlane), expected);
}

// The compact sweep gives the walk's order, for both orders, eyes anywhere (on the root's
// plane, on deep nodes' planes, far outside), reused buffers, and a tree not in pre-order.
TEST(drawOrder, theCompactSweepGivesTheWalksOrder) {
  std::vector<Tree> trees;
  trees.push_back(build(prepareLevel(3000, 4), SampledChooser{}, 2));
  trees.push_back(build(prepareFile(std::string(GBSP_SOURCE_DIR) + "/maps/seed_example.obj"), ExhaustiveChooser{}, 1));
  if (const std::string q = quakeMap("q1_mountain.obj"); !q.empty())
    trees.push_back(build(prepareFile(q), SampledChooser{}, 2));
  {
    // The same tree with its nodes stored in reverse: children before parents.
    Tree reversed = trees[0];
    const uint32_t n = static_cast<uint32_t>(reversed.nodes.size());
    auto renumber = [n](uint32_t i) { return isLeaf(i) ? i : n - 1 - i; };
    std::vector<Node> nodes(n);
    for (uint32_t i = 0; i < n; ++i) {
      Node node = reversed.nodes[i];
      node.back = renumber(node.back);
      node.front = renumber(node.front);
      nodes[n - 1 - i] = node;
    }
    std::swap(nodes.front(), nodes.back());  // the root must be node 0
    for (Node& node : nodes) {
      for (uint32_t* child : {&node.back, &node.front}) {
        if (*child == 0)
          *child = n - 1;
        else if (*child == n - 1)
          *child = 0;
      }
    }
    reversed.nodes = nodes;
    trees.push_back(reversed);
  }
  std::mt19937_64 random(5);
  std::vector<uint32_t> sweep, walk, sweepScratch, walkScratch;
  for (const Tree& tree : trees) {
    const DrawTree draw = makeDrawTree(tree);
    ASSERT_EQ(draw.fragmentCount, tree.fragments.size());
    std::vector<Vec3> eyes;
    std::uniform_real_distribution<double> coordinate(-500.0, 3500.0);
    for (int k = 0; k < 12; ++k) eyes.push_back({coordinate(random), coordinate(random), coordinate(random) * 0.2});
    for (size_t i = 0; i < tree.nodes.size(); i += 1 + tree.nodes.size() / 8) {
      const Plane& plane = tree.planes[tree.nodes[i].plane];
      eyes.push_back(plane.normal * plane.distance);
    }
    eyes.push_back({1e9, -1e9, 1e9});
    for (const Vec3& eye : eyes) {
      for (DrawOrder order : {DrawOrder::BackToFront, DrawOrder::FrontToBack}) {
        sweep.assign(3, 7u);  // appends after what the caller holds
        walk.assign(3, 7u);
        drawOrder(draw, eye, order, sweep, sweepScratch);
        drawOrder(tree, eye, order, walk, walkScratch);
        ASSERT_EQ(sweep, walk);
      }
    }
  }
}

TEST(mapgen, isDeterministicAndSizedByTheTarget) {
  const mapgen::LevelOptions options{42, 5000};
  const Map a = mapgen::generateLevel(options);
  const Map b = mapgen::generateLevel(options);
  EXPECT_EQ(mapgen::levelToObj(a, options), mapgen::levelToObj(b, options));
  EXPECT_NE(mapgen::levelToObj(a, options), mapgen::levelToObj(mapgen::generateLevel({43, 5000}), {43, 5000}));
  for (uint64_t target : {100u, 5000u, 20000u}) {
    const size_t faces = mapgen::generateLevel({1, target}).faceCount();
    EXPECT_GE(faces, target);
    EXPECT_LE(faces, target + 250);
  }
}

TEST(mapgen, everyBrushIsClosedConvexAndOutwardFacing) {
  const Map level = mapgen::generateLevel({9, 6000});
  std::set<std::string> kinds;
  for (const Brush& brush : level.brushes) {
    // Closed: every directed edge is matched by the reverse edge of another face.
    std::map<std::pair<std::tuple<double, double, double>, std::tuple<double, double, double>>, int> edges;
    Vec3 centroid;
    size_t corners = 0;
    for (const Face& face : brush.faces) {
      for (size_t k = 0; k < face.vertices.size(); ++k) {
        const Vec3& a = face.vertices[k].position;
        const Vec3& b = face.vertices[(k + 1) % face.vertices.size()].position;
        ++edges[{{a.x, a.y, a.z}, {b.x, b.y, b.z}}];
        centroid = centroid + a;
        ++corners;
      }
    }
    for (const auto& [edge, count] : edges) {
      ASSERT_EQ(count, 1) << brush.name;
      ASSERT_EQ(edges.count({edge.second, edge.first}), 1u) << brush.name << " is not closed";
    }
    centroid = centroid * (1.0 / double(corners));
    // Convex and outward: the centroid is strictly behind every face's plane.
    for (const Face& face : brush.faces) {
      const std::optional<Plane> plane = polygonPlane(face.vertices);
      ASSERT_TRUE(plane.has_value()) << brush.name;
      ASSERT_LT(plane->signedDistance(centroid), 0.0) << brush.name;
      for (const Face& other : brush.faces) {
        for (const Vertex& v : other.vertices) ASSERT_LE(plane->signedDistance(v.position), 1e-9) << brush.name;
      }
    }
    const std::string kind = brush.name.substr(brush.name.rfind('_') + 1);
    kinds.insert(kind.rfind("pillar", 0) == 0 ? "pillar" : kind.rfind("step", 0) == 0 ? "step" : kind);
  }
  for (const char* kind : {"floor", "ceiling", "pillar", "step", "ramp", "lintel"}) {
    EXPECT_EQ(kinds.count(kind), 1u) << "no " << kind << " brush";
  }
}

}  // namespace
}  // namespace gbsp
