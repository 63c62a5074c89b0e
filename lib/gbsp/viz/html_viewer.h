// The level viewer: one self-contained HTML page (its code, style and data inline, nothing
// fetched) that draws a compiled level in 3D with WebGL 2 (docs/viewer.md):
//
//   viewerTables   the level as compact tables: the polygons (drawn and hidden fragments of the
//                  world and of each submodel), their source polygons, brushes and materials,
//                  the world's nodes, planes and leaves (the page walks the tree itself for the
//                  draw order and the camera's leaf), the leaves each drawn fragment faces, the
//                  PVS rows, the portals, the leak path and the entities
//   viewerHtml     the page: the tables deflated and base64 in the document, the viewer's script and
//                  style (lib/gbsp/viz/html/, embedded when the library is built)
//
// The library does no file output: the tool writes the page. Deterministic: the same inputs
// give the same bytes.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"

namespace gbsp {

// ViewerEntity::model and the page's "no model".
inline constexpr uint32_t kNoViewerModel = 0xFFFFFFFFu;
// ViewerVisibility::rowOfLeaf of a leaf without a row (solid, sky, outside).
inline constexpr uint32_t kNoViewerRow = 0xFFFFFFFFu;

// One entity of the level, as the page's "jump to" list shows it.
struct ViewerEntity {
  std::string classname;
  std::string name;
  Vec3 origin;
  double yaw = 0.0;                 // degrees, counter-clockwise from +x (the entity's angles[1])
  uint32_t model = kNoViewerModel;  // the submodel it owns (1, 2, ...), or kNoViewerModel
};

// A brush entity's model: its tree in coordinates relative to `origin`.
struct ViewerModel {
  const Tree* tree = nullptr;
  Vec3 origin;
  uint32_t entity = 0xFFFFFFFFu;  // index into ViewerInput::entities, or none
};

// The potentially visible set as the page holds it: per world leaf the row it uses (leaves
// with the same row share it: a cluster), and per row the leaves it sees, in increasing order.
struct ViewerVisibility {
  std::string mode;                         // "fast", "full"; empty: the file has no PVS
  std::vector<uint32_t> rowOfLeaf;          // one per world leaf, or empty
  std::vector<std::vector<uint32_t>> rows;  // visible leaves per row
};

struct ViewerInput {
  std::string title;  // the page's title (the level's file name)
  const Tree* world = nullptr;
  std::vector<ViewerModel> submodels;  // model k + 1 is submodels[k]
  std::vector<ViewerEntity> entities;
  ViewerVisibility visibility;
  std::vector<Vec3> leakPath;  // a point file's points: from the entity to the void; empty: none
  std::string leakSource;      // where the path came from (the point file's name), for the caption
};

// The tables of the page (docs/viewer.md, "The page's data"): `meta` is a JSON document (the
// string tables, the entities, the models, and where each binary section lies in `data`);
// `data` the binary sections, little-endian, each starting at a multiple of 8 bytes.
struct ViewerTables {
  std::string meta;
  std::vector<uint8_t> data;
};
ViewerTables viewerTables(const ViewerInput& input);

std::string viewerHtml(const ViewerInput& input);

// The leaves fragment `fragment` of `tree` (a drawn one) faces: those its polygon reaches when
// pushed down the subtree on the side it faces (the node's front subtree for a fragment facing
// the plane's way, the back subtree for one facing the other way), split by the planes there;
// a piece within the tree's epsilon of a plane goes to both sides. In increasing order.
std::vector<uint32_t> fragmentFacedLeaves(const Tree& tree, uint32_t fragment);

// The zlib stream (RFC 1950, deflate level 6) of `bytes`, as the page's data element holds its
// tables: a browser's DecompressionStream("deflate") reads it back.
std::vector<uint8_t> zlibCompress(std::span<const uint8_t> bytes);

// Standard base64 (RFC 4648, with padding).
std::string base64Encode(std::span<const uint8_t> bytes);

}  // namespace gbsp
