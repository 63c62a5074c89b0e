// Leaf numbering (lib/gbsp/bsp/tree.h): one pre-order walk over the child links.
#include "gbsp/bsp/tree.h"

namespace gbsp {

std::vector<Vertex> Tree::fragmentVertices(const Fragment& fragment) const {
  std::vector<Vertex> result;
  result.reserve(fragment.vertexCount);
  for (uint32_t k = 0; k < fragment.vertexCount; ++k) result.push_back(vertex(fragment.firstVertex + k));
  return result;
}

bool attachLeaves(Tree& tree) {
  const size_t n = tree.nodes.size();
  if (n >= kMaxTreeIndex) return false;
  std::vector<Leaf> leaves;
  if (n == 0) {
    tree.leaves.assign(1, Leaf{});
    return true;
  }
  // First pass: check the links form a tree (each node reached once), without changing it.
  std::vector<uint8_t> reached(n, 0);
  std::vector<uint32_t> stack{0};
  reached[0] = 1;
  size_t leafCount = 0;
  while (!stack.empty()) {
    const uint32_t x = stack.back();
    stack.pop_back();
    for (uint32_t child : {tree.nodes[x].back, tree.nodes[x].front}) {
      if (isLeaf(child)) {
        ++leafCount;
        continue;
      }
      if (child >= n || reached[child]) return false;
      reached[child] = 1;
      stack.push_back(child);
    }
  }
  if (leafCount >= kMaxTreeIndex) return false;
  // Second pass, in pre-order (back before front): a leaf slot is numbered when its parent
  // is visited for the back slot, and after the back subtree for the front slot. An explicit
  // stack of (node, slot) visits does that: entries are "number the front slot of x" or
  // "enter node x".
  leaves.reserve(leafCount);
  struct Visit {
    uint32_t node;
    bool frontSlot;  // false: enter the node (number its back slot or descend)
  };
  std::vector<Visit> visits{{0, false}};
  while (!visits.empty()) {
    const Visit visit = visits.back();
    visits.pop_back();
    Node& node = tree.nodes[visit.node];
    if (visit.frontSlot) {
      if (isLeaf(node.front)) {
        node.front = leafChild(static_cast<uint32_t>(leaves.size()));
        leaves.push_back(Leaf{0, visit.node, true});
      } else {
        visits.push_back({node.front, false});
      }
      continue;
    }
    visits.push_back({visit.node, true});
    if (isLeaf(node.back)) {
      node.back = leafChild(static_cast<uint32_t>(leaves.size()));
      leaves.push_back(Leaf{0, visit.node, false});
    } else {
      visits.push_back({node.back, false});
    }
  }
  tree.leaves = std::move(leaves);
  return true;
}

}  // namespace gbsp
