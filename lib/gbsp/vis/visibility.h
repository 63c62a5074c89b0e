// The potentially visible set as a .gbsp file holds it: one bit row per vis cluster, zero-run
// compressed. This is the part of lib/gbsp/vis a program that reads a .gbsp needs (it is in
// gbsp_reader); computing the rows from the portals is gbsp/vis/vis.h, the lump's codec
// gbsp/gbspfile/visibility_lump.h.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gbsp {

enum class VisMode : uint32_t {
  None = 0,  // no PVS (an unsealed level, or --vis none)
  Fast = 1,
  Full = 2,
};

// "none", "fast", "full"; and back (false for another name).
std::string_view visModeName(VisMode mode);
bool parseVisMode(std::string_view name, VisMode& mode);

inline constexpr uint32_t kNoCluster = 0xFFFFFFFFu;  // a leaf without a PVS row (solid, sky, outside)

// The potentially visible set of a level, per vis cluster (lib/gbsp/vis/clusters.h: the leaves
// below one structural leaf). Each inside leaf belongs to one cluster; each cluster has one bit
// row over the clusters: bit b of cluster a's row (byte b / 8, bit b % 8, least significant
// first) is set when cluster b is potentially visible from cluster a. Leaves that are not
// inside (solid, sky, reached by the outside) have no cluster and appear in no row.
//
// The rows are kept as stored, zero-run compressed (see the lump below), and read on demand:
// the memory is the lump's size, not clusters² bits, and a look-up scans one compressed row.
struct Visibility {
  VisMode mode = VisMode::None;
  uint32_t leafCount = 0;
  uint32_t clusterCount = 0;
  std::vector<uint32_t> leafCluster;  // per leaf: its cluster, or kNoCluster
  std::vector<uint32_t> rowStart;     // per cluster and one more: row c is compressed[rowStart[c], rowStart[c + 1])
  std::vector<uint8_t> compressed;

  bool empty() const { return mode == VisMode::None; }
  uint32_t rowBytes() const { return (clusterCount + 7) / 8; }
  bool hasRow(uint32_t leaf) const { return cluster(leaf) != kNoCluster; }
  uint32_t cluster(uint32_t leaf) const { return leaf < leafCluster.size() ? leafCluster[leaf] : kNoCluster; }
  // Whether cluster `to` is potentially visible from cluster `from` (false out of range).
  bool clusterVisible(uint32_t from, uint32_t to) const;
  // Whether leaf `to` is potentially visible from leaf `from`: their clusters are (false when
  // either has none).
  bool visible(uint32_t from, uint32_t to) const { return clusterVisible(cluster(from), cluster(to)); }
  // Cluster c's row, expanded (rowBytes() bytes; all zero for a cluster out of range).
  void expandClusterRow(uint32_t cluster, std::vector<uint8_t>& bits) const;
  std::vector<uint32_t> visibleClusters(uint32_t cluster) const;  // increasing
  // The leaves visible from `leaf` (every leaf of every visible cluster), increasing.
  std::vector<uint32_t> visibleLeaves(uint32_t leaf) const;
  uint32_t visibleCount(uint32_t leaf) const;  // visibleLeaves(leaf).size()
  // visibleCount of every leaf at once (0 for a leaf without a cluster), each row read once.
  std::vector<uint32_t> visibleCounts() const;
  std::vector<uint32_t> clusterLeaves(uint32_t cluster) const;  // the leaves of one cluster, increasing

  // Sets the rows from a dense table (clusterCount rows of rowBytes() bytes each), compressing
  // them; leafCluster and clusterCount must be set.
  void setRows(std::span<const uint8_t> dense);
};

// The figures bspc and bspinfo report.
struct VisStats {
  uint32_t leavesWithVis = 0;
  uint32_t clusters = 0;
  double averageVisible = 0.0;  // leaves, over the leaves with a row
  uint32_t maxVisible = 0;
  double averageVisibleClusters = 0.0;  // over the clusters
  uint32_t maxVisibleClusters = 0;
};
VisStats visibilityStats(const Visibility& visibility);

// Zero-run compression of one row, and its inverse (false when `compressed` does not expand
// to exactly `rowBytes` bytes; `used` receives the bytes read).
void compressRow(std::span<const uint8_t> row, std::vector<uint8_t>& out);
bool expandRow(std::span<const uint8_t> compressed, uint32_t rowBytes, std::vector<uint8_t>& out, size_t& used,
               std::string& error);

}  // namespace gbsp
