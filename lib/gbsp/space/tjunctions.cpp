// T-junction repair (lib/gbsp/space/tjunctions.h).
#include "gbsp/space/tjunctions.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <tuple>
#include <vector>

namespace gbsp {

namespace {

bool lexicographicallyLess(const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); }

// Cell coordinates take 21 bits each.
constexpr int64_t kCellsPerAxis = int64_t(1) << 21;

uint64_t packCell(int64_t x, int64_t y, int64_t z) { return (uint64_t(x) << 42) | (uint64_t(y) << 21) | uint64_t(z); }

uint64_t mix(uint64_t x) {
  x ^= x >> 31;
  x *= 0x7fb5d329728ea185ull;
  x ^= x >> 27;
  x *= 0x81dadef4bc2dd44dull;
  x ^= x >> 33;
  return x;
}

// The drawn vertices' positions, listed per grid cell: each in every cell its box of
// `margin` meets (one cell mostly, at most eight).
class PositionGrid {
 public:
  PositionGrid(const Tree& tree, double cellSize, double margin, const Vec3& lo) : size_(cellSize), lo_(lo) {
    std::vector<Entry> entries;
    entries.reserve(tree.vertices.size() + tree.vertices.size() / 16);
    for (const Fragment& f : tree.fragments) {
      for (uint32_t v = f.firstVertex; v < f.firstVertex + f.vertexCount; ++v) {
        const Vec3& p = tree.vertices[v];
        const std::array<int64_t, 3> a = cellOf(p - Vec3{margin, margin, margin});
        const std::array<int64_t, 3> b = cellOf(p + Vec3{margin, margin, margin});
        for (int64_t x = a[0]; x <= b[0]; ++x)
          for (int64_t y = a[1]; y <= b[1]; ++y)
            for (int64_t z = a[2]; z <= b[2]; ++z) entries.push_back({packCell(x, y, z), v});
      }
    }
    // A total order (cell, then vertex index): the sorted list does not depend on the sort's
    // schedule.
    tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      return a.cell != b.cell ? a.cell < b.cell : a.vertex < b.vertex;
    });
    size_t cells = 0;
    for (size_t i = 0; i < entries.size(); ++i) cells += i == 0 || entries[i].cell != entries[i - 1].cell;
    size_t capacity = 16;
    while (capacity < 2 * cells) capacity *= 2;
    slots_.assign(capacity, Slot{});
    positions_.reserve(entries.size() / 4);
    std::vector<Vec3> cell;
    for (size_t i = 0; i < entries.size();) {
      size_t end = i + 1;
      while (end < entries.size() && entries[end].cell == entries[i].cell) ++end;
      // The cell's distinct positions, in lexicographic order.
      cell.clear();
      for (size_t k = i; k < end; ++k) cell.push_back(tree.vertices[entries[k].vertex]);
      std::sort(cell.begin(), cell.end(), lexicographicallyLess);
      cell.erase(std::unique(cell.begin(), cell.end()), cell.end());
      size_t s = mix(entries[i].cell) & (capacity - 1);
      while (slots_[s].cell != kEmpty) s = (s + 1) & (capacity - 1);
      slots_[s] = Slot{entries[i].cell, uint32_t(positions_.size()), uint32_t(positions_.size() + cell.size())};
      positions_.insert(positions_.end(), cell.begin(), cell.end());
      i = end;
    }
  }

  std::array<int64_t, 3> cellOf(const Vec3& p) const {
    std::array<int64_t, 3> c{};
    for (int axis = 0; axis < 3; ++axis) c[axis] = clampCell(std::floor((p[axis] - lo_[axis]) / size_));
    return c;
  }

  // The positions listed in cell c.
  std::span<const Vec3> at(const std::array<int64_t, 3>& c) const {
    const uint64_t key = packCell(c[0], c[1], c[2]);
    for (size_t s = mix(key) & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      if (slots_[s].cell == key)
        return std::span<const Vec3>(positions_).subspan(slots_[s].begin, slots_[s].end - slots_[s].begin);
      if (slots_[s].cell == kEmpty) return {};
    }
  }

  // For every listed position with a lexicographically smaller one within `distance` (at most
  // the margin: such a neighbour is listed in the position's own cell), the pair (position,
  // the smallest such one); sorted by position.
  std::vector<std::pair<Vec3, Vec3>> closePairs(double distance) const {
    std::vector<std::pair<Vec3, Vec3>> pairs;
    for (const Slot& slot : slots_) {
      if (slot.cell == kEmpty) continue;
      const std::array<int64_t, 3> here{int64_t(slot.cell >> 42), int64_t((slot.cell >> 21) & (kCellsPerAxis - 1)),
                                        int64_t(slot.cell & (kCellsPerAxis - 1))};
      const std::span<const Vec3> cell = std::span<const Vec3>(positions_).subspan(slot.begin, slot.end - slot.begin);
      for (size_t k = 0; k < cell.size(); ++k) {
        const Vec3& p = cell[k];
        if (cellOf(p) != here) continue;  // a margin copy: its own cell looks at it
        // The cell is in lexicographic order: the candidates are the earlier positions whose x
        // is within `distance`, the first one close enough being the smallest.
        size_t q = std::lower_bound(cell.begin(), cell.begin() + static_cast<std::ptrdiff_t>(k), p.x - distance,
                                    [](const Vec3& a, double x) { return a.x < x; }) -
                   cell.begin();
        for (; q < k; ++q) {
          const Vec3 d = cell[q] - p;
          if (dot(d, d) <= distance * distance) {
            pairs.emplace_back(p, cell[q]);
            break;
          }
        }
      }
    }
    std::sort(pairs.begin(), pairs.end(),
              [](const auto& a, const auto& b) { return lexicographicallyLess(a.first, b.first); });
    return pairs;
  }

  // Lists `to(p)` in place of every listed position p.
  template <class Map>
  void replace(Map&& to) {
    for (Vec3& p : positions_) p = to(p);
  }

  // Calls visit(cell) for every cell of a walk from a's cell to b's along the segment (3D DDA):
  // each step moves one axis one cell towards b's cell, the axis whose next boundary the
  // segment meets first, so the walk ends in b's cell after exactly the cells' Manhattan
  // distance steps whatever the rounding.
  template <class Visit>
  void walk(const Vec3& a, const Vec3& b, Visit&& visit) const {
    std::array<int64_t, 3> cell = cellOf(a);
    const std::array<int64_t, 3> last = cellOf(b);
    std::array<double, 3> next{}, delta{};
    std::array<int64_t, 3> step{};
    for (int axis = 0; axis < 3; ++axis) {
      const double ga = (a[axis] - lo_[axis]) / size_, gb = (b[axis] - lo_[axis]) / size_;
      const double d = gb - ga;
      step[axis] = last[axis] > cell[axis] ? 1 : (last[axis] < cell[axis] ? -1 : 0);
      if (step[axis] == 0 || d == 0.0) {
        next[axis] = delta[axis] = 0.0;
        continue;
      }
      const double boundary = double(step[axis] > 0 ? cell[axis] + 1 : cell[axis]);
      next[axis] = (boundary - ga) / d;
      delta[axis] = 1.0 / std::abs(d);
    }
    visit(cell);
    while (cell != last) {
      int best = -1;
      for (int axis = 0; axis < 3; ++axis) {
        if (cell[axis] == last[axis]) continue;
        if (best < 0 || next[axis] < next[best]) best = axis;
      }
      cell[best] += step[best];
      next[best] += delta[best];
      visit(cell);
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t(0);
  struct Entry {
    uint64_t cell;
    uint32_t vertex;  // into Tree::vertices
  };
  struct Slot {
    uint64_t cell = kEmpty;
    uint32_t begin = 0, end = 0;
  };
  static int64_t clampCell(double v) {
    if (!(v > 0.0)) return 0;
    if (v >= double(kCellsPerAxis - 1)) return kCellsPerAxis - 1;
    return int64_t(v);
  }
  double size_;
  Vec3 lo_;
  std::vector<Vec3> positions_;
  std::vector<Slot> slots_;
};

// Positions welded to another: a hash table from a position (its bits) to the one it becomes.
class WeldMap {
 public:
  explicit WeldMap(const std::vector<std::pair<Vec3, Vec3>>& pairs) {
    size_t capacity = 16;
    while (capacity < 2 * pairs.size()) capacity *= 2;
    slots_.assign(capacity, Slot{});
    for (const auto& [from, to] : pairs) {
      size_t s = hash(from) & (capacity - 1);
      while (slots_[s].used) s = (s + 1) & (capacity - 1);
      slots_[s] = Slot{from, to, true};
    }
    // A position welded to one that is welded in turn goes straight to the end of the chain
    // (each step is to a smaller position, so chains end).
    for (Slot& slot : slots_) {
      if (!slot.used) continue;
      for (const Vec3* next = find(slot.to); next; next = find(slot.to)) slot.to = *next;
    }
    empty_ = pairs.empty();
  }
  bool empty() const { return empty_; }
  // The position p becomes, or null when it stays.
  const Vec3* find(const Vec3& p) const {
    for (size_t s = hash(p) & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      if (!slots_[s].used) return nullptr;
      if (slots_[s].from == p) return &slots_[s].to;
    }
  }

 private:
  struct Slot {
    Vec3 from, to;
    bool used = false;
  };
  static uint64_t hash(const Vec3& p) {
    const double coordinates[3] = {p.x + 0.0, p.y + 0.0, p.z + 0.0};  // −0 as 0: they compare equal
    uint64_t bits[3];
    std::memcpy(bits, coordinates, sizeof bits);
    return mix(bits[0] ^ mix(bits[1] ^ mix(bits[2])));
  }
  std::vector<Slot> slots_;
  bool empty_ = true;
};

struct Candidate {
  uint32_t edge = 0;
  double t = 0.0;      // along the edge from its first corner
  double dist2 = 0.0;  // squared distance from the edge's line
  Vec3 position;
};

// The side a node lies on of each ancestor: parent and which child, per node.
struct Ancestry {
  std::vector<uint32_t> parent;
  std::vector<uint8_t> front;  // the node is its parent's front child

  // Whether a vertex at p of a fragment at `node` is where the oracle wants it, with room to
  // spare: within `limit` of the node's plane, and not more than `limit` on the wrong side of
  // any ancestor's plane. The oracle allows epsilon, exactly; a limit below it by a thousandth
  // of it or more leaves room for the rounding of these float distances.
  bool holds(const Tree& tree, uint32_t node, const Vec3& p, double limit) const {
    if (!(std::abs(tree.planes[tree.nodes[node].plane].signedDistance(p)) <= limit)) return false;
    for (uint32_t x = node; parent[x] != kNoNode; x = parent[x]) {
      const double s = tree.planes[tree.nodes[parent[x]].plane].signedDistance(p);
      if (front[x] ? !(s >= -limit) : !(s <= limit)) return false;
    }
    return true;
  }
  explicit Ancestry(const Tree& tree) : parent(tree.nodes.size(), kNoNode), front(tree.nodes.size(), 0) {
    for (uint32_t n = 0; n < tree.nodes.size(); ++n) {
      const Node& node = tree.nodes[n];
      if (!isLeaf(node.back) && node.back < tree.nodes.size()) parent[node.back] = n;
      if (!isLeaf(node.front) && node.front < tree.nodes.size()) {
        parent[node.front] = n;
        front[node.front] = 1;
      }
    }
  }
};

// A position to insert into edge `edge` (from vertex `edge` to the next) of a fragment.
struct Insert {
  uint32_t edge = 0;
  Vec3 position;
};

class Repairer {
 public:
  Repairer(const Tree& tree, const PositionGrid& grid, const Ancestry& ancestry)
      : tree_(tree), grid_(grid), ancestry_(ancestry), tolerance_(tree.epsilon) {}

  // Appends to `out` the positions to insert into the fragment's edges, by edge and then along
  // each edge; returns how many. `rejected` counts the candidates left out.
  uint32_t find(const Fragment& fragment, uint64_t& rejected, std::vector<Insert>& out) {
    const std::span<const Vec3> polygon = tree_.positions(fragment);
    const size_t n = polygon.size();
    candidates_.clear();
    for (uint32_t e = 0; e < n; ++e) findOnEdge(e, polygon[e], polygon[(e + 1) % n]);
    if (candidates_.empty()) return 0;
    // One entry per position: the nearest edge's (then the first edge's).
    std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
      if (a.position != b.position) return lexicographicallyLess(a.position, b.position);
      return a.dist2 != b.dist2 ? a.dist2 < b.dist2 : a.edge < b.edge;
    });
    candidates_.erase(std::unique(candidates_.begin(), candidates_.end(),
                                  [](const Candidate& a, const Candidate& b) { return a.position == b.position; }),
                      candidates_.end());
    std::erase_if(candidates_, [&](const Candidate& c) {
      for (const Vec3& v : polygon) {
        if (v == c.position) return true;
      }
      if (!ancestry_.holds(tree_, fragment.node, c.position, 0.5 * tolerance_)) {
        ++rejected;
        return true;
      }
      return false;
    });
    std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
      if (a.edge != b.edge) return a.edge < b.edge;
      if (a.t != b.t) return a.t < b.t;
      return lexicographicallyLess(a.position, b.position);
    });
    // The fragment's corners stay its corners: every inserted position is a point of an edge by
    // the corners rule (polygonCorners, which the oracle applies too), and no corner becomes
    // one. Mostly all the candidates pass together; otherwise each is tried in order and kept
    // when the corners are still the same.
    corners(polygon, {}, base_);
    if (!cornersAre(polygon, candidates_, base_)) {
      chosen_.clear();
      for (const Candidate& c : candidates_) {
        chosen_.push_back(c);
        if (!cornersAre(polygon, chosen_, base_)) {
          chosen_.pop_back();
          ++rejected;
        }
      }
      candidates_.swap(chosen_);
    }
    for (const Candidate& c : candidates_) out.push_back({c.edge, c.position});
    return static_cast<uint32_t>(candidates_.size());
  }

 private:
  void findOnEdge(uint32_t edge, const Vec3& a, const Vec3& b) {
    const Vec3 d = b - a;
    const double length2 = dot(d, d);
    if (!(length2 > 0.0)) return;
    const double length = std::sqrt(length2);
    const double tol = tolerance_, tol2 = tol * tol;
    const Vec3 lo{std::min(a.x, b.x) - tol, std::min(a.y, b.y) - tol, std::min(a.z, b.z) - tol};
    const Vec3 hi{std::max(a.x, b.x) + tol, std::max(a.y, b.y) + tol, std::max(a.z, b.z) + tol};
    grid_.walk(a, b, [&](const std::array<int64_t, 3>& cell) {
      for (const Vec3& p : grid_.at(cell)) {
        if (p.x < lo.x || p.x > hi.x || p.y < lo.y || p.y > hi.y || p.z < lo.z || p.z > hi.z) continue;
        if (p == a || p == b) continue;
        const Vec3 w = p - a;
        const double along = dot(w, d) / length;  // distance along the edge from a
        if (!(along > 0.0) || !(along < length)) continue;
        const double t = along / length;
        const Vec3 off = w - d * t;
        const double dist2 = dot(off, off);
        if (!(dist2 <= tol2)) continue;
        candidates_.push_back({edge, t, dist2, p});
      }
    });
  }

  // The corners' positions of the polygon with `inserts` (by edge, in order) put into its edges.
  void corners(std::span<const Vec3> polygon, std::span<const Candidate> inserts, std::vector<Vec3>& out) {
    trial_.clear();
    size_t c = 0;
    for (uint32_t e = 0; e < polygon.size(); ++e) {
      trial_.push_back(polygon[e]);
      for (; c < inserts.size() && inserts[c].edge == e; ++c) trial_.push_back(inserts[c].position);
    }
    out.clear();
    for (uint32_t k : polygonCorners(trial_, tolerance_)) out.push_back(trial_[k]);
  }
  bool cornersAre(std::span<const Vec3> polygon, std::span<const Candidate> inserts, const std::vector<Vec3>& base) {
    corners(polygon, inserts, scratch_);
    return scratch_ == base;
  }

  const Tree& tree_;
  const PositionGrid& grid_;
  const Ancestry& ancestry_;
  double tolerance_;
  std::vector<Candidate> candidates_, chosen_;
  std::vector<Vec3> trial_, base_, scratch_;
};

