// The potentially visible set (lib/gbsp/vis/vis.h), computed on the vis clusters and the
// portals between them (lib/gbsp/vis/clusters.h).
//
// Passages: each portal is used once in each direction, as a passage from one cluster into the
// other, its plane's normal pointing into the cluster entered.
//
// Might see (the fast mode's answer, and where the full mode starts), per passage p: a flood
// from the cluster p enters through every passage q that has a point beyond the tolerance in
// front of p's plane and that p has a point beyond it behind q's plane (a line that crosses p
// and then q is in front of p after p, and behind q before q).
//
// The flow (full mode), per passage p: a depth-first walk through the chains of passages a
// line through p could follow, as in Quake's vis. A frame of the walk keeps the source (p's
// winding, clipped behind each passage of the chain) and the pass (the last passage's winding,
// clipped in front of p and by the separating planes of the frame before). A separating plane
// runs through an edge of the pass and a corner of the source with the two windings on
// opposite sides; a line from the source through the pass stays on the pass's side of every
// such plane beyond the pass (Quake's vis also uses the planes through an edge of the source
// and a corner of the pass: they cost more than they save here, see separatorsOf). Each frame computes its separating
// planes once and uses them twice:
//   - each passage out of the frame's cluster is clipped by them: what of it a line of the
//     chain can reach is the next frame's pass;
//   - the clusters the chain could still add are culled: a cluster whose every portal lies
//     wholly behind the pass or behind one separating plane cannot be entered by a line of the
//     chain (every line into a cluster crosses one of its portals), so it leaves the frame's
//     might-see set for every chain that continues from here (a far tighter bound than each
//     frame's own planes, which Quake's vis relies on alone).
// A chain stops when its pass is clipped away, when it would enter a cluster it already
// crossed (a line meets a convex cell once), or when none of the clusters it could still
// reach is new to the passage's set.
//
// What a chain could still reach is narrowed at every step by three sets, each a superset of
// the truth: the might-see set of the passage crossed (its finished set once its flow is done),
// the clusters the cluster entered may see at all (see `possible` in flowSets: symmetric, and a
// finished cluster's row once it has one), and at the start what the first pass of a depth-4
// flow found. A passage's set starts with the clusters known to see its cluster (a cluster one of
// whose finished passages found it: the rows are made symmetric in the end, so the pair is in the
// answer whatever this flow finds), which spares the chains that would find only those. For the
// same reason it starts with what the passages of its own cluster walked before it found (the
// cluster's row is their union in any case): a cluster's passages are walked one after the
// other, and the later ones only look for what the earlier missed. A passage's set so holds
// what its siblings found within its might-see set, a superset of its own, which later flows
// read as its set (the frames fall from 6.4 to 2.9 million on q1_mountain and from 4.0 to 2.7
// million on retrojam1, for 0.04 % and 0.14 % more visible pairs; docs/benchmarks.md).
//
// Passages are processed in waves of a fixed size, the clusters whose passages might see least
// first, each cluster's passages together and in turn (so clusters finish early and narrow the
// others), the clusters of a wave in parallel. Every set the flow reads changes only between
// waves, or within one cluster's run, which one thread walks in order, so the answer is the
// same for every thread count. There is no budget that changes the answer: the walk finishes;
// VisOptions::maxFlowSteps only bounds the total work, past which the flow stops and the level
// gets the might-see sets, with VisReport::flowAbandoned set (the caller warns).
//
// Every clip keeps what lies within the tree's tolerance of the kept side, and every cull
// needs a portal beyond the tolerance, so rounding can only widen the result. Rows are made
// symmetric (a sees b exactly when b sees a) and every cluster sees itself.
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

#include "gbsp/geom/box.h"

