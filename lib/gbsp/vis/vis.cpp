// The potentially visible set (lib/gbsp/vis/vis.h).
//
// Passages: each portal between two inside leaves is used once in each direction, as a
// passage from one leaf into the other, its plane's normal pointing into the leaf entered.
// Leaves are numbered compactly (the inside leaves in leaf order) for the bit sets.
//
// Fast mode, per passage p: a flood from the leaf p enters through every passage q that has
// a point within tolerance in front of p's plane and that p has a point within tolerance
// behind of (a line that crosses p and then q is in front of p after p, and behind q before
// q). The set is the leaves the flood reaches ("might see" through p).
//
// Full mode, per leaf: for each passage p out of it, a depth-first flow through chains of
// passages. The flow keeps the source (p's winding, clipped behind each passage of the chain)
// and the pass (the last passage's winding, clipped in front of p and by the separating
// planes of the previous source and pass). A separating plane runs through an edge of one
// winding and a vertex of the other with the two windings on opposite sides: a line from the
// source through the pass stays on the pass's side beyond it, so the next passage is clipped
// to that side. A chain stops when its pass is clipped away, when it would enter a leaf it
// already crossed (a line meets a convex leaf once), or when none of the leaves it could still
// reach (the fast sets of its passages, intersected) is new to the leaf's row: skipping such a
// chain cannot change the row, so the order leaves and passages are processed in does not
// matter and the rows are the same for every thread count.
#include "gbsp/vis/vis.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>

