// libFuzzer target: the glTF reader (JSON or GLB, Draco included) and coplanar merging on
// arbitrary bytes. Both must either succeed or throw gbsp::Error; anything else (a crash, a
// sanitizer report, another exception) is a bug. Buffer URIs resolve in a folder that does
// not exist, so only data: URIs and the GLB BIN chunk can supply bytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "gbsp/formats/gltf/gltf_reader.h"
#include "gbsp/mesh/merge_coplanar.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gbsp::Diagnostics diagnostics;
  try {
    const gbsp::Map map = gbsp::parseGltf(std::span<const uint8_t>(data, size), "fuzz.glb",
                                          "/nonexistent-gbsp-fuzz-folder", gbsp::GltfOptions{}, diagnostics);
    gbsp::MergeReport report;
    const gbsp::Map merged = gbsp::mergeCoplanarTriangles(map, &report);
    // Merging never adds faces.
    if (merged.faceCount() > map.faceCount()) __builtin_trap();
  } catch (const gbsp::Error&) {
    // Rejected input: the expected outcome for most fuzzed bytes.
  }
  return 0;
}
