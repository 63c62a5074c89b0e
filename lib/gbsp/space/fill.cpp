#include "gbsp/space/fill.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "gbsp/geom/polygon.h"
#include "gbsp/model/contents.h"

namespace gbsp {

bool leafSeeThrough(const Leaf& leaf) { return !leaf.outside && !contentsOpaque(static_cast<Contents>(leaf.contents)); }

namespace {

enum class Facing : uint8_t { Visible, Outside, Opaque };

// Pushes a fragment's outline down the subtree on the side it faces, cutting it by each
// node's plane, until every piece has reached a leaf or one piece reaches a leaf that can be
// seen into. A piece lying in a node's plane (within epsilon) goes to the side the fragment
// faces.
class Walker {
 public:
  explicit Walker(const Tree& tree) : tree_(tree) {}

  Facing facing(const Fragment& fragment, bool opposite) {
    const Node& node = tree_.nodes[fragment.node];
    const Vec3 normal = opposite ? -tree_.planes[node.plane].normal : tree_.planes[node.plane].normal;
    stack_.clear();
    std::vector<Vec3> points;
    points.reserve(fragment.vertexCount);
    for (uint32_t k = 0; k < fragment.vertexCount; ++k) {
      points.push_back(tree_.vertices[fragment.firstVertex + k].position);
    }
    stack_.push_back({opposite ? node.back : node.front, std::move(points)});
    bool sawOutside = false;
    while (!stack_.empty()) {
      Item item = std::move(stack_.back());
      stack_.pop_back();
      if (isLeaf(item.child)) {
        const uint32_t leaf = leafIndex(item.child);
        if (leaf >= tree_.leaves.size() || leafSeeThrough(tree_.leaves[leaf])) return Facing::Visible;
        sawOutside = sawOutside || tree_.leaves[leaf].outside;
        continue;
      }
      const Node& at = tree_.nodes[item.child];
      const Plane& plane = tree_.planes[at.plane];
      back_.clear();
      front_.clear();
      switch (splitConvexPoints(item.points, plane, tree_.epsilon, back_, front_)) {
        case Classification::Coincident:
          stack_.push_back({dot(normal, plane.normal) >= 0.0 ? at.front : at.back, std::move(item.points)});
          break;
        case Classification::Front:
          stack_.push_back({at.front, std::move(item.points)});
          break;
        case Classification::Back:
          stack_.push_back({at.back, std::move(item.points)});
          break;
        case Classification::Spanning:
          if (front_.size() >= 3) stack_.push_back({at.front, front_});
          if (back_.size() >= 3) stack_.push_back({at.back, back_});
          break;
      }
    }
    return sawOutside ? Facing::Outside : Facing::Opaque;
  }

 private:
  struct Item {
    uint32_t child;
    std::vector<Vec3> points;
  };
  const Tree& tree_;
  std::vector<Item> stack_;
  std::vector<Vec3> back_, front_;
};

}  // namespace

FillReport fillAndHide(Tree& tree, std::span<const uint8_t> outside) {
  FillReport report;
  report.fragmentsBefore = static_cast<uint32_t>(tree.fragments.size());
  if (outside.size() == tree.leaves.size()) {
    for (size_t leaf = 0; leaf < outside.size(); ++leaf) {
      tree.leaves[leaf].outside = outside[leaf] != 0;
      report.outsideLeaves += outside[leaf] != 0;
    }
  }
  if (tree.leaves.empty() || tree.nodes.empty()) {
    report.fragmentsAfter = report.fragmentsBefore;
    return report;
  }

  // Which part of its node each fragment is in (same-facing or opposite).
  std::vector<uint8_t> opposite(tree.fragments.size(), 0);
  for (const Node& node : tree.nodes) {
    for (uint32_t k = node.sameCount; k < node.fragmentCount(); ++k) opposite[node.firstFragment + k] = 1;
  }
  std::vector<Facing> facing(tree.fragments.size(), Facing::Visible);
  const Tree& view = tree;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, view.fragments.size(), 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      Walker walker(view);
                      for (size_t f = r.begin(); f != r.end(); ++f)
                        facing[f] = walker.facing(view.fragments[f], opposite[f]);
                    });

  std::vector<Fragment> kept;
  kept.reserve(tree.fragments.size());
  std::vector<HiddenFragment> hidden = std::move(tree.hiddenFragments);
  for (size_t n = 0; n < tree.nodes.size(); ++n) {
    Node& node = tree.nodes[n];
    const uint32_t first = node.firstFragment, same = node.sameCount, count = node.fragmentCount();
    node.firstFragment = static_cast<uint32_t>(kept.size());
    node.sameCount = node.oppositeCount = 0;
    for (uint32_t k = 0; k < count; ++k) {
      const uint32_t f = first + k;
      if (facing[f] == Facing::Visible) {
        kept.push_back(tree.fragments[f]);
        ++(k < same ? node.sameCount : node.oppositeCount);
        continue;
      }
      const bool faceOutside = facing[f] == Facing::Outside;
      ++(faceOutside ? report.hiddenFacingOutside : report.hiddenFacingOpaque);
      hidden.push_back({tree.fragments[f], k >= same, faceOutside});
    }
  }
  std::stable_sort(hidden.begin(), hidden.end(),
                   [](const HiddenFragment& a, const HiddenFragment& b) { return a.fragment.node < b.fragment.node; });
  tree.fragments = std::move(kept);
  tree.hiddenFragments = std::move(hidden);
  report.fragmentsAfter = static_cast<uint32_t>(tree.fragments.size());
  return report;
}

}  // namespace gbsp