namespace gbsp {

namespace {

using Winding = std::vector<Vec3>;
using Word = uint64_t;

struct Passage {
  uint32_t from = 0, to = 0;  // compact leaf numbers
  Plane plane;                // normal into `to`
  Winding winding;
  Vec3 centre;
  double radius = 0.0;  // every point within it of the centre
};

// A fixed-width bit set over the compact leaves, stored in a shared table.
struct BitTable {
  uint32_t words = 0;
  std::vector<Word> bits;
  Word* row(size_t i) { return bits.data() + i * words; }
  const Word* row(size_t i) const { return bits.data() + i * words; }
};

inline bool test(const Word* bits, uint32_t i) { return (bits[i / 64] >> (i % 64) & 1) != 0; }
inline void mark(Word* bits, uint32_t i) { bits[i / 64] |= Word(1) << (i % 64); }

// Keeps the part of `in` where side·(n·x − d) >= −epsilon (side +1: the front, −1: the back),
// into `out`. Returns false when nothing of area is left.
bool clipKeep(const Winding& in, const Plane& plane, double side, double epsilon, Winding& out) {
  out.clear();
  const size_t count = in.size();
  if (count < 3) return false;
  double distances[64];
  std::vector<double> heap;
  double* d = distances;
  if (count > 64) {
    heap.resize(count);
    d = heap.data();
  }
  bool allKept = true, noneKept = true;
  for (size_t i = 0; i < count; ++i) {
    d[i] = side * plane.signedDistance(in[i]) + epsilon;
    if (d[i] < 0.0)
      allKept = false;
    else
      noneKept = false;
  }
  if (noneKept) return false;
  if (allKept) {
    out = in;
    return true;
  }
  for (size_t i = 0; i < count; ++i) {
    const size_t j = (i + 1) % count;
    if (d[i] >= 0.0) out.push_back(in[i]);
    if ((d[i] >= 0.0) != (d[j] >= 0.0) && d[i] != 0.0 && d[j] != 0.0) {
      const double t = d[i] / (d[i] - d[j]);
      out.push_back(in[i] + (in[j] - in[i]) * t);
    }
  }
  if (out.size() < 3) {
    out.clear();
    return false;
  }
  return true;
}

// Whether some point of `w` lies more than `epsilon` on `side` of `plane`, with the passage's
// bounding sphere deciding most cases.
bool partlyOnSide(const Passage& w, const Plane& plane, double side, double epsilon) {
  const double c = side * plane.signedDistance(w.centre);
  if (c - w.radius > epsilon) return true;
  if (c + w.radius <= epsilon) return false;
  for (const Vec3& p : w.winding) {
    if (side * plane.signedDistance(p) > epsilon) return true;
  }
  return false;
}

// Whether a line can cross `p` and then `q`: q reaches beyond the tolerance in front of p,
// and p beyond it behind q. (A passage within the tolerance of p's plane could only be met by
// a line running within the tolerance of that plane.)
bool mayFollow(const Passage& p, const Passage& q, double epsilon) {
  return partlyOnSide(q, p.plane, 1.0, epsilon) && partlyOnSide(p, q.plane, -1.0, epsilon);
}

struct Graph {
  uint32_t leaves = 0;
  std::vector<uint32_t> leafOf;  // compact → tree leaf
  std::vector<Passage> passages;
  std::vector<std::vector<uint32_t>> out;  // per compact leaf, its passages
};

Graph passageGraph(const PortalGraph& graph, const std::vector<uint8_t>& inside) {
  Graph g;
  std::vector<uint32_t> compact(graph.leafPortals.size(), kNoLeaf);
  for (uint32_t leaf = 0; leaf < graph.leafPortals.size(); ++leaf) {
    if (leaf < inside.size() && inside[leaf]) {
      compact[leaf] = g.leaves++;
      g.leafOf.push_back(leaf);
    }
  }
  g.out.resize(g.leaves);
  auto isInside = [&](uint32_t cell) {
    return cell != kOutsideCell && cell < compact.size() && compact[cell] != kNoLeaf;
  };
  for (const Portal& portal : graph.portals) {
    if (!isInside(portal.cells[0]) || !isInside(portal.cells[1]) || portal.winding.size() < 3) continue;
    for (int direction = 0; direction < 2; ++direction) {
      Passage p;
      p.from = compact[portal.cells[direction]];
      p.to = compact[portal.cells[1 - direction]];
      if (p.from == p.to) continue;
      p.plane = direction == 0 ? portal.plane : portal.plane.flipped();
      p.winding = portal.winding;
      if (direction == 1) std::reverse(p.winding.begin(), p.winding.end());
      Vec3 sum{0, 0, 0};
      for (const Vec3& v : p.winding) sum = sum + v;
      p.centre = sum * (1.0 / double(p.winding.size()));
      for (const Vec3& v : p.winding) p.radius = std::max(p.radius, length(v - p.centre));
      g.out[p.from].push_back(uint32_t(g.passages.size()));
      g.passages.push_back(std::move(p));
    }
  }
  return g;
}

// The fast set of passage `id` into `reached` (zeroed, the compact leaves' words).
void floodPassage(const Graph& g, size_t id, double epsilon, Word* reached, std::vector<uint32_t>& stack) {
  const Passage& p = g.passages[id];
  mark(reached, p.to);
  stack.assign(1, p.to);
  while (!stack.empty()) {
    const uint32_t leaf = stack.back();
    stack.pop_back();
    for (uint32_t qid : g.out[leaf]) {
      const Passage& q = g.passages[qid];
      if (test(reached, q.to) || !mayFollow(p, q, epsilon)) continue;
      mark(reached, q.to);
      stack.push_back(q.to);
    }
  }
}

// The fast set of every passage (BitTable rows by passage), for the full mode.
BitTable fastSets(const Graph& g, double epsilon) {
  BitTable table;
  table.words = (g.leaves + 63) / 64;
  table.bits.assign(g.passages.size() * table.words, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, g.passages.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<uint32_t> stack;
    for (size_t id = r.begin(); id != r.end(); ++id) floodPassage(g, id, epsilon, table.row(id), stack);
  });
  return table;
}

// Fast mode's leaf rows directly, one passage's set at a time (no table of every passage's
// set: a row per leaf is all the memory it needs).
BitTable fastRows(const Graph& g, double epsilon) {
  BitTable rows;
  rows.words = (g.leaves + 63) / 64;
  rows.bits.assign(size_t(g.leaves) * rows.words, 0);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, g.leaves, 4), [&](const tbb::blocked_range<uint32_t>& r) {
    std::vector<uint32_t> stack;
    std::vector<Word> reached(rows.words);
    for (uint32_t leaf = r.begin(); leaf != r.end(); ++leaf) {
      Word* row = rows.row(leaf);
      mark(row, leaf);
      for (uint32_t id : g.out[leaf]) {
        std::fill(reached.begin(), reached.end(), 0);
        floodPassage(g, id, epsilon, reached.data(), stack);
        for (uint32_t w = 0; w < rows.words; ++w) row[w] |= reached[w];
      }
    }
  });
  return rows;
}

