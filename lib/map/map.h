// The input model every reader (OBJ, glTF) produces and the build consumes: brushes made
// of polygonal faces, materials by index, and where each face came from for diagnostics.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "geom/polygon.h"

namespace gbsp {

inline constexpr uint32_t kNoMaterial = 0xFFFFFFFFu;

// Which per-vertex attributes a face carries.
enum AttributeFlags : uint32_t {
  kHasNormal = 1u << 0,
  kHasUv = 1u << 1,
};

struct Face {
  std::vector<Vertex> vertices;  // convex, counter-clockwise seen from the front
  uint32_t material = kNoMaterial;
  uint32_t attributes = 0;       // AttributeFlags
  uint32_t line = 0;             // source line (OBJ) or 0
};

struct Brush {
  std::string name;   // OBJ object/group name, glTF node name or path
  std::string group;  // OBJ group (class name for Quake brush entities), may be empty
  std::vector<Face> faces;
  uint32_t line = 0;  // where the brush starts in its source, or 0
  // The key/values of the brush entity this brush belongs to, when the reader finds them on
  // the brush itself (glTF node extras with a "classname"; classname first, then document
  // order; docs/gltf.md). Empty for world geometry and for OBJ (see Map::entityComments).
  std::vector<std::pair<std::string, std::string>> entityKeyValues{};
};

// A point entity found in the geometry source (glTF node extras); key/values are kept as
// text in input order.
struct PointEntity {
  std::string name;
  std::vector<std::pair<std::string, std::string>> keyValues;
  Vec3 origin;
};

struct Map {
  std::string sourceFile;              // as given on the command line
  std::vector<std::string> inputFiles; // every file read (for depfiles), sourceFile first
  std::vector<Brush> brushes;
  std::vector<std::string> materials;
  std::vector<PointEntity> pointEntities;
  // Brush entities' key/values as JSON text keyed by their object name, when a reader finds
  // them (OBJ "# entity N {...}" comments).
  std::vector<std::pair<std::string, std::string>> entityComments;

  // The index of material `name`, added on first use.
  uint32_t internMaterial(const std::string& name);
  std::unordered_map<std::string, uint32_t> materialIndex;
  size_t faceCount() const;
};

}  // namespace gbsp
