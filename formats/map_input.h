// Reads a map in any supported input format, chosen by the file's extension or named.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

struct InputOptions {
  int scene = -1;        // glTF: the scene to read (-1: the default scene)
  std::string format;    // obj, gltf, glb or map; empty: from the file's extension
  unsigned threads = 0;  // OBJ: the reader's threads (0: one per core); the map is the same for any
};

// The input formats, as InputOptions::format names them.
inline constexpr const char* kInputFormats[] = {"obj", "gltf", "glb", "map"};

// Throws Error(BadInput) for an unsupported extension or format or malformed content,
// Error(Io) when the file cannot be read.
Map readMapFile(const std::string& path, const InputOptions& options, Diagnostics& diagnostics);

// The same from bytes already read (standard input): `name` stands for the file in messages,
// and a glTF file's relative buffer URIs are resolved inside `folder`. options.format must
// name the format.
Map readMapBytes(std::span<const uint8_t> bytes, const std::string& name, const std::string& folder,
                 const InputOptions& options, Diagnostics& diagnostics);

}  // namespace gbsp