namespace gbsp {

namespace {

using Winding = std::vector<Vec3>;
using Word = uint64_t;

// Whether the whole box lies more than epsilon behind the plane.
bool boxBehind(const Box& box, const Plane& plane, double epsilon) {
  const Vec3& n = plane.normal;
  const Vec3 far{n.x >= 0 ? box.max.x : box.min.x, n.y >= 0 ? box.max.y : box.min.y, n.z >= 0 ? box.max.z : box.min.z};
  return plane.signedDistance(far) < -epsilon;
}

// What addSeparators needs of one edge of a winding `a`, whatever the other winding: the edge's
// first corner, its direction d, the unit e1 from the edge towards a's centre in a's plane, e2 =
// d × e1, and the centre's distance along e1. Edges shorter than the tolerance, or with the
// centre within it, form no plane and have no frame.
struct EdgeFrame {
  Vec3 a0, d, e1, e2;
  double inward = 0.0, edgeLength = 0.0;
};

void edgeFrames(const Winding& a, double epsilon, std::vector<EdgeFrame>& frames) {
  frames.clear();
  const size_t na = a.size();
  if (na < 3) return;
  Vec3 centre{0, 0, 0};  // which way a lies from each of its edges
  for (const Vec3& p : a) centre = centre + p;
  centre = centre * (1.0 / double(na));
  for (size_t i = 0; i < na; ++i) {
    EdgeFrame f;
    f.a0 = a[i];
    const Vec3 edge = a[(i + 1) % na] - f.a0;
    f.edgeLength = length(edge);
    if (f.edgeLength <= epsilon) continue;
    f.d = edge * (1.0 / f.edgeLength);
    Vec3 e1 = centre - f.a0;
    e1 = e1 - f.d * dot(e1, f.d);
    f.inward = length(e1);
    if (f.inward <= epsilon) continue;
    f.e1 = e1 * (1.0 / f.inward);
    f.e2 = cross(f.d, f.e1);
    frames.push_back(f);
  }
}

struct Passage {
  uint32_t from = 0, to = 0;  // clusters
  Plane plane;                // normal into `to`
  Winding winding;            // counter-clockwise seen from `to`
  Vec3 centre;
  double radius = 0.0;           // every point within it of the centre
  std::vector<EdgeFrame> edges;  // of the winding
};

// A fixed-width bit set over the clusters, per row of a table.
struct BitTable {
  uint32_t words = 0;
  std::vector<Word> bits;
  void resize(size_t rows, uint32_t rowWords) {
    words = rowWords;
    bits.assign(rows * rowWords, 0);
  }
  Word* row(size_t i) { return bits.data() + i * words; }
  const Word* row(size_t i) const { return bits.data() + i * words; }
};

inline bool test(const Word* bits, uint32_t i) { return (bits[i / 64] >> (i % 64) & 1) != 0; }
inline void mark(Word* bits, uint32_t i) { bits[i / 64] |= Word(1) << (i % 64); }
inline void unmark(Word* bits, uint32_t i) { bits[i / 64] &= ~(Word(1) << (i % 64)); }
inline uint32_t count(const Word* bits, uint32_t words) {
  uint32_t n = 0;
  for (uint32_t w = 0; w < words; ++w) n += uint32_t(std::popcount(bits[w]));
  return n;
}
// Calls f(i) for every set bit i of `bits` (`words` words).
template <typename F>
void forEachBit(const Word* bits, uint32_t words, F&& f) {
  for (uint32_t w = 0; w < words; ++w) {
    for (Word b = bits[w]; b; b &= b - 1) f(w * 64 + uint32_t(std::countr_zero(b)));
  }
}

// Keeps the part of `in` where side·(n·x − d) >= −epsilon (side +1: the front, −1: the back),
// into `out`. Returns false when nothing of area is left. `whole`, when given, tells whether
// `out` is `in` unchanged.
bool clipKeep(const Winding& in, const Plane& plane, double side, double epsilon, Winding& out, bool* whole = nullptr) {
  out.clear();
  if (whole) *whole = false;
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
    if (whole) *whole = true;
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

// Whether the plane keeps all of a winding within `radius` of `centre` (side·(n·x − d) >=
// −epsilon at each of its points, as clipKeep tests), by the sphere alone.
inline bool sphereKept(const Vec3& centre, double radius, const Plane& plane, double side, double epsilon) {
  return side * plane.signedDistance(centre) - radius * (1.0 + 1e-9) + epsilon >= 0.0;
}

// Clips `*w` (a part of a winding within `radius` of `centre`) to the side of the plane that
// clipKeep keeps. A plane that keeps all of it leaves `w` as it is (no copy); otherwise the part
// kept goes to `storage` and `w` points there, and `whole` is cleared. False when nothing of area
// is left. `scratch` is used when `*w` is `storage` already.
bool clipInto(const Winding*& w, const Vec3& centre, double radius, const Plane& plane, double side, double epsilon,
              Winding& storage, Winding& scratch, bool& whole) {
  if (sphereKept(centre, radius, plane, side, epsilon)) return true;
  bool allKept = true;
  for (const Vec3& v : *w) {
    if (side * plane.signedDistance(v) + epsilon < 0.0) {
      allKept = false;
      break;
    }
  }
  if (allKept) return true;
  whole = false;
  Winding& out = w == &storage ? scratch : storage;
  if (!clipKeep(*w, plane, side, epsilon, out)) return false;
  if (&out == &scratch) storage.swap(scratch);
  w = &storage;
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

double windingArea(const Winding& w) {
  Vec3 sum{0, 0, 0};
  for (size_t k = 1; k + 1 < w.size(); ++k) sum = sum + cross(w[k] - w[0], w[k + 1] - w[0]);
  return 0.5 * length(sum);
}

struct Graph {
  uint32_t clusters = 0;
  uint32_t words = 0;  // of a bit set over the clusters
  std::vector<Passage> passages;
  std::vector<std::vector<uint32_t>> out;    // per cluster, its passages, the largest first
  std::vector<std::vector<uint32_t>> outTo;  // per cluster, the cluster each of `out` enters
  std::vector<std::vector<uint32_t>> in;     // per cluster, the passages into it
  std::vector<Box> entryBox;                 // per cluster, the bounds of its portals
  // Per cluster, the bounding spheres of the passages into it (`in`, side by side for the cull).
  struct Entry {
    Vec3 centre;
    double radius = 0.0;
    uint32_t passage = 0;
  };
  std::vector<std::vector<Entry>> entries;
};

Graph passageGraph(const PortalGraph& graph, uint32_t clusters, double epsilon) {
  Graph g;
  g.clusters = clusters;
  g.words = (clusters + 63) / 64;
  g.out.resize(clusters);
  g.in.resize(clusters);
  g.entryBox.resize(clusters);
  for (const Portal& portal : graph.portals) {
    if (portal.pointCount < 3) continue;
    if (portal.cells[0] >= clusters || portal.cells[1] >= clusters || portal.cells[0] == portal.cells[1]) continue;
    for (int direction = 0; direction < 2; ++direction) {
      Passage p;
      p.from = portal.cells[direction];
      p.to = portal.cells[1 - direction];
      p.plane = direction == 0 ? graph.plane(portal) : graph.plane(portal).flipped();
      const std::span<const Vec3> winding = graph.winding(portal);
      p.winding.assign(winding.begin(), winding.end());
      if (direction == 1) std::reverse(p.winding.begin(), p.winding.end());
      Vec3 sum{0, 0, 0};
      for (const Vec3& v : p.winding) sum = sum + v;
      p.centre = sum * (1.0 / double(p.winding.size()));
      for (const Vec3& v : p.winding) {
        p.radius = std::max(p.radius, length(v - p.centre));
        g.entryBox[p.to].extend(v);
      }
      edgeFrames(p.winding, epsilon, p.edges);
      const uint32_t id = uint32_t(g.passages.size());
      g.out[p.from].push_back(id);
      g.in[p.to].push_back(id);
      g.passages.push_back(std::move(p));
    }
  }
  // The largest passages first: the clusters a flow finds early spare the chains after them.
  std::vector<double> area(g.passages.size());
  for (size_t i = 0; i < g.passages.size(); ++i) area[i] = windingArea(g.passages[i].winding);
  for (std::vector<uint32_t>& out : g.out) {
    std::stable_sort(out.begin(), out.end(), [&](uint32_t x, uint32_t y) { return area[x] > area[y]; });
  }
  g.entries.resize(clusters);
  for (uint32_t c = 0; c < clusters; ++c) {
    for (uint32_t id : g.in[c]) g.entries[c].push_back({g.passages[id].centre, g.passages[id].radius, id});
  }
  g.outTo.resize(clusters);
  for (uint32_t c = 0; c < clusters; ++c) {
    for (uint32_t id : g.out[c]) g.outTo[c].push_back(g.passages[id].to);
  }
  return g;
}

// The might-see set of passage `id` into `reached` (zeroed, the clusters' words). Returns the
// passage pairs tested.
uint64_t floodPassage(const Graph& g, size_t id, double epsilon, Word* reached, std::vector<uint32_t>& stack) {
  uint64_t tests = 0;
  const Passage& p = g.passages[id];
  mark(reached, p.to);
  stack.assign(1, p.to);
  while (!stack.empty()) {
    const uint32_t cluster = stack.back();
    stack.pop_back();
    for (uint32_t qid : g.out[cluster]) {
      const Passage& q = g.passages[qid];
      if (test(reached, q.to)) continue;
      ++tests;
      if (!mayFollow(p, q, epsilon)) continue;
      mark(reached, q.to);
      stack.push_back(q.to);
    }
  }
  return tests;
}

// The might-see set of every passage (rows by passage), and in `tests` the pairs tested. With a
// `limit` (0: none) the flood stops once more than that many were tested and returns false.
// Each passage's count is fixed by the input, so whether the total passes the limit does not
// depend on the threads (only how far past it the count is when they stop).
bool mightSets(const Graph& g, double epsilon, uint64_t limit, BitTable& table, uint64_t& tests) {
  table.resize(g.passages.size(), g.words);
  std::atomic<uint64_t> total{0};
  std::atomic<bool> over{false};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, g.passages.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<uint32_t> stack;
    for (size_t id = r.begin(); id != r.end(); ++id) {
      if (over.load(std::memory_order_relaxed)) return;
      const uint64_t n = floodPassage(g, id, epsilon, table.row(id), stack);
      if (total.fetch_add(n) + n > limit && limit) over.store(true);
    }
  });
  tests = total.load();
  return !over.load();
}

// Planes through an edge of `a` and a corner of `b` that have all of `a` behind them and all of
// `b` in front (within epsilon, some of b strictly), appended to `planes` facing the side to
// keep: their front, or their back when `flip`.
//
// Per edge of a, such a plane touches b at its extreme corner: seen along the edge, a lies in
// one direction from the edge's line (a is convex and planar) and b to one side of a's plane,
// and the plane through the line that has b wholly on its far side is the one through the
// corner of b at the smallest angle from a's plane. So each edge needs one pass over b to find
// that corner and one to confirm the plane, both in the plane across the edge (O(|a|·|b|) in
// all); planes through other corners, which cut into b, are never formed.
void addSeparators(const Winding& a, const std::vector<EdgeFrame>& edges, const Winding& b, bool flip, double epsilon,
                   std::vector<Plane>& planes) {
  const size_t na = a.size(), nb = b.size();
  if (na < 3 || nb < 3) return;
  double xs[64], ys[64];
  std::vector<double> heap;
  double* x = xs;
  double* y = ys;
  if (nb > 64) {
    heap.resize(2 * nb);
    x = heap.data();
    y = heap.data() + nb;
  }
  for (const EdgeFrame& f : edges) {
    const Vec3& a0 = f.a0;
    const Vec3& e1 = f.e1;
    const double inward = f.inward, edgeLength = f.edgeLength;
    Vec3 e2 = f.e2;
    int above = 0, below = 0;
    for (size_t j = 0; j < nb; ++j) {
      const Vec3 v = b[j] - a0;
      x[j] = dot(v, e1);
      y[j] = dot(v, e2);
      above += y[j] > epsilon;
      below += y[j] < -epsilon;
    }
    if ((above > 0) == (below > 0)) continue;  // b on both sides of a's plane, or in it
    if (below > 0) {                           // mirrored, so that b lies above
      e2 = -e2;
      for (size_t j = 0; j < nb; ++j) y[j] = -y[j];
    }
    // The corner at the smallest angle from e1 (the most clockwise in the (e1, e2) plane).
    size_t t = 0;
    for (size_t j = 1; j < nb; ++j) {
      if (x[t] * y[j] - y[t] * x[j] < 0.0) t = j;
    }
    const double lengthT = std::sqrt(x[t] * x[t] + y[t] * y[t]);
    if (y[t] <= epsilon || lengthT <= 1e-9 * edgeLength) continue;  // the plane would be a's own
    // Normal −y·e1 + x·e2: a (along e1) behind, b (counter-clockwise from t) in front; a point
    // (x, y) of the cross plane lies (x_t·y − y_t·x) / |t| in front of it.
    const double inverse = 1.0 / lengthT;
    bool separates = true, strictly = false;
    for (size_t k = 0; k < nb && separates; ++k) {
      const double dist = (x[t] * y[k] - y[t] * x[k]) * inverse;
      if (dist < -epsilon) separates = false;
      if (dist > epsilon) strictly = true;
    }
    if (!separates || !strictly) continue;
    // a behind beyond the tolerance: its centroid lies `inward` along e1, its deepest corner
    // deeper still.
    if (y[t] * inward * inverse <= epsilon) {
      double deepest = 0.0;
      for (size_t k = 0; k < na; ++k) deepest = std::max(deepest, dot(a[k] - a0, e1));
      if (y[t] * deepest * inverse <= epsilon) continue;
    }
    const Vec3 normal = e1 * (-y[t] * inverse) + e2 * (x[t] * inverse);
    const Plane plane{normal, dot(normal, b[t])};
    planes.push_back(flip ? plane.flipped() : plane);
  }
}

// The planes a line from `source` through `pass` stays in front of beyond the pass: those
// through an edge of the pass and a corner of the source, from the pass's edge frames. (The
// planes through an edge of the source and a corner of the pass bound the same lines too; on
// retrojam1 they take 1.2 times their CPU cost from the flow's and leave 3 % more visible pairs.
// docs/benchmarks.md.)
void separatorsOf(const Winding& source, const Winding& pass, const std::vector<EdgeFrame>& passEdges, double epsilon,
                  std::vector<Plane>& planes) {
  planes.clear();
  addSeparators(pass, passEdges, source, true, epsilon, planes);
}

struct Frame {
  uint32_t cluster = 0;
  uint32_t passage = 0;  // the passage crossed into the cluster
  uint32_t next = 0;     // the next of the cluster's passages to try
  bool ready = false;    // separators computed and might-see culled
  // The pass is its passage's winding, uncut: its edge frames are the passage's.
  bool passWhole = true;
  // The source and the pass: a passage's winding or an earlier frame's source where a clip kept
  // all of it, else this frame's own `source` or `pass`. No pass in the first frame (the
  // passage's own cluster).
  const Winding* src = nullptr;
  const Winding* pas = nullptr;
  Winding source, pass;
  std::vector<Word> might;
  std::vector<Plane> separators;
};

struct FlowScratch {
  std::vector<Frame> frames;  // by depth, reused; never moves during a walk (see passageRow)
  std::vector<uint8_t> onPath;
  Winding clipped;
  std::vector<EdgeFrame> passEdges;  // of a cut pass
  std::vector<Word> siblings;        // what the finished passages of the cluster found
};

class Flow {
 public:
  // `sets`: per passage, what it might see (its finished set once its flow is done);
  // `possible`: per cluster, the clusters it may see at all. `maxDepth`: chains stop there and
  // what they could still reach counts as seen (a quick, looser first pass).
  Flow(const Graph& g, const BitTable& sets, const BitTable& possible, double epsilon, size_t maxDepth)
      : g_(g), sets_(sets), possible_(possible), epsilon_(epsilon), maxDepth_(maxDepth) {}

