// The potentially visible set as stored: the bit rows' look-ups and the Visibility lump's
// codec (lib/gbsp/vis/visibility.h, docs/gbsp-format.md), in the little-endian fields of the
// .gbsp codec (gbsp/gbspfile/byte_codec.h).
#include "gbsp/vis/visibility.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "gbsp/gbspfile/byte_codec.h"

namespace gbsp {

std::string_view visModeName(VisMode mode) {
  switch (mode) {
    case VisMode::None:
      return "none";
    case VisMode::Fast:
      return "fast";
    case VisMode::Full:
      return "full";
  }
  return "unknown";
}

bool parseVisMode(std::string_view name, VisMode& mode) {
  for (VisMode m : {VisMode::None, VisMode::Fast, VisMode::Full}) {
    if (name == visModeName(m)) {
      mode = m;
      return true;
    }
  }
  return false;
}

bool Visibility::clusterVisible(uint32_t from, uint32_t to) const {
  if (from >= clusterCount || to >= clusterCount || from + 1 >= rowStart.size()) return false;
  const uint32_t wanted = to / 8;
  uint32_t at = 0;  // the expanded byte the next compressed byte stands for
  for (uint32_t i = rowStart[from], end = rowStart[from + 1]; i < end && at <= wanted;) {
    const uint8_t byte = compressed[i++];
    if (byte != 0) {
      if (at == wanted) return (byte >> (to % 8) & 1) != 0;
      ++at;
      continue;
    }
    if (i >= end) break;
    at += compressed[i++];
  }
  return false;
}

void Visibility::expandClusterRow(uint32_t cluster, std::vector<uint8_t>& bits) const {
  bits.assign(rowBytes(), 0);
  if (cluster >= clusterCount || cluster + 1 >= rowStart.size()) return;
  size_t at = 0;
  for (uint32_t i = rowStart[cluster], end = rowStart[cluster + 1]; i < end && at < bits.size();) {
    const uint8_t byte = compressed[i++];
    if (byte != 0) {
      bits[at++] = byte;
      continue;
    }
    if (i >= end) break;
    at += compressed[i++];
  }
}

std::vector<uint32_t> Visibility::visibleClusters(uint32_t cluster) const {
  std::vector<uint32_t> clusters;
  std::vector<uint8_t> bits;
  expandClusterRow(cluster, bits);
  for (uint32_t byte = 0; byte < bits.size(); ++byte) {
    for (uint32_t bit = 0; bit < 8; ++bit) {
      if (bits[byte] >> bit & 1) clusters.push_back(byte * 8 + bit);
    }
  }
  return clusters;
}

std::vector<uint32_t> Visibility::visibleLeaves(uint32_t leaf) const {
  std::vector<uint32_t> leaves;
  const uint32_t from = cluster(leaf);
  if (from == kNoCluster) return leaves;
  std::vector<uint8_t> bits;
  expandClusterRow(from, bits);
  for (uint32_t other = 0; other < leafCluster.size(); ++other) {
    const uint32_t c = leafCluster[other];
    if (c != kNoCluster && (bits[c / 8] >> (c % 8) & 1)) leaves.push_back(other);
  }
  return leaves;
}

uint32_t Visibility::visibleCount(uint32_t leaf) const { return static_cast<uint32_t>(visibleLeaves(leaf).size()); }

std::vector<uint32_t> Visibility::visibleCounts() const {
  std::vector<uint32_t> leavesOf(clusterCount, 0);
  for (uint32_t c : leafCluster) {
    if (c < clusterCount) ++leavesOf[c];
  }
  std::vector<uint32_t> perCluster(clusterCount, 0);
  std::vector<uint8_t> bits;
  for (uint32_t c = 0; c < clusterCount; ++c) {
    expandClusterRow(c, bits);
    for (uint32_t other = 0; other < clusterCount; ++other) {
      if (bits[other / 8] >> (other % 8) & 1) perCluster[c] += leavesOf[other];
    }
  }
  std::vector<uint32_t> counts(leafCluster.size(), 0);
  for (size_t leaf = 0; leaf < leafCluster.size(); ++leaf) {
    if (leafCluster[leaf] < clusterCount) counts[leaf] = perCluster[leafCluster[leaf]];
  }
  return counts;
}

std::vector<uint32_t> Visibility::clusterLeaves(uint32_t cluster) const {
  std::vector<uint32_t> leaves;
  for (uint32_t leaf = 0; leaf < leafCluster.size(); ++leaf) {
    if (leafCluster[leaf] == cluster) leaves.push_back(leaf);
  }
  return leaves;
}

void Visibility::setRows(std::span<const uint8_t> dense) {
  const uint32_t bytes = rowBytes();
  compressed.clear();
  rowStart.assign(size_t(clusterCount) + 1, 0);
  for (uint32_t c = 0; c < clusterCount; ++c) {
    rowStart[c] = static_cast<uint32_t>(compressed.size());
    compressRow(dense.subspan(size_t(c) * bytes, bytes), compressed);
  }
  rowStart[clusterCount] = static_cast<uint32_t>(compressed.size());
}

VisStats visibilityStats(const Visibility& visibility) {
  VisStats stats;
  if (visibility.empty()) return stats;
  stats.clusters = visibility.clusterCount;
  // Leaves per cluster, then each cluster's visible clusters and leaves from its row.
  std::vector<uint32_t> leavesOf(visibility.clusterCount, 0);
  for (uint32_t c : visibility.leafCluster) {
    if (c != kNoCluster && c < visibility.clusterCount) ++leavesOf[c];
  }
  uint64_t totalLeaves = 0, totalClusters = 0;
  std::vector<uint8_t> bits;
  for (uint32_t c = 0; c < visibility.clusterCount; ++c) {
    visibility.expandClusterRow(c, bits);
    uint32_t clusters = 0, leaves = 0;
    for (uint32_t other = 0; other < visibility.clusterCount; ++other) {
      if (bits[other / 8] >> (other % 8) & 1) ++clusters, leaves += leavesOf[other];
    }
    stats.leavesWithVis += leavesOf[c];
    totalLeaves += uint64_t(leaves) * leavesOf[c];
    totalClusters += clusters;
    stats.maxVisible = std::max(stats.maxVisible, leavesOf[c] ? leaves : 0u);
    stats.maxVisibleClusters = std::max(stats.maxVisibleClusters, clusters);
  }
  if (stats.leavesWithVis) stats.averageVisible = double(totalLeaves) / double(stats.leavesWithVis);
  if (stats.clusters) stats.averageVisibleClusters = double(totalClusters) / double(stats.clusters);
  return stats;
}

namespace {

constexpr size_t kHeaderBytes = 12;    // leaf count, mode, cluster count
constexpr size_t kOldHeaderBytes = 8;  // the leaf rows' lump (type 18): leaf count, mode

std::string byteCount(size_t bytes) { return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes"); }

bool knownMode(uint32_t mode, std::string& error) {
  if (mode == uint32_t(VisMode::Fast) || mode == uint32_t(VisMode::Full)) return true;
  error = "unknown mode " + std::to_string(mode) + " (expected 1, fast, or 2, full)";
  return false;
}

// The leaf rows' lump (type 18): a row over the leaves per leaf with a row. Decoded as one cluster per
// such leaf (in leaf order), the rows mapped onto the clusters.
bool decodeLeafRows(std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& vis, std::string& error);

}  // namespace

void compressRow(std::span<const uint8_t> row, std::vector<uint8_t>& out) {
  for (size_t i = 0; i < row.size();) {
    if (row[i] != 0) {
      out.push_back(row[i++]);
      continue;
    }
    size_t run = 0;
    while (i < row.size() && row[i] == 0 && run < 255) ++i, ++run;
    out.push_back(0);
    out.push_back(uint8_t(run));
  }
}

bool expandRow(std::span<const uint8_t> compressed, uint32_t rowBytes, std::vector<uint8_t>& out, size_t& used,
               std::string& error) {
  out.clear();
  size_t at = 0;
  while (out.size() < rowBytes) {
    if (at >= compressed.size()) {
      error = "the row ends after " + std::to_string(out.size()) + " of its " + std::to_string(rowBytes) + " bytes";
      return false;
    }
    const uint8_t byte = compressed[at++];
    if (byte != 0) {
      out.push_back(byte);
      continue;
    }
    if (at >= compressed.size()) {
      error = "a zero byte at the end of the data has no run length";
      return false;
    }
    const uint8_t run = compressed[at++];
    if (run == 0) {
      error = "a zero run of length 0";
      return false;
    }
    if (out.size() + run > rowBytes) {
      error =
          "a zero run of " + std::to_string(run) + " bytes runs past the row's " + std::to_string(rowBytes) + " bytes";
      return false;
    }
    out.insert(out.end(), run, 0);
  }
  used = at;
  return true;
}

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

namespace {

// Expands every row once to check it (one row's bytes at a time), and records where each
// starts and ends in `vis.compressed`.
bool checkRows(std::span<const uint8_t> data, std::span<const uint32_t> offsets, Visibility& vis, const char* unit,
               std::string& error) {
  const uint32_t rows = static_cast<uint32_t>(offsets.size());
  const uint32_t bits = vis.clusterCount;
  std::vector<uint8_t> row;
  std::vector<std::pair<uint32_t, uint32_t>> spans(rows);
  for (uint32_t c = 0; c < rows; ++c) {
    const uint32_t offset = offsets[c];
    const std::string where =
        std::string(unit) + " " + std::to_string(c) + "'s row (at data offset " + std::to_string(offset) + ")";
    if (offset >= data.size()) {
      error = where + " starts past the end of the " + byteCount(data.size()) + " of row data";
      return false;
    }
    size_t used = 0;
    std::string rowError;
    if (!expandRow(data.subspan(offset), vis.rowBytes(), row, used, rowError)) {
      error = where + ": " + rowError;
      return false;
    }
    if (bits % 8 != 0 && (row.back() >> (bits % 8)) != 0) {
      error = where + " sets bits past the last " + unit;
      return false;
    }
    if (!(row[c / 8] >> (c % 8) & 1)) {
      error = std::string(unit) + " " + std::to_string(c) + "'s row does not hold the " + unit + " itself";
      return false;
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
  return true;
}

bool decodeLeafRows(std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& vis, std::string& error) {
  if (bytes.size() < kOldHeaderBytes) {
    error = "the lump is " + std::to_string(bytes.size()) + " bytes, shorter than its 8-byte header";
    return false;
  }
  ByteReader header(bytes);
  const uint32_t count = header.u32();
  const uint32_t mode = header.u32();
  if (count != leafCount) {
    error = "the lump has rows for " + std::to_string(count) + " leaves, the tree has " + std::to_string(leafCount);
    return false;
  }
  if (!knownMode(mode, error)) return false;
  if ((bytes.size() - kOldHeaderBytes) / 4 < count) {
    error = "the offset table of " + std::to_string(count) + " leaves runs past the lump's " +
            std::to_string(bytes.size()) + " bytes";
    return false;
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
      error = where + " starts past the end of the " + byteCount(data.size()) + " of row data";
      return false;
    }
    size_t used = 0;
    std::string rowError;
    if (!expandRow(data.subspan(offset), leafRowBytes, row, used, rowError)) {
      error = where + ": " + rowError;
      return false;
    }
    if (count % 8 != 0 && (row.back() >> (count % 8)) != 0) {
      error = where + " sets bits past the last leaf";
      return false;
    }
    if (!(row[leaf / 8] >> (leaf % 8) & 1)) {
      error = "leaf " + std::to_string(leaf) + "'s row does not hold the leaf itself";
      return false;
    }
    mapped.assign(vis.rowBytes(), 0);
    for (uint32_t byte = 0; byte < leafRowBytes; ++byte) {
      for (uint32_t bits = row[byte]; bits; bits &= bits - 1) {
        const uint32_t other = byte * 8 + uint32_t(std::countr_zero(bits));
        const uint32_t to = vis.leafCluster[other];
        if (to == kNoCluster) {
          error = "leaf " + std::to_string(leaf) + "'s row names leaf " + std::to_string(other) +
                  ", which has no row (not an inside leaf)";
          return false;
        }
        mapped[to / 8] |= uint8_t(1u << (to % 8));
      }
    }
    vis.rowStart[c] = static_cast<uint32_t>(vis.compressed.size());
    compressRow(mapped, vis.compressed);
  }
  vis.rowStart[vis.clusterCount] = static_cast<uint32_t>(vis.compressed.size());
  return true;
}

}  // namespace

bool decodeVisibilityLump(uint32_t lumpType, std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& out,
                          std::string& error) {
  out = Visibility{};
  Visibility vis;
  if (lumpType == kLeafVisibilityLump) {
    if (!decodeLeafRows(bytes, leafCount, vis, error)) return false;
    out = std::move(vis);
    return true;
  }
  if (bytes.size() < kHeaderBytes) {
    error = "the lump is " + std::to_string(bytes.size()) + " bytes, shorter than its 12-byte header";
    return false;
  }
  ByteReader header(bytes);
  const uint32_t count = header.u32();
  const uint32_t mode = header.u32();
  const uint32_t clusters = header.u32();
  if (count != leafCount) {
    error = "the lump has clusters for " + std::to_string(count) + " leaves, the tree has " + std::to_string(leafCount);
    return false;
  }
  if (!knownMode(mode, error)) return false;
  if (clusters > count) {
    error = "the lump has " + std::to_string(clusters) + " clusters, more than the tree's " + std::to_string(count) +
            " leaves";
    return false;
  }
  if ((bytes.size() - kHeaderBytes) / 4 < size_t(count) + clusters) {
    error = "the cluster and offset tables (" + std::to_string(count) + " leaves, " + std::to_string(clusters) +
            " clusters) run past the lump's " + std::to_string(bytes.size()) + " bytes";
    return false;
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
      error =
          "leaf " + std::to_string(leaf) + " names cluster " + std::to_string(c) + " of " + std::to_string(clusters);
      return false;
    }
    vis.leafCluster[leaf] = c;
    if (c != kNoCluster) held[c] = 1;
  }
  for (uint32_t c = 0; c < clusters; ++c) {
    if (!held[c]) {
      error = "cluster " + std::to_string(c) + " holds no leaf";
      return false;
    }
  }
  std::vector<uint32_t> offsets(clusters);
  for (uint32_t& offset : offsets) offset = tables.u32();
  const std::span<const uint8_t> data = bytes.subspan(kHeaderBytes + 4 * (size_t(count) + clusters));
  if (!checkRows(data, offsets, vis, "cluster", error)) return false;
  out = std::move(vis);
  return true;
}

}  // namespace gbsp
