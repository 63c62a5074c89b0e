// The pictures' shared public helpers (gbsp/viz/viz.h): the contents colours and node depths.
#include "gbsp/model/contents.h"
#include "gbsp/viz/viz.h"

namespace gbsp {

uint32_t contentsColorRgb(uint32_t contents) {
  static constexpr uint32_t kColors[kContentsCount] = {
      0xfff8dc,  // empty: pale cream
      0x8a7f73,  // solid: stone
      0x3f7fd8,  // water
      0x7cc43c,  // slime
      0xe4572e,  // lava
      0x9ad4f0,  // sky
      0xc46fd0,  // clip
      0xf0b43c,  // trigger
      0xb8b8f0,  // hint
      0xd0d0d0,  // skip
      0xf08cc0,  // origin
      0xc7a774,  // detail
      0xe8d8b0,  // detail_illusionary
      0xa88d5c,  // detail_wall
      0x9c8c4c,  // detail_fence
      0xc8d8e8,  // mist
      0x8c9cb8,  // illusionary_visblocker
      0xd070d0,  // areaportal
  };
  return contents < kContentsCount ? kColors[contents] : 0x000000;
}

std::vector<uint32_t> nodeDepths(const Tree& tree) {
  std::vector<uint32_t> depth(tree.nodes.size(), 0);
  // Pre-order: a child always comes after its parent, so one forward pass suffices.
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    const Node& node = tree.nodes[i];
    if (!isLeaf(node.back) && node.back < depth.size()) depth[node.back] = depth[i] + 1;
    if (!isLeaf(node.front) && node.front < depth.size()) depth[node.front] = depth[i] + 1;
  }
  return depth;
}

}  // namespace gbsp