// Planes through an edge of `a` and a vertex of `b` that have all of `a` on their back
// and all of `b` in front (within epsilon, some of b strictly): `target` is clipped to the
// front of each (to the back when `flip`). Returns false when nothing is left.
bool clipToSeparators(const Winding& a, const Winding& b, bool flip, double epsilon, Winding& target,
                      Winding& scratch) {
  const size_t na = a.size(), nb = b.size();
  for (size_t i = 0; i < na; ++i) {
    const Vec3& a0 = a[i];
    const Vec3& a1 = a[(i + 1) % na];
    const Vec3 edge = a1 - a0;
    const double edgeLength = length(edge);
    if (edgeLength <= epsilon) continue;
    for (size_t j = 0; j < nb; ++j) {
      const Vec3 toB = b[j] - a0;
      Vec3 normal = cross(edge, toB);
      const double normalLength = length(normal);
      // Nearly collinear: the plane's direction is not defined well enough to clip by.
      if (normalLength <= 1e-9 * edgeLength * length(toB) || normalLength == 0.0) continue;
      normal = normal * (1.0 / normalLength);
      Plane plane{normal, dot(normal, b[j])};
      // Which side of the plane `a` lies on (it must lie on one side, not on the plane).
      int aSide = 0;
      bool mixed = false;
      for (size_t k = 0; k < na; ++k) {
        if (k == i || k == (i + 1) % na) continue;
        const double d = plane.signedDistance(a[k]);
        const int s = d > epsilon ? 1 : (d < -epsilon ? -1 : 0);
        if (s == 0) continue;
        if (aSide == 0)
          aSide = s;
        else if (s != aSide)
          mixed = true;
      }
      if (aSide == 0 || mixed) continue;
      if (aSide > 0) plane = plane.flipped();  // a behind
      // All of b in front (within epsilon), some of it strictly.
      bool separates = true, strictly = false;
      for (size_t k = 0; k < nb; ++k) {
        if (k == j) continue;
        const double d = plane.signedDistance(b[k]);
        if (d < -epsilon) {
          separates = false;
          break;
        }
        if (d > epsilon) strictly = true;
      }
      if (!separates || !strictly) continue;
      if (!clipKeep(target, plane, flip ? -1.0 : 1.0, epsilon, scratch)) return false;
      target.swap(scratch);
    }
  }
  return true;
}

struct Frame {
  Winding source, pass;
  std::vector<Word> might;
  uint32_t passage = 0;  // the passage this frame crossed
};

struct FlowScratch {
  std::vector<Frame> frames;  // by depth
  std::vector<uint8_t> onPath;
  Winding clipped;
  uint64_t steps = 0;
  uint64_t leafSteps = 0;  // steps of the leaf being computed
  bool cut = false;        // that leaf ran out of its budget
  uint32_t cutLeaves = 0;
};

class Flow {
 public:
  // `sets`: per passage, its fast set, replaced by its full set once its wave is done.
  Flow(const Graph& g, const BitTable& sets, double epsilon, uint64_t budget)
      : g_(g), sets_(sets), epsilon_(epsilon), budget_(budget) {}

