// The cluster visibility lump's encoder (gbsp/gbspfile/visibility_lump.h, docs/gbsp-format.md),
// in the little-endian fields of the .gbsp codec (gbsp/gbspfile/byte_codec.h).
#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/visibility_lump.h"

namespace gbsp {

namespace {

constexpr size_t kHeaderBytes = 12;  // leaf count, mode, cluster count

}  // namespace

std::vector<uint8_t> encodeVisibilityLump(const Visibility& visibility) {
  ByteWriter out;
  out.buffer().reserve(kHeaderBytes + 4 * (size_t(visibility.leafCount) + visibility.clusterCount) +
                       visibility.compressed.size());
  out.u32(visibility.leafCount);
  out.u32(uint32_t(visibility.mode));
  out.u32(visibility.clusterCount);
  for (uint32_t leaf = 0; leaf < visibility.leafCount; ++leaf) out.u32(visibility.cluster(leaf));
  for (uint32_t c = 0; c < visibility.clusterCount; ++c) out.u32(visibility.rowStart[c]);
  out.bytes(visibility.compressed);
  return out.take();
}

}  // namespace gbsp
