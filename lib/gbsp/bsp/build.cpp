// Autopartition BSP construction: the seed's BSPTSimplu (the BSP article), iterative.
//
// Parallel and deterministic: while a node holds many polygons, its children become separate
// tasks (a TBB task group), each building a local tree with local numbering; when all tasks
// are done, one pre-order walk splices the local trees into the final arrays. Every node's
// content depends only on its polygon list, and the splice order only on the tree's shape, so
// the output is the same for every thread count and schedule.
//
// Memory: a node's polygons are compact records (a view of the positions and, when the level
// has any, of the attributes, plane, source and a bounding box); the records move down one
// level at a time and the parent's list is freed once distributed. The input's positions are
// the tree's outline table; vertices are never copied until the final splice, except the parts
// created by splits, which go to a per-thread arena of fixed chunks (positions, and attributes
// only when the level has them).
#include "gbsp/bsp/build.h"
#include "gbsp/model/contents.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>

namespace gbsp {

namespace {

// Nodes with at least this many polygons build their children as separate tasks.
constexpr size_t kParallelCutoff = 1024;

// Stable storage for the vertices of split parts: their positions and, when the level has
// any, their attributes, in chunks that never move once allocated. A part split at a node is
// read no more (its parts are stored first), so its room is kept for a later part with as many
// vertices: the arenas hold about the parts alive, not every part ever made. The input
// polygons' positions are the tree's outline table and are never written over.
class VertexArena {
 public:
  struct Room {
    Vec3* positions = nullptr;
    VertexAttributes* attributes = nullptr;
  };

  Room store(const std::vector<Vertex>& vertices, bool withAttributes) {
    const size_t count = vertices.size();
    Room out;
    if (count < kRecycledCounts && !free_[count].empty()) {
      out = free_[count].back();
      free_[count].pop_back();
    } else {
      if (chunks_.empty() || used_ + count > capacity_) {
        capacity_ = std::max(kChunkVertices, count);
        chunks_.push_back(std::make_unique<Vec3[]>(capacity_));
        if (withAttributes) attributeChunks_.push_back(std::make_unique<VertexAttributes[]>(capacity_));
        used_ = 0;
      }
      out.positions = chunks_.back().get() + used_;
      if (withAttributes) out.attributes = attributeChunks_.back().get() + used_;
      used_ += count;
    }
    for (size_t k = 0; k < count; ++k) {
      out.positions[k] = vertices[k].position;
      if (out.attributes) out.attributes[k] = {vertices[k].normal, vertices[k].uv};
    }
    return out;
  }

  // The room of a part that nothing will read again (in some thread's arena, alive until the
  // splice has copied the fragments).
  void recycle(const NodePolygon& polygon) {
    const size_t count = polygon.count;
    if (count == 0 || count >= kRecycledCounts) return;
    free_[count].push_back({const_cast<Vec3*>(polygon.positions), const_cast<VertexAttributes*>(polygon.attributes)});
  }

