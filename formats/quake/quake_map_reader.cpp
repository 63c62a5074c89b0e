#include "gbsp/formats/quake/quake_map_reader.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <span>
#include <unordered_map>
#include <utility>

#include "gbsp/formats/quake/brush_builder.h"
#include "gbsp/formats/quake/map_tokenizer.h"
#include "gbsp/formats/quake/texture_projection.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp {

namespace {

using quake::Token;
using quake::TokenKind;

struct RawPlane {
  quake::PlanePoints points;
  std::string texture;
  TextureInfo texinfo;
  uint32_t line = 0, column = 0;
};

struct RawBrush {
  std::vector<RawPlane> planes;
  uint32_t line = 0, column = 0;
};

class QuakeMapParser {
 public:
  QuakeMapParser(std::string_view text, const std::string& fileName, Diagnostics& diagnostics,
                 const QuakeMapOptions& options)
      : tokens_(text, fileName), file_(fileName), diagnostics_(diagnostics), options_(options) {}

  Map parse() {
    map_.sourceFile = file_;
    map_.inputFiles.push_back(file_);
    for (Token token = tokens_.next(); token.kind != TokenKind::End; token = tokens_.next()) {
      if (token.kind != TokenKind::OpenBrace) {
        tokens_.fail(token, "expected '{' to start entity " + std::to_string(entityCount_) + ", found " +
                                quake::describe(token));
      }
      if (entityCount_ >= quake::kMaxEntities) {
        tokens_.fail(token, "more than " + std::to_string(quake::kMaxEntities) + " entities");
      }
      parseEntity(token);
      ++entityCount_;
    }
    if (entityCount_ == 0) {
      throwInputError(file_, 0, "",
                      "the file holds no entities (expected a Quake .map: { \"classname\" \"worldspawn\" ... })");
    }
    resolveRotateOrigins();
    // The entity lump lists the point entities first, then worldspawn and the brush entities.
    map_.entities = std::move(pointEntities_);
    for (MapEntity& e : brushEntities_) map_.entities.push_back(std::move(e));
    return std::move(map_);
  }

 private:
  std::string place(uint32_t entity, size_t brush) const {
    return "entity " + std::to_string(entity) + ", brush " + std::to_string(brush);
  }

  void parseEntity(const Token& open) {
    std::vector<std::pair<std::string, std::string>> keyValues;
    std::unordered_map<std::string, size_t> keyIndex;  // key -> its place in keyValues
    std::vector<RawBrush> brushes;
    while (true) {
      Token token = tokens_.next();
      if (token.kind == TokenKind::CloseBrace) break;
      if (token.kind == TokenKind::End) {
        tokens_.fail(
            open, "entity " + std::to_string(entityCount_) + " is not closed: expected '}' before the end of the file");
      }
      if (token.kind == TokenKind::String) {
        Token value = tokens_.next();
        if (value.kind != TokenKind::String) {
          tokens_.fail(value, "expected the value of key \"" + quake::printable(token.text) +
                                  "\" as a quoted string, found " + quake::describe(value));
        }
        entityBytes_ += token.text.size() + value.text.size();
        if (entityBytes_ > quake::kMaxEntityBytes) {
          tokens_.fail(token, "the entities' keys and values hold more than " +
                                  std::to_string(quake::kMaxEntityBytes >> 20) + " MiB (the limit)");
        }
        // A repeated key keeps its first place and takes the last value, as Quake reads it.
        const auto [at, added] = keyIndex.try_emplace(token.text, keyValues.size());
        if (added) {
          keyValues.emplace_back(std::move(token.text), std::move(value.text));
        } else {
          keyValues[at->second].second = std::move(value.text);
        }
        continue;
      }
      if (token.kind == TokenKind::OpenBrace) {
        if (brushCount_ >= quake::kMaxBrushes) {
          tokens_.fail(token, "more than " + std::to_string(quake::kMaxBrushes) + " brushes");
        }
        brushes.push_back(parseBrush(token, brushes.size()));
        ++brushCount_;
        continue;
      }
      tokens_.fail(token, "expected a quoted key, a '{' starting a brush or the '}' ending entity " +
                              std::to_string(entityCount_) + ", found " + quake::describe(token));
    }
    finishEntity(open, std::move(keyValues), brushes);
  }

