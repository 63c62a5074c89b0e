#include "gbsp/formats/map_input.h"

#include <algorithm>
#include <cctype>

#include "gbsp/formats/gltf/gltf_reader.h"
#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/io/file_io.h"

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
  if (!options.format.empty()) {
    if (options.format != "obj" && options.format != "gltf" && options.format != "glb" && options.format != "map") {
      throwInputError(path, 0, "", "unknown input format '" + options.format + "' (expected obj, gltf, glb or map)");
    }
    if (options.format == "obj") return readObjFile(path, diagnostics, ObjOptions{options.threads});
    if (options.format == "map") return parseQuakeMap(readFileText(path), path, diagnostics);
    return readGltfFile(path, GltfOptions{options.scene}, diagnostics);
  }
  const std::string ext = lowerExtension(path);
  if (ext == "obj") return readObjFile(path, diagnostics, ObjOptions{options.threads});
  if (ext == "gltf" || ext == "glb") return readGltfFile(path, GltfOptions{options.scene}, diagnostics);
  if (ext == "map") return parseQuakeMap(readFileText(path), path, diagnostics);
  if (ext.empty()) {
    throwInputError(path, 0, "",
                    "the name has no extension to tell its format by (.obj, .gltf, .glb or .map); name it with "
                    "--format obj|gltf|glb|map");
  }
  throwInputError(path, 0, "", "unsupported input format '." + ext + "' (expected .obj, .gltf, .glb or .map)");
}

Map readMapBytes(std::span<const uint8_t> bytes, const std::string& name, const std::string& folder,
                 const InputOptions& options, Diagnostics& diagnostics) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  Map map;
  if (options.format == "obj") {
    map = parseObj(text, name, diagnostics, ObjOptions{options.threads});
  } else if (options.format == "map") {
    map = parseQuakeMap(text, name, diagnostics);
  } else if (options.format == "gltf" || options.format == "glb") {
    map = parseGltf(bytes, name, folder, GltfOptions{options.scene}, diagnostics);
  } else {
    throwInputError(name, 0, "",
                    options.format.empty()
                        ? std::string("the input format is not named (--format obj|gltf|glb|map)")
                        : "unknown input format '" + options.format + "' (expected obj, gltf, glb or map)");
  }
  return map;
}

}  // namespace gbsp