 private:
  static constexpr size_t kChunkVertices = size_t(1) << 14;  // 384 KiB of positions per chunk
  static constexpr size_t kRecycledCounts = 32;              // parts of up to 31 vertices
  std::vector<std::unique_ptr<Vec3[]>> chunks_;
  std::vector<std::unique_ptr<VertexAttributes[]>> attributeChunks_;
  size_t used_ = 0;
  size_t capacity_ = 0;
  std::vector<Room> free_[kRecycledCounts];
};

// Per-thread scratch for finding a node's distinct planes in linear time.
struct Scratch {
  std::vector<uint32_t> stamp;  // per plane pair: the generation that last saw it
  uint32_t generation = 0;
  std::vector<uint32_t> distinct;
  std::vector<NodePolygon> opposite;
  std::vector<Vertex> gathered;  // a polygon being split, as whole records
};

struct Counters {
  uint32_t splits = 0;
  uint32_t droppedSlivers = 0;
  uint32_t reclassifiedSplits = 0;
  uint32_t maxDepth = 0;
};

struct Shared {
  const PlaneTable& planes;
  double epsilon;
  SplitWeights weights;
  const SplitterChooser& chooser;
  bool parallel;
  bool withAttributes;  // some input vertex has a normal or a UV
  // The input polygons' positions (the tree's outline table): their room is never recycled.
  std::span<const Vec3> inputPositions;
  tbb::enumerable_thread_specific<VertexArena> arenas;
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::enumerable_thread_specific<Counters> counters;
  // Progress: fragments placed at a node so far, and polygons still waiting for one.
  const std::function<void(uint64_t, uint64_t)>* progress = nullptr;
  std::atomic<uint64_t> placed{0};
  std::atomic<int64_t> waiting{0};
  std::atomic<uint64_t> nodes{0};
  // Per source polygon: its brush's split tier (contentsSplitTier: 0 structure, 1 detail, 2
  // clip, trigger, skip, origin). A node chooses among the planes of its polygons of the
  // lowest tier it holds: detail cuts only what the structure leaves (the peers' detail), and
  // the never-drawn brushes only cells without a drawn face, so they split none.
  std::vector<uint8_t> detail{};

  // A node kept `kept` of its `received` polygons and passed `passed` to its children.
  // Counted only for a progress callback: without one the build touches no shared counter.
  void noteNode(size_t received, size_t kept, size_t passed) {
    if (!progress) return;
    const uint64_t nowPlaced = placed.fetch_add(kept, std::memory_order_relaxed) + kept;
    const int64_t nowWaiting = waiting.fetch_add(int64_t(passed) - int64_t(received), std::memory_order_relaxed) +
                               int64_t(passed) - int64_t(received);
    if (nodes.fetch_add(1, std::memory_order_relaxed) % 1024 == 0) {
      (*progress)(nowPlaced, nowPlaced + uint64_t(std::max<int64_t>(nowWaiting, 0)));
    }
  }
};

struct LocalFragment {
  const Vec3* positions = nullptr;
  const VertexAttributes* attributes = nullptr;  // or null: all zero
  uint32_t count = 0;
  uint32_t source = 0;
};

LocalFragment fragmentOf(const NodePolygon& polygon) {
  return LocalFragment{polygon.positions, polygon.attributes, polygon.count, polygon.source};
}

// Chooses the node's splitter and distributes its polygons: those on the plane are appended to
// `fragments` (facing the same way first), the rest go to `back` and `front` in their input
// order, split parts in place of the polygon they came from. Returns the node with its plane
// and fragment counts (children and firstFragment are the caller's).
Node partitionNode(Shared& shared, std::span<const NodePolygon> polygons, uint32_t depth,
                   std::vector<LocalFragment>& fragments, std::vector<NodePolygon>& back,
                   std::vector<NodePolygon>& front) {
  Scratch& scratch = shared.scratch.local();
  Counters& counters = shared.counters.local();
  counters.maxDepth = std::max(counters.maxDepth, depth);

  // Each distinct plane once, at its first polygon: the chooser scores planes, not polygons.
  const size_t pairs = (shared.planes.size() + 1) / 2;
  if (scratch.stamp.size() < pairs) scratch.stamp.assign(pairs, 0);
  if (++scratch.generation == 0) {
    std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0);
    scratch.generation = 1;
  }
  scratch.distinct.clear();
  uint8_t tier = 0;  // the lowest split tier among the node's polygons
  if (!shared.detail.empty()) {
    tier = 255;
    for (size_t i = 0; i < polygons.size() && tier != 0; ++i) tier = std::min(tier, shared.detail[polygons[i].source]);
  }
  for (size_t i = 0; i < polygons.size(); ++i) {
    if (!shared.detail.empty() && shared.detail[polygons[i].source] != tier) continue;
    uint32_t& seen = scratch.stamp[polygons[i].plane >> 1];
    if (seen != scratch.generation) {
      seen = scratch.generation;
      scratch.distinct.push_back(static_cast<uint32_t>(i));
    }
  }