// The vertex at `position` on edge a → b: its attributes interpolated from the
// lexicographically smaller endpoint, at the position's parameter.
Vertex onEdge(const Vertex& a, const Vertex& b, const Vec3& position) {
  const bool swap = lexicographicallyLess(b.position, a.position);
  const Vertex& from = swap ? b : a;
  const Vertex& to = swap ? a : b;
  const Vec3 d = to.position - from.position;
  const double t = std::clamp(dot(position - from.position, d) / dot(d, d), 0.0, 1.0);
  return Vertex{position, lerp(from.normal, to.normal, t), lerp(from.uv, to.uv, t)};
}

// Writes `polygon` with its inserts (by edge, in order along each) to `out`.
void writeRepaired(std::span<const Vertex> polygon, std::span<const Insert> inserts, Vertex* out) {
  size_t c = 0;
  for (uint32_t e = 0; e < polygon.size(); ++e) {
    const Vertex& a = polygon[e];
    const Vertex& b = polygon[(e + 1) % polygon.size()];
    *out++ = a;
    for (; c < inserts.size() && inserts[c].edge == e; ++c) *out++ = onEdge(a, b, inserts[c].position);
  }
}

// Fragments are looked at in blocks of this many, each block's inserts in its own list.
constexpr uint32_t kBlock = 1024;

