// The potentially visible set as a .gbsp file holds it: one bit row per vis cluster, and the
// Visibility lump's codec. This is the part of lib/gbsp/vis a program that reads a .gbsp
// needs (it is in gbsp_reader); computing the rows from the portals is gbsp/vis/vis.h.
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
// row exactly its length, no bit past the last cluster, each row's own bit set. False with
// `error` saying what and where. The rows stay compressed (no clusters² allocation).
bool decodeVisibilityLump(uint32_t lumpType, std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& out,
                          std::string& error);

// Zero-run compression of one row, and its inverse (false when `compressed` does not expand
// to exactly `rowBytes` bytes; `used` receives the bytes read).
void compressRow(std::span<const uint8_t> row, std::vector<uint8_t>& out);
bool expandRow(std::span<const uint8_t> compressed, uint32_t rowBytes, std::vector<uint8_t>& out, size_t& used,
               std::string& error);

}  // namespace gbsp
