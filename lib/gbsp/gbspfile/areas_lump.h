// The Quake 2 lumps' codec (docs/gbsp-format.md): the areas lump (type 21, the world's areas of
// gbsp/vis/areas.h) and the brush content bits lump (type 22, each world brush's Quake 2 content
// bits as written, BrushRecord::quake2Contents). Both are optional: a file without them (every
// Quake 1, OBJ and glTF level, and every file written before them) decodes as before.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/gbspfile/decode_status.h"
#include "gbsp/vis/areas.h"

namespace gbsp {

inline constexpr uint32_t kAreasLump = 21, kBrushQuake2ContentsLump = 22;

// Areas lump: u32 area count, u32 leaf count, u32 portal count, u32 zero; per leaf its area
// (u32, 0 none); per areaportal k + 1 its two areas (u32, u32).
std::vector<uint8_t> encodeAreasLump(const Areas& areas);
// Decodes and validates it against a tree of `leafCount` leaves: the leaf count that of the
// tree, every area at most the area count, every area 1 .. count holding a leaf.
DecodeStatus decodeAreasLump(std::span<const uint8_t> bytes, uint32_t leafCount, Areas& out);

// The brushes' Quake 2 content bits (BrushRecord::quake2Contents) when any is set, else empty
// (no lump).
std::vector<uint32_t> brushQuake2Contents(const Tree& tree);
// Brush content bits lump: u32 brush count, u32 zero, then per brush its bits (u32).
std::vector<uint8_t> encodeBrushQuake2ContentsLump(std::span<const uint32_t> bits);
// Decodes it against a tree of `brushCount` brushes (the count must be the tree's).
DecodeStatus decodeBrushQuake2ContentsLump(std::span<const uint8_t> bytes, uint32_t brushCount,
                                           std::vector<uint32_t>& out);

}  // namespace gbsp
