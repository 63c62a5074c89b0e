// Quake .map input (docs/quake-map.md): the dialects TrenchBroom writes — Quake 1 standard,
// Valve 220 and Quake 2 (the three trailing content/surface/value numbers) — with `//`
// comments, quoted strings with \" and \\ escapes and CRLF line ends. Quake 3 brushDef and
// patchDef are rejected.
//
// Every brush becomes a Brush named as the shared OBJ levels name it: "brush_E_B" for the
// world, "brush_E_B_<classname>" for brush entities (E, B: TrenchBroom's entity and brush
// numbers, from 0), with its faces computed from its planes (brush_builder.h), texel UVs and
// the raw texinfo, and its contents (model/contents.h). Every entity becomes a MapEntity
// (Map::entities: its number, key/values, origin, the line of its '{', its brushes): the
// point entities first, then worldspawn and the brush entities (func_group too), so the
// entity lump holds every entity of the file. Keys and values are kept as the file's bytes; a
// repeated key keeps its first place and takes its last value (as Quake reads an entity).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

namespace quake {
inline constexpr size_t kMaxPlanesPerBrush = 256;
inline constexpr size_t kMaxEntities = 65536;
inline constexpr size_t kMaxBrushes = 1u << 20;
inline constexpr double kMaxCoordinate = 1048576.0;  // 2^20: |plane point coordinate|
inline constexpr double kMaxTextureNumber = 1e9;     // |offset|, |rotation|, |scale|, |axis component|
// |scale| unless 0: texel coordinates stay below 1e9 × 2^20 × √3 / 1e-9 ≈ 2e24 + 1e9, finite
// as floats (a scale of 1e-300 would give infinities).
inline constexpr double kMinTextureScale = 1e-9;
// The bytes of every key and value of the file together (real maps hold a few MB).
inline constexpr size_t kMaxEntityBytes = size_t(256) << 20;
// Side tests decided with rational arithmetic in the whole file (each costs microseconds; real
// levels need a few per brush, only planes built to meet in one point need many).
inline constexpr uint64_t kMaxExactDecisions = 1u << 18;
}  // namespace quake

struct QuakeMapOptions {
  // Keep the faces of hint, skip and origin brushes too (by default such a brush is kept with
  // its contents but without faces, so it adds nothing to the tree). Clip and trigger brushes
  // always keep theirs: never drawn (contentsNeverDrawn), they give their leaves contents.
  bool keepInvisibleFaces = false;
  uint64_t maxExactDecisions = quake::kMaxExactDecisions;
  // When set, receives how many side tests needed exact arithmetic.
  uint64_t* exactDecisions = nullptr;
};

// Parses .map text. Throws Error(BadInput) naming the file, line and column on malformed
// input; brushes that cannot be built are dropped with a warning naming "entity E, brush B".
Map parseQuakeMap(std::string_view text, const std::string& fileName, Diagnostics& diagnostics,
                  const QuakeMapOptions& options = {});

}  // namespace gbsp
