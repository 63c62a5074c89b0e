// Pictures of a compiled tree, as text or bytes for the caller to write (the library does
// no file output):
//   partitionSvg   top-down view (looking down −Z) of the fragments below a cut height (a
//                  floor plan), painted back to front and coloured by the depth of their
//                  node, walls as the segments they make in the plan, the vertical splitting
//                  planes as segments clipped to their node's region inside the level, a
//                  coordinate grid, the cut height and the scale; optionally, under them, the
//                  leaves' cross-sections at the cut by contents or by visible count
//   treeDot        the top levels of the tree in Graphviz DOT
//   fragmentsGltf  every fragment as triangles coloured by the node that stores it, as glTF
//                  2.0 (.gltf with an embedded buffer, or binary .glb)
// All three are deterministic: fixed number formats, orders taken from the tree tables.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "gbsp/bsp/tree.h"

namespace gbsp {

// What a floor plan draws under its fragments: nothing, or each leaf's cross-section at the cut
// (its cell, lib/gbsp/portals/cells.h) filled by the leaf's contents or by how many leaves it sees.
enum class SvgLeaves : uint8_t { None, Contents, Visible };

// SvgOptions::visibleCounts of a leaf without a PVS row (solid, sky, outside).
inline constexpr uint32_t kNoVisibleCount = 0xFFFFFFFFu;

struct SvgOptions {
  double width = 1024.0;  // picture width in pixels (the width attribute); the height follows the map
  bool planes = true;     // draw the vertical splitting planes
  // A floor plan's cut: fragments lying wholly above this height (map units, z) are left
  // out, so ceilings do not hide the rooms. NaN: halfway between the map's lowest and highest
  // points.
  double cutHeight = std::numeric_limits<double>::quiet_NaN();
  // A leak's path (a pointfile's points, lib/gbsp/portals formatPointfile): drawn as a red line on
  // top, from a circle at its first point (the entity) to its last (outside). Empty: none.
  std::vector<Vec3> leakPath;
  // Leaves under the fragments (then drawn translucent): each leaf the cut meets is a polygon
  // with data-leaf="N" and a <title> naming its contents (Contents) or its visible count
  // (Visible), and a legend row says what the fills mean.
  SvgLeaves leaves = SvgLeaves::None;
  // For SvgLeaves::Visible: per leaf, the number of leaves its PVS row holds, or
  // kNoVisibleCount (left unfilled). One entry per leaf of the tree.
  std::vector<uint32_t> visibleCounts;
};

// The SVG is drawn in map units (x right, y up: SVG y is −y); its view box is the level's
// bounds (x, y of every fragment) with a margin, plus a caption band above (cut height, scale,
// grid step) and a legend band below. Splitting lines stay inside the level's bounds. Its
// root element carries data-level-bounds="minX minY maxX maxY" and data-cut-height. Leaf
// cross-sections (SvgOptions::leaves) are clipped to the plan area (the view box without its
// bands).
std::string partitionSvg(const Tree& tree, const SvgOptions& options = {});

// The cut height partitionSvg uses: options.cutHeight, or halfway up the map when it is NaN.
double svgCutHeight(const Tree& tree, const SvgOptions& options = {});

// Nodes deeper than `levels` (root = level 0) are folded into one box per cut subtree that
// says how many nodes it holds.
std::string treeDot(const Tree& tree, uint32_t levels = 4);

enum class GltfContainer : uint8_t { Text, Binary };  // .gltf (JSON, data: URI buffer) or .glb

// Positions are converted from the map's Z-up frame to glTF's Y-up frame:
// (x, y, z) → (x, z, −y). `generator` goes into asset.generator.
// `leakPath` (a pointfile's points), when not empty, is one more node, "leak_path": a red line
// strip through the points. `leavesByContents` adds, after them, one node per contents value
// other than empty and solid that some leaf has (water, slime, lava, sky, clip, ...), named
// after it ("water"): the boundary of those leaves' cells (lib/gbsp/portals/cells.h: the faces
// between a leaf of the contents and a leaf of another, or the cells' box), as triangles in a
// translucent material of the contents' colour; extras give the contents, the leaves and their
// volume.
std::vector<uint8_t> fragmentsGltf(const Tree& tree, GltfContainer container, const std::string& generator,
                                   std::span<const Vec3> leakPath = {}, bool leavesByContents = false);

// The colour of a contents value in every picture (0xRRGGBB; black for an unknown value).
uint32_t contentsColorRgb(uint32_t contents);

// Depth of every node (root 0), from the pre-order tables.
std::vector<uint32_t> nodeDepths(const Tree& tree);

}  // namespace gbsp