  RawBrush parseBrush(const Token& open, size_t brushIndex) {
    RawBrush brush;
    brush.line = open.line;
    brush.column = open.column;
    const Token& first = tokens_.peek();
    if (first.kind == TokenKind::Word &&
        (first.text.rfind("brushDef", 0) == 0 || first.text.rfind("patchDef", 0) == 0 ||
         first.text.rfind("patchTerrain", 0) == 0)) {
      tokens_.fail(first, "Quake 3 " + quake::printable(first.text) +
                              " is not supported (expected a Quake 1, Quake 2 or Valve 220 brush of planes)");
    }
    while (true) {
      Token token = tokens_.next();
      if (token.kind == TokenKind::CloseBrace) break;
      if (token.kind == TokenKind::OpenParen) {
        if (brush.planes.size() >= quake::kMaxPlanesPerBrush) {
          tokens_.fail(token, place(entityCount_, brushIndex) + ": more than " +
                                  std::to_string(quake::kMaxPlanesPerBrush) + " planes in one brush");
        }
        brush.planes.push_back(parsePlane(token));
        continue;
      }
      if (token.kind == TokenKind::End) {
        tokens_.fail(open, place(entityCount_, brushIndex) + " is not closed: expected '}' before the end of the file");
      }
      if (token.kind == TokenKind::OpenBrace) {
        tokens_.fail(token, "'{' inside " + place(entityCount_, brushIndex) +
                                ": brushes do not nest (an entity holds brushes, a brush holds planes)");
      }
      tokens_.fail(token, "expected '(' starting a plane or the '}' ending " + place(entityCount_, brushIndex) +
                              ", found " + quake::describe(token));
    }
    if (brush.planes.size() < 4) {
      tokens_.fail(open, place(entityCount_, brushIndex) + " has " + std::to_string(brush.planes.size()) +
                             (brush.planes.size() == 1 ? " plane" : " planes") +
                             "; a brush needs at least 4 planes to enclose a volume");
    }
    return brush;
  }

  void expect(TokenKind kind, const char* what) {
    const Token token = tokens_.next();
    if (token.kind != kind) tokens_.fail(token, std::string("expected ") + what + ", found " + quake::describe(token));
  }

  // A texture scale: 0 (which means 1) or at least quake::kMinTextureScale in magnitude, so
  // that the texel coordinates (position / scale) stay finite numbers a float holds.
  double textureScale() {
    const Token token = tokens_.peek();  // a copy: the next token replaces the peeked one
    const double value = number("a texture scale", quake::kMaxTextureNumber);
    if (value != 0.0 && std::abs(value) < quake::kMinTextureScale) {
      tokens_.fail(token, "texture scale \"" + quake::printable(token.text) +
                              "\" is too small: a scale is 0 (meaning 1) or at least " +
                              formatNumber(quake::kMinTextureScale) +
                              " in magnitude (texture coordinates are positions divided by it)");
    }
    return value;
  }

  double number(const char* what, double limit) {
    const Token token = tokens_.next();
    if (token.kind != TokenKind::Word) {
      tokens_.fail(token, std::string("expected a number for ") + what + ", found " + quake::describe(token));
    }
    const std::string& text = token.text;
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    if (begin != end && *begin == '+') ++begin;
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec == std::errc::result_out_of_range && ptr == end) {
      tokens_.fail(token, "number \"" + quake::printable(text) + "\" for " + what +
                              " is out of range (beyond the limits of a double)");
    }
    if (ec != std::errc() || ptr != end || begin == end || (begin != text.data() && (*begin == '-' || *begin == '+'))) {
      tokens_.fail(token, std::string("expected a number for ") + what + ", found " + quake::describe(token));
    }
    if (!std::isfinite(value)) {
      tokens_.fail(token, std::string(what) + " \"" + quake::printable(text) + "\" is not a finite number");
    }
    if (std::abs(value) > limit) {
      tokens_.fail(token, "number \"" + quake::printable(text) + "\" for " + what + " is out of range (at most " +
                              formatNumber(limit) + " in magnitude)");
    }
    return value == 0.0 ? 0.0 : value;
  }