  const size_t chosen = shared.chooser.choose(
      ChooserInput{polygons, shared.planes, shared.epsilon, shared.weights, depth, scratch.distinct});
  if (chosen >= polygons.size()) {
    throw std::logic_error("splitter chooser \"" + shared.chooser.name() + "\" returned an index out of range");
  }
  const uint32_t splitterPlane = polygons[chosen].plane;
  const Plane& plane = shared.planes[splitterPlane];
  const double epsilon = shared.epsilon;

  Node node;
  node.plane = splitterPlane;
  std::vector<NodePolygon>& opposite = scratch.opposite;
  opposite.clear();
  for (const NodePolygon& polygon : polygons) {
    const Classification where = PlaneTable::coplanar(polygon.plane, splitterPlane)
                                     ? Classification::Coincident
                                     : classifyNodePolygon(polygon, plane, epsilon);
    switch (where) {
      case Classification::Coincident: {
        const bool sameFacing = dot(shared.planes[polygon.plane].normal, plane.normal) > 0.0;
        if (sameFacing) {
          fragments.push_back(fragmentOf(polygon));
          ++node.sameCount;
        } else {
          opposite.push_back(polygon);
        }
        break;
      }
      case Classification::Back:
        back.push_back(polygon);
        break;
      case Classification::Front:
        front.push_back(polygon);
        break;
      case Classification::Spanning: {
        ++counters.splits;
        gatherVertices(polygon, scratch.gathered);
        const SplitResult parts = splitPolygon(scratch.gathered, plane, epsilon, &shared.planes[polygon.plane]);
        VertexArena& arena = shared.arenas.local();
        auto stored = [&](const std::vector<Vertex>& part) {
          const VertexArena::Room room = arena.store(part, shared.withAttributes);
          return makeNodePolygon({room.positions, part.size()}, room.attributes, polygon.plane, polygon.source);
        };
        if (!parts.back.empty())
          back.push_back(stored(parts.back));
        else
          ++counters.droppedSlivers;
        if (!parts.front.empty())
          front.push_back(stored(parts.front));
        else
          ++counters.droppedSlivers;
        for (const std::vector<Vertex>& part : parts.moreBack) back.push_back(stored(part));
        for (const std::vector<Vertex>& part : parts.moreFront) front.push_back(stored(part));
        counters.reclassifiedSplits += parts.reclassified;
        const std::less<const Vec3*> before;
        const bool input = !before(polygon.positions, shared.inputPositions.data()) &&
                           before(polygon.positions, shared.inputPositions.data() + shared.inputPositions.size());
        if (!input) arena.recycle(polygon);
        break;
      }
    }
  }
  for (const NodePolygon& polygon : opposite) fragments.push_back(fragmentOf(polygon));
  node.oppositeCount = static_cast<uint32_t>(opposite.size());
  shared.noteNode(polygons.size(), node.fragmentCount(), back.size() + front.size());
  return node;
}

// A tree with local numbering: nodes in pre-order, children and firstFragment local.
struct Subtree {
  std::vector<Node> nodes;
  std::vector<LocalFragment> fragments;
};

// Builds a subtree on the calling thread (explicit stack: chains may be very deep).
void buildSubtree(Shared& shared, std::vector<NodePolygon> polygons, uint32_t depth, Subtree& out) {
  struct Task {
    std::vector<NodePolygon> polygons;
    uint32_t parent = kNoNode;
    bool frontChild = false;
    uint32_t depth = 0;
  };
  std::vector<Task> stack;
  stack.push_back(Task{std::move(polygons), kNoNode, false, depth});
  while (!stack.empty()) {
    Task task = std::move(stack.back());
    stack.pop_back();
    const uint32_t nodeIndex = static_cast<uint32_t>(out.nodes.size());
    if (task.parent != kNoNode) {
      (task.frontChild ? out.nodes[task.parent].front : out.nodes[task.parent].back) = nodeIndex;
    }
    std::vector<NodePolygon> back, front;
    const uint32_t firstFragment = static_cast<uint32_t>(out.fragments.size());
    Node node = partitionNode(shared, task.polygons, task.depth, out.fragments, back, front);
    node.firstFragment = firstFragment;
    task.polygons = {};
    out.nodes.push_back(node);
    // Front first onto the stack so the back subtree is built (and numbered) first: pre-order.
    if (!front.empty()) stack.push_back(Task{std::move(front), nodeIndex, true, task.depth + 1});
    if (!back.empty()) stack.push_back(Task{std::move(back), nodeIndex, false, task.depth + 1});
  }
}

// The tree as built by the tasks: either a local subtree, or one node whose children are
// pieces of their own.
struct Piece {
  bool isSubtree = false;
  Subtree subtree;
  Node node;
  std::vector<LocalFragment> fragments;
  std::unique_ptr<Piece> back, front;
};

// Builds the tree of `polygons` into `piece`, handing children of large nodes to other tasks.
// Loops down the chain of large nodes instead of recursing, so deep chains are fine.
void buildPiece(Shared& shared, std::vector<NodePolygon> polygons, uint32_t depth, Piece* piece) {
  tbb::task_group group;
  for (;;) {
    if (!shared.parallel || polygons.size() < kParallelCutoff) {
      piece->isSubtree = true;
      buildSubtree(shared, std::move(polygons), depth, piece->subtree);
      break;
    }
    std::vector<NodePolygon> back, front;
    piece->node = partitionNode(shared, polygons, depth, piece->fragments, back, front);
    polygons = {};
    if (!back.empty()) piece->back = std::make_unique<Piece>();
    if (!front.empty()) piece->front = std::make_unique<Piece>();
    if (back.empty() && front.empty()) break;
    // Continue with the larger child here; the other becomes a task.
    const bool continueFront = front.size() >= back.size();
    std::vector<NodePolygon>& other = continueFront ? back : front;
    Piece* otherPiece = continueFront ? piece->back.get() : piece->front.get();
    if (!other.empty()) {
      auto list = std::make_shared<std::vector<NodePolygon>>(std::move(other));
      group.run([&shared, list, depth, otherPiece] { buildPiece(shared, std::move(*list), depth + 1, otherPiece); });
    }
    polygons = std::move(continueFront ? front : back);
    piece = continueFront ? piece->front.get() : piece->back.get();
    ++depth;
  }
  group.wait();
}

// Splices the pieces into the tree's arrays in pre-order (back subtree before front).
void splice(Piece& root, Tree& tree, bool withAttributes) {
  size_t nodeCount = 0, fragmentCount = 0, vertexCount = 0;
  std::vector<Piece*> pending{&root};
  while (!pending.empty()) {
    Piece* piece = pending.back();
    pending.pop_back();
    const std::vector<LocalFragment>& fragments = piece->isSubtree ? piece->subtree.fragments : piece->fragments;
    nodeCount += piece->isSubtree ? piece->subtree.nodes.size() : 1;
    fragmentCount += fragments.size();
    for (const LocalFragment& fragment : fragments) vertexCount += fragment.count;
    if (piece->back) pending.push_back(piece->back.get());
    if (piece->front) pending.push_back(piece->front.get());
  }
  tree.nodes.reserve(nodeCount);
  tree.fragments.reserve(fragmentCount);
  // Room behind the vertices for the stages that rewrite the table in place (the fill's pieces,
  // lib/gbsp/space/fill.h, then the T-junction repair's corners): never written, never resident.
  // The attributes are kept only when some input vertex has any (a split interpolates zeros
  // into zeros, so the parts of attribute-free polygons have none either).
  tree.vertices.reserve(vertexCount * 2);
  if (withAttributes) tree.vertexAttributes.reserve(vertexCount * 2);

  auto appendFragments = [&tree, withAttributes](std::span<const LocalFragment> fragments, uint32_t nodeIndex) {
    for (const LocalFragment& local : fragments) {
      Fragment fragment;
      fragment.firstVertex = static_cast<uint32_t>(tree.vertices.size());
      fragment.vertexCount = local.count;
      fragment.sourcePolygon = local.source;
      fragment.node = nodeIndex;
      tree.vertices.insert(tree.vertices.end(), local.positions, local.positions + local.count);
      if (withAttributes) {
        tree.vertexAttributes.insert(tree.vertexAttributes.end(), local.attributes, local.attributes + local.count);
      }
      tree.fragments.push_back(fragment);
    }
  };

  struct Entry {
    Piece* piece;
    uint32_t parent;
    bool frontChild;
  };
  std::vector<Entry> stack{{&root, kNoNode, false}};
  while (!stack.empty()) {
    const Entry entry = stack.back();
    stack.pop_back();
    const uint32_t start = static_cast<uint32_t>(tree.nodes.size());
    if (entry.parent != kNoNode) {
      (entry.frontChild ? tree.nodes[entry.parent].front : tree.nodes[entry.parent].back) = start;
    }
    Piece& piece = *entry.piece;
    if (piece.isSubtree) {
      const uint32_t fragmentBase = static_cast<uint32_t>(tree.fragments.size());
      for (const Node& local : piece.subtree.nodes) {
        Node node = local;
        if (node.back != kNoNode) node.back += start;
        if (node.front != kNoNode) node.front += start;
        node.firstFragment += fragmentBase;
        const uint32_t nodeIndex = static_cast<uint32_t>(tree.nodes.size());
        appendFragments(std::span(piece.subtree.fragments).subspan(local.firstFragment, local.fragmentCount()),
                        nodeIndex);
        tree.nodes.push_back(node);
      }
      continue;
    }
    Node node = piece.node;
    node.firstFragment = static_cast<uint32_t>(tree.fragments.size());
    node.back = node.front = kNoNode;
    appendFragments(piece.fragments, start);
    tree.nodes.push_back(node);
    if (piece.front) stack.push_back({piece.front.get(), start, true});
    if (piece.back) stack.push_back({piece.back.get(), start, false});
  }
}

}  // namespace