// Positions this share of epsilon apart are one point (welded).
constexpr double kWeldShare = 1e-3;

}  // namespace

namespace {

// Where the position grid lies: its corner and cell size, over the drawn vertices' box (cells
// the mean edge length, at least 4 epsilon, and few enough to number in 21 bits per axis).
struct GridFrame {
  bool usable = false;  // some drawn edge, all positions finite
  Vec3 origin;
  double cellSize = 0.0;
};

GridFrame gridFrame(const Tree& tree) {
  GridFrame frame;
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  double edgeLength = 0.0;
  uint64_t edges = 0;
  for (const Fragment& f : tree.fragments) {
    for (uint32_t k = 0; k < f.vertexCount; ++k) {
      const Vec3& p = tree.vertices[f.firstVertex + k];
      const Vec3& q = tree.vertices[f.firstVertex + (k + 1) % f.vertexCount];
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      edgeLength += length(q - p);
      ++edges;
    }
  }
  if (!(edges > 0) || !isFinite(lo) || !isFinite(hi)) return frame;
  const double epsilon = tree.epsilon;
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, epsilon});
  frame.usable = true;
  frame.cellSize = std::max({edgeLength / double(edges), 4.0 * epsilon, 4.0 * extent / double(kCellsPerAxis)});
  frame.origin = lo - Vec3{4.0 * epsilon, 4.0 * epsilon, 4.0 * epsilon};
  return frame;
}

