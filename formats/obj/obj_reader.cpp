#include "gbsp/formats/obj/obj_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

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

// A face's vertices and attribute flags, as a chunk's task resolves them (the ordered pass
// gives it its material and makes it a Face of its brush).
struct ResolvedFace {
  std::vector<Vertex> vertices;
  uint32_t attributes = 0;
};

// How many positions, texture coordinates and normals: those defined before a line, or a
// chunk's.
struct VertexCounts {
  size_t positions = 0;
  size_t uvs = 0;
  size_t normals = 0;
};

// The statements of one line that need no state of the file but the vertices defined before
// it: numbers, vectors and a face's vertex references. Each chunk task has its own; `line` is
// the line its errors name.
class LineReader {
 public:
  explicit LineReader(const std::string& fileName) : file_(fileName) {}

  uint32_t line = 0;

  [[noreturn]] void fail(const std::string& message) const { throwInputError(file_, line, "", message); }

  double parseNumber(std::string_view token, const char* what) const {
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

  void parseVector(std::string_view rest, int required, int allowed, const char* what, double* out) const {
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
  size_t resolveIndex(std::string_view token, size_t available, const char* what) const {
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

  // The face of an 'f' statement's tokens (`rest`), its references resolved among the first
  // `available` vertices of `pools` (those defined before the line).
  template <class Pools>
  ResolvedFace parseFace(std::string_view rest, const Pools& pools, const VertexCounts& available) const {
    ResolvedFace face;
    face.vertices.reserve(4);  // most faces are triangles or quads: one allocation
    bool allUv = true, allNormal = true;
    for (std::string_view token = nextToken(rest); !token.empty(); token = nextToken(rest)) {
      Vertex vertex;
      const size_t slash1 = token.find('/');
      const std::string_view positionPart = token.substr(0, slash1);
      vertex.position = pools.position(resolveIndex(positionPart, available.positions, "vertex"));
      bool hasUv = false, hasNormal = false;
      if (slash1 != std::string_view::npos) {
        std::string_view tail = token.substr(slash1 + 1);
        const size_t slash2 = tail.find('/');
        const std::string_view uvPart = tail.substr(0, slash2);
        if (!uvPart.empty()) {
          vertex.uv = pools.uv(resolveIndex(uvPart, available.uvs, "texture coordinate"));
          hasUv = true;
        }
        if (slash2 != std::string_view::npos) {
          const std::string_view normalPart = tail.substr(slash2 + 1);
          if (normalPart.find('/') != std::string_view::npos)
            fail("face vertex \"" + printable(token) + "\" has too many '/'");
          if (!normalPart.empty()) {
            vertex.normal = pools.normal(resolveIndex(normalPart, available.normals, "normal"));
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
    return face;
  }

 private:
  const std::string& file_;
};

// A line of a chunk that the ordered pass (ObjParser::parse) handles: a face, whose vertices
// are resolved in the chunk's task, or any statement but 'v', 'vt' and 'vn'.
struct Statement {
  std::string_view text;  // a face's tokens after 'f'; otherwise the whole line
  uint32_t line = 0;      // in the chunk, from 1
  // The positions, texture coordinates and normals defined earlier in the chunk.
  uint32_t positions = 0, uvs = 0, normals = 0;
  bool face = false;
};

// A run of whole lines parsed by one task: its vertices, its other statements in order, and
// its first error, which the ordered pass reports when it gets there (an error of an earlier
// line, in this chunk or before it, is reported instead).
struct Chunk {
  std::string owned;  // the text when the chunk holds it (a piece of a file), freed once taken in
  std::string_view text;
  uint32_t firstLine = 0;  // the file's lines before the chunk
  uint32_t lineCount = 0;
  bool hasObject = false;  // an 'o' statement (anywhere in the chunk, even after its error)
  std::vector<Vec3> positions;
  std::vector<Vec2> uvs;
  std::vector<Vec3> normals;
  std::vector<Statement> statements;
  std::vector<ResolvedFace> faces;  // the faces of `statements`, in order
  uint32_t errorLine = 0;           // in the chunk; 0 when the chunk has no error
  std::string errorMessage;
};

// Splits `text` into chunks of whole lines, about `chunkBytes` each.
std::vector<Chunk> splitIntoChunks(std::string_view text, size_t chunkBytes) {
  std::vector<Chunk> chunks;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = begin + std::max<size_t>(chunkBytes, 1);
    if (end >= text.size()) {
      end = text.size();
    } else {
      const size_t newline = text.find('\n', end - 1);
      end = newline == std::string_view::npos ? text.size() : newline + 1;
    }
    Chunk chunk;
    chunk.text = text.substr(begin, end - begin);
    chunks.push_back(std::move(chunk));
    begin = end;
  }
  return chunks;
}

// The first pass of a chunk: counts its lines, parses its vertices and lists its other
// statements. It stops parsing at the first error but still looks for 'o' statements, which
// decide what 'g' means in the whole file.
void scanChunk(Chunk& chunk, const std::string& fileName) {
  LineReader reader(fileName);
  uint32_t line = 0;
  const std::string_view text = chunk.text;
  size_t position = 0;
  while (position < text.size()) {
    size_t end = text.find('\n', position);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    const std::string_view lineText = text.substr(position, end - position);
    position = end + 1;
    std::string_view rest = lineText;
    const std::string_view keyword = nextToken(rest);
    if (keyword == "o") chunk.hasObject = true;
    if (keyword.empty() || chunk.errorLine != 0) continue;
    try {
      if (keyword == "v") {
        double xyzw[4] = {0, 0, 0, 1};
        reader.parseVector(rest, 3, 4, "vertex position", xyzw);
        chunk.positions.push_back(Vec3{xyzw[0], xyzw[1], xyzw[2]});
      } else if (keyword == "vt") {
        double uvw[3] = {0, 0, 0};
        reader.parseVector(rest, 1, 3, "texture coordinate", uvw);
        chunk.uvs.push_back(Vec2{uvw[0], uvw[1]});
      } else if (keyword == "vn") {
        double xyz[3] = {0, 0, 0};
        reader.parseVector(rest, 3, 3, "normal", xyz);
        chunk.normals.push_back(Vec3{xyz[0], xyz[1], xyz[2]});
      } else {
        const bool face = keyword == "f";
        chunk.statements.push_back(Statement{face ? rest : lineText, line, uint32_t(chunk.positions.size()),
                                             uint32_t(chunk.uvs.size()), uint32_t(chunk.normals.size()), face});
      }
    } catch (const Error& error) {
      chunk.errorLine = line;
      chunk.errorMessage = error.diagnostic().message;
    }
  }
  chunk.lineCount = line;
}

// The vertices of every chunk, addressed by their index in the file.
class VertexPools {
 public:
  explicit VertexPools(const std::vector<Chunk>& chunks) : chunks_(chunks) {
    starts_.resize(chunks.size() + 1);
    for (size_t c = 0; c < chunks.size(); ++c) {
      starts_[c + 1].positions = starts_[c].positions + chunks[c].positions.size();
      starts_[c + 1].uvs = starts_[c].uvs + chunks[c].uvs.size();
      starts_[c + 1].normals = starts_[c].normals + chunks[c].normals.size();
    }
  }
  // Defined before chunk `c`.
  const VertexCounts& start(size_t c) const { return starts_[c]; }

  const Vec3& position(size_t index) const { return find(index, &VertexCounts::positions, &Chunk::positions); }
  const Vec2& uv(size_t index) const { return find(index, &VertexCounts::uvs, &Chunk::uvs); }
  const Vec3& normal(size_t index) const { return find(index, &VertexCounts::normals, &Chunk::normals); }

 private:
  template <class T>
  const T& find(size_t index, size_t VertexCounts::*count, std::vector<T> Chunk::*pool) const {
    // The last chunk that starts at or before `index` and holds some of the pool.
    const auto after = std::upper_bound(starts_.begin(), starts_.end(), index,
                                        [&](size_t i, const VertexCounts& s) { return i < s.*count; });
    const size_t c = size_t(after - starts_.begin()) - 1;
    return (chunks_[c].*pool)[index - starts_[c].*count];
  }

  const std::vector<Chunk>& chunks_;
  std::vector<VertexCounts> starts_;
};

// The second pass of a chunk: its faces, their references resolved among the vertices of the
// file defined before each face. Stops at the first error (which comes before the first
// pass's, as faces after that were not listed).
void resolveFaces(Chunk& chunk, const VertexPools& pools, size_t c, const std::string& fileName) {
  LineReader reader(fileName);
  const VertexCounts& start = pools.start(c);
  size_t faceCount = 0;
  for (const Statement& statement : chunk.statements) faceCount += statement.face;
  chunk.faces.reserve(faceCount);
  for (const Statement& statement : chunk.statements) {
    if (!statement.face) continue;
    reader.line = chunk.firstLine + statement.line;
    const VertexCounts available{start.positions + statement.positions, start.uvs + statement.uvs,
                                 start.normals + statement.normals};
    try {
      chunk.faces.push_back(reader.parseFace(statement.text, pools, available));
    } catch (const Error& error) {
      chunk.errorLine = statement.line;
      chunk.errorMessage = error.diagnostic().message;
      return;
    }
  }
}

class ObjParser {
 public:
  // `chunks`: the text in runs of whole lines, in order (their text set).
  ObjParser(std::vector<Chunk> chunks, const std::string& fileName, Diagnostics& diagnostics, const ObjOptions& options)
      : chunks_(std::move(chunks)), file_(fileName), diagnostics_(diagnostics), options_(options) {}

  // The chunks are scanned and their faces resolved in parallel; then one pass over their
  // statements in order builds the brushes, so the map, the warnings and the first error are
  // those of reading the file line by line, for any thread count and chunk size.
  Map parse() {
    map_.sourceFile = file_;
    map_.inputFiles.push_back(file_);
    std::vector<Chunk>& chunks = chunks_;
    if (std::all_of(chunks.begin(), chunks.end(), [](const Chunk& c) { return isBlank(c.text); })) {
      throwInputError(file_, 0, "",
                      chunks.empty()
                          ? "the file is empty (expected OBJ text with 'v' and 'f' statements)"
                          : "the file holds only white space (expected OBJ text with 'v' and 'f' statements)");
    }
    const unsigned wanted = options_.threads ? options_.threads : unsigned(tbb::info::default_concurrency());
    const unsigned allowed =
        static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    tbb::task_arena arena(static_cast<int>(std::clamp(wanted, 1u, std::max(1u, allowed))));
    arena.execute([&] { tbb::parallel_for(size_t(0), chunks.size(), [&](size_t c) { scanChunk(chunks[c], file_); }); });
    // Faces are resolved up to the first chunk with an error: the ordered pass stops there.
    size_t resolved = chunks.size();
    for (size_t c = 0; c < chunks.size(); ++c) {
      if (c > 0) chunks[c].firstLine = chunks[c - 1].firstLine + chunks[c - 1].lineCount;
      objectsDefineBrushes_ |= chunks[c].hasObject;
      if (chunks[c].errorLine != 0 && resolved == chunks.size()) resolved = c + 1;
    }
    // Each window of chunks is resolved while the ordered pass takes in the one before it, so
    // only a few chunks' faces wait at once.
    const VertexPools pools(chunks);
    const size_t window = 2 * size_t(arena.max_concurrency());
    auto resolve = [&](size_t from) {
      tbb::parallel_for(from, std::min(from + window, resolved),
                        [&](size_t c) { resolveFaces(chunks[c], pools, c, file_); });
    };
    arena.execute([&] {
      resolve(0);
      tbb::task_group next;
      for (size_t first = 0; first < resolved; first += window) {
        if (first + window < resolved) next.run([&, first] { resolve(first + window); });
        try {
          for (size_t c = first; c < std::min(first + window, resolved); ++c) takeIn(chunks[c]);
        } catch (...) {
          next.cancel();
          next.wait();
          throw;
        }
        next.wait();
      }
    });
    finishBrush();
    linkBrushesToEntities();
    return std::move(map_);
  }

 private:
  [[noreturn]] void fail(const std::string& message) { throwInputError(file_, line_, "", message); }

  // The ordered pass over a chunk's statements (resolved), up to its error, which it throws.
  void takeIn(Chunk& chunk) {
    size_t face = 0;
    for (const Statement& statement : chunk.statements) {
      if (chunk.errorLine != 0 && statement.line >= chunk.errorLine) break;
      line_ = chunk.firstLine + statement.line;
      if (statement.face) {
        addFace(std::move(chunk.faces[face++]));
      } else {
        parseStatement(statement.text);
      }
    }
    if (chunk.errorLine != 0) throwInputError(file_, chunk.firstLine + chunk.errorLine, "", chunk.errorMessage);
    chunk.statements = {};
    chunk.faces = {};
    chunk.owned = {};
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
    current_.faces.shrink_to_fit();  // the map is large when the file is: no spare room
    map_.brushes.push_back(std::move(current_));
  }

  void addFace(ResolvedFace&& resolved) {
    if (!open_) startBrush(unnamedBrushName(), "");
    Face& face = current_.faces.emplace_back();
    face.vertices = std::move(resolved.vertices);
    face.material = material_;
    face.attributes = resolved.attributes;
    face.line = line_;
  }

  std::string unnamedBrushName() { return "unnamed_" + std::to_string(map_.brushes.size()); }

  void warnOnce(std::string_view keyword, const std::string& message) {
    if (warned_.insert(std::string(keyword)).second) diagnostics_.warn(file_, line_, "", message);
  }

  // A statement other than a vertex or a face.
  void parseStatement(std::string_view lineText) {
    std::string_view rest = lineText;
    const std::string_view keyword = nextToken(rest);
    if (keyword.empty()) return;
    if (keyword.front() == '#') {
      parseComment(trim(lineText.substr(1 + (lineText.find('#')))));
      return;
    }
    if (keyword == "o") {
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

  std::vector<Chunk> chunks_;
  std::string file_;
  Diagnostics& diagnostics_;
  ObjOptions options_;
  Map map_;
  uint32_t line_ = 0;
  bool objectsDefineBrushes_ = false;
  bool open_ = false;
  Brush current_;
  uint32_t material_ = kNoMaterial;
  std::set<std::string> warned_;
};

}  // namespace

Map parseObj(std::string_view text, const std::string& fileName, Diagnostics& diagnostics, const ObjOptions& options) {
  return ObjParser(splitIntoChunks(text, options.chunkBytes), fileName, diagnostics, options).parse();
}

// The file is read in pieces of whole lines, one chunk each, and each piece is freed as soon
// as the ordered pass has taken it in: the whole text is never alive beside the whole map.
Map readObjFile(const std::string& path, Diagnostics& diagnostics, const ObjOptions& options) {
  std::vector<std::string> pieces = readFileTextInPieces(path, options.chunkBytes);
  std::vector<Chunk> chunks(pieces.size());
  for (size_t c = 0; c < pieces.size(); ++c) {
    chunks[c].owned = std::move(pieces[c]);
    chunks[c].text = chunks[c].owned;
  }
  pieces = {};
  return ObjParser(std::move(chunks), path, diagnostics, options).parse();
}

}  // namespace gbsp
