// The potentially visible set (PVS): for each leaf a level is made of (SealCheck::inside),
// the leaves a viewer anywhere in it might see, computed from the portals between them.
//
//   computeVisibility   PortalGraph + inside leaves → one bit row per leaf
//   encode/decode       the rows, zero-run compressed, as the .gbsp Visibility lump
//
// Two modes, both conservative (a leaf that some unblocked segment reaches is never left
// out):
//   fast   per directed portal, a flood through the portals that reach beyond the tolerance
//          in front of it and that it reaches beyond the tolerance behind (the only ones a
//          line through it can cross later, but for lines within the tolerance of its plane)
//   full   the portal flow with separating planes: a line from the source portal through
//          each portal of the chain bounds where the next portal can be seen, and the
//          windings are clipped accordingly (Quake's vis, within the fast mode's sets), with
//          a bounded amount of work per leaf
// Every clip of the full mode keeps what lies within the tree's tolerance of the kept side,
// so rounding can only widen its result. Rows are made symmetric (a sees b exactly when b sees a) and every
// inside leaf sees itself. Deterministic for any thread count (each directed portal's flow
// is independent of the others').
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/portals/portals.h"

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

struct VisOptions {
  VisMode mode = VisMode::Full;
  double epsilon = 0.0;  // the tree's distance tolerance (Tree::epsilon)
  uint32_t threads = 0;  // 0: all cores; the result never depends on it
  // Full mode: at most this many flow steps (leaves entered) per passage (0: no limit). A
  // passage that runs out takes every leaf its open chains could still reach (by the sets
  // known) as visible: looser, still conservative, and the same for any thread count.
  uint64_t maxFlowSteps = 4096;
};

struct VisReport {
  uint32_t insideLeaves = 0;        // leaves with a row
  uint32_t portals = 0;             // portals between two inside leaves
  uint64_t flowSteps = 0;           // full mode: portals entered by the flow (a measure of its work)
  uint32_t passagesOverBudget = 0;  // full mode: passages whose flow stopped at VisOptions::maxFlowSteps
};

// The PVS of the inside leaves (`inside[leaf]`, one entry per leaf of the graph). Mode None
// gives an empty Visibility. Never prints; uses its own TBB arena when threads is set.
Visibility computeVisibility(const PortalGraph& graph, const std::vector<uint8_t>& inside, const VisOptions& options,
                             VisReport* report = nullptr);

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