  // The set of passage `pid` into `row` (which holds what is known beforehand). Returns the
  // frames entered. With a `cap` (0: none) the walk stops once it has entered more frames than
  // that and sets `stopped` (the row is then unfinished and must not be used).
  uint64_t passageRow(uint32_t pid, Word* row, FlowScratch& s, uint64_t cap, bool& stopped) const {
    stopped = false;
    const uint32_t words = g_.words;
    const Passage& p = g_.passages[pid];
    if (s.onPath.size() != g_.clusters) s.onPath.assign(g_.clusters, 0);
    // A chain crosses each cluster once, so it has at most `clusters` frames: with that room the
    // frames never move, and a frame may point at an earlier frame's source.
    if (s.frames.capacity() < size_t(g_.clusters) + 1) s.frames.reserve(size_t(g_.clusters) + 1);
    uint64_t steps = 0;
    s.onPath[p.from] = 1;
    s.onPath[p.to] = 1;
    mark(row, p.to);
    Frame& base = frame(s, 0);
    base.cluster = p.to;
    base.passage = pid;
    base.next = 0;
    base.ready = true;  // no pass: nothing to separate yet
    base.src = &p.winding;
    base.pas = nullptr;
    base.might.resize(words);
    const Word* might = sets_.row(pid);
    const Word* fromPossible = possible_.row(p.from);
    const Word* toPossible = possible_.row(p.to);
    for (uint32_t w = 0; w < words; ++w) base.might[w] = might[w] & fromPossible[w] & toPossible[w];
    size_t depth = 0;
    for (;;) {
      Frame& here = s.frames[depth];
      if (!here.ready) {
        here.ready = true;
        if (!mayContinue(s, here, row)) {
          if (!pop(s, depth)) break;
          continue;
        }
        separators(s, here);
        if (!cull(here, row)) {
          if (!pop(s, depth)) break;
          continue;
        }
      }
      const std::vector<uint32_t>& out = g_.out[here.cluster];
      if (here.next == out.size()) {
        if (!pop(s, depth)) break;
        continue;
      }
      const uint32_t to = g_.outTo[here.cluster][here.next];
      const uint32_t qid = out[here.next++];
      if (s.onPath[to] || !test(here.might.data(), to)) continue;
      const Passage& q = g_.passages[qid];
      Frame& next = frame(s, depth + 1);
      const Frame& at = s.frames[depth];
      // What a line through q can reach: what q might see, and what q's cluster may see.
      const Word* qMight = sets_.row(qid);
      const Word* qPossible = possible_.row(q.to);
      next.might.resize(words);
      bool fresh = false;
      for (uint32_t w = 0; w < words; ++w) {
        next.might[w] = at.might[w] & qMight[w] & qPossible[w];
        fresh |= (next.might[w] & ~row[w]) != 0;
      }
      if (!fresh) continue;
      // The pass: q in front of the chain's first passage, within the frame's separators.
      bool passWhole = true;
      const Winding* pass = &q.winding;
      if (!clipInto(pass, q.centre, q.radius, p.plane, 1.0, epsilon_, next.pass, s.clipped, passWhole)) continue;
      bool clippedAway = false;
      const size_t planes = depth > 0 ? at.separators.size() : 0;  // none in the first frame
      for (size_t k = 0; k < planes && !clippedAway; ++k) {
        clippedAway =
            !clipInto(pass, q.centre, q.radius, at.separators[k], 1.0, epsilon_, next.pass, s.clipped, passWhole);
      }
      if (clippedAway) continue;
      // The source: behind q.
      const Winding* source = at.src;
      bool sourceWhole = true;
      if (!clipInto(source, p.centre, p.radius, q.plane, -1.0, epsilon_, next.source, s.clipped, sourceWhole)) continue;
      next.src = source;
      next.pas = pass;
      next.passWhole = passWhole;
      mark(row, q.to);
      ++steps;
      if (cap && steps > cap) {
        stopped = true;
        for (size_t d = 0; d <= depth; ++d) s.onPath[s.frames[d].cluster] = 0;
        break;
      }
      next.passage = qid;
      if (depth + 1 >= maxDepth_) {  // the depth cap: what the chain could still reach counts as seen
        separators(s, next);
        cull(next, row);
        for (uint32_t w = 0; w < words; ++w) row[w] |= next.might[w];
        continue;
      }
      next.cluster = q.to;
      next.next = 0;
      next.ready = false;
      s.onPath[q.to] = 1;
      ++depth;
    }
    s.onPath[p.from] = 0;
    return steps;
  }

