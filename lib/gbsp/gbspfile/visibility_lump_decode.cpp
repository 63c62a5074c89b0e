// The visibility lumps' checked decoder (gbsp/gbspfile/visibility_lump.h, docs/gbsp-format.md):
// the cluster rows (type 20) and the leaf rows older files hold (type 18), in the
// little-endian fields of the .gbsp codec (gbsp/gbspfile/byte_codec.h).
#include <bit>

#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/visibility_lump.h"

namespace gbsp {

namespace {

constexpr size_t kHeaderBytes = 12;    // leaf count, mode, cluster count
constexpr size_t kOldHeaderBytes = 8;  // the leaf rows' lump (type 18): leaf count, mode

std::string byteCount(size_t bytes) { return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes"); }

DecodeStatus knownMode(uint32_t mode) {
  if (mode == uint32_t(VisMode::Fast) || mode == uint32_t(VisMode::Full)) return {};
  return decodeFailure("unknown mode " + std::to_string(mode) + " (expected 1, fast, or 2, full)");
}

// The leaf rows' lump (type 18): a row over the leaves per leaf with a row. Decoded as one cluster per
// such leaf (in leaf order), the rows mapped onto the clusters.
DecodeStatus decodeLeafRows(std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& vis);

}  // namespace

namespace {

// Expands every row once to check it (one row's bytes at a time), and records where each
// starts and ends in `vis.compressed`.
DecodeStatus checkRows(std::span<const uint8_t> data, std::span<const uint32_t> offsets, Visibility& vis,
                       const char* unit) {
  const uint32_t rows = static_cast<uint32_t>(offsets.size());
  const uint32_t bits = vis.clusterCount;
  std::vector<uint8_t> row;
  std::vector<std::pair<uint32_t, uint32_t>> spans(rows);
  for (uint32_t c = 0; c < rows; ++c) {
    const uint32_t offset = offsets[c];
    const std::string where =
        std::string(unit) + " " + std::to_string(c) + "'s row (at data offset " + std::to_string(offset) + ")";
    if (offset >= data.size()) {
      return decodeFailure(where + " starts past the end of the " + byteCount(data.size()) + " of row data");
    }
    size_t used = 0;
    std::string rowError;
    if (!expandRow(data.subspan(offset), vis.rowBytes(), row, used, rowError)) {
      return decodeFailure(where + ": " + rowError);
    }
    if (bits % 8 != 0 && (row.back() >> (bits % 8)) != 0) {
      return decodeFailure(where + " sets bits past the last " + unit);
    }
    if (!(row[c / 8] >> (c % 8) & 1)) {
      return decodeFailure(std::string(unit) + " " + std::to_string(c) + "'s row does not hold the " + unit +
                           " itself");
    }
    spans[c] = {offset, static_cast<uint32_t>(offset + used)};
  }
  // Stored again row after row, so that each row is one contiguous range.
  vis.compressed.clear();
  vis.rowStart.assign(size_t(rows) + 1, 0);
  for (uint32_t c = 0; c < rows; ++c) {
    vis.rowStart[c] = static_cast<uint32_t>(vis.compressed.size());
    vis.compressed.insert(vis.compressed.end(), data.begin() + spans[c].first, data.begin() + spans[c].second);
  }
  vis.rowStart[rows] = static_cast<uint32_t>(vis.compressed.size());
  return {};
}

DecodeStatus decodeLeafRows(std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& vis) {
  if (bytes.size() < kOldHeaderBytes) {
    return decodeFailure("the lump is " + std::to_string(bytes.size()) + " bytes, shorter than its 8-byte header");
  }
  ByteReader header(bytes);
  const uint32_t count = header.u32();
  const uint32_t mode = header.u32();
  if (count != leafCount) {
    return decodeFailure("the lump has rows for " + std::to_string(count) + " leaves, the tree has " +
                         std::to_string(leafCount));
  }
  if (DecodeStatus known = knownMode(mode); !known.ok) return known;
  if ((bytes.size() - kOldHeaderBytes) / 4 < count) {
    return decodeFailure("the offset table of " + std::to_string(count) + " leaves runs past the lump's " +
                         std::to_string(bytes.size()) + " bytes");
  }
  ByteReader offsets(bytes.subspan(kOldHeaderBytes, 4 * size_t(count)));
  const std::span<const uint8_t> data = bytes.subspan(kOldHeaderBytes + 4 * size_t(count));
  vis.mode = VisMode(mode);
  vis.leafCount = count;
  vis.leafCluster.assign(count, kNoCluster);
  std::vector<uint32_t> rowOffsets;
  for (uint32_t leaf = 0; leaf < count; ++leaf) {
    const uint32_t offset = offsets.u32();
    if (offset == kNoVisRow) continue;
    vis.leafCluster[leaf] = static_cast<uint32_t>(rowOffsets.size());
    rowOffsets.push_back(offset);
  }
  // Each row is over the leaves: expand it, keep the bits of leaves with a row, as clusters.
  vis.clusterCount = static_cast<uint32_t>(rowOffsets.size());
  const uint32_t leafRowBytes = (count + 7) / 8;
  // One row at a time (never clusters² bits at once), each compressed again as it is mapped.
  std::vector<uint8_t> row, mapped;
  vis.rowStart.assign(size_t(vis.clusterCount) + 1, 0);
  for (uint32_t leaf = 0; leaf < count; ++leaf) {
    const uint32_t c = vis.leafCluster[leaf];
    if (c == kNoCluster) continue;
    const uint32_t offset = rowOffsets[c];
    const std::string where = "leaf " + std::to_string(leaf) + "'s row (at data offset " + std::to_string(offset) + ")";
    if (offset >= data.size()) {
      return decodeFailure(where + " starts past the end of the " + byteCount(data.size()) + " of row data");
    }
    size_t used = 0;
    std::string rowError;
    if (!expandRow(data.subspan(offset), leafRowBytes, row, used, rowError)) {
      return decodeFailure(where + ": " + rowError);
    }
    if (count % 8 != 0 && (row.back() >> (count % 8)) != 0) {
      return decodeFailure(where + " sets bits past the last leaf");
    }
    if (!(row[leaf / 8] >> (leaf % 8) & 1)) {
      return decodeFailure("leaf " + std::to_string(leaf) + "'s row does not hold the leaf itself");
    }
    mapped.assign(vis.rowBytes(), 0);
    for (uint32_t byte = 0; byte < leafRowBytes; ++byte) {
      for (uint32_t bits = row[byte]; bits; bits &= bits - 1) {
        const uint32_t other = byte * 8 + uint32_t(std::countr_zero(bits));
        const uint32_t to = vis.leafCluster[other];
        if (to == kNoCluster) {
          return decodeFailure("leaf " + std::to_string(leaf) + "'s row names leaf " + std::to_string(other) +
                               ", which has no row (not an inside leaf)");
        }
        mapped[to / 8] |= uint8_t(1u << (to % 8));
      }
    }
    vis.rowStart[c] = static_cast<uint32_t>(vis.compressed.size());
    compressRow(mapped, vis.compressed);
  }
  vis.rowStart[vis.clusterCount] = static_cast<uint32_t>(vis.compressed.size());
  return {};
}

}  // namespace

DecodeStatus decodeVisibilityLump(uint32_t lumpType, std::span<const uint8_t> bytes, uint32_t leafCount,
                                  Visibility& out) {
  out = Visibility{};
  Visibility vis;
  if (lumpType == kLeafVisibilityLump) {
    DecodeStatus status = decodeLeafRows(bytes, leafCount, vis);
    if (status.ok) out = std::move(vis);
    return status;
  }
  if (bytes.size() < kHeaderBytes) {
    return decodeFailure("the lump is " + std::to_string(bytes.size()) + " bytes, shorter than its 12-byte header");
  }
  ByteReader header(bytes);
  const uint32_t count = header.u32();
  const uint32_t mode = header.u32();
  const uint32_t clusters = header.u32();
  if (count != leafCount) {
    return decodeFailure("the lump has clusters for " + std::to_string(count) + " leaves, the tree has " +
                         std::to_string(leafCount));
  }
  if (DecodeStatus known = knownMode(mode); !known.ok) return known;
  if (clusters > count) {
    return decodeFailure("the lump has " + std::to_string(clusters) + " clusters, more than the tree's " +
                         std::to_string(count) + " leaves");
  }
  if ((bytes.size() - kHeaderBytes) / 4 < size_t(count) + clusters) {
    return decodeFailure("the cluster and offset tables (" + std::to_string(count) + " leaves, " +
                         std::to_string(clusters) + " clusters) run past the lump's " + std::to_string(bytes.size()) +
                         " bytes");
  }
  vis.mode = VisMode(mode);
  vis.leafCount = count;
  vis.clusterCount = clusters;
  ByteReader tables(bytes.subspan(kHeaderBytes, 4 * (size_t(count) + clusters)));
  vis.leafCluster.resize(count);
  std::vector<uint8_t> held(clusters, 0);
  for (uint32_t leaf = 0; leaf < count; ++leaf) {
    const uint32_t c = tables.u32();
    if (c != kNoCluster && c >= clusters) {
      return decodeFailure("leaf " + std::to_string(leaf) + " names cluster " + std::to_string(c) + " of " +
                           std::to_string(clusters));
    }
    vis.leafCluster[leaf] = c;
    if (c != kNoCluster) held[c] = 1;
  }
  for (uint32_t c = 0; c < clusters; ++c) {
    if (!held[c]) {
      return decodeFailure("cluster " + std::to_string(c) + " holds no leaf");
    }
  }
  std::vector<uint32_t> offsets(clusters);
  for (uint32_t& offset : offsets) offset = tables.u32();
  const std::span<const uint8_t> data = bytes.subspan(kHeaderBytes + 4 * (size_t(count) + clusters));
  if (DecodeStatus rows = checkRows(data, offsets, vis, "cluster"); !rows.ok) return rows;
  out = std::move(vis);
  return {};
}

}  // namespace gbsp