  // The full set of passage `pid` into `row` (words of the compact leaves).
  void passageRow(uint32_t pid, Word* row, FlowScratch& s) const {
    const uint32_t words = sets_.words;
    const Passage& p = g_.passages[pid];
    if (s.onPath.size() != g_.leaves) s.onPath.assign(g_.leaves, 0);
    s.onPath[p.from] = 1;
    s.leafSteps = 0;
    s.cut = false;
    Frame& base = frame(s, 0);
    base.source = p.winding;
    base.pass.clear();
    const Word* might = sets_.row(pid);
    base.might.assign(might, might + words);
    base.passage = pid;
    recurse(p, p.to, 0, row, s);
    s.onPath[p.from] = 0;
    s.cutLeaves += s.cut;
  }

 private:
  static Frame& frame(FlowScratch& s, size_t depth) {
    if (s.frames.size() <= depth) s.frames.resize(depth + 1);
    return s.frames[depth];
  }

  // The flow has entered `leaf` through frame `depth`'s passage (p is the chain's first).
  void recurse(const Passage& p, uint32_t leaf, size_t depth, Word* row, FlowScratch& s) const {
    const uint32_t words = sets_.words;
    mark(row, leaf);
    ++s.steps;
    ++s.leafSteps;
    s.onPath[leaf] = 1;
    for (uint32_t qid : g_.out[leaf]) {
      const Passage& q = g_.passages[qid];
      if (s.onPath[q.to]) continue;
      // frames may grow below: take references only after frame() for the next depth.
      Frame& next = frame(s, depth + 1);
      const Frame& here = s.frames[depth];
      if (!test(here.might.data(), q.to)) continue;
      // What a line through q can reach: q's full set when known, else its fast set.
      const Word* qMight = sets_.row(qid);
      next.might.resize(words);
      bool fresh = false;
      for (uint32_t w = 0; w < words; ++w) {
        next.might[w] = here.might[w] & qMight[w];
        fresh |= (next.might[w] & ~row[w]) != 0;
      }
      if (!fresh) continue;
      // The pass: q in front of the chain's first passage.
      if (!clipKeep(q.winding, p.plane, 1.0, epsilon_, next.pass)) continue;
      // The source: behind q.
      if (!clipKeep(here.source, q.plane, -1.0, epsilon_, next.source)) continue;
      if (depth > 0) {
        if (!clipToSeparators(here.source, here.pass, false, epsilon_, next.pass, s.clipped)) continue;
        if (!clipToSeparators(here.pass, here.source, true, epsilon_, next.pass, s.clipped)) continue;
        // The same seen backwards: from the new pass through the last one to the source.
        if (!clipToSeparators(next.pass, here.pass, false, epsilon_, next.source, s.clipped)) continue;
        if (!clipToSeparators(here.pass, next.pass, true, epsilon_, next.source, s.clipped)) continue;
      }
      if (s.leafSteps >= budget_) {
        // Out of work for this passage: whatever the chain could still reach is taken as seen.
        for (uint32_t w = 0; w < words; ++w) row[w] |= next.might[w];
        s.cut = true;
        continue;
      }
      next.passage = qid;
      recurse(p, q.to, depth + 1, row, s);
    }
    s.onPath[leaf] = 0;
  }

  const Graph& g_;
  const BitTable& sets_;
  double epsilon_;
  uint64_t budget_;
};

// Leaf rows from per-passage sets: each leaf sees itself and what its passages reach.
BitTable leafRowsFromPassages(const Graph& g, const BitTable& sets) {
  BitTable rows;
  rows.words = sets.words;
  rows.bits.assign(size_t(g.leaves) * rows.words, 0);
  for (uint32_t leaf = 0; leaf < g.leaves; ++leaf) {
    Word* row = rows.row(leaf);
    mark(row, leaf);
    for (uint32_t pid : g.out[leaf]) {
      const Word* set = sets.row(pid);
      for (uint32_t w = 0; w < rows.words; ++w) row[w] |= set[w];
    }
  }
  return rows;
}

}  // namespace

