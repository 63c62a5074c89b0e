#include "gbsp/model/contents.h"

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "gbsp/model/map.h"

namespace gbsp {

namespace {

constexpr std::array<std::string_view, kContentsCount> kNames = {"empty",
                                                                 "solid",
                                                                 "water",
                                                                 "slime",
                                                                 "lava",
                                                                 "sky",
                                                                 "clip",
                                                                 "trigger",
                                                                 "hint",
                                                                 "skip",
                                                                 "origin",
                                                                 "detail",
                                                                 "detail_illusionary",
                                                                 "detail_wall",
                                                                 "detail_fence",
                                                                 "mist",
                                                                 "illusionary_visblocker",
                                                                 "areaportal"};

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); });
  return out;
}

bool startsWith(std::string_view text, std::string_view prefix) { return text.substr(0, prefix.size()) == prefix; }
bool endsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

// A face's kind from its texture name.
Contents contentsFromTextureName(std::string_view texture) {
  const size_t slash = texture.find_last_of("/\\");
  const std::string name = lower(slash == std::string_view::npos ? texture : texture.substr(slash + 1));
  if (name == "origin") return Contents::Origin;
  if (endsWith(name, "clip")) return Contents::Clip;
  if (name == "trigger") return Contents::Trigger;
  if (name == "hint") return Contents::Hint;
  if (name == "skip") return Contents::Skip;
  if (name == "areaportal") return Contents::AreaPortal;
  if (startsWith(name, "sky")) return Contents::Sky;
  if (startsWith(name, "*") || startsWith(name, "!")) {
    if (name.find("lava") != std::string::npos) return Contents::Lava;
    if (name.find("slime") != std::string::npos) return Contents::Slime;
    return Contents::Water;
  }
  return Contents::Solid;
}

// A face's kind from its Quake 2 flags; Empty when no flag the rule knows is set. Several
// content bits: the strongest kind decides (lava + clip is lava, lava + water is lava); the
// bits themselves are kept beside the contents (Brush::quake2Contents).
Contents contentsFromQuake2Flags(uint32_t contentFlags, uint32_t surfaceFlags) {
  if (contentFlags & kQuake2ContentsOrigin) return Contents::Origin;
  if (surfaceFlags & kQuake2SurfaceSkip) return Contents::Skip;
  if (surfaceFlags & kQuake2SurfaceHint) return Contents::Hint;
  if (surfaceFlags & kQuake2SurfaceSky) return Contents::Sky;
  Contents best = Contents::Empty;
  auto consider = [&](uint32_t bits, Contents kind) {
    if ((contentFlags & bits) != 0 && contentsStrength(kind) > contentsStrength(best)) best = kind;
  };
  consider(kQuake2ContentsSolid | kQuake2ContentsAux, Contents::Solid);
  consider(kQuake2ContentsWindow, Contents::DetailFence);
  consider(kQuake2ContentsLava, Contents::Lava);
  consider(kQuake2ContentsSlime, Contents::Slime);
  consider(kQuake2ContentsWater, Contents::Water);
  consider(kQuake2ContentsMist, Contents::Mist);
  consider(kQuake2ContentsPlayerClip | kQuake2ContentsMonsterClip, Contents::Clip);
  consider(kQuake2ContentsTrigger, Contents::Trigger);
  consider(kQuake2ContentsAreaPortal, Contents::AreaPortal);
  const bool translucent =
      (surfaceFlags & (kQuake2SurfaceTrans33 | kQuake2SurfaceTrans66 | kQuake2SurfaceAlphaTest)) != 0;
  if (best == Contents::Solid && translucent) best = Contents::DetailFence;  // a window
  if ((contentFlags & kQuake2ContentsDetail) != 0 && (best == Contents::Solid || best == Contents::Empty))
    best = Contents::Detail;
  return best;
}

