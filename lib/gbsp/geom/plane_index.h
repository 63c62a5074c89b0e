// An index of boxes (the bounds of a cell's faces, of a cell's portals, of a brush's vertices)
// that finds those reaching beyond a plane without looking at the others, so that cutting a
// cell of N faces by a plane that meets a few of them costs about log N, not N. Carrying one
// cell down a chain of N nodes (a convex brush of N faces builds one) then costs N log N in
// all instead of N² (docs/exit-codes.md, "Growth").
//
// Items are ids with boxes, added one at a time. An item leaves when the caller says it no
// longer counts (the `live` predicate of insert and query): dead items are dropped when their
// part of the index is rebuilt, which happens once the queries have met about as many dead
// items as it holds, so the work for dead items is bounded by the work already done.
//
// The index is a few static bounding-volume hierarchies of sizes growing by powers of two (the
// logarithmic method): an insertion merges the small ones, amortized O(log² n); a query visits
// each hierarchy's nodes whose box reaches beyond the plane. Deterministic: the same calls give
// the same answers in the same order.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/geom/plane.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

class PlaneQueryIndex {
 public:
  struct Item {
    Vec3 min, max;
    uint32_t id = 0;
  };

  bool empty() const { return count_ == 0; }
  // Items held, dead ones not yet dropped included.
  size_t size() const { return count_; }

  // Replaces the contents by `items`, in one hierarchy (the fastest to query: for a set that
  // does not change).
  void assign(std::vector<Item> items);

  // Adds an item whose box is [min, max]. `live(id)` is asked about items already held when
  // the insertion rebuilds part of the index (dead ones are dropped then).
  template <typename Live>
  void insert(uint32_t id, const Vec3& min, const Vec3& max, Live&& live) {
    buffer_.push_back(Item{min, max, id});
    ++count_;
    if (buffer_.size() >= kBuffer) merge(live);
  }

  // Calls visit(id) for every live item whose box may reach above `threshold` on the plane's
  // front (n·x − d > threshold at some point of the box; a box within rounding of it counts),
  // each once, in the order of the index. Items found dead are counted, and a hierarchy that
  // has met as many dead items as it holds is rebuilt from its live ones.
  template <typename Live, typename Visit>
  void query(const Plane& plane, double threshold, Live&& live, Visit&& visit) {
    for (const Item& item : buffer_) {
      if (reaches(plane, threshold, item.min, item.max) && live(item.id)) visit(item.id);
    }
    for (Level& level : levels_) {
      if (level.items.empty()) continue;
      stack_.clear();
      stack_.push_back(0);
      while (!stack_.empty()) {
        const Node& node = level.nodes[stack_.back()];
        stack_.pop_back();
        if (!reaches(plane, threshold, node.min, node.max)) continue;
        if (node.count > 0) {
          for (uint32_t k = node.first; k < node.first + node.count; ++k) {
            const Item& item = level.items[k];
            if (!reaches(plane, threshold, item.min, item.max)) continue;
            if (live(item.id))
              visit(item.id);
            else
              ++level.deadSeen;
          }
        } else {
          stack_.push_back(node.right);
          stack_.push_back(node.left);
        }
      }
      if (level.deadSeen > level.items.size()) rebuild(level, live);
    }
  }

  // Whether some live item whose box may reach above `threshold` passes `accept(id)`: the
  // query above stopping at the first one that does.
  template <typename Live, typename Accept>
  bool any(const Plane& plane, double threshold, Live&& live, Accept&& accept) const {
    for (const Item& item : buffer_) {
      if (reaches(plane, threshold, item.min, item.max) && live(item.id) && accept(item.id)) return true;
    }
    std::vector<uint32_t> stack;
    for (const Level& level : levels_) {
      if (level.items.empty()) continue;
      stack.assign(1, 0);
      while (!stack.empty()) {
        const Node& node = level.nodes[stack.back()];
        stack.pop_back();
        if (!reaches(plane, threshold, node.min, node.max)) continue;
        if (node.count > 0) {
          for (uint32_t k = node.first; k < node.first + node.count; ++k) {
            const Item& item = level.items[k];
            if (reaches(plane, threshold, item.min, item.max) && live(item.id) && accept(item.id)) return true;
          }
        } else {
          stack.push_back(node.right);
          stack.push_back(node.left);
        }
      }
    }
    return false;
  }