void hideNeverDrawn(Tree& tree) {
  auto neverDrawn = [&](const Fragment& f) {
    const uint32_t brush = tree.sourcePolygons[f.sourcePolygon].brush;
    return brush < tree.brushes.size() && contentsNeverDrawn(static_cast<Contents>(tree.brushes[brush].contents));
  };
  if (std::none_of(tree.fragments.begin(), tree.fragments.end(), neverDrawn)) return;
  std::vector<Fragment> kept;
  kept.reserve(tree.fragments.size());
  for (Node& node : tree.nodes) {
    const uint32_t first = node.firstFragment, same = node.sameCount, count = node.fragmentCount();
    node.firstFragment = static_cast<uint32_t>(kept.size());
    node.sameCount = node.oppositeCount = 0;
    for (uint32_t k = 0; k < count; ++k) {
      const Fragment& f = tree.fragments[first + k];
      if (neverDrawn(f)) {
        tree.hiddenFragments.push_back(HiddenFragment{f, k >= same, false});
        continue;
      }
      kept.push_back(f);
      ++(k >= same ? node.oppositeCount : node.sameCount);
    }
  }
  tree.fragments = std::move(kept);
}

Tree buildTree(PreparedInput&& input, const BuildOptions& options, BuildReport* report) {
  const SampledChooser defaultChooser;
  const SplitterChooser& chooser = options.chooser ? *options.chooser : defaultChooser;
  BuildReport local;

  Tree tree;
  tree.epsilon = input.tolerance.distance;
  tree.sourcePolygons = std::move(input.sources);
  tree.brushes = std::move(input.brushes);
  tree.materials = std::move(input.materials);

  // The outlines the fragments must tile, kept for the oracle (lib/gbsp/verify) and the file.
  tree.outlines.assign(tree.sourcePolygons.size(), Outline{});
  size_t outlineVertexCount = 0;
  bool withAttributes = false;
  for (const BuildPolygon& polygon : input.polygons) {
    outlineVertexCount += polygon.vertices.size();
    for (const Vertex& v : polygon.vertices) withAttributes = withAttributes || hasAttributes(v);
  }
  // The input's positions are the outline table, which the build reads and never writes; their
  // attributes, when there are any, a table beside it until the splice has copied them.
  tree.outlineVertices.reserve(outlineVertexCount);
  std::vector<VertexAttributes> inputAttributes;
  if (withAttributes) inputAttributes.reserve(outlineVertexCount);
  for (const BuildPolygon& polygon : input.polygons) {
    if (polygon.source >= tree.outlines.size()) throw std::logic_error("prepared polygon names no source polygon");
    tree.outlines[polygon.source] =
        Outline{static_cast<uint32_t>(tree.outlineVertices.size()), static_cast<uint32_t>(polygon.vertices.size())};
    for (const Vertex& v : polygon.vertices) tree.outlineVertices.push_back(v.position);
    if (withAttributes) {
      for (const Vertex& v : polygon.vertices) inputAttributes.push_back({v.normal, v.uv});
    }
  }

  if (!input.polygons.empty()) {
    // The records view the input's positions (and attributes); the polygons' own vertices go.
    std::vector<NodePolygon> root;
    root.reserve(input.polygons.size());
    for (const BuildPolygon& polygon : input.polygons) {
      const uint32_t first = tree.outlines[polygon.source].firstVertex;
      root.push_back(
          makeNodePolygon(std::span<const Vec3>(tree.outlineVertices).subspan(first, polygon.vertices.size()),
                          withAttributes ? inputAttributes.data() + first : nullptr, polygon.plane, polygon.source));
    }
    input.polygons.clear();
    input.polygons.shrink_to_fit();
    const unsigned threads = options.threads ? options.threads : unsigned(tbb::info::default_concurrency());
    Shared shared{input.planes,
                  input.tolerance.distance,
                  options.weights,
                  chooser,
                  threads > 1,
                  withAttributes,
                  tree.outlineVertices,
                  {},
                  {},
                  {}};
    if (options.progress) shared.progress = &options.progress;
    bool anyDetail = false;
    std::vector<uint8_t> detail(tree.sourcePolygons.size(), 0);
    for (size_t i = 0; i < detail.size(); ++i) {
      const uint32_t brush = tree.sourcePolygons[i].brush;
      detail[i] = brush < tree.brushes.size()
                      ? uint8_t(contentsSplitTier(static_cast<Contents>(tree.brushes[brush].contents)))
                      : uint8_t(0);
      anyDetail = anyDetail || detail[i];
    }
    if (anyDetail) shared.detail = std::move(detail);
    shared.waiting = int64_t(root.size());
    Piece rootPiece;
    // Never more threads than the process allows (TBB's max_allowed_parallelism, the cores
    // unless the application raised it): the library leaves that process-wide limit to the
    // application (bspc raises it for --threads above the core count). The output is the
    // same for every thread count.
    const unsigned allowed =
        static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    tbb::task_arena arena(static_cast<int>(std::clamp(threads, 1u, std::max(1u, allowed))));
    arena.execute([&] { buildPiece(shared, std::move(root), 0, &rootPiece); });
    splice(rootPiece, tree, withAttributes);
    if (options.progress) options.progress(shared.placed, shared.placed);
    for (const Counters& counters : shared.counters) {
      local.splits += counters.splits;
      local.droppedSlivers += counters.droppedSlivers;
      local.reclassifiedSplits += counters.reclassifiedSplits;
      local.maxDepth = std::max(local.maxDepth, counters.maxDepth);
    }
  }

  tree.planes = input.planes.planes();
  hideNeverDrawn(tree);
  // Every empty child slot becomes a leaf (contents empty; lib/gbsp/space assigns them).
  if (!attachLeaves(tree)) throw std::logic_error("built tree is not a tree");
  if (report) *report = local;
  return tree;
}

}  // namespace gbsp
