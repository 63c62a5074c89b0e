#include "map_input.h"

#include <algorithm>
#include <cctype>

#include "gltf/gltf_reader.h"
#include "io/file_io.h"
#include "obj/obj_reader.h"
#include "quake/quake_map_reader.h"

namespace gbsp {

namespace {
std::string lowerExtension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

Map readMapFile(const std::string& path, const InputOptions& options, Diagnostics& diagnostics) {
  const std::string ext = lowerExtension(path);
  if (ext == "obj") return readObjFile(path, diagnostics);
  if (ext == "gltf" || ext == "glb") return readGltfFile(path, GltfOptions{options.scene}, diagnostics);
  if (ext == "map") return parseQuakeMap(readFileText(path), path, diagnostics);
  throwInputError(path, 0, "", "unsupported input format '." + ext + "' (expected .obj, .gltf, .glb or .map)");
}

}  // namespace gbsp
