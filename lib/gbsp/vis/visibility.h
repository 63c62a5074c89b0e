// The potentially visible set as a .gbsp file holds it: one bit row per leaf, and the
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

// One bit row per leaf of the tree: bit b of row a (byte b / 8, bit b % 8, least
// significant first) is set when leaf b is potentially visible from leaf a. Leaves that are
// not inside (solid, sky, or reached by the outside) have a row of zeros and appear in no
// row.
struct Visibility {
  VisMode mode = VisMode::None;
  uint32_t leafCount = 0;
  uint32_t rowBytes = 0;        // (leafCount + 7) / 8
  std::vector<uint8_t> hasRow;  // per leaf: 1 for an inside leaf
  std::vector<uint8_t> rows;    // leafCount × rowBytes

  bool empty() const { return mode == VisMode::None; }
  std::span<const uint8_t> row(uint32_t leaf) const { return {rows.data() + size_t(leaf) * rowBytes, rowBytes}; }
  bool visible(uint32_t from, uint32_t to) const {
    return from < leafCount && to < leafCount && (rows[size_t(from) * rowBytes + to / 8] >> (to % 8) & 1) != 0;
  }
  void set(uint32_t from, uint32_t to) { rows[size_t(from) * rowBytes + to / 8] |= uint8_t(1u << (to % 8)); }
  void clear(uint32_t from, uint32_t to) { rows[size_t(from) * rowBytes + to / 8] &= uint8_t(~(1u << (to % 8))); }
  // The leaves visible from `leaf`, in increasing order.
  std::vector<uint32_t> visibleLeaves(uint32_t leaf) const;
  uint32_t visibleCount(uint32_t leaf) const;
};

// The figures bspc and bspinfo report.
struct VisStats {
  uint32_t leavesWithVis = 0;
  double averageVisible = 0.0;  // over the leaves with a row
  uint32_t maxVisible = 0;
};
VisStats visibilityStats(const Visibility& visibility);

// The Visibility lump (docs/gbsp-format.md): leaf count, mode, one offset per leaf into the
// compressed rows (kNoVisRow for a leaf without a row), then the rows, each a run of bytes in
// which a zero byte is followed by the number (1–255) of zero bytes it stands for.
inline constexpr uint32_t kNoVisRow = 0xFFFFFFFFu;
std::vector<uint8_t> encodeVisibilityLump(const Visibility& visibility);
// Decodes and validates the whole lump against a tree of `leafCount` leaves: every offset and
// run in range, every row exactly its length, no bit past the last leaf, each row's own bit
// set and no bit of a leaf without a row. False with `error` saying what and where.
bool decodeVisibilityLump(std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& out, std::string& error);

// Zero-run compression of one row, and its inverse (false when `compressed` does not expand
// to exactly `rowBytes` bytes; `used` receives the bytes read).
void compressRow(std::span<const uint8_t> row, std::vector<uint8_t>& out);
bool expandRow(std::span<const uint8_t> compressed, uint32_t rowBytes, std::vector<uint8_t>& out, size_t& used,
               std::string& error);

}  // namespace gbsp