 private:
  // Whether some passage out of the frame's cluster leads to a cluster off the chain that its
  // might-see set holds, with something new to the row in reach: a frame without one ends
  // without its separators, which could only take clusters away.
  bool mayContinue(const FlowScratch& s, const Frame& f, const Word* row) const {
    const std::vector<uint32_t>& out = g_.out[f.cluster];
    const std::vector<uint32_t>& outTo = g_.outTo[f.cluster];
    for (size_t k = 0; k < out.size(); ++k) {
      const uint32_t to = outTo[k];
      if (s.onPath[to] || !test(f.might.data(), to)) continue;
      const Word* qMight = sets_.row(out[k]);
      const Word* qPossible = possible_.row(to);
      for (uint32_t w = 0; w < g_.words; ++w) {
        if ((f.might[w] & qMight[w] & qPossible[w] & ~row[w]) != 0) return true;
      }
    }
    return false;
  }

  // The frame's separators, from the passage's edge frames where its pass is uncut.
  void separators(FlowScratch& s, Frame& f) const {
    const std::vector<EdgeFrame>* passEdges = &g_.passages[f.passage].edges;
    if (!f.passWhole) {
      edgeFrames(*f.pas, epsilon_, s.passEdges);
      passEdges = &s.passEdges;
    }
    separatorsOf(*f.src, *f.pas, *passEdges, epsilon_, f.separators);
  }

