// What a brush is made of: solid, a liquid, sky, or one of the editor brushes that are not
// drawn (clip, trigger, hint, skip, origin). One rule decides it for every input format
// (.map texture names and Quake 2 flags, OBJ `usemtl` names and groups, glTF material names
// and node classnames), so the same level gives the same contents whatever it was saved as.
// docs/quake-map.md has the table.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace gbsp {

struct Brush;
struct Map;

// Stored as uint32_t in Brush::contents and BrushRecord::contents (and in the .gbsp). The
// values are part of the file format: never renumber, only add.
enum class Contents : uint32_t {
  Empty = 0,
  Solid = 1,
  Water = 2,
  Slime = 3,
  Lava = 4,
  Sky = 5,
  Clip = 6,                    // player/monster clip: blocks movement, never drawn
  Trigger = 7,                 // trigger_* volumes: never drawn
  Hint = 8,                    // splitting hints: never drawn
  Skip = 9,                    // faces that are skipped: never drawn
  Origin = 10,                 // the rotation origin of a brush entity: never drawn
  Detail = 11,                 // a solid brush of a func_detail* entity (solid, but seals nothing)
  DetailIllusionary = 12,      // func_detail_illusionary: drawn, but no collision and fills nothing
  DetailWall = 13,             // func_detail_wall: solid detail that hides only what it covers wholly
  DetailFence = 14,            // func_detail_fence: solid detail that hides nothing and blocks no vis
  Mist = 15,                   // Quake 2 CONTENTS_MIST: drawn, not solid, seen through
  IllusionaryVisblocker = 16,  // func_illusionary_visblocker: drawn, not solid, blocks vis
  AreaPortal = 17,             // Quake 2 func_areaportal / CONTENTS_AREAPORTAL: never drawn, not solid, bounds areas
};

inline constexpr uint32_t kContentsCount = 18;

// "empty", "solid", "water", ... (lower case, as in docs and JSON); "unknown" out of range.
std::string_view contentsName(Contents contents);
std::string_view contentsName(uint32_t contents);

// The established Quake order: solid > sky > detail > detail_wall > detail_fence > lava >
// slime > water > mist > illusionary_visblocker > detail_illusionary > areaportal > clip >
// trigger > hint > skip > origin > empty. A larger number wins where brushes of two kinds overlap.
int contentsStrength(Contents contents);

// Water, slime and lava: seen through, their faces drawn from both sides (kDrawnBothSides).
bool contentsLiquid(Contents contents);

// Whether brushes of these contents are drawn (produce visible fragments): false for clip,
// trigger, hint, skip, origin and empty.
bool contentsVisible(Contents contents);

// Whether the faces of brushes of these contents are never drawn, though they still split
// space so that the leaves get the contents (a clip brush blocks traces, a trigger's leaves
// are its touch volume, an areaportal's leaves bound the areas): clip, trigger, hint, skip,
// origin and areaportal. The build keeps their
// fragments out of the draw order (Tree::hiddenFragments). Empty is not among them: a
// hand-made brush of contents empty is drawn and fills nothing.
bool contentsNeverDrawn(Contents contents);

// Whether the inside of a closed brush of these contents has them (gives its leaves those
// contents): every kind but empty, hint and detail_illusionary (a hint brush only splits
// space, an illusionary one is only drawn; the inside of either stays what the other brushes
// make it, empty in open air or the liquid it lies in, as in the Quake compilers).
bool contentsFillsSpace(Contents contents);

// In which order the faces of brushes of these contents cut space: a node chooses its
// splitter among the planes of its polygons of the lowest tier it holds (lib/gbsp/bsp/build.h).
//   0  the structure: solid, sky, hint (hint faces are splitters by purpose), areaportal (its
//      leaves separate the areas, lib/gbsp/vis/areas.h, as qbsp3 keeps it structural), empty;
//   1  detail (every variant) and the liquids: they cut only what the structure leaves, so
//      they never split a vis cluster (the leaves below one structural leaf,
//      lib/gbsp/vis/clusters.h) nor a world face;
//   2  clip, trigger, skip, origin: never drawn, they cut only cells where no drawn face is
//      left, so they never split a drawn face.
int contentsSplitTier(Contents contents);

// What a closed brush of these contents gives the leaves it holds: skip gives solid (a brush
// textured only with skip is a solid whose faces are never drawn: it seals, blocks traces and
// hides what it covers, as in qbsp); every other kind gives itself. The build's leaf contents
// (lib/gbsp/space/leaves.h) and the oracle's (lib/gbsp/verify) both apply it.
Contents filledContents(Contents brush);
uint32_t filledContents(uint32_t brush);

// Whether a solid of these contents hides what lies inside it and behind it: solid, sky,
// detail and detail_wall. Liquids and detail_fence are seen through (a fence blocks no vis and
// hides no face); clip, trigger, hint, skip and origin are not drawn; detail_illusionary fills
// no leaf.
bool contentsOpaque(Contents contents);

// Whether a viewer's sight stops in a leaf of these contents, for the PVS (lib/gbsp/vis/clusters.h):
// the opaque ones and illusionary_visblocker (not solid and hiding no face, but the vis
// treats it as a wall, as qbsp does).
bool contentsBlocksVis(Contents contents);

