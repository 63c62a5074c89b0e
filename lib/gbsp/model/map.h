// The input model every reader (OBJ, glTF, Quake .map) produces and the build consumes: brushes made
// of polygonal faces, materials by index, and where each face came from for diagnostics.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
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
  // The face is drawn from both sides (a renderer does not cull it when it faces away): the
  // faces of liquids, and of the brushes of a `_mirrorinside 1` entity (docs/quake-map.md).
  kDrawnBothSides = 1u << 2,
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
  // Quake 2: the content bits its faces were written with, all of them (those the contents
  // rule gave no meaning to, and those a stronger bit outranked); 0 for other input.
  uint32_t quake2Contents = 0;
  // The entity the brush belongs to, by its number in the source file (MapEntity::number), or
  // kNoEntity: a Quake brush's entity, an OBJ object named brush_N_... after an "# entity N"
  // comment (docs/quake-map.md), a glTF mesh node under a node with a "classname"
  // (docs/gltf.md). Only brushes with an entity can leave the world for a submodel of their own
  // (lib/gbsp/compile/models.h).
  uint32_t entity = kNoEntity;
  // Face rules from the entity's keys (docs/quake-map.md, "Which faces are drawn"): where
  // coplanar faces of overlapping brushes compete, the higher chop order wins, then the later
  // brush (`_chop_order N`; `_chop 0` is -1); noClipFaces (`_noclipfaces 1`) keeps the faces
  // where brushes of the same contents touch.
  int32_t chopOrder = 0;
  bool noClipFaces = false;
};

// Where something is in an input file: the file as named and its line (0: not known).
struct SourceLocation {
  std::string file;
  uint32_t line = 0;
};

// An entity of the input file as its reader found it: Quake .map entities (point entities,
// worldspawn, brush entities), OBJ "# entity N {json}" comments, glTF nodes whose extras carry
// a "classname" (brush entities when they or their descendants have meshes). The entity compiler
// (lib/gbsp/entity/manifest.h) makes the entity lump of them; the models compiler (lib/gbsp/compile/models.h) takes
// each brush entity's brushes and origin from them.
struct MapEntity {
  // Its number in the source file: TrenchBroom's entity number from 0 (Quake), the N of
  // "# entity N" (OBJ), the node's index (glTF); kNoEntity when the source numbers none (an
  // OBJ N that is not a number). Brush::entity refers to it.
  uint32_t number = kNoEntity;
  std::string name;  // the glTF node's name (its brush's name for a mesh node); empty for Quake and OBJ
  // The key/values in the file's order, each key once (Quake: a repeated key keeps its first
  // place and its last value); Quake's bytes as they are (high-bit characters included).
  std::vector<std::pair<std::string, std::string>> keyValues;
  // Where the reader places it: a glTF point entity's node's world position, or the "origin"
  // key when it is three finite numbers (a Quake brush entity's origin brush writes that key). None when
  // the key is missing or is not three numbers (parseOriginValue).
  std::optional<Vec3> origin;
  SourceLocation location;  // the file and the line where the entity starts (0: unknown)
  // How messages name it: "entity 3" (Quake, OBJ), "node 'door'" (a glTF brush entity); empty
  // for a glTF point entity, which the entity compiler names "node 'start'" by its name.
  std::string place;
  std::vector<uint32_t> brushes;  // its brushes when the reader knows them: indices in Map::brushes

  // The value of `key`, or null.
  const std::string* find(std::string_view key) const;
  // Gives `key` the value: replaces the value of the key where it stands, or appends the pair
  // (keys are unique, so the file order of the others is kept).
  void set(std::string_view key, std::string value);
};

// What MapEntity::set does, on any key/value list in file order with each key once (the entity
// lump's entity::Entity::keys too).
void setKeyValue(std::vector<std::pair<std::string, std::string>>& keyValues, std::string_view key, std::string value);

// An "origin" value as three finite numbers (negative zeros made positive), or none.
std::optional<Vec3> parseOriginValue(const std::string& value);

struct Map {
  std::string sourceFile;               // as given on the command line
  std::vector<std::string> inputFiles;  // every file read (for depfiles), sourceFile first
  std::vector<Brush> brushes;
  std::vector<std::string> materials;
  // The file's entities in the order the entity lump lists them (docs/entities.md; Quake:
  // the point entities, then worldspawn and the brush entities, each in file order).
  std::vector<MapEntity> entities;

  // Whether the positions came from binary32 values that show rounding (showsFloat32Rounding)
  // and were then moved by a transform (a glTF node's): the world coordinates carry that
  // rounding though they are no binary32 values themselves. Set by the glTF reader; the
  // tolerance is then the float32 one (docs/epsilon-policy.md).
  bool float32Rounded = false;
  // Whether the map is Quake 2 (some face carries Quake 2 flags, the .map reader): the file then
  // gets the areas (lib/gbsp/vis/areas.h) and each brush's raw Quake 2 content bits.
  bool quake2 = false;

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