  static Frame& frame(FlowScratch& s, size_t depth) {
    if (s.frames.size() <= depth) s.frames.resize(depth + 1);
    return s.frames[depth];
  }

  // Leaves the frame at `depth`; false when it was the first.
  static bool pop(FlowScratch& s, size_t& depth) {
    s.onPath[s.frames[depth].cluster] = 0;
    if (depth == 0) return false;
    --depth;
    return true;
  }

  // Removes from the frame's might-see set the clusters not yet in `row` that no line of the
  // chain can enter. False when no cluster new to the row is left.
  bool cull(Frame& f, const Word* row) const {
    const Plane& passPlane = g_.passages[f.passage].plane;
    bool fresh = false;
    for (uint32_t w = 0; w < g_.words; ++w) {
      for (Word bits = f.might[w] & ~row[w]; bits; bits &= bits - 1) {
        const uint32_t c = w * 64 + uint32_t(std::countr_zero(bits));
        if (unreachable(c, passPlane, f.separators))
          unmark(f.might.data(), c);
        else
          fresh = true;
      }
    }
    return fresh;
  }

  // Whether every portal into `cluster` lies wholly behind the pass or behind one separator
  // (the portals' bounding box first, then each portal's bounding sphere against every plane,
  // then its corners against the planes its sphere straddles).
  bool unreachable(uint32_t cluster, const Plane& passPlane, const std::vector<Plane>& separators) const {
    const Box& box = g_.entryBox[cluster];
    if (boxBehind(box, passPlane, epsilon_)) return true;
    for (const Plane& plane : separators) {
      if (boxBehind(box, plane, epsilon_)) return true;
    }
    const size_t planes = separators.size() + 1;
    const auto planeAt = [&](size_t k) -> const Plane& { return k == 0 ? passPlane : separators[k - 1]; };
    for (const Graph::Entry& e : g_.entries[cluster]) {
      // Per plane: the sphere wholly behind it (the portal is excluded), wholly in front, or
      // straddling it (the corners decide).
      bool excluded = false, straddles = false;
      for (size_t k = 0; k < planes && !excluded; ++k) {
        const double c = planeAt(k).signedDistance(e.centre);
        if (c + e.radius <= -epsilon_) excluded = true;
        if (c - e.radius <= -epsilon_) straddles = true;
      }
      if (excluded) continue;
      if (!straddles) return false;
      const Winding& winding = g_.passages[e.passage].winding;
      for (size_t k = 0; k < planes && !excluded; ++k) {
        const Plane& plane = planeAt(k);
        if (plane.signedDistance(e.centre) - e.radius > -epsilon_) continue;  // wholly in front
        excluded = true;
        for (const Vec3& v : winding) {
          if (plane.signedDistance(v) > -epsilon_) {
            excluded = false;
            break;
          }
        }
      }
      if (!excluded) return false;
    }
    return true;
  }

