// Draco decoding for KHR_draco_mesh_compression (see gltf_draco.h). Draco applies its own
// dequantization while decoding, so positions come back as the encoder's grid values.
#include "gbsp/formats/gltf/gltf_draco.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

#include <cmath>

namespace gbsp::gltf {

namespace {

// Reads `components` values of every point of attribute `id` as doubles.
std::optional<std::string> readAttribute(const draco::Mesh& mesh, int id, int components, const char* name,
                                         std::vector<double>& values) {
  const draco::PointAttribute* attribute = mesh.GetAttributeByUniqueId(static_cast<uint32_t>(id));
  if (attribute == nullptr)
    return std::string("the stream has no attribute with id ") + std::to_string(id) + " (" + name + ")";
  if (attribute->num_components() < components) {
    return std::string(name) + " attribute has " + std::to_string(attribute->num_components()) + " components, needs " +
           std::to_string(components);
  }
  values.resize(static_cast<size_t>(mesh.num_points()) * components);
  float scratch[4] = {0, 0, 0, 0};
  for (uint32_t point = 0; point < mesh.num_points(); ++point) {
    const draco::AttributeValueIndex valueIndex = attribute->mapped_index(draco::PointIndex(point));
    if (valueIndex.value() >= attribute->size() ||
        !attribute->ConvertValue<float>(valueIndex, static_cast<int8_t>(components), scratch)) {
      return std::string(name) + " value of point " + std::to_string(point) + " cannot be read";
    }
    for (int c = 0; c < components; ++c) {
      if (!std::isfinite(scratch[c]))
        return std::string(name) + " value of point " + std::to_string(point) + " is not finite";
      values[static_cast<size_t>(point) * components + c] = scratch[c];
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> decodeDracoPrimitive(std::span<const uint8_t> stream, int positionId, int normalId, int uvId,
                                                uint64_t maxTriangles, DracoPrimitive& out) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(stream.data()), stream.size());
  draco::Decoder decoder;
  auto geometryType = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!geometryType.ok()) return "Draco stream header: " + geometryType.status().error_msg_string();
  if (geometryType.value() != draco::TRIANGULAR_MESH) return "the Draco stream holds a point cloud, not a mesh";
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) return "Draco decoding failed: " + decoded.status().error_msg_string();
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) return "Draco decoding gave no mesh";
  if (mesh->num_faces() > maxTriangles) {
    return "the Draco mesh has " + std::to_string(mesh->num_faces()) + " triangles, more than the limit of " +
           std::to_string(maxTriangles);
  }

  std::vector<double> values;
  if (auto problem = readAttribute(*mesh, positionId, 3, "POSITION", values)) return problem;
  out.positions.resize(mesh->num_points());
  for (size_t i = 0; i < out.positions.size(); ++i)
    out.positions[i] = Vec3{values[3 * i], values[3 * i + 1], values[3 * i + 2]};
  if (normalId >= 0) {
    if (auto problem = readAttribute(*mesh, normalId, 3, "NORMAL", values)) return problem;
    out.normals.resize(mesh->num_points());
    for (size_t i = 0; i < out.normals.size(); ++i)
      out.normals[i] = Vec3{values[3 * i], values[3 * i + 1], values[3 * i + 2]};
  }
  if (uvId >= 0) {
    if (auto problem = readAttribute(*mesh, uvId, 2, "TEXCOORD_0", values)) return problem;
    out.uvs.resize(mesh->num_points());
    for (size_t i = 0; i < out.uvs.size(); ++i) out.uvs[i] = Vec2{values[2 * i], values[2 * i + 1]};
  }
  out.triangles.resize(mesh->num_faces());
  for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      if (face[k].value() >= mesh->num_points()) return "triangle " + std::to_string(f) + " names a point out of range";
      out.triangles[f][k] = face[k].value();
    }
  }
  return std::nullopt;
}

}  // namespace gbsp::gltf