Contents faceKind(const FaceContentsSource& face) {
  if (face.hasQuake2Flags) {
    const Contents fromFlags = contentsFromQuake2Flags(face.contentFlags, face.surfaceFlags);
    if (fromFlags != Contents::Empty) return fromFlags;
  }
  return contentsFromTextureName(face.texture);
}

std::string_view firstWord(std::string_view text) {
  const size_t end = text.find_first_of(" \t");
  return end == std::string_view::npos ? text : text.substr(0, end);
}

}  // namespace

std::string_view contentsName(Contents contents) { return contentsName(static_cast<uint32_t>(contents)); }

std::string_view contentsName(uint32_t contents) {
  return contents < kContentsCount ? kNames[contents] : std::string_view("unknown");
}

int contentsStrength(Contents contents) {
  switch (contents) {
    case Contents::Solid:
      return 17;
    case Contents::Sky:
      return 16;
    case Contents::Detail:
      return 15;
    case Contents::DetailWall:
      return 14;
    case Contents::DetailFence:
      return 13;
    case Contents::Lava:
      return 12;
    case Contents::Slime:
      return 11;
    case Contents::Water:
      return 10;
    case Contents::Mist:
      return 9;
    case Contents::IllusionaryVisblocker:
      return 8;
    case Contents::DetailIllusionary:
      return 7;
    case Contents::AreaPortal:
      return 6;
    case Contents::Clip:
      return 5;
    case Contents::Trigger:
      return 4;
    case Contents::Hint:
      return 3;
    case Contents::Skip:
      return 2;
    case Contents::Origin:
      return 1;
    case Contents::Empty:
      return 0;
  }
  return 0;
}

bool contentsOpaque(Contents contents) {
  return contents == Contents::Solid || contents == Contents::Sky || contents == Contents::Detail ||
         contents == Contents::DetailWall;
}

bool contentsHidesOnlyWhole(Contents contents) { return contents == Contents::DetailWall; }

bool contentsBlocksVis(Contents contents) {
  return contentsOpaque(contents) || contents == Contents::IllusionaryVisblocker;
}

bool contentsFillsSpace(Contents contents) {
  return contents != Contents::Empty && contents != Contents::Hint && contents != Contents::DetailIllusionary;
}

Contents filledContents(Contents brush) { return brush == Contents::Skip ? Contents::Solid : brush; }

uint32_t filledContents(uint32_t brush) {
  return brush == uint32_t(Contents::Skip) ? uint32_t(Contents::Solid) : brush;
}

bool contentsNeverDrawn(Contents contents) {
  return contents == Contents::Clip || contents == Contents::Trigger || contents == Contents::Hint ||
         contents == Contents::Skip || contents == Contents::Origin || contents == Contents::AreaPortal;
}

int contentsSplitTier(Contents contents) {
  if (contents == Contents::Detail || contents == Contents::DetailIllusionary || contents == Contents::DetailWall ||
      contents == Contents::DetailFence || contents == Contents::Water || contents == Contents::Slime ||
      contents == Contents::Lava || contents == Contents::Mist || contents == Contents::IllusionaryVisblocker)
    return 1;
  if (contents == Contents::Clip || contents == Contents::Trigger || contents == Contents::Skip ||
      contents == Contents::Origin)
    return 2;
  return 0;
}

bool contentsLiquid(Contents contents) {
  return contents == Contents::Water || contents == Contents::Slime || contents == Contents::Lava;
}

bool contentsVisible(Contents contents) {
  switch (contents) {
    case Contents::Solid:
    case Contents::Water:
    case Contents::Slime:
    case Contents::Lava:
    case Contents::Sky:
    case Contents::Detail:
    case Contents::DetailIllusionary:
    case Contents::DetailWall:
    case Contents::DetailFence:
    case Contents::Mist:
    case Contents::IllusionaryVisblocker:
      return true;
    default:
      return false;
  }
}