  uint32_t flags(const char* what) {
    const Token token = tokens_.next();
    long long value = 0;
    const char* begin = token.text.data();
    const char* end = begin + token.text.size();
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (token.kind != TokenKind::Word || ec != std::errc() || ptr != end || begin == end) {
      tokens_.fail(token,
                   std::string("expected an integer for the Quake 2 ") + what + ", found " + quake::describe(token));
    }
    if (value < -2147483648LL || value > 4294967295LL) {
      tokens_.fail(token, std::string("Quake 2 ") + what + " " + quake::printable(token.text) +
                              " is out of range (a 32-bit integer)");
    }
    return static_cast<uint32_t>(value);
  }

  Vec3 point() {
    expect(TokenKind::OpenParen, "'(' starting a plane point");
    Vec3 p;
    p.x = number("a plane point coordinate", quake::kMaxCoordinate);
    p.y = number("a plane point coordinate", quake::kMaxCoordinate);
    p.z = number("a plane point coordinate", quake::kMaxCoordinate);
    expect(TokenKind::CloseParen, "')' ending a plane point");
    return p;
  }

  RawPlane parsePlane(const Token& open) {
    RawPlane plane;
    plane.line = open.line;
    plane.column = open.column;
    plane.points.a.x = number("a plane point coordinate", quake::kMaxCoordinate);
    plane.points.a.y = number("a plane point coordinate", quake::kMaxCoordinate);
    plane.points.a.z = number("a plane point coordinate", quake::kMaxCoordinate);
    expect(TokenKind::CloseParen, "')' ending a plane point");
    plane.points.b = point();
    plane.points.c = point();
    const Token texture = tokens_.nextTextureName();
    if ((texture.kind != TokenKind::Word && texture.kind != TokenKind::String) || texture.text.empty()) {
      tokens_.fail(texture, "expected a texture name after the three plane points, found " + quake::describe(texture));
    }
    plane.texture = texture.text;
    TextureInfo& info = plane.texinfo;
    info.present = true;
    constexpr double kLimit = quake::kMaxTextureNumber;
    if (tokens_.peek().kind == TokenKind::OpenBracket) {
      info.valve = true;
      tokens_.next();
      info.uAxis = {number("a texture axis", kLimit), number("a texture axis", kLimit),
                    number("a texture axis", kLimit)};
      info.uOffset = number("a texture offset", kLimit);
      expect(TokenKind::CloseBracket, "']' ending the texture's U axis");
      expect(TokenKind::OpenBracket, "'[' starting the texture's V axis");
      info.vAxis = {number("a texture axis", kLimit), number("a texture axis", kLimit),
                    number("a texture axis", kLimit)};
      info.vOffset = number("a texture offset", kLimit);
      expect(TokenKind::CloseBracket, "']' ending the texture's V axis");
    } else {
      info.uOffset = number("a texture offset", kLimit);
      info.vOffset = number("a texture offset", kLimit);
    }
    info.rotation = number("the texture rotation", kLimit);
    info.uScale = textureScale();
    info.vScale = textureScale();
    const Token& next = tokens_.peek();
    if (next.kind == TokenKind::Word && !next.text.empty() &&
        (next.text[0] == '-' || next.text[0] == '+' || (next.text[0] >= '0' && next.text[0] <= '9'))) {
      info.hasQuake2Flags = true;
      info.contentFlags = flags("content flags");
      info.surfaceFlags = flags("surface flags");
      info.value = static_cast<int32_t>(flags("value"));
    }
    return plane;
  }

