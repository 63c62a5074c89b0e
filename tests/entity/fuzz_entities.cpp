// libFuzzer target: the two untrusted readers of lib/gbsp/entity on arbitrary bytes.
//  1. As an entity lump: decodeEntityLump must return a status (never throw, never read out
//     of bounds); a lump it accepts must print (canonical manifest, DOT) and encode to bytes
//     that decode to the same lump.
//  2. As a manifest: compileManifest may only throw gbsp::Error; a manifest it accepts must
//     encode to a lump that decodes to the same lump, and whose canonical manifest compiles
//     back to the same bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "gbsp/entity/canonical.h"
#include "gbsp/entity/manifest.h"
#include "gbsp/gbspfile/entity_lump.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gbsp::entity;
  {
    EntityLump lump;
    const gbsp::DecodeStatus status = decodeEntityLump(std::span<const uint8_t>(data, size), lump);
    if (status.ok) {
      (void)canonicalManifest(lump);
      for (const StateMachine& m : lump.stateMachines) (void)stateMachineDot(lump, m);
      EntityLump again;
      if (!decodeEntityLump(encodeEntityLump(lump), again).ok || !(again == lump)) __builtin_trap();
    } else if (status.message.empty()) {
      __builtin_trap();  // a rejection must say why
    }
  }
  gbsp::Diagnostics diagnostics;
  ManifestOptions options;
  options.allowUnknownClasses = true;
  EntityLump compiled;
  try {
    compiled = compileManifest("fuzz.ents.json", std::string_view(reinterpret_cast<const char*>(data), size), options,
                               diagnostics);
  } catch (const gbsp::Error&) {
    return 0;
  }
  const std::vector<uint8_t> bytes = encodeEntityLump(compiled);
  EntityLump decoded;
  if (!decodeEntityLump(bytes, decoded).ok || !(decoded == compiled)) __builtin_trap();
  gbsp::Diagnostics again;
  if (encodeEntityLump(compileManifest("canonical.json", canonicalManifest(decoded), options, again)) != bytes) {
    __builtin_trap();
  }
  return 0;
}
