#include "gbsp/formats/obj/obj_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>

#include "gbsp/entity/manifest.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/contents.h"

namespace gbsp {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// Splits off the next whitespace-separated token.
std::string_view nextToken(std::string_view& rest) {
  while (!rest.empty() && isSpace(rest.front())) rest.remove_prefix(1);
  size_t end = 0;
  while (end < rest.size() && !isSpace(rest[end])) ++end;
  std::string_view token = rest.substr(0, end);
  rest.remove_prefix(end);
  return token;
}

// The token as it can be printed in a message: at most 40 characters, bytes outside
// printable ASCII as \xNN.
std::string printable(std::string_view token) { return printableExcerpt(token); }

bool isBlank(std::string_view text) {
  for (char c : text) {
    if (!isSpace(c) && c != '\n') return false;
  }
  return true;
}

class ObjParser {
 public:
  ObjParser(std::string_view text, const std::string& fileName, Diagnostics& diagnostics)
      : text_(text), file_(fileName), diagnostics_(diagnostics) {}

  Map parse() {
    map_.sourceFile = file_;
    map_.inputFiles.push_back(file_);
    if (isBlank(text_)) {
      throwInputError(file_, 0, "",
                      text_.empty()
                          ? "the file is empty (expected OBJ text with 'v' and 'f' statements)"
                          : "the file holds only white space (expected OBJ text with 'v' and 'f' statements)");
    }
    objectsDefineBrushes_ = hasObjectStatement();
    size_t position = 0;
    while (position < text_.size()) {
      size_t end = text_.find('\n', position);
      if (end == std::string_view::npos) end = text_.size();
      ++line_;
      parseLine(text_.substr(position, end - position));
      position = end + 1;
    }
    finishBrush();
    linkBrushesToEntities();
    return std::move(map_);
  }

 private:
  [[noreturn]] void fail(const std::string& message) { throwInputError(file_, line_, "", message); }

  bool hasObjectStatement() const {
    size_t position = 0;
    while (position < text_.size()) {
      std::string_view rest = text_.substr(position, text_.find('\n', position) - position);
      std::string_view keyword = nextToken(rest);
      if (keyword == "o") return true;
      const size_t end = text_.find('\n', position);
      if (end == std::string_view::npos) break;
      position = end + 1;
    }
    return false;
  }

  double parseNumber(std::string_view token, const char* what) {
    double value = 0.0;
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (!token.empty() && *begin == '+') ++begin;
    const bool signAfterPlus = begin != token.data() && begin != end && (*begin == '-' || *begin == '+');
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec == std::errc::result_out_of_range && ptr == end && !signAfterPlus) {
      // Out of range either way: too large (overflow) or too close to 0 (underflow).
      const double magnitude = std::abs(std::strtod(std::string(begin, end).c_str(), nullptr));
      if (magnitude < 1.0) {
        fail(std::string("number \"") + printable(token) + "\" for " + what +
             " underflows: it is nonzero but closer to 0 than a double can hold (about 4.9e-324); write 0");
      }
      fail(std::string("number \"") + printable(token) + "\" for " + what +
           " is out of range (beyond the limits of a double, about 1.8e308)");
    }
    if (token.empty() || ec != std::errc() || ptr != end || signAfterPlus) {
      fail(std::string("expected a number for ") + what + ", found \"" + printable(token) + "\"");
    }
    if (!std::isfinite(value)) {
      fail(std::string(what) + " \"" + printable(token) + "\" is not a finite number; coordinates must be finite");
    }
    if (std::abs(value) > kMaxCoordinateMagnitude) {
      fail(std::string("number \"") + printable(token) + "\" for " + what + " is out of range (at most " +
           formatNumber(kMaxCoordinateMagnitude) + " in magnitude)");
    }
    return value;
  }

