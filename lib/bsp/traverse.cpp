#include "bsp/traverse.h"

namespace gbsp {

namespace {
// A stack entry is a node index; the high bit marks "emit this node's fragments".
constexpr uint32_t kEmit = 0x80000000u;
}  // namespace

void drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order, std::vector<uint32_t>& out,
               std::vector<uint32_t>& scratch) {
  if (tree.nodes.empty()) return;
  const bool backToFront = order == DrawOrder::BackToFront;
  scratch.clear();
  scratch.push_back(0);
  while (!scratch.empty()) {
    const uint32_t entry = scratch.back();
    scratch.pop_back();
    const Node& node = tree.nodes[entry & ~kEmit];
    const bool eyeInFront = tree.planes[node.plane].signedDistance(eye) > 0.0;
    if (entry & kEmit) {
      // Fragments facing away from the eye are drawn first (back to front).
      const uint32_t sameBegin = node.firstFragment, sameEnd = sameBegin + node.sameCount;
      const uint32_t oppositeEnd = sameEnd + node.oppositeCount;
      const bool sameFirst = eyeInFront != backToFront;
      if (sameFirst) {
        for (uint32_t f = sameBegin; f < sameEnd; ++f) out.push_back(f);
        for (uint32_t f = sameEnd; f < oppositeEnd; ++f) out.push_back(f);
      } else {
        for (uint32_t f = sameEnd; f < oppositeEnd; ++f) out.push_back(f);
        for (uint32_t f = sameBegin; f < sameEnd; ++f) out.push_back(f);
      }
      continue;
    }
    // Far side first: pushed last so it pops first.
    const bool backIsFar = eyeInFront == backToFront;
    const uint32_t farChild = backIsFar ? node.back : node.front;
    const uint32_t nearChild = backIsFar ? node.front : node.back;
    if (nearChild != kNoNode) scratch.push_back(nearChild);
    scratch.push_back((entry & ~kEmit) | kEmit);
    if (farChild != kNoNode) scratch.push_back(farChild);
  }
}

std::vector<uint32_t> drawOrder(const Tree& tree, const Vec3& eye, DrawOrder order) {
  std::vector<uint32_t> out, scratch;
  out.reserve(tree.fragments.size());
  drawOrder(tree, eye, order, out, scratch);
  return out;
}

}  // namespace gbsp
