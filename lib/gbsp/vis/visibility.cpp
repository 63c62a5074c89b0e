// The potentially visible set as stored: the bit rows' look-ups and their zero-run
// compression (lib/gbsp/vis/visibility.h). The lump's codec is in gbsp/gbspfile/visibility_lump.h.
#include "gbsp/vis/visibility.h"

#include <algorithm>
#include <bit>
#include <cstring>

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

}  // namespace gbsp
