// glTF 2.0 brushes: .gltf (JSON with data: URIs or buffer files beside it) and .glb, with
// KHR_draco_mesh_compression and KHR_mesh_quantization. See docs/gltf.md.
//
// Every node with a mesh in the chosen scene is one brush: its primitives' triangles in
// world space (the whole node hierarchy applied, winding reversed where the transform
// mirrors, normals by the inverse transpose). The brush is named by the node's name, or by
// its path "scene/parent/child" when the name is missing or shared with another mesh node.
// Materials are named by the glTF materials. Node extras with a "classname" carry entity
// key/values: on a mesh node they become the brush's entity, on a node without a mesh a
// point entity at the node's world position.
//
// Untrusted input: files and buffers are size-capped, buffer URIs must be data: URIs or
// relative paths inside the model's folder, JSON nesting is bounded, every buffer view and
// accessor range is checked with overflow-checked arithmetic before a byte is read, and no
// image is ever decoded. Errors name the file and the JSON path.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "gbsp/model/diagnostics.h"
#include "gbsp/model/map.h"

namespace gbsp {

struct GltfOptions {
  int scene = -1;  // the scene to read; -1: the file's default scene (or the first)
};

// Reads a .gltf or .glb file. Throws Error(BadInput) on malformed or unsafe content and
// Error(Io) when the file or one of its buffer files cannot be read.
Map readGltfFile(const std::string& path, const GltfOptions& options, Diagnostics& diagnostics);

// Parses glTF bytes (JSON or GLB, told apart by the GLB magic). `fileName` is used in
// diagnostics; relative buffer URIs are resolved inside `folder`.
Map parseGltf(std::span<const uint8_t> bytes, const std::string& fileName, const std::string& folder,
              const GltfOptions& options, Diagnostics& diagnostics);

}  // namespace gbsp
