// The visibility lumps' codec (docs/gbsp-format.md): the potentially visible set of
// gbsp/vis/visibility.h as the cluster visibility lump (type 20) holds it, and the leaf rows
// older files hold (type 18), which decode into the same clusters.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/gbspfile/decode_status.h"
#include "gbsp/vis/visibility.h"

namespace gbsp {

// The cluster visibility lump (docs/gbsp-format.md, type 20): leaf count, mode, cluster count,
// each leaf's cluster (kNoCluster for none), each cluster's offset into the row data, then the
// rows, each a run of bytes in which a zero byte is followed by the number (1–255) of zero
// bytes it stands for. Files written before it hold the visibility lump (type 18) instead: a
// row per leaf, no clusters; it decodes as one cluster per leaf with a row.
inline constexpr uint32_t kClusterVisibilityLump = 20, kLeafVisibilityLump = 18;
inline constexpr uint32_t kNoVisRow = 0xFFFFFFFFu;
std::vector<uint8_t> encodeVisibilityLump(const Visibility& visibility);  // type 20
// Decodes and validates the whole lump of type `lumpType` (20 or 18) against a tree of
// `leafCount` leaves: every cluster and offset in range, every cluster holding a leaf, every
// row exactly its length, no bit past the last cluster, each row's own bit set. A failure
// says what and where (decodeGbsp puts the lump's name in front). The rows stay compressed
// (no clusters² allocation).
DecodeStatus decodeVisibilityLump(uint32_t lumpType, std::span<const uint8_t> bytes, uint32_t leafCount,
                                  Visibility& out);

}  // namespace gbsp