  void finishEntity(const Token& open, std::vector<std::pair<std::string, std::string>> keyValues,
                    const std::vector<RawBrush>& brushes) {
    std::string classname;
    for (const auto& [key, value] : keyValues) {
      if (key == "classname") {
        classname = value;
        break;
      }
    }
    const uint32_t entity = entityCount_;
    if (classname.empty()) {
      tokens_.fail(open, "entity " + std::to_string(entity) + " has no \"classname\"");
    }
    const bool world = classname == "worldspawn";
    MapEntity mapEntity;
    mapEntity.number = entity;
    mapEntity.location = SourceLocation{file_, open.line};
    mapEntity.place = "entity " + std::to_string(entity);
    if (!world && brushes.empty()) {
      mapEntity.keyValues = std::move(keyValues);
      if (const std::string* origin = mapEntity.find("origin")) {
        mapEntity.origin = parseOriginValue(*origin);
        if (!mapEntity.origin) {
          diagnostics_.warn(file_, open.line, mapEntity.place,
                            "\"origin\" \"" + quake::printable(*origin) + "\" is not three numbers; (0, 0, 0) used");
        }
      }
      pointEntities_.push_back(std::move(mapEntity));
      return;
    }
    originBounds_.reset();
    const size_t firstBrush = map_.brushes.size();
    for (size_t b = 0; b < brushes.size(); ++b) {
      const size_t before = map_.brushes.size();
      addBrush(entity, b, classname, world, brushes[b]);
      if (map_.brushes.size() > before) mapEntity.brushes.push_back(static_cast<uint32_t>(before));
    }
    mapEntity.keyValues = std::move(keyValues);
    applyFaceKeys(mapEntity.keyValues, std::span<Brush>(map_.brushes).subspan(firstBrush));
    // An origin brush: its centre is the entity's origin (replacing an "origin" key), the
    // point its submodel is built around (docs/quake-map.md).
    if (!mergesIntoWorld(classname) && originBounds_) {
      const Vec3 centre = (originBounds_->first + originBounds_->second) * 0.5;
      mapEntity.set("origin", formatNumber(centre.x) + " " + formatNumber(centre.y) + " " + formatNumber(centre.z));
    }
    if (lower(classname) == "func_areaportal") numberAreaPortal(mapEntity);
    if (const std::string* origin = mapEntity.find("origin")) mapEntity.origin = parseOriginValue(*origin);
    if (!world) applyHulls(mapEntity);
    if (!mergesIntoWorld(classname) && !originBounds_ && lower(classname).rfind("rotate_", 0) == 0)
      rotateEntities_.push_back(brushEntities_.size());
    brushEntities_.push_back(std::move(mapEntity));
  }

  static std::string lower(std::string_view text) {
    std::string out(text);
    for (char& c : out) c = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    return out;
  }

  // A Quake 2 func_areaportal: numbered from 1 in file order, the number written as its "style"
  // (replacing one it had), as qbsp3 does; the game opens and closes portal "style". Its brush
  // merges into the world (mergesIntoWorld) with contents areaportal, and the areas flood
  // (lib/gbsp/vis/areas.h) finds the two areas it joins. qbsp3 takes exactly one brush.
  void numberAreaPortal(MapEntity& entity) {
    areaPortals_ += 1;
    entity.set("style", std::to_string(areaPortals_));
    if (entity.brushes.size() != 1) {
      diagnostics_.warn(file_, entity.location.line, entity.place,
                        "func_areaportal has " + std::to_string(entity.brushes.size()) +
                            " brushes; an areaportal is one brush (all of them are portal " +
                            std::to_string(areaPortals_) + ")");
    }
  }

  // "_hulls": the collision hulls a brush entity has, bit 0 the point hull (the one drawn).
  // Without bit 0 its model is not drawn but still collides: its drawn brushes become clip
  // (docs/quake-map.md). The other bits say nothing to gbsp, whose box traces need no hulls.
  void applyHulls(const MapEntity& entity) {
    const std::string* hulls = entity.find("_hulls");
    if (!hulls) return;
    unsigned long long bits = 0;
    const char* end = hulls->data() + hulls->size();
    const auto [ptr, ec] = std::from_chars(hulls->data(), end, bits);
    if (ec != std::errc() || ptr != end || hulls->empty()) {
      diagnostics_.warn(file_, entity.location.line, entity.place,
                        "\"_hulls\" \"" + quake::printable(*hulls) + "\" is not a non-negative integer; ignored");
      return;
    }
    if (bits & 1u) return;
    for (uint32_t b : entity.brushes) {
      Brush& brush = map_.brushes[b];
      if (contentsVisible(static_cast<Contents>(brush.contents))) brush.contents = uint32_t(Contents::Clip);
    }
  }

