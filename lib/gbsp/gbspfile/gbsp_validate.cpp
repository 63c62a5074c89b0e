// The checks of a decoded tree (validateGbsp) and the walk of its links (walkTreeLinks), one
// step per table: the values (finite, within the coordinate limit), the brushes and outlines,
// the source polygons, the nodes and their links, the fragments, the leaves, the hidden
// fragments. The first failure is the status.
#include <cmath>

#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/gbspfile/gbsp_records.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp {

using namespace gbspfile_detail;

namespace {

std::string at(const char* lump, uint64_t index) { return std::string(lump) + " record " + std::to_string(index); }

bool withinLimit(const Vec3& p) {
  return std::abs(p.x) <= kMaxCoordinateMagnitude && std::abs(p.y) <= kMaxCoordinateMagnitude &&
         std::abs(p.z) <= kMaxCoordinateMagnitude;
}

std::string beyondLimit() { return " is beyond ±" + formatNumber(kMaxCoordinateMagnitude) + " (the coordinate limit)"; }

}  // namespace

bool walkTreeLinks(std::span<const Node> nodes, TreeLinks* links,
                   const std::function<bool(const LinkIssue&)>& onIssue) {
  const size_t n = nodes.size();
  if (links) {
    links->order.clear();
    links->order.reserve(n);
    links->back.assign(n, kNoNode);
    links->front.assign(n, kNoNode);
    links->parent.assign(n, kNoNode);
    links->entry.assign(n, kNoNode);
  }
  if (n == 0) return true;
  bool clean = true;
  auto report = [&](const LinkIssue& issue) {
    clean = false;
    return onIssue(issue);
  };
  std::vector<uint8_t> reached(n, 0);
  std::vector<uint32_t> stack{0};
  reached[0] = 1;
  uint32_t position = 0;
  while (!stack.empty()) {
    const uint32_t x = stack.back();
    stack.pop_back();
    if (links) {
      links->entry[x] = position;
      links->order.push_back(x);
    }
    if (position != x && !report({LinkIssueKind::NotPreOrder, x, kNoNode, false, position})) return false;
    ++position;
    uint32_t accepted[2] = {kNoNode, kNoNode};
    const uint32_t children[2] = {nodes[x].back, nodes[x].front};
    for (int k = 0; k < 2; ++k) {
      const uint32_t c = children[k];
      if (isLeaf(c)) continue;
      const bool front = k == 1;
      if (c >= n) {
        if (!report({LinkIssueKind::ChildOutOfRange, x, c, front, 0})) return false;
        continue;
      }
      if (reached[c]) {
        if (!report({LinkIssueKind::ChildReachedTwice, x, c, front, 0})) return false;
        continue;
      }
      if (c < x && !report({LinkIssueKind::ChildBeforeParent, x, c, front, 0})) return false;
      reached[c] = 1;
      accepted[k] = c;
      if (links) links->parent[c] = x;
    }
    if (links) {
      links->back[x] = accepted[0];
      links->front[x] = accepted[1];
    }
    if (accepted[1] != kNoNode) stack.push_back(accepted[1]);
    if (accepted[0] != kNoNode) stack.push_back(accepted[0]);
  }
  for (uint32_t x = 0; x < n; ++x) {
    if (!reached[x] && !report({LinkIssueKind::Unreachable, x, kNoNode, false, 0})) return false;
  }
  return clean;
}