// Whether a leaf of these contents hides only the faces it covers wholly: detail_wall. The
// fill hides a fragment every leaf of whose side is opaque, but never cuts a fragment along a
// detail_wall leaf (lib/gbsp/space/fill.h): a world face partly behind one is drawn whole.
bool contentsHidesOnlyWhole(Contents contents);

// Quake 2 face flags (q_shared.h): CONTENTS_* and SURF_* bits used by the rule.
inline constexpr uint32_t kQuake2ContentsSolid = 0x1, kQuake2ContentsWindow = 0x2, kQuake2ContentsAux = 0x4,
                          kQuake2ContentsLava = 0x8, kQuake2ContentsSlime = 0x10, kQuake2ContentsWater = 0x20,
                          kQuake2ContentsMist = 0x40, kQuake2ContentsPlayerClip = 0x10000,
                          kQuake2ContentsAreaPortal = 0x8000, kQuake2ContentsMonsterClip = 0x20000,
                          kQuake2ContentsOrigin = 0x1000000, kQuake2ContentsDetail = 0x8000000,
                          kQuake2ContentsTrigger = 0x40000000;
inline constexpr uint32_t kQuake2SurfaceSky = 0x4, kQuake2SurfaceTrans33 = 0x10, kQuake2SurfaceTrans66 = 0x20,
                          kQuake2SurfaceHint = 0x100, kQuake2SurfaceSkip = 0x200, kQuake2SurfaceAlphaTest = 0x2000000;
// The content bits the rule gives a meaning (every other bit is kept, Brush::quake2Contents, and
// decides nothing).
inline constexpr uint32_t kQuake2ContentsKnown =
    kQuake2ContentsSolid | kQuake2ContentsWindow | kQuake2ContentsAux | kQuake2ContentsLava | kQuake2ContentsSlime |
    kQuake2ContentsWater | kQuake2ContentsMist | kQuake2ContentsPlayerClip | kQuake2ContentsMonsterClip |
    kQuake2ContentsOrigin | kQuake2ContentsDetail | kQuake2ContentsTrigger | kQuake2ContentsAreaPortal;

// The direction of a Half-Life water current named by its texture (`!cur_0` +x, `!cur_90` +y,
// `!cur_180` −x, `!cur_270` −y, `!cur_up` +z, `!cur_dwn` −z; case-insensitive, the part after
// the last '/'), or nullopt for any other name. The brush is water (decideContents); the
// direction is carried by the face's material name, which the .gbsp keeps (materials lump).
std::optional<std::array<int, 3>> waterCurrent(std::string_view texture);

// One face's say in its brush's contents.
struct FaceContentsSource {
  std::string_view texture;  // the texture or material name (may be empty)
  bool hasQuake2Flags = false;
  uint32_t contentFlags = 0;
  uint32_t surfaceFlags = 0;
};

// THE rule (docs/quake-map.md). Each face gives a kind: from its Quake 2 flags when it has
// any the rule knows, else from its texture name (the part after the last '/', compared
// case-insensitively): "origin" → origin; "clip" or a name ending in "clip" ("playerclip",
// "monsterclip") → clip; "trigger", "hint", "skip" → themselves; a name starting with "sky"
// → sky; a name starting with '*' (Quake) or '!' (Half-Life) → lava if it contains "lava",
// slime if it contains "slime", else water (*04water1, *teleport, !waterblue, !cur_90);
// anything else → solid. Quake 2 flags: origin, then the SURF_ skip, hint and sky bits, then
// the strongest (contentsStrength) of the kinds its content bits name (solid and aux: solid;
// window: detail_fence; lava, slime, water, mist; player and monster clip: clip; trigger), a
// solid with SURF_TRANS33, SURF_TRANS66 or SURF_ALPHATEST being a window (detail_fence), and
// CONTENTS_DETAIL turning solid into detail. The brush: origin if
// any face is origin, else clip if any face is clip, else the strongest kind
// (contentsStrength) among its faces that are not hint or skip, else hint if any face is
// hint, else skip. Then its entity class: "trigger_*" makes it trigger (unless origin),
// "func_detail_illusionary", "func_detail_wall", "func_detail_fence" and
// "func_illusionary_visblocker" turn solid into their own kinds, every other "func_detail*" turns solid into detail;
// every other class (worldspawn, func_group, func_door, ...) keeps what the faces say. No faces: solid (trigger for
// trigger_*).
Contents decideContents(std::span<const FaceContentsSource> faces, std::string_view classname);

// The rule applied to a brush of a map: its faces' material names and .map texinfo flags,
// and its classname, the first word of Brush::group (OBJ "g func_detail", glTF's node
// classname, the .map entity's classname). An OBJ group word "special_<kind>" (clip,
// trigger, hint, skip, origin) says the kind directly.
Contents brushContents(const Map& map, const Brush& brush);

// Whether the brushes of an entity of this class are part of the world (model 0): worldspawn,
// func_group, every func_detail* class and func_illusionary_visblocker (compared
// case-insensitively), as in qbsp, and the Quake 2 func_areaportal (its brush bounds the
// world's areas, lib/gbsp/vis/areas.h, as qbsp3 moves it into the world). Every
// other brush entity (func_door, func_plat, trigger_*, ...) is a submodel of its own.
bool mergesIntoWorld(std::string_view classname);

}  // namespace gbsp
