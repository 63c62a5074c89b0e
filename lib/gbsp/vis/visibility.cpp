// The potentially visible set as stored: the bit rows' look-ups and the Visibility lump's
// codec (lib/gbsp/vis/visibility.h, docs/gbsp-format.md), in the little-endian fields of the
// .gbsp codec (gbsp/format/byte_codec.h).
#include "gbsp/vis/visibility.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "gbsp/format/byte_codec.h"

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

std::vector<uint32_t> Visibility::visibleLeaves(uint32_t leaf) const {
  std::vector<uint32_t> leaves;
  if (leaf >= leafCount) return leaves;
  const std::span<const uint8_t> bits = row(leaf);
  for (uint32_t byte = 0; byte < rowBytes; ++byte) {
    for (uint32_t bit = 0; bit < 8; ++bit) {
      if (bits[byte] >> bit & 1) leaves.push_back(byte * 8 + bit);
    }
  }
  return leaves;
}

uint32_t Visibility::visibleCount(uint32_t leaf) const {
  if (leaf >= leafCount) return 0;
  uint32_t count = 0;
  for (uint8_t byte : row(leaf)) count += uint32_t(std::popcount(unsigned(byte)));
  return count;
}

VisStats visibilityStats(const Visibility& visibility) {
  VisStats stats;
  if (visibility.empty()) return stats;
  uint64_t total = 0;
  for (uint32_t leaf = 0; leaf < visibility.leafCount; ++leaf) {
    if (!visibility.hasRow[leaf]) continue;
    const uint32_t count = visibility.visibleCount(leaf);
    ++stats.leavesWithVis;
    total += count;
    stats.maxVisible = std::max(stats.maxVisible, count);
  }
  if (stats.leavesWithVis) stats.averageVisible = double(total) / double(stats.leavesWithVis);
  return stats;
}

namespace {

constexpr size_t kHeaderBytes = 8;  // leaf count, mode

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
  std::vector<uint8_t> data;
  std::vector<uint32_t> offsets(visibility.leafCount, kNoVisRow);
  for (uint32_t leaf = 0; leaf < visibility.leafCount; ++leaf) {
    if (!visibility.hasRow[leaf]) continue;
    offsets[leaf] = static_cast<uint32_t>(data.size());
    compressRow(visibility.row(leaf), data);
  }
  ByteWriter out;
  out.buffer().reserve(kHeaderBytes + 4 * size_t(visibility.leafCount) + data.size());
  out.u32(visibility.leafCount);
  out.u32(uint32_t(visibility.mode));
  for (uint32_t offset : offsets) out.u32(offset);
  out.bytes(data);
  return out.take();
}

bool decodeVisibilityLump(std::span<const uint8_t> bytes, uint32_t leafCount, Visibility& out, std::string& error) {
  out = Visibility{};
  if (bytes.size() < kHeaderBytes) {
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
  if (mode != uint32_t(VisMode::Fast) && mode != uint32_t(VisMode::Full)) {
    error = "unknown mode " + std::to_string(mode) + " (expected 1, fast, or 2, full)";
    return false;
  }
  if ((bytes.size() - kHeaderBytes) / 4 < count) {
    error = "the offset table of " + std::to_string(count) + " leaves runs past the lump's " +
            std::to_string(bytes.size()) + " bytes";
    return false;
  }
  ByteReader offsets(bytes.subspan(kHeaderBytes, 4 * size_t(count)));
  const std::span<const uint8_t> data = bytes.subspan(kHeaderBytes + 4 * size_t(count));
  Visibility vis;
  vis.mode = VisMode(mode);
  vis.leafCount = count;
  vis.rowBytes = (count + 7) / 8;
  vis.hasRow.assign(count, 0);
  vis.rows.assign(size_t(count) * vis.rowBytes, 0);
  std::vector<uint8_t> row;
  for (uint32_t leaf = 0; leaf < count; ++leaf) {
    const uint32_t offset = offsets.u32();
    if (offset == kNoVisRow) continue;
    const std::string where = "leaf " + std::to_string(leaf) + "'s row (at data offset " + std::to_string(offset) + ")";
    if (offset >= data.size()) {
      error = where + " starts past the end of the " + std::to_string(data.size()) + " bytes of row data";
      return false;
    }
    size_t used = 0;
    std::string rowError;
    if (!expandRow(data.subspan(offset), vis.rowBytes, row, used, rowError)) {
      error = where + ": " + rowError;
      return false;
    }
    if (count % 8 != 0 && (row.back() >> (count % 8)) != 0) {
      error = where + " sets bits past the last leaf";
      return false;
    }
    vis.hasRow[leaf] = 1;
    std::memcpy(vis.rows.data() + size_t(leaf) * vis.rowBytes, row.data(), vis.rowBytes);
  }
  for (uint32_t leaf = 0; leaf < count; ++leaf) {
    if (!vis.hasRow[leaf]) continue;
    if (!vis.visible(leaf, leaf)) {
      error = "leaf " + std::to_string(leaf) + "'s row does not hold the leaf itself";
      return false;
    }
    const std::span<const uint8_t> bits = vis.row(leaf);
    for (uint32_t byte = 0; byte < vis.rowBytes; ++byte) {
      if (bits[byte] == 0) continue;
      for (uint32_t bit = 0; bit < 8; ++bit) {
        const uint32_t other = byte * 8 + bit;
        if ((bits[byte] >> bit & 1) && !vis.hasRow[other]) {
          error = "leaf " + std::to_string(leaf) + "'s row names leaf " + std::to_string(other) +
                  ", which has no row (not an inside leaf)";
          return false;
        }
      }
    }
  }
  out = std::move(vis);
  return true;
}

}  // namespace gbsp