// What the search finds, per block of kBlock fragments: the positions to insert into each
// fragment's edges (insertCount of them from insertFirst in its block's list), and the counts.
struct FoundInserts {
  std::vector<uint32_t> insertCount, insertFirst;  // per fragment
  std::vector<std::vector<Insert>> blockInserts;
  std::vector<uint64_t> blockRejected;
  std::vector<uint32_t> welded, weldsRefused;
  std::span<const Insert> of(uint32_t f) const {
    return std::span<const Insert>(blockInserts[f / kBlock]).subspan(insertFirst[f], insertCount[f]);
  }
};

// Welds the drawn positions within a thousandth of epsilon of a smaller one into it, then finds
// every fragment's inserts, on `threads` threads (0: all cores).
FoundInserts weldAndFind(Tree& tree, const GridFrame& frame, uint32_t threads) {
  const double epsilon = tree.epsilon;
  const double cellSize = frame.cellSize;
  const Vec3 origin = frame.origin;
  const unsigned wanted = threads ? threads : unsigned(tbb::info::default_concurrency());
  const unsigned allowed =
      static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  tbb::task_arena arena(static_cast<int>(std::clamp(wanted, 1u, std::max(1u, allowed))));

  const uint32_t fragmentCount = static_cast<uint32_t>(tree.fragments.size());
  const uint32_t blockCount = (fragmentCount + kBlock - 1) / kBlock;
  FoundInserts found;
  found.insertCount.assign(fragmentCount, 0);
  found.insertFirst.assign(fragmentCount, 0);
  found.blockInserts.resize(blockCount);
  found.blockRejected.assign(blockCount, 0);
  found.welded.assign(blockCount, 0);
  found.weldsRefused.assign(blockCount, 0);
  std::vector<uint32_t>& insertCount = found.insertCount;
  std::vector<uint32_t>& insertFirst = found.insertFirst;
  std::vector<std::vector<Insert>>& blockInserts = found.blockInserts;
  std::vector<uint64_t>& blockRejected = found.blockRejected;
  std::vector<uint32_t>& welded = found.welded;
  std::vector<uint32_t>& weldsRefused = found.weldsRefused;
  arena.execute([&] {
    PositionGrid grid(tree, cellSize, 2.0 * epsilon, origin);
    const Ancestry ancestry(tree);
    // Welding: drawn positions within a thousandth of epsilon of a smaller one become it.
    const WeldMap welds(grid.closePairs(kWeldShare * epsilon));
    if (!welds.empty()) {
      tbb::parallel_for(tbb::blocked_range<uint32_t>(0, blockCount, 1), [&](const tbb::blocked_range<uint32_t>& range) {
        std::vector<Vec3> moved;
        for (uint32_t block = range.begin(); block != range.end(); ++block) {
          for (uint32_t f = block * kBlock; f < std::min(fragmentCount, (block + 1) * kBlock); ++f) {
            const Fragment& fragment = tree.fragments[f];
            const std::span<Vec3> polygon =
                std::span<Vec3>(tree.vertices).subspan(fragment.firstVertex, fragment.vertexCount);
            moved.clear();
            uint32_t count = 0;
            bool refused = false;
            for (const Vec3& position : polygon) {
              const Vec3* to = welds.find(position);
              moved.push_back(to ? *to : position);
              if (!to) continue;
              ++count;
              refused = refused || !ancestry.holds(tree, fragment.node, *to, (1.0 - kWeldShare) * epsilon);
            }
            if (count == 0) continue;
            // Two corners welded into one would leave an edge without length: such a
            // fragment, or one a moved corner would take off its planes, keeps its positions.
            for (size_t k = 0; k < moved.size() && !refused; ++k) refused = moved[k] == moved[(k + 1) % moved.size()];
            if (refused) {
              weldsRefused[block] += count;
              continue;
            }
            for (size_t k = 0; k < moved.size(); ++k) polygon[k] = moved[k];
            welded[block] += count;
          }
        }
      });
      grid.replace([&](const Vec3& p) {
        const Vec3* to = welds.find(p);
        return to ? *to : p;
      });
    }
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, blockCount, 1), [&](const tbb::blocked_range<uint32_t>& range) {
      Repairer repairer(tree, grid, ancestry);
      for (uint32_t block = range.begin(); block != range.end(); ++block) {
        std::vector<Insert>& inserts = blockInserts[block];
        for (uint32_t f = block * kBlock; f < std::min(fragmentCount, (block + 1) * kBlock); ++f) {
          insertFirst[f] = static_cast<uint32_t>(inserts.size());
          insertCount[f] = repairer.find(tree.fragments[f], blockRejected[block], inserts);
        }
      }
    });
  });
  return found;
}