  // The largest value(id) over the items, for `value` no larger than n·x anywhere in the
  // item's box (the item's own point's n·x, for an index of points): the hierarchies are
  // searched best bound first and a part whose box cannot beat the best so far is skipped.
  // `atLeast`: a value some item is known to reach (it prunes from the start); the result is
  // -HUGE_VAL for an empty index. Dead items are not told apart: use it on an index without.
  template <typename Value>
  double maximum(const Vec3& n, Value&& value, double atLeast = -HUGE_VAL) const {
    double best = atLeast;
    auto bound = [&](const Vec3& min, const Vec3& max) {
      const Vec3 c = (min + max) * 0.5, h = (max - min) * 0.5;
      const double spread = std::fabs(n.x) * h.x + std::fabs(n.y) * h.y + std::fabs(n.z) * h.z;
      const double scale = std::fabs(n.x) * (std::fabs(c.x) + h.x) + std::fabs(n.y) * (std::fabs(c.y) + h.y) +
                           std::fabs(n.z) * (std::fabs(c.z) + h.z);
      return dot(n, c) + spread + 1e-12 * scale;
    };
    for (const Item& item : buffer_) best = std::max(best, double(value(item.id)));
    std::vector<uint32_t> stack;
    for (const Level& level : levels_) {
      if (level.items.empty()) continue;
      stack.assign(1, 0);
      while (!stack.empty()) {
        const Node& node = level.nodes[stack.back()];
        stack.pop_back();
        if (bound(node.min, node.max) < best) continue;
        if (node.count > 0) {
          for (uint32_t k = node.first; k < node.first + node.count; ++k)
            best = std::max(best, double(value(level.items[k].id)));
        } else {
          const Node& l = level.nodes[node.left];
          const Node& r = level.nodes[node.right];
          const bool leftFirst = bound(l.min, l.max) >= bound(r.min, r.max);
          stack.push_back(leftFirst ? node.right : node.left);
          stack.push_back(leftFirst ? node.left : node.right);
        }
      }
    }
    return best;
  }

  // Calls visit(id) for every live item, in the order of the index.
  template <typename Live, typename Visit>
  void forEach(Live&& live, Visit&& visit) const {
    for (const Item& item : buffer_) {
      if (live(item.id)) visit(item.id);
    }
    for (const Level& level : levels_) {
      for (const Item& item : level.items) {
        if (live(item.id)) visit(item.id);
      }
    }
  }

  // A box holding every live item's box (and perhaps dead ones'); false when the index is empty.
  bool bounds(Vec3& min, Vec3& max) const;

  // Whether some point of the box [min, max] may lie above `threshold` on the plane's front:
  // false only when every point is below it by more than the rounding of the computation.
  static bool reaches(const Plane& plane, double threshold, const Vec3& min, const Vec3& max) {
    const Vec3 c = (min + max) * 0.5, h = (max - min) * 0.5;
    const Vec3& n = plane.normal;
    const double spread = std::fabs(n.x) * h.x + std::fabs(n.y) * h.y + std::fabs(n.z) * h.z;
    const double top = dot(n, c) + spread - plane.distance;
    const double scale = std::fabs(n.x) * (std::fabs(c.x) + h.x) + std::fabs(n.y) * (std::fabs(c.y) + h.y) +
                         std::fabs(n.z) * (std::fabs(c.z) + h.z) + std::fabs(plane.distance);
    return top + 1e-12 * scale >= threshold;
  }

 private:
  struct Node {
    Vec3 min, max;
    uint32_t first = 0, count = 0;  // a leaf's items (count > 0)
    uint32_t left = 0, right = 0;   // an inner node's children
  };
  struct Level {
    std::vector<Item> items;
    std::vector<Node> nodes;
    size_t deadSeen = 0;
  };
  static constexpr size_t kBuffer = 16;
  static constexpr uint32_t kLeafItems = 4;

  // The buffer and the smaller hierarchies become one (a binary counter: hierarchy k holds at
  // most kBuffer·2^k items), their dead items dropped.
  template <typename Live>
  void merge(Live&& live) {
    std::vector<Item> carry;
    auto take = [&](const std::vector<Item>& items) {
      for (const Item& item : items) {
        if (live(item.id))
          carry.push_back(item);
        else
          --count_;
      }
    };
    take(buffer_);
    buffer_.clear();
    size_t k = 0;
    for (;; ++k) {
      if (k == levels_.size()) levels_.emplace_back();
      Level& level = levels_[k];
      if (level.items.empty() && carry.size() <= (kBuffer << k)) break;
      take(level.items);
      level.items.clear();
      level.nodes.clear();
      level.deadSeen = 0;
    }
    build(levels_[k], std::move(carry));
  }

  template <typename Live>
  void rebuild(Level& level, Live&& live) {
    std::vector<Item> alive;
    for (const Item& item : level.items) {
      if (live(item.id)) alive.push_back(item);
    }
    count_ -= level.items.size() - alive.size();
    build(level, std::move(alive));
  }

  void build(Level& level, std::vector<Item> items);

  std::vector<Item> buffer_;
  std::vector<Level> levels_;
  std::vector<uint32_t> stack_;
  size_t count_ = 0;
};

// The points as items of zero extent, each with its index as id (for PlaneQueryIndex::assign).
std::vector<PlaneQueryIndex::Item> pointItems(std::span<const Vec3> points);

// Whether no point lies more than `tolerance` in front of any plane (signedDistance(p) >
// tolerance for none): the decision of testing every pair, found through an index of the
// points, so that the face planes of a convex solid of N faces are checked against its
// vertices in about N log N instead of N².
bool allBehind(std::span<const Plane> planes, std::span<const Vec3> points, double tolerance);

}  // namespace gbsp
