// libFuzzer target: the Quake .map reader (tokenizer, parser, brushes from planes with the
// exact fallback, texture projection, contents) and the input preparation stage on
// arbitrary bytes. Both must either succeed or throw gbsp::Error; anything else (a crash, a
// sanitizer report, another exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gbsp/bsp/prepare.h"
#include "gbsp/formats/quake/quake_map_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  gbsp::Diagnostics diagnostics;
  try {
    const gbsp::Map map = gbsp::parseQuakeMap(text, "fuzz.map", diagnostics);
    // Every face of a built brush is a convex polygon with at least 3 finite vertices.
    for (const gbsp::Brush& brush : map.brushes) {
      for (const gbsp::Face& face : brush.faces) {
        if (face.vertices.size() < 3) __builtin_trap();
        for (const gbsp::Vertex& v : face.vertices) {
          if (!gbsp::isFinite(v.position)) __builtin_trap();
        }
      }
    }
    const gbsp::PreparedInput input = gbsp::prepareInput(map, diagnostics);
    for (const gbsp::BuildPolygon& polygon : input.polygons) {
      if (polygon.vertices.size() < 3) __builtin_trap();
    }
  } catch (const gbsp::Error&) {
    // Rejected input: the expected outcome for most fuzzed bytes.
  }
  return 0;
}