  // Hipnotic's rotate_* entities without an origin brush are built around the origin of the
  // entity their "target" names (an info_rotate), as qbsp does; with no such target they keep
  // an "origin" of their own, and with neither a warning says so.
  void resolveRotateOrigins() {
    std::unordered_map<std::string, const MapEntity*> named;
    for (const std::vector<MapEntity>* list : {&pointEntities_, &brushEntities_}) {
      for (const MapEntity& e : *list) {
        const std::string* name = e.find("targetname");
        if (name && e.origin) named.emplace(*name, &e);
      }
    }
    for (size_t index : rotateEntities_) {
      MapEntity& entity = brushEntities_[index];
      const std::string* target = entity.find("target");
      const auto it = target ? named.find(*target) : named.end();
      if (it == named.end()) {
        // An "origin" of its own is kept; with none, the model stays where the brushes are.
        if (!entity.origin) {
          diagnostics_.warn(file_, entity.location.line, entity.place,
                            "rotation entity has no origin brush, no \"origin\" and no \"target\" naming an entity "
                            "with an origin (an info_rotate); its model is built around (0, 0, 0)");
        }
        continue;
      }
      const Vec3 origin = *it->second->origin;
      entity.set("origin", formatNumber(origin.x) + " " + formatNumber(origin.y) + " " + formatNumber(origin.z));
      entity.origin = origin;
    }
  }

  // The entity keys that decide which of its faces are drawn (docs/quake-map.md, "Which faces
  // are drawn"): "_chop_order" N (an integer; the later brush wins among equals), the old
  // "_chop" "0" (as -1: chopped by every other brush), "_mirrorinside" "1" (its faces drawn from
  // both sides), "_noclipfaces" "1" (faces where its brushes of one contents meet are kept).
  static void applyFaceKeys(const std::vector<std::pair<std::string, std::string>>& keyValues,
                            std::span<Brush> brushes) {
    int32_t chopOrder = 0;
    bool mirrorInside = false, noClipFaces = false;
    auto integer = [](const std::string& value) {
      const long parsed = std::strtol(value.c_str(), nullptr, 10);
      return static_cast<int32_t>(std::clamp<long>(parsed, INT32_MIN, INT32_MAX));
    };
    for (const auto& [key, value] : keyValues) {
      if (key == "_chop" && value == "0") chopOrder = -1;
    }
    for (const auto& [key, value] : keyValues) {
      if (key == "_chop_order") chopOrder = integer(value);
      if (key == "_mirrorinside") mirrorInside = integer(value) != 0;
      if (key == "_noclipfaces") noClipFaces = integer(value) != 0;
    }
    for (Brush& brush : brushes) {
      brush.chopOrder = chopOrder;
      brush.noClipFaces = noClipFaces;
      if (!mirrorInside) continue;
      for (Face& face : brush.faces) face.attributes |= kDrawnBothSides;
    }
  }