Contents decideContents(std::span<const FaceContentsSource> faces, std::string_view classname) {
  bool anyOrigin = false, anyClip = false, anyHint = false, anySkip = false;
  bool anyOther = false;
  Contents strongest = Contents::Empty;
  for (const FaceContentsSource& face : faces) {
    const Contents kind = faceKind(face);
    switch (kind) {
      case Contents::Origin:
        anyOrigin = true;
        break;
      case Contents::Clip:
        anyClip = true;
        break;
      case Contents::Hint:
        anyHint = true;
        break;
      case Contents::Skip:
        anySkip = true;
        break;
      default:
        if (!anyOther || contentsStrength(kind) > contentsStrength(strongest)) strongest = kind;
        anyOther = true;
        break;
    }
  }
  Contents result = Contents::Solid;
  if (anyOrigin) return Contents::Origin;
  if (anyClip)
    result = Contents::Clip;
  else if (anyOther)
    result = strongest;
  else if (anyHint)
    result = Contents::Hint;
  else if (anySkip)
    result = Contents::Skip;

  const std::string name = lower(classname);
  if (startsWith(name, "trigger_")) return Contents::Trigger;
  if (name == "func_areaportal") return Contents::AreaPortal;  // whatever its faces say, as qbsp3 makes it
  if (startsWith(name, "func_detail") && result == Contents::Solid) {
    if (name == "func_detail_illusionary") return Contents::DetailIllusionary;
    if (name == "func_detail_wall") return Contents::DetailWall;
    if (name == "func_detail_fence") return Contents::DetailFence;
    return Contents::Detail;
  }
  if (name == "func_illusionary_visblocker" && result == Contents::Solid) return Contents::IllusionaryVisblocker;
  return result;
}

std::optional<std::array<int, 3>> waterCurrent(std::string_view texture) {
  const size_t slash = texture.find_last_of("/\\");
  const std::string name = lower(slash == std::string_view::npos ? texture : texture.substr(slash + 1));
  if (!startsWith(name, "!cur_")) return std::nullopt;
  const std::string_view direction = std::string_view(name).substr(5);
  if (direction == "0") return std::array<int, 3>{1, 0, 0};
  if (direction == "90") return std::array<int, 3>{0, 1, 0};
  if (direction == "180") return std::array<int, 3>{-1, 0, 0};
  if (direction == "270") return std::array<int, 3>{0, -1, 0};
  if (direction == "up") return std::array<int, 3>{0, 0, 1};
  if (direction == "dwn" || direction == "down") return std::array<int, 3>{0, 0, -1};
  return std::nullopt;
}

bool mergesIntoWorld(std::string_view classname) {
  const std::string name = lower(classname);
  return name == "worldspawn" || name == "func_group" || startsWith(name, "func_detail") ||
         name == "func_illusionary_visblocker" || name == "func_areaportal";
}

Contents brushContents(const Map& map, const Brush& brush) {
  std::vector<FaceContentsSource> faces;
  faces.reserve(brush.faces.size());
  for (const Face& face : brush.faces) {
    FaceContentsSource source;
    if (face.material < map.materials.size()) source.texture = map.materials[face.material];
    source.hasQuake2Flags = face.texinfo.hasQuake2Flags;
    source.contentFlags = face.texinfo.contentFlags;
    source.surfaceFlags = face.texinfo.surfaceFlags;
    faces.push_back(source);
  }
  // OBJ groups of the shared levels: "worldspawn special_clip".
  std::string_view group = brush.group;
  const std::string_view classname = firstWord(group);
  for (size_t at = group.find("special_"); at != std::string_view::npos; at = group.find("special_", at + 1)) {
    if (at != 0 && group[at - 1] != ' ' && group[at - 1] != '\t') continue;
    const std::string_view kind = firstWord(group.substr(at + 8));
    if (kind == "clip" || kind == "trigger" || kind == "hint" || kind == "skip" || kind == "origin") {
      FaceContentsSource special;
      special.texture = kind;  // the kind is its texture's name
      return decideContents({&special, 1}, classname);
    }
  }
  return decideContents(faces, classname);
}

}  // namespace gbsp
