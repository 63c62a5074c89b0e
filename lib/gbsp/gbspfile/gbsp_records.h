// The container's record layout, shared by the encoder, the decoder and the checks of the
// .gbsp codec (gbsp_encode.cpp, gbsp_decode.cpp, gbsp_validate.cpp): sizes of the header,
// the directory entries and the tree lumps' records, their flag bits, the models lump's
// records, and the pre-order of the leaf slots the leaves lump follows. Not part of the API.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gbsp/bsp/tree.h"

namespace gbsp::gbspfile_detail {

inline constexpr uint8_t kMagic[4] = {'G', 'B', 'S', 'P'};
inline constexpr size_t kHeaderSize = 16;
inline constexpr size_t kDirectoryEntrySize = 32;
inline constexpr uint32_t kMaxLumps = 256;

inline constexpr uint32_t kInfoSize = 16;
inline constexpr uint32_t kPlaneSize = 32;
inline constexpr uint32_t kNodeSize = 24;
inline constexpr uint32_t kFragmentSize = 16;
inline constexpr uint32_t kHiddenFragmentSize = 20;
// Leaf record flags (version 4; versions 3 allows only the front bit).
inline constexpr uint32_t kLeafFront = 1u, kLeafOutside = 2u;
// Hidden fragment record flags.
inline constexpr uint32_t kHiddenOpposite = 1u, kHiddenFacedOutside = 2u;
inline constexpr uint32_t kVertexSize = 64;
inline constexpr uint32_t kSourcePolygonSize = 16;
inline constexpr uint32_t kBrushSize = 12;
inline constexpr uint32_t kMaterialSize = 4;
inline constexpr uint32_t kOutlineSize = 8;
inline constexpr uint32_t kOutlineVertexSize = 24;
inline constexpr uint32_t kBrushContentsSize = 4;
inline constexpr uint32_t kLeafSize = 12;

inline constexpr size_t kModelsHeaderSize = 8;  // u32 model_count, u32 reserved
inline constexpr size_t kModelRecordSize = 40;  // u32 entity, u32 reserved, f64 origin[3], u64 size
inline constexpr uint32_t kMaxModels = 1u << 20;

inline size_t paddedTo8(size_t size) { return (size + 7) & ~size_t(7); }

// of the tree's shape (node, back subtree, front subtree): the order the leaves lump stores
// them and attachLeaves numbers them. An empty tree has one slot, leaf 0 of no node. A link to
// a node out of range or already entered (a tree built by hand) is neither followed nor a slot.
template <typename Visit>
void forEachLeafSlot(const std::vector<Node>& nodes, Visit&& visit) {
  if (nodes.empty()) {
    visit(leafChild(0), kNoNode, false);
    return;
  }
  std::vector<uint8_t> reached(nodes.size(), 0);
  struct Step {
    uint32_t node;
    bool frontSlot;  // false: enter the node (its back slot or back subtree first)
  };
  std::vector<Step> steps{{0, false}};
  reached[0] = 1;
  auto slotOrEnter = [&](uint32_t child, uint32_t node, bool front) {
    if (isLeaf(child)) {
      visit(child, node, front);
    } else if (child < nodes.size() && !reached[child]) {
      reached[child] = 1;
      steps.push_back({child, false});
    }
  };
  while (!steps.empty()) {
    const Step step = steps.back();
    steps.pop_back();
    const Node& n = nodes[step.node];
    if (step.frontSlot) {
      slotOrEnter(n.front, step.node, true);
      continue;
    }
    steps.push_back({step.node, true});
    slotOrEnter(n.back, step.node, false);
  }
}

}  // namespace gbsp::gbspfile_detail