Visibility computeVisibility(const PortalGraph& graph, const std::vector<uint8_t>& inside, const VisOptions& options,
                             VisReport* report) {
  Visibility vis;
  if (options.mode == VisMode::None) return vis;
  const uint32_t leafCount = static_cast<uint32_t>(graph.leafPortals.size());
  vis.mode = options.mode;
  vis.leafCount = leafCount;
  vis.rowBytes = (leafCount + 7) / 8;
  vis.hasRow.assign(leafCount, 0);
  vis.rows.assign(size_t(leafCount) * vis.rowBytes, 0);
  const double epsilon = std::max(options.epsilon, 1e-9);

  const Graph g = passageGraph(graph, inside);
  BitTable rows;
  uint64_t steps = 0;
  uint32_t cutLeaves = 0;
  const unsigned threads = options.threads ? options.threads : unsigned(tbb::info::default_concurrency());
  const unsigned allowed =
      static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  tbb::task_arena arena(static_cast<int>(std::clamp(threads, 1u, std::max(1u, allowed))));
  arena.execute([&] {
    if (options.mode == VisMode::Fast) {
      rows = fastRows(g, epsilon);
      return;
    }
    const BitTable fast = fastSets(g, epsilon);
    // Passages with the smallest fast sets first, in waves of a fixed size: a wave's flows
    // use the full sets of the waves before it (tighter than the fast sets, so less work),
    // and never those of their own wave, so the result does not depend on the threads.
    std::vector<uint32_t> order(g.passages.size());
    std::vector<uint32_t> fastCount(g.passages.size());
    for (uint32_t id = 0; id < order.size(); ++id) {
      order[id] = id;
      for (uint32_t w = 0; w < fast.words; ++w) fastCount[id] += uint32_t(std::popcount(fast.row(id)[w]));
    }
    std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return fastCount[x] < fastCount[y]; });
    BitTable sets = fast;  // each row becomes the passage's full set when its wave ends
    BitTable full;
    full.words = fast.words;
    full.bits.assign(fast.bits.size(), 0);
    const Flow flow(g, sets, epsilon, options.maxFlowSteps ? options.maxFlowSteps : UINT64_MAX);
    tbb::enumerable_thread_specific<FlowScratch> scratch;
    constexpr size_t kWave = 64;
    for (size_t begin = 0; begin < order.size(); begin += kWave) {
      const size_t end = std::min(order.size(), begin + kWave);
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 1), [&](const tbb::blocked_range<size_t>& r) {
        FlowScratch& s = scratch.local();
        for (size_t i = r.begin(); i != r.end(); ++i) flow.passageRow(order[i], full.row(order[i]), s);
      });
      for (size_t i = begin; i < end; ++i) {
        std::copy(full.row(order[i]), full.row(order[i]) + full.words, sets.row(order[i]));
      }
    }
    rows = leafRowsFromPassages(g, full);
    for (const FlowScratch& s : scratch) steps += s.steps, cutLeaves += s.cutLeaves;
  });

  // Into the tree's leaf numbering, made symmetric.
  for (uint32_t a = 0; a < g.leaves; ++a) {
    const uint32_t leafA = g.leafOf[a];
    vis.hasRow[leafA] = 1;
    const Word* row = rows.row(a);
    for (uint32_t w = 0; w < rows.words; ++w) {
      for (Word bits = row[w]; bits; bits &= bits - 1) {
        const uint32_t b = w * 64 + uint32_t(std::countr_zero(bits));
        const uint32_t leafB = g.leafOf[b];
        vis.set(leafA, leafB);
        vis.set(leafB, leafA);
      }
    }
  }
  if (report) {
    report->insideLeaves = g.leaves;
    report->portals = static_cast<uint32_t>(g.passages.size() / 2);
    report->flowSteps = steps;
    report->passagesOverBudget = cutLeaves;
  }
  return vis;
}

}  // namespace gbsp