namespace {

// Finite values: the tolerance, unit plane normals, vertices within ±kMaxCoordinateMagnitude
// (every reader keeps to it), so that volumes, box traces and the glTF export's 32-bit floats
// stay finite.
DecodeStatus checkValues(const Tree& tree) {
  if (!(tree.epsilon > 0.0) || !std::isfinite(tree.epsilon))
    return decodeFailure("info: epsilon is not a positive finite number");

  for (size_t i = 0; i < tree.planes.size(); ++i) {
    const Plane& p = tree.planes[i];
    if (!isFinite(p.normal) || !std::isfinite(p.distance) || !(std::abs(length(p.normal) - 1.0) < 1e-6)) {
      return decodeFailure(at("planes", i) + ": not a finite plane with a unit normal");
    }
  }
  const std::string beyond = beyondLimit();
  if (!tree.vertexAttributes.empty() && tree.vertexAttributes.size() != tree.vertices.size()) {
    return decodeFailure("vertices: the attribute table does not hold one record per position");
  }
  for (size_t i = 0; i < tree.vertices.size(); ++i) {
    const Vertex v = tree.vertex(i);
    if (!isFinite(v.position)) return decodeFailure(at("vertices", i) + ": position is not finite");
    if (!withinLimit(v.position)) return decodeFailure(at("vertices", i) + ": position" + beyond);
    if (!isFinite(v.normal)) return decodeFailure(at("vertices", i) + ": normal is not finite");
    if (!std::isfinite(v.uv.u) || !std::isfinite(v.uv.v)) {
      return decodeFailure(at("vertices", i) + ": texture coordinate is not finite");
    }
    if (!(std::abs(v.uv.u) <= kMaxCoordinateMagnitude && std::abs(v.uv.v) <= kMaxCoordinateMagnitude)) {
      return decodeFailure(at("vertices", i) + ": texture coordinate" + beyond);
    }
  }

  return {};
}

// The brushes, the outlines and the source polygons: every range and index inside its table.
DecodeStatus checkBrushesAndSources(const Tree& tree) {
  for (size_t i = 0; i < tree.brushes.size(); ++i) {
    const BrushRecord& b = tree.brushes[i];
    if (uint64_t(b.firstSourcePolygon) + b.sourcePolygonCount > tree.sourcePolygons.size()) {
      return decodeFailure(at("brushes", i) + ": source polygon range is out of bounds");
    }
  }
  for (size_t i = 0; i < tree.brushes.size(); ++i) {
    if (tree.brushes[i].contents >= kContentsCount) {
      return decodeFailure(at("brush_contents", i) + ": unknown contents " + std::to_string(tree.brushes[i].contents));
    }
  }
  for (size_t i = 0; i < tree.outlines.size(); ++i) {
    const Outline& o = tree.outlines[i];
    if (uint64_t(o.firstVertex) + o.vertexCount > tree.outlineVertices.size()) {
      return decodeFailure(at("outlines", i) + ": vertex range is out of bounds");
    }
  }
  const std::string beyond = beyondLimit();
  for (size_t i = 0; i < tree.outlineVertices.size(); ++i) {
    if (!isFinite(tree.outlineVertices[i]))
      return decodeFailure(at("outline_vertices", i) + ": position is not finite");
    if (!withinLimit(tree.outlineVertices[i])) return decodeFailure(at("outline_vertices", i) + ": position" + beyond);
  }

  for (size_t i = 0; i < tree.sourcePolygons.size(); ++i) {
    const SourcePolygon& s = tree.sourcePolygons[i];
    if (s.brush >= tree.brushes.size()) return decodeFailure(at("source_polygons", i) + ": brush index out of range");
    if (s.material != 0xFFFFFFFFu && s.material >= tree.materials.size()) {
      return decodeFailure(at("source_polygons", i) + ": material index out of range");
    }
    if (s.plane >= tree.planes.size()) return decodeFailure(at("source_polygons", i) + ": plane index out of range");
  }

  return {};
}

// Nodes: each names a plane and a fragment range; the links must make a tree rooted at node 0
// in which every child comes after its parent (the numbering need not be exactly pre-order;
// the oracle reports that).
DecodeStatus checkNodes(const Tree& tree) {
  const uint64_t fragmentCount = tree.fragments.size();
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    const Node& n = tree.nodes[i];
    if (n.plane >= tree.planes.size()) return decodeFailure(at("nodes", i) + ": plane index out of range");
    if (uint64_t(n.firstFragment) + n.sameCount + n.oppositeCount > fragmentCount) {
      return decodeFailure(at("nodes", i) + ": fragment range is out of bounds");
    }
  }
  std::string linkError;
  walkTreeLinks(tree.nodes, nullptr, [&](const LinkIssue& issue) {
    switch (issue.kind) {
      case LinkIssueKind::NotPreOrder:
        return true;
      case LinkIssueKind::Unreachable:
        linkError = at("nodes", issue.node) + ": not reachable from the root";
        return false;
      case LinkIssueKind::ChildReachedTwice:
        if (issue.child > issue.node) {
          linkError = at("nodes", issue.node) + ": child " + std::to_string(issue.child) + " has two parents";
          return false;
        }
        break;
      case LinkIssueKind::ChildOutOfRange:
      case LinkIssueKind::ChildBeforeParent:
        break;
    }
    linkError = at("nodes", issue.node) + ": child " + std::to_string(issue.child) + " is not a later node (pre-order)";
    return false;
  });
  if (!linkError.empty()) return decodeFailure(linkError);

  return {};
}