  const Graph& g_;
  const BitTable& sets_;
  const BitTable& possible_;
  double epsilon_;
  size_t maxDepth_;
};

// Cluster rows from per-passage sets: each cluster sees itself and what its passages reach.
BitTable rowsFromPassages(const Graph& g, const BitTable& sets) {
  BitTable rows;
  rows.resize(g.clusters, g.words);
  for (uint32_t c = 0; c < g.clusters; ++c) {
    Word* row = rows.row(c);
    mark(row, c);
    for (uint32_t pid : g.out[c]) {
      const Word* set = sets.row(pid);
      for (uint32_t w = 0; w < g.words; ++w) row[w] |= set[w];
    }
  }
  return rows;
}

// Clears bit b of row a and bit a of row b wherever the two differ: what a cannot see does not
// see a.
void intersectWithTranspose(BitTable& rows, uint32_t clusters) {
  for (uint32_t a = 0; a < clusters; ++a) {
    for (uint32_t b = a + 1; b < clusters; ++b) {
      if (test(rows.row(a), b) != test(rows.row(b), a)) {
        unmark(rows.row(a), b);
        unmark(rows.row(b), a);
      }
    }
  }
}

// The flow over every passage (see the file comment), `sets` becoming each passage's set.
// `maxDepth`: the chains' depth cap (SIZE_MAX: none). `budget`: the total frames the flow may
// enter (0: no limit); false when it ran out (`sets` then holds a mix and must not be used).
//
// `possible`, per cluster, the clusters it may see at all: a line through a cluster that
// reaches T shows T from that cluster, so a chain entering the cluster keeps only those. At
// first it is what the cluster's own passages might see, made symmetric; once every passage
// out of a cluster is done, its row, and the clusters not in that row drop it from theirs.
// `known`, per cluster, the clusters one of whose finished passages found it.
bool flowSets(const Graph& g, BitTable& sets, double epsilon, size_t maxDepth, uint64_t budget,
              const std::function<void(uint64_t, uint64_t)>& progress, uint64_t& steps) {
  const uint32_t words = g.words;
  BitTable possible = rowsFromPassages(g, sets);
  intersectWithTranspose(possible, g.clusters);
  // The order: clusters by the largest set one of their passages might see, then each
  // cluster's passages by theirs.
  std::vector<uint32_t> mightCount(g.passages.size());
  for (uint32_t id = 0; id < g.passages.size(); ++id) mightCount[id] = count(sets.row(id), words);
  std::vector<uint32_t> largest(g.clusters, 0);
  for (uint32_t c = 0; c < g.clusters; ++c) {
    for (uint32_t q : g.out[c]) largest[c] = std::max(largest[c], mightCount[q]);
  }
  std::vector<uint32_t> order(g.passages.size());
  for (uint32_t id = 0; id < order.size(); ++id) order[id] = id;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
    const uint32_t cx = g.passages[x].from, cy = g.passages[y].from;
    if (largest[cx] != largest[cy]) return largest[cx] < largest[cy];
    if (cx != cy) return cx < cy;
    return mightCount[x] < mightCount[y];
  });