  void addBrush(uint32_t entity, size_t brushIndex, const std::string& classname, bool world, const RawBrush& raw) {
    const std::string where = place(entity, brushIndex);
    std::vector<quake::PlanePoints> points;
    points.reserve(raw.planes.size());
    for (const RawPlane& plane : raw.planes) points.push_back(plane.points);
    const quake::BrushGeometry geometry = builder_.build(points);
    exactDecisions_ += geometry.exactDecisions;
    if (options_.exactDecisions) *options_.exactDecisions = exactDecisions_;
    if (exactDecisions_ > options_.maxExactDecisions) {
      tokens_.fail(raw.line, raw.column,
                   where + ": the brushes so far needed more than " + std::to_string(options_.maxExactDecisions) +
                       " exact side tests (planes meeting in common points); the file is too degenerate to build");
    }
    auto warnAt = [&](uint32_t line, uint32_t column, const std::string& message) {
      Diagnostic diagnostic{Severity::Warning, file_, line, where, message};
      diagnostic.column = column;
      diagnostics_.add(std::move(diagnostic));
    };
    for (uint32_t p : geometry.collinearPlanes) {
      warnAt(raw.planes[p].line, raw.planes[p].column,
             "plane " + std::to_string(p) + ": its three points lie on one line (no plane); plane ignored");
    }
    for (const auto& [repeat, earlier] : geometry.duplicatePlanes) {
      warnAt(raw.planes[repeat].line, raw.planes[repeat].column,
             "plane " + std::to_string(repeat) + " repeats plane " + std::to_string(earlier) + "; plane ignored");
    }
    if (geometry.status != quake::BrushStatus::Ok) {
      warnAt(raw.line, raw.column,
             geometry.status == quake::BrushStatus::Empty
                 ? "brush encloses no volume (its planes exclude each other, or their points are in the wrong "
                   "order, inside out); brush dropped"
                 : "brush is not closed: its planes leave it open (fewer than 4 independent planes, or planes "
                   "inside out) or reaching beyond " +
                       std::to_string(static_cast<long>(quake::kClipBoxHalfSize)) + "; brush dropped");
      return;
    }
    Brush brush;
    brush.name = "brush_" + std::to_string(entity) + "_" + std::to_string(brushIndex) +
                 (world ? std::string() : "_" + classname);
    brush.group = classname;
    brush.line = raw.line;
    brush.entity = entity;
    for (const quake::BrushFace& built : geometry.faces) {
      const RawPlane& plane = raw.planes[built.plane];
      Face face;
      face.line = plane.line;
      face.material = map_.internMaterial(plane.texture);
      face.texinfo = plane.texinfo;
      if (plane.texinfo.hasQuake2Flags) brush.quake2Contents |= plane.texinfo.contentFlags;
      if (plane.texinfo.hasQuake2Flags) map_.quake2 = true;
      face.attributes = kHasUv;
      const quake::TextureAxes axes = quake::textureAxes(plane.texinfo, built.normal);
      face.vertices.reserve(built.polygon.size());
      for (const Vec3& p : built.polygon) {
        Vertex v;
        v.position = p;
        v.uv = quake::texelCoordinates(axes, p);
        face.vertices.push_back(v);
      }
      brush.faces.push_back(std::move(face));
    }
    const Contents contents = brushContents(map_, brush);
    brush.contents = static_cast<uint32_t>(contents);
    if (contents == Contents::Origin) {
      for (const Face& face : brush.faces) {
        for (const Vertex& v : face.vertices) {
          if (!originBounds_) originBounds_.emplace(v.position, v.position);
          Vec3& low = originBounds_->first;
          Vec3& high = originBounds_->second;
          low = {std::min(low.x, v.position.x), std::min(low.y, v.position.y), std::min(low.z, v.position.z)};
          high = {std::max(high.x, v.position.x), std::max(high.y, v.position.y), std::max(high.z, v.position.z)};
        }
      }
    }
    // Clip, trigger, skip, hint and areaportal brushes keep their faces: never drawn, they split
    // space so that their leaves block traces (clip), are the entity's touch volume (trigger) or
    // are solid (skip), split vis clusters (hint: its skip faces are left out when prepared) or
    // separate the areas (areaportal).
    const bool splitsSpace = contents == Contents::Clip || contents == Contents::Trigger ||
                             contents == Contents::Skip || contents == Contents::Hint ||
                             contents == Contents::AreaPortal;
    if (!options_.keepInvisibleFaces && !contentsVisible(contents) && !splitsSpace) brush.faces.clear();
    map_.brushes.push_back(std::move(brush));
  }

  quake::Tokenizer tokens_;
  std::string file_;
  Diagnostics& diagnostics_;
  QuakeMapOptions options_;
  Map map_;
  quake::BrushBuilder builder_;
  uint32_t entityCount_ = 0;
  std::vector<MapEntity> pointEntities_;  // in file order
  std::vector<MapEntity> brushEntities_;  // worldspawn and the brush entities, in file order
  std::vector<size_t> rotateEntities_;    // rotate_* entities without an origin brush (brushEntities_)
  size_t entityBytes_ = 0;                // the keys and values read so far
  // The bounds of the current entity's origin brushes, when it has any.
  std::optional<std::pair<Vec3, Vec3>> originBounds_;
  size_t brushCount_ = 0;
  uint64_t exactDecisions_ = 0;
  uint32_t areaPortals_ = 0;  // the func_areaportal entities so far
};

}  // namespace

Map parseQuakeMap(std::string_view text, const std::string& fileName, Diagnostics& diagnostics,
                  const QuakeMapOptions& options) {
  return QuakeMapParser(text, fileName, diagnostics, options).parse();
}

}  // namespace gbsp