  void parseVector(std::string_view rest, int required, int allowed, const char* what, double* out) {
    int count = 0;
    for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
      if (count >= allowed)
        fail(std::string("too many numbers in ") + what + " (at most " + std::to_string(allowed) + ")");
      out[count++] = parseNumber(token, what);
    }
    if (count < required) {
      fail(std::string(what) + " needs " + std::to_string(required) + " numbers, found " + std::to_string(count));
    }
  }

  // Resolves a 1-based (or negative, relative) OBJ index into a 0-based one.
  size_t resolveIndex(std::string_view token, size_t available, const char* what) {
    long long value = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (token.empty() || ec != std::errc() || ptr != token.data() + token.size()) {
      fail(std::string("expected an integer ") + what + " index in face, found \"" + printable(token) + "\"");
    }
    long long index = value > 0 ? value - 1 : static_cast<long long>(available) + value;
    if (value == 0 || index < 0 || index >= static_cast<long long>(available)) {
      fail(std::string(what) + " index " + std::to_string(value) + " is out of range (" + std::to_string(available) +
           " defined so far; indices count from 1, negative ones back from the last)");
    }
    return static_cast<size_t>(index);
  }

  void startBrush(std::string name, std::string group) {
    finishBrush();
    current_ = Brush{};
    current_.name = std::move(name);
    current_.group = std::move(group);
    current_.line = line_;
    open_ = true;
  }

  void finishBrush() {
    if (!open_) return;
    open_ = false;
    if (current_.faces.empty()) {
      diagnostics_.warn(file_, current_.line, "object \"" + current_.name + "\"", "object has no faces; ignored");
      return;
    }
    current_.contents = static_cast<uint32_t>(brushContents(map_, current_));  // model/contents.h
    map_.brushes.push_back(std::move(current_));
  }

  void parseFace(std::string_view rest) {
    if (!open_) startBrush(unnamedBrushName(), "");
    Face face;
    face.line = line_;
    face.material = material_;
    face.vertices.reserve(4);  // most faces are triangles or quads: one allocation
    bool allUv = true, allNormal = true;
    for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
      Vertex vertex;
      const size_t slash1 = token.find('/');
      const std::string_view positionPart = token.substr(0, slash1);
      vertex.position = positions_[resolveIndex(positionPart, positions_.size(), "vertex")];
      bool hasUv = false, hasNormal = false;
      if (slash1 != std::string_view::npos) {
        std::string_view tail = token.substr(slash1 + 1);
        const size_t slash2 = tail.find('/');
        const std::string_view uvPart = tail.substr(0, slash2);
        if (!uvPart.empty()) {
          vertex.uv = uvs_[resolveIndex(uvPart, uvs_.size(), "texture coordinate")];
          hasUv = true;
        }
        if (slash2 != std::string_view::npos) {
          const std::string_view normalPart = tail.substr(slash2 + 1);
          if (normalPart.find('/') != std::string_view::npos)
            fail("face vertex \"" + printable(token) + "\" has too many '/'");
          if (!normalPart.empty()) {
            vertex.normal = normals_[resolveIndex(normalPart, normals_.size(), "normal")];
            hasNormal = true;
          }
        }
      }
      allUv &= hasUv;
      allNormal &= hasNormal;
      face.vertices.push_back(vertex);
    }
    if (face.vertices.empty()) fail("face has no vertices");
    face.attributes = (allUv ? kHasUv : 0u) | (allNormal ? kHasNormal : 0u);
    current_.faces.push_back(std::move(face));
  }

  std::string unnamedBrushName() { return "unnamed_" + std::to_string(map_.brushes.size()); }

  void warnOnce(std::string_view keyword, const std::string& message) {
    if (warned_.insert(std::string(keyword)).second) diagnostics_.warn(file_, line_, "", message);
  }

  void parseLine(std::string_view lineText) {
    std::string_view rest = lineText;
    const std::string_view keyword = nextToken(rest);
    if (keyword.empty()) return;
    if (keyword.front() == '#') {
      parseComment(trim(lineText.substr(1 + (lineText.find('#')))));
      return;
    }
    if (keyword == "v") {
      double xyzw[4] = {0, 0, 0, 1};
      parseVector(rest, 3, 4, "vertex position", xyzw);
      positions_.push_back(Vec3{xyzw[0], xyzw[1], xyzw[2]});
    } else if (keyword == "vt") {
      double uvw[3] = {0, 0, 0};
      parseVector(rest, 1, 3, "texture coordinate", uvw);
      uvs_.push_back(Vec2{uvw[0], uvw[1]});
    } else if (keyword == "vn") {
      double xyz[3] = {0, 0, 0};
      parseVector(rest, 3, 3, "normal", xyz);
      normals_.push_back(Vec3{xyz[0], xyz[1], xyz[2]});
    } else if (keyword == "f") {
      parseFace(rest);
    } else if (keyword == "o") {
      std::string name(trim(rest));
      if (name.empty()) fail("'o' needs an object name");
      startBrush(std::move(name), "");
    } else if (keyword == "g") {
      std::string name(trim(rest));
      if (objectsDefineBrushes_) {
        if (open_) current_.group = name;
      } else {
        startBrush(name.empty() ? unnamedBrushName() : name, name);
      }
    } else if (keyword == "usemtl") {
      std::string name(trim(rest));
      if (name.empty()) fail("'usemtl' needs a material name");
      material_ = map_.internMaterial(name);
    } else if (keyword == "mtllib" || keyword == "s") {
      // Material libraries and smoothing groups do not affect the partition.
    } else if (keyword == "l" || keyword == "p") {
      warnOnce(keyword, "'" + printable(keyword) + "' elements (lines, points) are not brush geometry; ignored");
    } else {
      warnOnce(keyword, "unknown statement '" + printable(keyword) + "'; ignored");
    }
  }

  // "# entity N {json}" comments carry brush entities' key/values.
  void parseComment(std::string_view comment) {
    constexpr std::string_view prefix = "entity ";
    if (comment.substr(0, prefix.size()) != prefix) return;
    std::string_view rest = comment.substr(prefix.size());
    const std::string_view index = nextToken(rest);
    const std::string_view json = trim(rest);
    if (index.empty() || json.empty() || json.front() != '{') return;
    MapEntity entity;
    uint32_t number = 0;
    const auto [end, error] = std::from_chars(index.data(), index.data() + index.size(), number);
    if (error == std::errc() && end == index.data() + index.size() && number != kNoEntity) entity.number = number;
    entity.place = "entity " + std::string(index);
    entity.location = SourceLocation{file_, line_};
    entity.keyValues = entity::entityKeysFromJson(json, file_, line_, entity.place);
    if (const std::string* origin = entity.find("origin")) entity.origin = parseOriginValue(*origin);
    map_.entities.push_back(std::move(entity));
  }

  // The entity number N of an object named brush_N_B or brush_N_B_<classname> (N and B
  // decimal), as the shared levels' converter names a brush of entity N; none otherwise.
  static std::optional<uint32_t> entityOfBrushName(std::string_view name) {
    constexpr std::string_view prefix = "brush_";
    if (name.substr(0, prefix.size()) != prefix) return std::nullopt;
    name.remove_prefix(prefix.size());
    uint32_t number = 0, brush = 0;
    const auto [afterNumber, numberError] = std::from_chars(name.data(), name.data() + name.size(), number);
    if (numberError != std::errc() || afterNumber == name.data() + name.size() || *afterNumber != '_')
      return std::nullopt;
    const char* end = name.data() + name.size();
    const auto [afterBrush, brushError] = std::from_chars(afterNumber + 1, end, brush);
    if (brushError != std::errc() || afterBrush == afterNumber + 1 || (afterBrush != end && *afterBrush != '_'))
      return std::nullopt;
    return number;
  }

  // Each brush named after an entity of a "# entity N" comment (entityOfBrushName) belongs to
  // it: Brush::entity and MapEntity::brushes. A brush entity that does not merge into the world
  // and has origin brushes gets their centre as its "origin", as a .map entity does
  // (docs/quake-map.md).
  void linkBrushesToEntities() {
    std::map<uint32_t, size_t> byNumber;
    for (size_t e = 0; e < map_.entities.size(); ++e) {
      if (map_.entities[e].number != kNoEntity) byNumber.emplace(map_.entities[e].number, e);
    }
    if (byNumber.empty()) return;
    for (size_t b = 0; b < map_.brushes.size(); ++b) {
      const std::optional<uint32_t> number = entityOfBrushName(map_.brushes[b].name);
      const auto it = number ? byNumber.find(*number) : byNumber.end();
      if (it == byNumber.end()) continue;
      map_.brushes[b].entity = *number;
      map_.entities[it->second].brushes.push_back(static_cast<uint32_t>(b));
    }
    for (MapEntity& entity : map_.entities) {
      const std::string* classname = entity.find("classname");
      if (!classname || mergesIntoWorld(*classname)) continue;
      std::optional<std::pair<Vec3, Vec3>> bounds;
      for (uint32_t b : entity.brushes) {
        if (map_.brushes[b].contents != static_cast<uint32_t>(Contents::Origin)) continue;
        for (const Face& face : map_.brushes[b].faces) {
          for (const Vertex& v : face.vertices) {
            if (!bounds) bounds.emplace(v.position, v.position);
            bounds->first = {std::min(bounds->first.x, v.position.x), std::min(bounds->first.y, v.position.y),
                             std::min(bounds->first.z, v.position.z)};
            bounds->second = {std::max(bounds->second.x, v.position.x), std::max(bounds->second.y, v.position.y),
                              std::max(bounds->second.z, v.position.z)};
          }
        }
      }
      if (!bounds) continue;
      const Vec3 centre = (bounds->first + bounds->second) * 0.5;
      const std::string origin = formatNumber(centre.x) + " " + formatNumber(centre.y) + " " + formatNumber(centre.z);
      entity.set("origin", origin);
      entity.origin = parseOriginValue(origin);
    }
  }

  std::string_view text_;
  std::string file_;
  Diagnostics& diagnostics_;
  Map map_;
  uint32_t line_ = 0;
  bool objectsDefineBrushes_ = false;
  bool open_ = false;
  Brush current_;
  uint32_t material_ = kNoMaterial;
  std::vector<Vec3> positions_;
  std::vector<Vec2> uvs_;
  std::vector<Vec3> normals_;
  std::set<std::string> warned_;
};

}  // namespace

Map parseObj(std::string_view text, const std::string& fileName, Diagnostics& diagnostics) {
  return ObjParser(text, fileName, diagnostics).parse();
}

Map readObjFile(const std::string& path, Diagnostics& diagnostics) {
  const std::string text = readFileText(path);
  return parseObj(text, path, diagnostics);
}

}  // namespace gbsp