// Fragments: at least 3 vertices in range, their source polygon, inside their node's range.
DecodeStatus checkFragments(const Tree& tree) {
  for (size_t i = 0; i < tree.fragments.size(); ++i) {
    const Fragment& f = tree.fragments[i];
    if (f.vertexCount < 3) return decodeFailure(at("fragments", i) + ": has fewer than 3 vertices");
    if (uint64_t(f.firstVertex) + f.vertexCount > tree.vertices.size()) {
      return decodeFailure(at("fragments", i) + ": vertex range is out of bounds");
    }
    if (f.sourcePolygon >= tree.sourcePolygons.size())
      return decodeFailure(at("fragments", i) + ": source polygon index out of range");
    if (f.node >= tree.nodes.size()) return decodeFailure(at("fragments", i) + ": node index out of range");
    const Node& n = tree.nodes[f.node];
    if (i < n.firstFragment || i >= uint64_t(n.firstFragment) + n.sameCount + n.oppositeCount) {
      return decodeFailure(at("fragments", i) + ": not inside the fragment range of its node " +
                           std::to_string(f.node));
    }
  }

  return {};
}

// Leaves: every empty child slot, numbered in pre-order of the shape checked above. From
// version 3 each record gives its contents and names its slot; versions 1 and 2 have no
// records (their leaves read as empty).
DecodeStatus checkLeaves(const Tree& tree, uint32_t version) {
  if (tree.nodes.size() >= kMaxTreeIndex) return decodeFailure("nodes: too many nodes for the leaf numbering");
  if (version >= 3 || !tree.leaves.empty()) {
    const uint64_t slots = tree.nodes.size() + 1;  // a tree of n nodes has n + 1 empty child slots
    if (tree.leaves.size() != slots) {
      return decodeFailure("leaves lump holds " + std::to_string(tree.leaves.size()) + " records for the tree's " +
                           std::to_string(slots) + " empty child slots");
    }
    std::string leafError;
    uint64_t i = 0;
    forEachLeafSlot(tree.nodes, [&](uint32_t, uint32_t node, bool front) {
      const Leaf& leaf = tree.leaves[i];
      if (leafError.empty() && leaf.contents >= kContentsCount) {
        leafError = at("leaves", i) + ": unknown contents " + std::to_string(leaf.contents);
      }
      if (leafError.empty() && (leaf.node != node || leaf.front != front)) {
        auto nodeName = [](uint32_t x) { return x == kNoNode ? std::string("none") : std::to_string(x); };
        leafError = at("leaves", i) + ": names the " + (leaf.front ? "front" : "back") + " slot of node " +
                    nodeName(leaf.node) + ", but pre-order leaf " + std::to_string(i) + " is the " +
                    (front ? "front" : "back") + " slot of node " + nodeName(node);
      }
      ++i;
    });
    if (!leafError.empty()) return decodeFailure(leafError);
  }

  return {};
}

// Hidden fragments: the same checks as drawn ones, ordered by node (the oracle puts each back
// into the part of its node its flag names).
DecodeStatus checkHiddenFragments(const Tree& tree) {
  for (size_t i = 0; i < tree.hiddenFragments.size(); ++i) {
    const Fragment& f = tree.hiddenFragments[i].fragment;
    if (f.vertexCount < 3) return decodeFailure(at("hidden_fragments", i) + ": has fewer than 3 vertices");
    if (uint64_t(f.firstVertex) + f.vertexCount > tree.vertices.size()) {
      return decodeFailure(at("hidden_fragments", i) + ": vertex range is out of bounds");
    }
    if (f.sourcePolygon >= tree.sourcePolygons.size()) {
      return decodeFailure(at("hidden_fragments", i) + ": source polygon index out of range");
    }
    if (f.node >= tree.nodes.size()) return decodeFailure(at("hidden_fragments", i) + ": node index out of range");
    if (i > 0 && f.node < tree.hiddenFragments[i - 1].fragment.node) {
      return decodeFailure(at("hidden_fragments", i) + ": not in node order");
    }
  }
  return {};
}

}  // namespace

DecodeStatus validateGbsp(const GbspFile& file) {
  const Tree& tree = file.tree;
  for (DecodeStatus (*step)(const Tree&) : {checkValues, checkBrushesAndSources, checkNodes, checkFragments}) {
    if (DecodeStatus status = step(tree); !status.ok) return status;
  }
  if (DecodeStatus status = checkLeaves(tree, file.version); !status.ok) return status;
  return checkHiddenFragments(tree);
}

}  // namespace gbsp
