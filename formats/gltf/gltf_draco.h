// KHR_draco_mesh_compression: one primitive's Draco bit stream decoded into indexed
// triangles with the attributes the glTF primitive maps to Draco attribute ids.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gbsp/geom/vec.h"

namespace gbsp::gltf {

struct DracoPrimitive {
  std::vector<std::array<uint32_t, 3>> triangles;  // indices into the per-point arrays
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // empty when the primitive has no NORMAL
  std::vector<Vec2> uvs;      // empty when the primitive has no TEXCOORD_0
};

// Decodes `stream`. Attribute ids are the glTF extension's `attributes` values; -1 means
// the attribute is absent. Returns the reason when the stream does not decode to a mesh
// with those attributes (or holds more than `maxTriangles` triangles).
std::optional<std::string> decodeDracoPrimitive(std::span<const uint8_t> stream, int positionId, int normalId, int uvId,
                                                uint64_t maxTriangles, DracoPrimitive& out);

}  // namespace gbsp::gltf