// Writes the repaired fragments' longer vertex lists (every fragment's range, drawn and hidden,
// in the order of the old table), in place when the table has room, else into a new table.
// Returns false, changing nothing, when the new table would need more than 32-bit numbers.
bool rewriteVertexTable(Tree& tree, const FoundInserts& found, uint64_t verticesAdded) {
  const uint32_t fragmentCount = static_cast<uint32_t>(tree.fragments.size());
  const std::vector<uint32_t>& insertCount = found.insertCount;
  auto insertsOf = [&](uint32_t f) { return found.of(f); };
  // The new vertex table: every fragment's range, drawn and hidden, in the order of the old
  // table, the repaired fragments' lists longer.
  struct Range {
    uint32_t first;  // in the old table
    uint32_t count;
    uint32_t drawn;  // a drawn fragment's index, or kNoNode for a hidden one
    uint32_t hidden;
  };
  std::vector<Range> ranges;
  ranges.reserve(tree.fragments.size() + tree.hiddenFragments.size());
  for (uint32_t f = 0; f < fragmentCount; ++f)
    ranges.push_back({tree.fragments[f].firstVertex, tree.fragments[f].vertexCount, f, kNoNode});
  for (uint32_t h = 0; h < tree.hiddenFragments.size(); ++h) {
    const Fragment& fragment = tree.hiddenFragments[h].fragment;
    ranges.push_back({fragment.firstVertex, fragment.vertexCount, kNoNode, h});
  }
  auto byFirst = [](const Range& a, const Range& b) { return a.first < b.first; };
  if (!std::is_sorted(ranges.begin(), ranges.end(), byFirst)) std::stable_sort(ranges.begin(), ranges.end(), byFirst);
  auto fragmentOf = [&](const Range& r) -> Fragment& {
    return r.drawn != kNoNode ? tree.fragments[r.drawn] : tree.hiddenFragments[r.hidden].fragment;
  };
  auto added = [&](const Range& r) { return r.drawn != kNoNode ? insertCount[r.drawn] : 0u; };

  // When the old table is the ranges end to end (the build and the fill write it so) and has
  // room for the new vertices, it grows in place: each range moves towards the end by the
  // vertices added before it, the last range first. Otherwise a new table is written.
  uint64_t expected = 0;
  bool contiguous = true;
  for (const Range& r : ranges) {
    contiguous = contiguous && r.first == expected;
    expected += r.count;
  }
  contiguous = contiguous && expected == tree.vertices.size();
  const uint64_t newSize = expected + verticesAdded;
  if (newSize > std::numeric_limits<uint32_t>::max()) return false;  // vertices are numbered in 32 bits
  std::vector<Vec3>& positions = tree.vertices;
  std::vector<VertexAttributes>& attributes = tree.vertexAttributes;
  const bool withAttributes = !attributes.empty();
  std::vector<Vertex> polygon, repaired;
  // The repaired list of range r, from the old tables (read before anything is written over them).
  auto repair = [&](const Range& r) {
    polygon.clear();
    for (uint32_t k = 0; k < r.count; ++k) polygon.push_back(tree.vertex(r.first + k));
    repaired.resize(r.count + added(r));
    writeRepaired(polygon, insertsOf(r.drawn), repaired.data());
  };
  if (contiguous && positions.capacity() >= newSize && (!withAttributes || attributes.capacity() >= newSize)) {
    positions.resize(newSize);
    if (withAttributes) attributes.resize(newSize);
    uint64_t end = newSize;
    for (size_t i = ranges.size(); i-- > 0;) {
      const Range& r = ranges[i];
      const uint32_t grown = r.count + added(r);
      const uint64_t first = end - grown;
      if (added(r) == 0) {
        std::copy_backward(positions.begin() + r.first, positions.begin() + r.first + r.count, positions.begin() + end);
        if (withAttributes) {
          std::copy_backward(attributes.begin() + r.first, attributes.begin() + r.first + r.count,
                             attributes.begin() + end);
        }
      } else {
        repair(r);
        for (uint32_t k = 0; k < grown; ++k) {
          positions[first + k] = repaired[k].position;
          if (withAttributes) attributes[first + k] = {repaired[k].normal, repaired[k].uv};
        }
      }
      Fragment& fragment = fragmentOf(r);
      fragment.firstVertex = static_cast<uint32_t>(first);
      fragment.vertexCount = grown;
      end = first;
    }
  } else {
    std::vector<Vec3> newPositions;
    newPositions.reserve(newSize);
    std::vector<VertexAttributes> newAttributes;
    if (withAttributes) newAttributes.reserve(newSize);
    for (const Range& r : ranges) {
      Fragment& fragment = fragmentOf(r);
      fragment.firstVertex = static_cast<uint32_t>(newPositions.size());
      if (added(r) == 0) {
        newPositions.insert(newPositions.end(), positions.begin() + r.first, positions.begin() + r.first + r.count);
        if (withAttributes) {
          newAttributes.insert(newAttributes.end(), attributes.begin() + r.first,
                               attributes.begin() + r.first + r.count);
        }
      } else {
        repair(r);
        for (const Vertex& v : repaired) {
          newPositions.push_back(v.position);
          if (withAttributes) newAttributes.push_back({v.normal, v.uv});
        }
      }
      fragment.vertexCount = static_cast<uint32_t>(newPositions.size()) - fragment.firstVertex;
    }
    positions = std::move(newPositions);
    attributes = std::move(newAttributes);
  }
  return true;
}

}  // namespace

TJunctionReport repairTJunctions(Tree& tree, uint32_t threads) {
  TJunctionReport report;
  report.fragments = static_cast<uint32_t>(tree.fragments.size());
  if (tree.fragments.empty() || tree.nodes.empty() || !(tree.epsilon > 0.0)) return report;
  const GridFrame frame = gridFrame(tree);
  if (!frame.usable) return report;
  const FoundInserts found = weldAndFind(tree, frame, threads);
  const uint32_t fragmentCount = static_cast<uint32_t>(tree.fragments.size());
  for (uint32_t block = 0; block < found.blockInserts.size(); ++block) {
    report.verticesWelded += found.welded[block];
    report.weldsRefused += found.weldsRefused[block];
    report.candidatesRejected += found.blockRejected[block];
    report.verticesAdded += found.blockInserts[block].size();
  }
  for (uint32_t f = 0; f < fragmentCount; ++f) report.fragmentsTouched += found.insertCount[f] > 0;
  if (report.verticesAdded == 0) return report;
  if (!rewriteVertexTable(tree, found, report.verticesAdded)) {  // left as it is
    report.fragmentsTouched = 0;
    report.verticesAdded = 0;
  }
  return report;
}

}  // namespace gbsp