  BitTable known, full;
  known.resize(g.clusters, words);
  full.resize(g.passages.size(), words);
  std::vector<uint32_t> remaining(g.clusters);
  for (uint32_t c = 0; c < g.clusters; ++c) remaining[c] = static_cast<uint32_t>(g.out[c].size());
  const Flow flow(g, sets, possible, epsilon, maxDepth);
  tbb::enumerable_thread_specific<FlowScratch> scratch;
  constexpr size_t kWave = 64;
  std::vector<uint64_t> waveSteps(kWave);
  std::vector<uint8_t> waveStopped(kWave);
  std::vector<Word> row(words);
  // A passage whose walk runs past kDeferAfter frames is stopped and walked again once every
  // other passage is done: by then the clusters around it have their rows, `possible` holds
  // only what they see, and the chains that could find nothing new end at once. (One passage
  // of retrojam1 took 48 of the flow's 52 million frames in its first place in the order; with
  // the deferral the whole flow takes 4.0 million, and q1_mountain's 6.4 instead of 10.4.)
  constexpr uint64_t kDeferAfter = 20000;
  const size_t firstOrder = order.size();
  std::vector<size_t> groups;  // where each cluster's run of the wave starts
  for (size_t begin = 0, end = 0; begin < order.size(); begin = end) {
    end = std::min(begin < firstOrder ? firstOrder : order.size(), begin + kWave);
    const uint64_t cap = begin < firstOrder && maxDepth == SIZE_MAX ? kDeferAfter : 0;
    // The wave's passages by cluster: a cluster's passages run one after the other, each
    // starting with what its finished siblings found.
    groups.clear();
    for (size_t i = begin; i < end; ++i) {
      if (i == begin || g.passages[order[i]].from != g.passages[order[i - 1]].from) groups.push_back(i);
    }
    groups.push_back(end);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, groups.size() - 1, 1), [&](const tbb::blocked_range<size_t>& r) {
      FlowScratch& s = scratch.local();
      for (size_t k = r.begin(); k != r.end(); ++k) {
        s.siblings.assign(words, 0);
        for (size_t i = groups[k]; i < groups[k + 1]; ++i) {
          const uint32_t pid = order[i];
          Word* set = full.row(pid);
          const Word* seen = known.row(g.passages[pid].from);
          const Word* might = sets.row(pid);
          for (uint32_t w = 0; w < words; ++w) set[w] = (seen[w] | s.siblings[w]) & might[w];
          bool stopped = false;
          waveSteps[i - begin] = flow.passageRow(pid, set, s, cap, stopped);
          waveStopped[i - begin] = stopped;
          if (stopped) continue;
          for (uint32_t w = 0; w < words; ++w) s.siblings[w] |= set[w];
        }
      }
    });
    for (size_t i = begin; i < end; ++i) {
      const uint32_t pid = order[i];
      steps += waveSteps[i - begin];
      if (waveStopped[i - begin]) {
        order.push_back(pid);  // walked again after the rest (see kDeferAfter)
        continue;
      }
      std::copy(full.row(pid), full.row(pid) + words, sets.row(pid));
      const uint32_t c = g.passages[pid].from;
      // What the passage found is in c's row, so c is known to each of them.
      forEachBit(full.row(pid), words, [&](uint32_t other) { mark(known.row(other), c); });
      if (--remaining[c] != 0) continue;
      // Cluster c is finished: its row is what it may see (it is known to those it sees already).
      std::fill(row.begin(), row.end(), 0);
      mark(row.data(), c);
      for (uint32_t q : g.out[c]) {
        for (uint32_t w = 0; w < words; ++w) row[w] |= full.row(q)[w];
      }
      Word* mine = possible.row(c);
      for (uint32_t w = 0; w < words; ++w) {
        for (Word gone = mine[w] & ~row[w]; gone; gone &= gone - 1) {
          unmark(possible.row(w * 64 + uint32_t(std::countr_zero(gone))), c);
        }
        mine[w] &= row[w];
      }
    }
    if (progress) progress(std::min(end, firstOrder), firstOrder);
    if (budget && steps > budget) return false;
  }
  return true;
}

}  // namespace

