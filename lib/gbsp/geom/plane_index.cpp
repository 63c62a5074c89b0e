// The plane query index (lib/gbsp/geom/plane_index.h): static hierarchies built by median
// splits of the items' centres along the longest axis.
#include "gbsp/geom/plane_index.h"

#include <algorithm>
#include <utility>

namespace gbsp {

namespace {

void grow(Vec3& min, Vec3& max, const Vec3& lo, const Vec3& hi) {
  min = {std::min(min.x, lo.x), std::min(min.y, lo.y), std::min(min.z, lo.z)};
  max = {std::max(max.x, hi.x), std::max(max.y, hi.y), std::max(max.z, hi.z)};
}

}  // namespace

void PlaneQueryIndex::build(Level& level, std::vector<Item> items) {
  level.items = std::move(items);
  level.nodes.clear();
  level.deadSeen = 0;
  if (level.items.empty()) return;
  level.nodes.reserve(2 * (level.items.size() / kLeafItems) + 1);
  // (node, first item, item count) still to be made; the node is in place already.
  struct Task {
    uint32_t node, first, count;
  };
  std::vector<Task> tasks{{0, 0, static_cast<uint32_t>(level.items.size())}};
  level.nodes.emplace_back();
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Vec3 min = level.items[task.first].min, max = level.items[task.first].max;
    Vec3 centreMin = (min + max) * 0.5, centreMax = centreMin;
    for (uint32_t k = task.first; k < task.first + task.count; ++k) {
      const Item& item = level.items[k];
      grow(min, max, item.min, item.max);
      const Vec3 centre = (item.min + item.max) * 0.5;
      grow(centreMin, centreMax, centre, centre);
    }
    Node& node = level.nodes[task.node];
    node.min = min;
    node.max = max;
    if (task.count <= kLeafItems) {
      node.first = task.first;
      node.count = task.count;
      continue;
    }
    const Vec3 extent = centreMax - centreMin;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    auto key = [axis](const Item& item) {
      const Vec3 centre = (item.min + item.max) * 0.5;
      return axis == 0 ? centre.x : axis == 1 ? centre.y : centre.z;
    };
    const uint32_t half = task.count / 2;
    auto begin = level.items.begin() + task.first;
    // Ties by id: the same items in any order give the same hierarchy.
    std::nth_element(begin, begin + half, begin + task.count, [&](const Item& a, const Item& b) {
      const double ka = key(a), kb = key(b);
      return ka != kb ? ka < kb : a.id < b.id;
    });
    const uint32_t left = static_cast<uint32_t>(level.nodes.size());
    level.nodes.emplace_back();
    level.nodes.emplace_back();
    level.nodes[task.node].left = left;
    level.nodes[task.node].right = left + 1;
    tasks.push_back({left + 1, task.first + half, task.count - half});
    tasks.push_back({left, task.first, half});
  }
}

void PlaneQueryIndex::assign(std::vector<Item> items) {
  buffer_.clear();
  levels_.clear();
  count_ = items.size();
  size_t k = 0;
  while ((kBuffer << k) < items.size()) ++k;
  levels_.resize(k + 1);
  build(levels_[k], std::move(items));
}

bool PlaneQueryIndex::bounds(Vec3& min, Vec3& max) const {
  bool any = false;
  auto add = [&](const Vec3& lo, const Vec3& hi) {
    if (!any) {
      min = lo, max = hi;
      any = true;
    } else {
      grow(min, max, lo, hi);
    }
  };
  for (const Item& item : buffer_) add(item.min, item.max);
  for (const Level& level : levels_) {
    if (!level.nodes.empty()) add(level.nodes[0].min, level.nodes[0].max);
  }
  return any;
}

std::vector<PlaneQueryIndex::Item> pointItems(std::span<const Vec3> points) {
  std::vector<PlaneQueryIndex::Item> items;
  items.reserve(points.size());
  for (uint32_t k = 0; k < points.size(); ++k) items.push_back({points[k], points[k], k});
  return items;
}

bool allBehind(std::span<const Plane> planes, std::span<const Vec3> points, double tolerance) {
  if (planes.size() * points.size() <= 4096) {
    for (const Plane& plane : planes) {
      for (const Vec3& p : points) {
        if (plane.signedDistance(p) > tolerance) return false;
      }
    }
    return true;
  }
  PlaneQueryIndex index;
  auto always = [](uint32_t) { return true; };
  index.assign(pointItems(points));
  for (const Plane& plane : planes) {
    if (index.any(plane, tolerance, always, [&](uint32_t k) { return plane.signedDistance(points[k]) > tolerance; }))
      return false;
  }
  return true;
}

}  // namespace gbsp
