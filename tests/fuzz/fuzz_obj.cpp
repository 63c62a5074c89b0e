// libFuzzer target: the OBJ reader and the input preparation stage (validation, repair,
// convex partition, brush topology) on arbitrary bytes. Both must either succeed or throw
// gbsp::Error; anything else (a crash, a sanitizer report, another exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gbsp/bsp/prepare.h"
#include "gbsp/formats/obj/obj_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  gbsp::Diagnostics diagnostics;
  try {
    const gbsp::Map map = gbsp::parseObj(text, "fuzz.obj", diagnostics);
    const gbsp::PreparedInput input = gbsp::prepareInput(map, diagnostics);
    // Every polygon handed to the build is convex and has at least 3 vertices.
    for (const gbsp::BuildPolygon& polygon : input.polygons) {
      if (polygon.vertices.size() < 3) __builtin_trap();
    }
  } catch (const gbsp::Error&) {
    // Rejected input: the expected outcome for most fuzzed bytes.
  }
  return 0;
}
