// The input model every reader (OBJ, glTF, Quake .map) produces and the build consumes: brushes made
// of polygonal faces, materials by index, and where each face came from for diagnostics.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "gbsp/geom/polygon.h"
#include "gbsp/geom/tolerance.h"

namespace gbsp {

inline constexpr uint32_t kNoMaterial = 0xFFFFFFFFu;
// Brush::entity of a brush whose reader does not say which entity it belongs to.
inline constexpr uint32_t kNoEntity = 0xFFFFFFFFu;

// Which per-vertex attributes a face carries.
enum AttributeFlags : uint32_t {
  kHasNormal = 1u << 0,
  kHasUv = 1u << 1,
};

// The texture alignment of a Quake .map face as written (formats/quake, docs/quake-map.md):
// the standard projection (offsets, rotation, scale on an axis-aligned texture plane) or
// Valve 220 axes, and the three Quake 2 numbers when the face has them.
struct TextureInfo {
  bool present = false;                 // the face came with a texinfo (.map input)
  bool valve = false;                   // Valve 220: uAxis/vAxis and their offsets are given
  Vec3 uAxis, vAxis;                    // Valve 220 texture axes (unscaled)
  double uOffset = 0.0, vOffset = 0.0;  // offsets in texels (both dialects)
  double rotation = 0.0;                // degrees
  double uScale = 1.0, vScale = 1.0;    // as written (0 means 1)
  bool hasQuake2Flags = false;
  uint32_t contentFlags = 0, surfaceFlags = 0;
  int32_t value = 0;
};

struct Face {
  std::vector<Vertex> vertices;  // convex, counter-clockwise seen from the front
  uint32_t material = kNoMaterial;
  uint32_t attributes = 0;  // AttributeFlags
  uint32_t line = 0;        // source line (OBJ) or 0
  TextureInfo texinfo{};    // .map input only
};

struct Brush {
  std::string name;   // OBJ object/group name, glTF node name or path
  std::string group;  // OBJ group (class name for Quake brush entities), may be empty
  std::vector<Face> faces;
  uint32_t line = 0;      // where the brush starts in its source, or 0
  uint32_t contents = 0;  // a gbsp::Contents value (model/contents.h); 0 is Contents::Empty
  // The key/values of the brush entity this brush belongs to, when the reader finds them on
  // the brush itself (glTF node extras with a "classname"; classname first, then document
  // order; docs/gltf.md). Empty for world geometry and for OBJ (see Map::entityComments).
  std::vector<std::pair<std::string, std::string>> entityKeyValues{};
  // The entity the brush belongs to, by its number in the source file (Quake .map: TrenchBroom's
  // entity number, the key of its Map::entityComments entry), or kNoEntity. Only brushes with
  // an entity can leave the world for a submodel of their own (lib/gbsp/compile/models.h).
  uint32_t entity = kNoEntity;
};

// A point entity found in the geometry source (glTF node extras); key/values are kept as
// text in input order.
struct PointEntity {
  std::string name;
  std::vector<std::pair<std::string, std::string>> keyValues;
  Vec3 origin;
};

struct Map {
  std::string sourceFile;               // as given on the command line
  std::vector<std::string> inputFiles;  // every file read (for depfiles), sourceFile first
  std::vector<Brush> brushes;
  std::vector<std::string> materials;
  std::vector<PointEntity> pointEntities;
  // Brush entities' key/values as JSON text keyed by their object name, when a reader finds
  // them (OBJ "# entity N {...}" comments).
  std::vector<std::pair<std::string, std::string>> entityComments;
  // Brush entities' key/values as read, when a reader has them as text (Quake .map: worldspawn
  // and every entity with brushes, in file order), keyed by their entity number as
  // entityComments is. Keys and values are the file's bytes (Quake's high-bit characters
  // included); each key appears once (a repeated key keeps its first place and its last value,
  // as Quake reads it). The entity lump lists entityComments' entities, then these.
  struct EntityKeys {
    std::string entity;
    std::vector<std::pair<std::string, std::string>> keyValues;
  };
  std::vector<EntityKeys> entityKeys;

  // Whether the positions came from binary32 values that show rounding (showsFloat32Rounding)
  // and were then moved by a transform (a glTF node's): the world coordinates carry that
  // rounding though they are no binary32 values themselves. Set by the glTF reader; the
  // tolerance is then the float32 one (docs/epsilon-policy.md).
  bool float32Rounded = false;

  // The index of material `name`, added on first use.
  uint32_t internMaterial(const std::string& name);
  std::unordered_map<std::string, uint32_t> materialIndex;
  size_t faceCount() const;
};

// Whether a binary32 value looks rounded from a real number: it uses the lowest 8 of its 23
// stored mantissa bits and is not a multiple of 1/8. Integers and the 1/8-unit grid of a
// Quake level are never taken for rounding, whatever their size (past 2^16 an integer uses
// those bits; past 2^20 every binary32 value is a multiple of 1/8, so rounding there cannot
// be told from a grid: docs/epsilon-policy.md).
bool showsFloat32Rounding(float value);

// Whether the map's coordinates carry float32 rounding: Map::float32Rounded, or every finite
// coordinate is a float32 value and some show rounding (showsFloat32Rounding).
bool hasFloat32RoundedCoordinates(const Map& map);

// The map's geometric tolerance (docs/epsilon-policy.md): from its largest finite coordinate
// and whether its coordinates were rounded to float32. Input preparation and coplanar
// merging both use it.
Tolerance mapTolerance(const Map& map);

}  // namespace gbsp