VisInput visInput(const Tree& tree, const PortalGraph& leafPortals, const std::vector<uint8_t>& inside) {
  VisInput input;
  input.clusters = clusterLeaves(tree, inside);
  input.portals = clusterPortals(tree, leafPortals, input.clusters, inside);
  return input;
}

Visibility computeVisibility(const VisInput& input, const VisOptions& options, VisReport* report) {
  Visibility vis;
  if (options.mode == VisMode::None) return vis;
  vis.mode = options.mode;
  vis.leafCount = static_cast<uint32_t>(input.clusters.leafCluster.size());
  vis.clusterCount = input.clusters.count;
  vis.leafCluster = input.clusters.leafCluster;
  const double epsilon = std::max(options.epsilon, 1e-9);

  const Graph g = passageGraph(input.portals, input.clusters.count, epsilon);
  BitTable rows;
  uint64_t steps = 0;
  bool abandoned = false;
  const unsigned threads = options.threads ? options.threads : unsigned(tbb::info::default_concurrency());
  const unsigned allowed =
      static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  tbb::task_arena arena(static_cast<int>(std::clamp(threads, 1u, std::max(1u, allowed))));
  bool floodAbandoned = false;
  uint64_t floodTests = 0;
  arena.execute([&] {
    BitTable sets;
    if (!mightSets(g, epsilon, options.maxFloodTests, sets, floodTests)) {
      floodAbandoned = true;
      for (size_t id = 0; id < g.passages.size(); ++id) {
        for (uint32_t c = 0; c < g.clusters; ++c) mark(sets.row(id), c);
      }
    } else if (options.mode == VisMode::Full) {
      const BitTable might = sets;  // kept to fall back on
      // A first pass with chains cut at depth 4 (cheap, conservative) narrows every passage's
      // set before the exact flow (depth 3 or 5 gives more frames in all on retrojam1).
      constexpr size_t kFirstPassDepth = 4;
      const bool finished = flowSets(g, sets, epsilon, kFirstPassDepth, options.maxFlowSteps, {}, steps) &&
                            flowSets(g, sets, epsilon, SIZE_MAX, options.maxFlowSteps, options.progress, steps);
      if (!finished) {
        abandoned = true;
        sets = might;
      }
    }
    rows = rowsFromPassages(g, sets);
  });

  // Symmetric (a sees b exactly when b sees a), then each row compressed as stored.
  for (uint32_t a = 0; a < g.clusters; ++a) {
    forEachBit(rows.row(a), rows.words, [&](uint32_t b) { mark(rows.row(b), a); });
  }
  std::vector<uint8_t> bytes(vis.rowBytes());
  vis.rowStart.assign(size_t(vis.clusterCount) + 1, 0);
  for (uint32_t c = 0; c < vis.clusterCount; ++c) {
    const Word* row = rows.row(c);
    for (uint32_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t(row[i / 8] >> (8 * (i % 8)));
    vis.rowStart[c] = static_cast<uint32_t>(vis.compressed.size());
    compressRow(bytes, vis.compressed);
  }
  vis.rowStart[vis.clusterCount] = static_cast<uint32_t>(vis.compressed.size());
  if (report) {
    report->insideLeaves = input.clusters.leavesInClusters;
    report->clusters = g.clusters;
    report->portals = static_cast<uint32_t>(g.passages.size() / 2);
    report->flowSteps = steps;
    report->flowAbandoned = abandoned;
    report->floodTests = floodTests;
    report->floodAbandoned = floodAbandoned;
  }
  return vis;
}

}  // namespace gbsp
