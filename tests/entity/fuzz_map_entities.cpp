// libFuzzer target: the JSON entry points of the geometry sources (issue 13), on arbitrary
// bytes taken as JSON text:
//  1. as the JSON of an OBJ "# entity N {json}" comment, read by parseObj and compiled with
//     compileEntities;
//  2. as the extras of a glTF node in a minimal document, read by parseGltf and compiled.
// Both may only throw gbsp::Error (nesting beyond 64 levels, numbers beyond a double, bad
// keys); a crash, a stack overflow or another exception is a bug. (Manifests are fuzzed by
// fuzz_entities.)
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "gbsp/entity/manifest.h"
#include "gbsp/formats/gltf/gltf_reader.h"
#include "gbsp/formats/obj/obj_reader.h"

namespace {

void compile(const gbsp::Map& map) {
  gbsp::entity::EntitySources sources;
  sources.map = &map;
  gbsp::entity::ManifestOptions options;
  options.allowUnknownClasses = true;
  gbsp::Diagnostics diagnostics;
  (void)gbsp::entity::compileEntities(sources, options, diagnostics);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // One line: the comment ends at the first line break, as the OBJ reader reads it.
    std::string comment = "# entity 1 " + text.substr(0, text.find_first_of("\r\n")) + "\n";
    gbsp::Diagnostics diagnostics;
    compile(gbsp::parseObj(comment, "fuzz.obj", diagnostics));
  } catch (const gbsp::Error&) {
  }
  try {
    const std::string document =
        "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}], "
        "\"nodes\": [{\"name\": \"point\", \"extras\": " +
        text + "\n}]}";
    gbsp::Diagnostics diagnostics;
    const gbsp::Map map =
        gbsp::parseGltf(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(document.data()), document.size()),
                        "fuzz.gltf", "/nonexistent-gbsp-fuzz-folder", gbsp::GltfOptions{}, diagnostics);
    compile(map);
  } catch (const gbsp::Error&) {
  }
  return 0;
}
