// Reads a map in any supported input format, chosen by the file's extension.
#pragma once

#include <string>

#include "model/diagnostics.h"
#include "model/map.h"

namespace gbsp {

struct InputOptions {
  int scene = -1;  // glTF: the scene to read (-1: the default scene)
};

// Throws Error(BadInput) for an unsupported extension or malformed content, Error(Io) when
// the file cannot be read.
Map readMapFile(const std::string& path, const InputOptions& options, Diagnostics& diagnostics);

}  // namespace gbsp
