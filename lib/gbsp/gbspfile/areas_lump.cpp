#include "gbsp/gbspfile/areas_lump.h"

#include <string>

#include "gbsp/gbspfile/byte_codec.h"

namespace gbsp {

namespace {

constexpr size_t kAreasHeaderSize = 16, kBrushBitsHeaderSize = 8;

DecodeStatus failure(const std::string& message) { return decodeFailure(message); }

}  // namespace

std::vector<uint8_t> encodeAreasLump(const Areas& areas) {
  ByteWriter w;
  w.u32(areas.count);
  w.u32(static_cast<uint32_t>(areas.leafAreas.size()));
  w.u32(static_cast<uint32_t>(areas.portals.size()));
  w.u32(0);
  for (uint32_t area : areas.leafAreas) w.u32(area);
  for (const auto& sides : areas.portals) {
    w.u32(sides[0]);
    w.u32(sides[1]);
  }
  return w.take();
}

DecodeStatus decodeAreasLump(std::span<const uint8_t> bytes, uint32_t leafCount, Areas& out) {
  out = Areas{};
  if (bytes.size() < kAreasHeaderSize) {
    return failure(std::to_string(bytes.size()) + " bytes, shorter than its 16-byte header");
  }
  ByteReader r(bytes);
  const uint32_t count = r.u32(), leaves = r.u32(), portals = r.u32();
  if (r.u32() != 0) return failure("reserved header field is not zero");
  if (leaves != leafCount) {
    return failure("lists " + std::to_string(leaves) + " leaves, the tree has " + std::to_string(leafCount));
  }
  if ((uint64_t(leaves) + 2 * uint64_t(portals)) * 4 != bytes.size() - kAreasHeaderSize) {
    return failure("is " + std::to_string(bytes.size()) + " bytes, not the header, " + std::to_string(leaves) +
                   " leaf areas and " + std::to_string(portals) + " portals");
  }
  if (count > leaves) return failure(std::to_string(count) + " areas, more than the leaves");
  out.count = count;
  out.leafAreas.resize(leaves);
  std::vector<uint8_t> used(size_t(count) + 1, 0);
  for (uint32_t leaf = 0; leaf < leaves; ++leaf) {
    const uint32_t area = r.u32();
    if (area > count) {
      return failure("leaf " + std::to_string(leaf) + " is in area " + std::to_string(area) + " of " +
                     std::to_string(count));
    }
    out.leafAreas[leaf] = area;
    used[area] = 1;
  }
  for (uint32_t area = 1; area <= count; ++area) {
    if (!used[area]) return failure("area " + std::to_string(area) + " holds no leaf");
  }
  out.portals.resize(portals);
  for (uint32_t p = 0; p < portals; ++p) {
    out.portals[p] = {r.u32(), r.u32()};
    if (out.portals[p][0] > count || out.portals[p][1] > count) {
      return failure("areaportal " + std::to_string(p + 1) + " names an area beyond " + std::to_string(count));
    }
  }
  if (!r.ok()) return failure(r.error());
  return {};
}

std::vector<uint32_t> brushQuake2Contents(const Tree& tree) {
  std::vector<uint32_t> bits;
  bool any = false;
  bits.reserve(tree.brushes.size());
  for (const BrushRecord& brush : tree.brushes) {
    bits.push_back(brush.quake2Contents);
    any = any || brush.quake2Contents != 0;
  }
  if (!any) bits.clear();
  return bits;
}

std::vector<uint8_t> encodeBrushQuake2ContentsLump(std::span<const uint32_t> bits) {
  ByteWriter w;
  w.u32(static_cast<uint32_t>(bits.size()));
  w.u32(0);
  for (uint32_t b : bits) w.u32(b);
  return w.take();
}

DecodeStatus decodeBrushQuake2ContentsLump(std::span<const uint8_t> bytes, uint32_t brushCount,
                                           std::vector<uint32_t>& out) {
  out.clear();
  if (bytes.size() < kBrushBitsHeaderSize) {
    return failure(std::to_string(bytes.size()) + " bytes, shorter than its 8-byte header");
  }
  ByteReader r(bytes);
  const uint32_t count = r.u32();
  if (r.u32() != 0) return failure("reserved header field is not zero");
  if (count != brushCount) {
    return failure("lists " + std::to_string(count) + " brushes, the tree has " + std::to_string(brushCount));
  }
  if (uint64_t(count) * 4 != bytes.size() - kBrushBitsHeaderSize) {
    return failure("is " + std::to_string(bytes.size()) + " bytes, not the header and " + std::to_string(count) +
                   " brushes");
  }
  out.resize(count);
  for (uint32_t& b : out) b = r.u32();
  if (!r.ok()) return failure(r.error());
  return {};
}

}  // namespace gbsp
