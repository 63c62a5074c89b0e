// glTF 2.0 reader (see gltf_reader.h). The steps, in order:
//   readRegularFile    the file, size-capped
//   splitGlb           GLB container checks (magic, version, lengths, chunks)
//   jsonNestingDepth   bounded nesting before any JSON parser sees the text
//   parse JSON         our own DOM (input order kept) for exact numbers and JSON paths
//   checkBuffers       buffer URIs: data: or relative paths inside the model's folder
//   validateViews      every buffer view and accessor range, overflow-checked, against the
//                      declared buffer lengths (then checked against the loaded bytes)
//   tinygltf           the document model and buffer loading, through our file callbacks,
//                      with images and primitive indices removed from its copy
//   walkScene          the node hierarchy of the chosen scene: brushes and point entities
#include "gbsp/formats/gltf/gltf_reader.h"

#include <sys/stat.h>
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <set>

#include "gbsp/formats/gltf/gltf_draco.h"
#include "gbsp/formats/gltf/gltf_security.h"
#include "gbsp/formats/gltf/tinygltf_config.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/json_check.h"

namespace gbsp {

namespace {

using Json = nlohmann::ordered_json;
using namespace gbsp::gltf;

static_assert(std::endian::native == std::endian::little, "glTF buffers are read in place as little-endian");

constexpr int kComponentByte = 5120, kComponentUnsignedByte = 5121, kComponentShort = 5122,
              kComponentUnsignedShort = 5123, kComponentUnsignedInt = 5125, kComponentFloat = 5126;

int componentSize(int componentType) {
  switch (componentType) {
    case kComponentByte:
    case kComponentUnsignedByte:
      return 1;
    case kComponentShort:
    case kComponentUnsignedShort:
      return 2;
    case kComponentUnsignedInt:
    case kComponentFloat:
      return 4;
    default:
      return 0;
  }
}

int componentsOf(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

const char* modeName(int mode) {
  switch (mode) {
    case 0:
      return "POINTS";
    case 1:
      return "LINES";
    case 2:
      return "LINE_LOOP";
    case 3:
      return "LINE_STRIP";
    case 4:
      return "TRIANGLES";
    case 5:
      return "TRIANGLE_STRIP";
    case 6:
      return "TRIANGLE_FAN";
    default:
      return "unknown";
  }
}

// Column-major 4x4, as glTF stores node matrices.
using Matrix = std::array<double, 16>;
constexpr Matrix kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix out{};
  for (int column = 0; column < 4; ++column) {
    for (int row = 0; row < 4; ++row) {
      double sum = 0.0;
      for (int k = 0; k < 4; ++k) sum += a[k * 4 + row] * b[column * 4 + k];
      out[column * 4 + row] = sum;
    }
  }
  return out;
}

Vec3 transformPoint(const Matrix& m, const Vec3& p) {
  return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
          m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

double determinant3(const Matrix& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
}

// The inverse transpose of the upper 3x3 (row-major 3x3 result), for normals: its rows are
// the cofactors divided by the determinant.
std::array<double, 9> normalMatrix(const Matrix& m) {
  const double a = m[0], b = m[4], c = m[8];
  const double d = m[1], e = m[5], f = m[9];
  const double g = m[2], h = m[6], i = m[10];
  const double det = determinant3(m);
  const double s = det != 0.0 ? 1.0 / det : 0.0;
  // Cofactor matrix (the transpose of the adjugate) equals det * inverse transpose.
  return {(e * i - f * h) * s,  -(d * i - f * g) * s, (d * h - e * g) * s,  -(b * i - c * h) * s, (a * i - c * g) * s,
          -(a * h - b * g) * s, (b * f - c * e) * s,  -(a * f - c * d) * s, (a * e - b * d) * s};
}

Vec3 transformNormal(const std::array<double, 9>& n, const Vec3& v) {
  const Vec3 out{n[0] * v.x + n[1] * v.y + n[2] * v.z, n[3] * v.x + n[4] * v.y + n[5] * v.z,
                 n[6] * v.x + n[7] * v.y + n[8] * v.z};
  const double len = length(out);
  return len > 0.0 ? out * (1.0 / len) : out;
}

std::string formatJsonNumber(const Json& value) {
  if (value.is_number_unsigned()) return std::to_string(value.get<uint64_t>());
  if (value.is_number_integer()) return std::to_string(value.get<int64_t>());
  return formatNumber(value.get<double>());
}

// The file-system callbacks tinygltf gets: only regular files inside the model's folder,
// size-capped; writes are refused. Problems are kept for the error message.
struct FileAccess {
  std::string folder;
  std::vector<std::string> filesRead;
  std::string problem;
};

std::string stripDotSlash(const std::string& path) {
  std::string out = path;
  while (out.size() > 2 && out[0] == '.' && out[1] == '/') out = out.substr(2);
  return out;
}

std::string joinFolder(const std::string& folder, const std::string& relative) {
  return folder.empty() || folder == "." ? relative : folder + "/" + relative;
}

bool callbackFileExists(const std::string& path, void* user) {
  auto* access = static_cast<FileAccess*>(user);
  const std::string relative = stripDotSlash(path);
  if (auto problem = relativeUriProblem(relative)) {
    access->problem = "'" + relative + "': " + *problem;
    return false;
  }
  struct stat info {};
  const std::string full = joinFolder(access->folder, relative);
  if (auto problem = outsideFolderProblem(access->folder, full)) {
    access->problem = "'" + relative + "' " + *problem;
    return false;
  }
  if (::stat(full.c_str(), &info) != 0 || !S_ISREG(info.st_mode)) {
    access->problem = "'" + relative + "' is not a regular file";
    return false;
  }
  return true;
}

std::string callbackExpandFilePath(const std::string& path, void*) { return path; }

bool callbackReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* access = static_cast<FileAccess*>(user);
  const std::string relative = stripDotSlash(path);
  if (auto problem = relativeUriProblem(relative)) {
    access->problem = "'" + relative + "': " + *problem;
    if (err) *err += access->problem;
    return false;
  }
  const std::string full = joinFolder(access->folder, relative);
  if (auto problem = outsideFolderProblem(access->folder, full)) {
    access->problem = "'" + relative + "' " + *problem;
    if (err) *err += access->problem;
    return false;
  }
  FileRead read = readRegularFile(full, kMaxFileBytes);
  if (!read.problem.empty()) {
    access->problem = full + " " + read.problem;
    if (err) *err += access->problem;
    return false;
  }
  access->filesRead.push_back(full);
  *out = std::move(read.bytes);
  return true;
}

bool callbackWriteWholeFile(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// Images are removed from the document before loading; this loader is installed anyway so
// that no decoder could ever run.
bool ignoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

struct AccessorInfo {
  int64_t bufferView = -1;  // -1: all zeros (then only sparse values)
  uint64_t byteOffset = 0;
  int componentType = 0;
  bool normalized = false;
  int components = 0;
  std::string type;
  uint64_t count = 0;
  uint64_t stride = 0;
  bool sparse = false;
  uint64_t sparseCount = 0;
  int64_t sparseIndicesView = -1;
  uint64_t sparseIndicesOffset = 0;
  int sparseIndicesType = 0;
  int64_t sparseValuesView = -1;
  uint64_t sparseValuesOffset = 0;
};

struct ViewInfo {
  uint64_t buffer = 0;
  uint64_t byteOffset = 0;
  uint64_t byteLength = 0;
  uint64_t byteStride = 0;
};

class GltfReader {
 public:
  GltfReader(const std::string& fileName, const std::string& folder, const GltfOptions& options,
             Diagnostics& diagnostics)
      : file_(fileName), folder_(folder), options_(options), diagnostics_(diagnostics) {}

  Map read(std::span<const uint8_t> bytes) {
    heldBytes_ = bytes.size();
    map_.sourceFile = file_;
    map_.inputFiles.push_back(file_);
    const bool isGlb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    GlbChunks chunks;
    std::string_view jsonText;
    if (isGlb || hasGlbExtension()) {
      if (auto problem = splitGlb(bytes, chunks)) fail("", *problem);
      jsonText = chunks.json;
    } else {
      jsonText = std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    }
    const size_t depth = jsonNestingDepth(jsonText);
    if (depth > kMaxJsonDepth) {
      fail("", "JSON nesting is " + std::to_string(depth) + " levels deep, more than the limit of " +
                   std::to_string(kMaxJsonDepth));
    }
    // Numbers beyond a double, with their position (nlohmann gives none, model/json_check.h).
    if (auto problem = checkJsonText(jsonText, kMaxJsonDepth)) fail("", problem->format());
    try {
      document_ = Json::parse(jsonText.begin(), jsonText.end());
    } catch (const Json::parse_error& error) {
      // FILE:LINE:COLUMN of the offending character (the last one read), both counted from 1,
      // and nlohmann's words without its tag and its own position.
      const size_t offset = std::min<size_t>(error.byte > 0 ? error.byte - 1 : 0, jsonText.size());
      uint32_t line = 1, column = 1;
      for (size_t i = 0; i < offset; ++i) {
        if (jsonText[i] == '\n') {
          ++line;
          column = 1;
        } else {
          ++column;
        }
      }
      std::string what = error.what();
      if (const size_t tag = what.find("] "); tag != std::string::npos) what = what.substr(tag + 2);
      if (const size_t colon = what.find(": "); what.rfind("parse error", 0) == 0 && colon != std::string::npos) {
        what = what.substr(colon + 2);
      }
      Diagnostic diagnostic{Severity::Error, file_, line, "", "not valid JSON: " + what};
      diagnostic.column = column;
      throw Error(ErrorKind::BadInput, std::move(diagnostic));
    } catch (const Json::exception& error) {
      fail("", std::string("invalid JSON: ") + error.what());
    }
    if (!document_.is_object()) fail("", "the glTF document is not a JSON object");
    document_.erase("images");
    checkExtensions();
    checkBuffers();
    readViewsAndAccessors();
    load(chunks, isGlb || hasGlbExtension());
    walkScene();
    return std::move(map_);
  }

 private:
  [[noreturn]] void fail(const std::string& place, const std::string& message) {
    throw Error(ErrorKind::BadInput, Diagnostic{Severity::Error, file_, 0, place, message});
  }
  [[noreturn]] void failIo(const std::string& place, const std::string& message) {
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, file_, 0, place, message});
  }
  void warn(const std::string& place, const std::string& message) { diagnostics_.warn(file_, 0, place, message); }

  bool hasGlbExtension() const {
    return file_.size() >= 4 &&
           (file_.compare(file_.size() - 4, 4, ".glb") == 0 || file_.compare(file_.size() - 4, 4, ".GLB") == 0);
  }

  // ---- exact numbers from our own DOM -----------------------------------------------

  const Json& array(const char* name) {
    static const Json kEmpty = Json::array();
    auto it = document_.find(name);
    if (it == document_.end()) return kEmpty;
    if (!it->is_array()) fail(std::string("/") + name, "must be an array");
    return *it;
  }

  // A non-negative integer property; `fallback` when it is absent (required when nullopt).
  uint64_t unsignedProperty(const Json& object, const char* key, const std::string& path,
                            std::optional<uint64_t> fallback) {
    const std::string place = path + "/" + key;
    auto it = object.find(key);
    if (it == object.end()) {
      if (!fallback) fail(place, "is required");
      return *fallback;
    }
    if (it->is_number_unsigned()) return it->get<uint64_t>();
    if (it->is_number_integer()) fail(place, "must not be negative (found " + formatJsonNumber(*it) + ")");
    if (it->is_number_float()) {
      const double value = it->get<double>();
      // Integers written with a fraction or exponent are accepted up to 2^53 (exact).
      if (std::isfinite(value) && value >= 0.0 && value <= 9007199254740992.0 && std::floor(value) == value) {
        return static_cast<uint64_t>(value);
      }
      fail(place, "must be a non-negative integer (found " + formatJsonNumber(*it) + ")");
    }
    fail(place, "must be a number");
  }

  // An index property that must name an element of the top-level array `target`.
  int64_t indexProperty(const Json& object, const char* key, const std::string& path, const char* target,
                        bool required) {
    if (object.find(key) == object.end()) {
      if (required) fail(path + "/" + key, "is required");
      return -1;
    }
    const uint64_t index = unsignedProperty(object, key, path, 0);
    const size_t available = array(target).size();
    if (index >= available) {
      fail(path + "/" + key, std::string("index ") + std::to_string(index) + " is out of range (" +
                                 std::to_string(available) + " " + target + ")");
    }
    return static_cast<int64_t>(index);
  }

  // ---- extensions and buffers ---------------------------------------------------------

  void checkExtensions() {
    const Json& required = array("extensionsRequired");
    for (size_t i = 0; i < required.size(); ++i) {
      const std::string place = "/extensionsRequired/" + std::to_string(i);
      if (!required[i].is_string()) fail(place, "must be a string");
      const std::string name = required[i].get<std::string>();
      if (name != "KHR_draco_mesh_compression" && name != "KHR_mesh_quantization") {
        fail(place, "the file requires extension " + name + ", which is not supported");
      }
    }
  }

  void checkBuffers() {
    const Json& buffers = array("buffers");
    for (size_t i = 0; i < buffers.size(); ++i) {
      const std::string path = "/buffers/" + std::to_string(i);
      if (!buffers[i].is_object()) fail(path, "must be an object");
      const uint64_t byteLength = unsignedProperty(buffers[i], "byteLength", path, std::nullopt);
      bufferLengths_.push_back(byteLength);
      if (byteLength > kMaxFileBytes) {
        fail(path + "/byteLength", "buffer of " + std::to_string(byteLength) + " bytes is more than the limit of " +
                                       std::to_string(kMaxFileBytes));
      }
      auto uri = buffers[i].find("uri");
      if (uri == buffers[i].end()) continue;  // the GLB BIN chunk
      if (!uri->is_string()) fail(path + "/uri", "must be a string");
      const std::string text = uri->get<std::string>();
      if (text.rfind("data:", 0) == 0) continue;  // decoded by tinygltf, bounded by the file size
      const std::string decoded = percentDecode(text);
      if (auto problem = relativeUriProblem(decoded)) fail(path + "/uri", "'" + text + "': " + *problem);
      const std::string full = joinFolder(folder_, decoded);
      if (auto problem = outsideFolderProblem(folder_, full)) fail(path + "/uri", "'" + text + "' " + *problem);
      struct stat info {};
      if (::stat(full.c_str(), &info) != 0)
        failIo(path + "/uri", "cannot open buffer file " + full + ": " + std::strerror(errno));
      if (S_ISDIR(info.st_mode)) fail(path + "/uri", "'" + text + "' names a folder, not a file");
      if (!S_ISREG(info.st_mode)) fail(path + "/uri", "'" + text + "' is not a regular file");
      if (static_cast<uint64_t>(info.st_size) > kMaxFileBytes) {
        fail(path + "/uri", "buffer file " + full + " is " + std::to_string(info.st_size) +
                                " bytes, more than the limit of " + std::to_string(kMaxFileBytes));
      }
      heldBytes_ += static_cast<uint64_t>(info.st_size);
      if (static_cast<uint64_t>(info.st_size) != byteLength) {
        fail(path + "/byteLength", "is " + std::to_string(byteLength) + " but buffer file " + full + " has " +
                                       std::to_string(info.st_size) + " bytes");
      }
    }
  }

  // What tinygltf gets: the document without images (never loaded) and without primitive
  // indices (tinygltf 2.7 insists that an indices accessor has a buffer view, which Draco
  // primitives do not have; the reader takes indices from its own DOM, range-checked).
  std::string sanitizedDocument() const {
    Json copy = document_;
    auto meshes = copy.find("meshes");
    if (meshes != copy.end() && meshes->is_array()) {
      for (Json& mesh : *meshes) {
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
        for (Json& primitive : mesh["primitives"]) {
          if (primitive.is_object()) primitive.erase("indices");
        }
      }
    }
    return copy.dump();
  }

  void load(const GlbChunks& chunks, bool binary) {
    const std::string sanitized = sanitizedDocument();
    if (sanitized.size() > kMaxFileBytes) fail("", "the glTF document is too large");
    access_.folder = folder_;
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&callbackFileExists, &callbackExpandFilePath, &callbackReadWholeFile,
                                                &callbackWriteWholeFile, &access_});
    loader.SetImageLoader(&ignoreImage, nullptr);
    std::string error, warning;
    bool ok = false;
    if (binary) {
      const std::vector<uint8_t> glb = makeGlb(sanitized, chunks.hasBin ? &chunks.bin : nullptr);
      ok =
          loader.LoadBinaryFromMemory(&model_, &error, &warning, glb.data(), static_cast<unsigned int>(glb.size()), "");
    } else {
      ok = loader.LoadASCIIFromString(&model_, &error, &warning, sanitized.data(),
                                      static_cast<unsigned int>(sanitized.size()), "");
    }
    if (!ok) {
      std::string message = error;
      while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
      for (char& c : message) {
        if (c == '\n') c = ';';
      }
      if (!access_.problem.empty()) message = access_.problem + (message.empty() ? "" : " (" + message + ")");
      fail("", "glTF document rejected: " + message);
    }
    for (const std::string& file : access_.filesRead) map_.inputFiles.push_back(file);
    // The ranges were checked against the declared byte lengths: the data must hold them.
    for (size_t i = 0; i < model_.buffers.size() && i < bufferLengths_.size(); ++i) {
      if (model_.buffers[i].data.size() < bufferLengths_[i]) {
        fail("/buffers/" + std::to_string(i) + "/byteLength",
             "is " + std::to_string(bufferLengths_[i]) + " but the buffer holds " +
                 std::to_string(model_.buffers[i].data.size()) + " bytes");
      }
    }
    if (model_.buffers.size() != array("buffers").size() || model_.accessors.size() != array("accessors").size() ||
        model_.bufferViews.size() != array("bufferViews").size() || model_.nodes.size() != array("nodes").size() ||
        model_.meshes.size() != array("meshes").size()) {
      fail("", "the glTF document's arrays were not all read (malformed elements)");
    }
  }

  // ---- buffer views and accessors -----------------------------------------------------

  void readViewsAndAccessors() {
    const Json& views = array("bufferViews");
    for (size_t i = 0; i < views.size(); ++i) {
      const std::string path = "/bufferViews/" + std::to_string(i);
      if (!views[i].is_object()) fail(path, "must be an object");
      ViewInfo view;
      view.buffer = static_cast<uint64_t>(indexProperty(views[i], "buffer", path, "buffers", true));
      view.byteOffset = unsignedProperty(views[i], "byteOffset", path, 0);
      view.byteLength = unsignedProperty(views[i], "byteLength", path, std::nullopt);
      view.byteStride = unsignedProperty(views[i], "byteStride", path, 0);
      if (view.byteLength == 0) fail(path + "/byteLength", "must be at least 1");
      // Absent means tightly packed; a written 0 is outside the spec's range [4, 252].
      if (views[i].contains("byteStride") && view.byteStride == 0) {
        fail(path + "/byteStride",
             "is 0 (must be a multiple of 4 in [4, 252]; leave it out for tightly packed elements)");
      }
      if (view.byteStride != 0 && (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % 4 != 0)) {
        fail(path + "/byteStride", "is " + std::to_string(view.byteStride) + " (must be a multiple of 4 in [4, 252])");
      }
      const uint64_t bufferSize = bufferLengths_[view.buffer];
      uint64_t end = 0;
      if (!checkedAdd(view.byteOffset, view.byteLength, end) || end > bufferSize) {
        fail(path + (view.byteOffset > bufferSize ? "/byteOffset" : "/byteLength"),
             "bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                 " lie beyond buffer " + std::to_string(view.buffer) + " (" + std::to_string(bufferSize) + " bytes)");
      }
      views_.push_back(view);
    }

    const Json& accessors = array("accessors");
    for (size_t i = 0; i < accessors.size(); ++i) accessors_.push_back(validateAccessor(accessors[i], i));
  }

  // Checks that the bytes [offset, offset + (count-1)*stride + size) lie inside view `v`.
  void requireInView(uint64_t v, uint64_t offset, uint64_t count, uint64_t stride, uint64_t size,
                     const std::string& place) {
    const ViewInfo& view = views_[v];
    uint64_t span = 0, end = 0;
    const bool fits = count > 0 && checkedMul(count - 1, stride, span) && checkedAdd(span, size, span) &&
                      checkedAdd(offset, span, end) && end <= view.byteLength;
    if (!fits) {
      fail(place, std::to_string(count) + " elements of " + std::to_string(size) + " bytes (stride " +
                      std::to_string(stride) + ") from byte offset " + std::to_string(offset) +
                      " do not fit in buffer view " + std::to_string(v) + " (" + std::to_string(view.byteLength) +
                      " bytes)");
    }
  }

  AccessorInfo validateAccessor(const Json& object, size_t index) {
    const std::string path = "/accessors/" + std::to_string(index);
    if (!object.is_object()) fail(path, "must be an object");
    AccessorInfo info;
    info.bufferView = indexProperty(object, "bufferView", path, "bufferViews", false);
    info.byteOffset = unsignedProperty(object, "byteOffset", path, 0);
    const uint64_t componentType = unsignedProperty(object, "componentType", path, std::nullopt);
    info.componentType = componentType <= 0xFFFF ? static_cast<int>(componentType) : 0;
    if (componentSize(info.componentType) == 0) {
      fail(path + "/componentType", "is " + std::to_string(componentType) + " (not a glTF component type)");
    }
    auto normalized = object.find("normalized");
    if (normalized != object.end()) {
      if (!normalized->is_boolean()) fail(path + "/normalized", "must be true or false");
      info.normalized = normalized->get<bool>();
    }
    auto type = object.find("type");
    if (type == object.end() || !type->is_string()) fail(path + "/type", "is required and must be a string");
    info.type = type->get<std::string>();
    info.components = componentsOf(info.type);
    if (info.components == 0) fail(path + "/type", "'" + info.type + "' is not a glTF accessor type");
    info.count = unsignedProperty(object, "count", path, std::nullopt);
    if (info.count == 0) fail(path + "/count", "must be at least 1");
    if (info.count > kMaxAccessorCount) {
      fail(path + "/count",
           "is " + std::to_string(info.count) + ", more than the limit of " + std::to_string(kMaxAccessorCount));
    }
    const uint64_t elementSize = static_cast<uint64_t>(info.components) * componentSize(info.componentType);
    if (info.bufferView < 0) {
      // All zeros (but for sparse values): no bytes behind it, so the memory it may ask for is
      // bounded by the bytes the file and its buffers hold (docs/gltf.md).
      const uint64_t allowed = kZeroFillFactor * heldBytes_ + kZeroFillSlack;
      uint64_t asked = 0;
      if (!checkedMul(info.count, elementSize, asked) || asked > allowed) {
        fail(path + "/count", "is " + std::to_string(info.count) +
                                  ": an accessor without a bufferView (all zeros) of " + std::to_string(asked) +
                                  " bytes is more than " + std::to_string(kZeroFillFactor) + " times the " +
                                  std::to_string(heldBytes_) + " bytes the file and its buffers hold, plus 1 MiB");
      }
    }
    if (info.bufferView >= 0) {
      const ViewInfo& view = views_[info.bufferView];
      info.stride = view.byteStride != 0 ? view.byteStride : elementSize;
      if (info.stride < elementSize) {
        fail("/bufferViews/" + std::to_string(info.bufferView) + "/byteStride",
             "stride " + std::to_string(info.stride) + " is smaller than accessor " + std::to_string(index) +
                 "'s element of " + std::to_string(elementSize) + " bytes");
      }
      requireInView(info.bufferView, info.byteOffset, info.count, info.stride, elementSize, path + "/byteOffset");
    }
    auto sparse = object.find("sparse");
    if (sparse != object.end()) {
      const std::string sparsePath = path + "/sparse";
      if (!sparse->is_object()) fail(sparsePath, "must be an object");
      info.sparse = true;
      info.sparseCount = unsignedProperty(*sparse, "count", sparsePath, std::nullopt);
      if (info.sparseCount == 0 || info.sparseCount > info.count) {
        fail(sparsePath + "/count",
             "is " + std::to_string(info.sparseCount) + " (must be in [1, " + std::to_string(info.count) + "])");
      }
      auto indices = sparse->find("indices");
      auto values = sparse->find("values");
      if (indices == sparse->end() || !indices->is_object()) fail(sparsePath + "/indices", "is required");
      if (values == sparse->end() || !values->is_object()) fail(sparsePath + "/values", "is required");
      const std::string indicesPath = sparsePath + "/indices", valuesPath = sparsePath + "/values";
      info.sparseIndicesView = indexProperty(*indices, "bufferView", indicesPath, "bufferViews", true);
      info.sparseIndicesOffset = unsignedProperty(*indices, "byteOffset", indicesPath, 0);
      const uint64_t indexType = unsignedProperty(*indices, "componentType", indicesPath, std::nullopt);
      info.sparseIndicesType = indexType <= 0xFFFF ? static_cast<int>(indexType) : 0;
      if (info.sparseIndicesType != kComponentUnsignedByte && info.sparseIndicesType != kComponentUnsignedShort &&
          info.sparseIndicesType != kComponentUnsignedInt) {
        fail(indicesPath + "/componentType", "is " + std::to_string(indexType) + " (indices are 5121, 5123 or 5125)");
      }
      const uint64_t indexSize = componentSize(info.sparseIndicesType);
      requireInView(info.sparseIndicesView, info.sparseIndicesOffset, info.sparseCount, indexSize, indexSize,
                    indicesPath + "/byteOffset");
      info.sparseValuesView = indexProperty(*values, "bufferView", valuesPath, "bufferViews", true);
      info.sparseValuesOffset = unsignedProperty(*values, "byteOffset", valuesPath, 0);
      requireInView(info.sparseValuesView, info.sparseValuesOffset, info.sparseCount, elementSize, elementSize,
                    valuesPath + "/byteOffset");
    }
    return info;
  }

  const uint8_t* viewData(uint64_t v) const {
    const ViewInfo& view = views_[v];
    return model_.buffers[view.buffer].data.data() + view.byteOffset;
  }

  static double readComponent(const uint8_t* p, int componentType, bool normalized) {
    switch (componentType) {
      case kComponentByte: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case kComponentUnsignedByte:
        return normalized ? p[0] / 255.0 : p[0];
      case kComponentShort: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case kComponentUnsignedShort: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
      }
      case kComponentUnsignedInt: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return normalized ? v / 4294967295.0 : v;
      }
      default: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
    }
  }

  // The accessor's elements as doubles, `components` per element (sparse substitution
  // applied). Every range was checked by validateAccessor.
  std::vector<double> readAccessor(size_t index) {
    const AccessorInfo& info = accessors_[index];
    const std::string path = "/accessors/" + std::to_string(index);
    const int size = componentSize(info.componentType);
    std::vector<double> out(info.count * info.components, 0.0);
    if (info.bufferView >= 0) {
      const uint8_t* base = viewData(info.bufferView) + info.byteOffset;
      for (uint64_t e = 0; e < info.count; ++e) {
        for (int c = 0; c < info.components; ++c) {
          out[e * info.components + c] =
              readComponent(base + e * info.stride + c * size, info.componentType, info.normalized);
        }
      }
    }
    if (info.sparse) {
      const uint8_t* indices = viewData(info.sparseIndicesView) + info.sparseIndicesOffset;
      const uint8_t* values = viewData(info.sparseValuesView) + info.sparseValuesOffset;
      const int indexSize = componentSize(info.sparseIndicesType);
      const uint64_t elementSize = static_cast<uint64_t>(info.components) * size;
      uint64_t previous = 0;
      for (uint64_t s = 0; s < info.sparseCount; ++s) {
        const uint64_t target =
            static_cast<uint64_t>(readComponent(indices + s * indexSize, info.sparseIndicesType, false));
        if (target >= info.count || (s > 0 && target <= previous)) {
          fail(path + "/sparse/indices",
               "index " + std::to_string(target) + " at position " + std::to_string(s) +
                   (target >= info.count ? " is out of range (count " + std::to_string(info.count) + ")"
                                         : " does not increase"));
        }
        previous = target;
        for (int c = 0; c < info.components; ++c) {
          out[target * info.components + c] =
              readComponent(values + s * elementSize + c * size, info.componentType, info.normalized);
        }
      }
    }
    for (double value : out) {
      if (!std::isfinite(value)) fail(path, "holds a value that is not a finite number");
    }
    return out;
  }

  // ---- scene graph --------------------------------------------------------------------

  Matrix localMatrix(size_t nodeIndex) {
    const tinygltf::Node& node = model_.nodes[nodeIndex];
    const std::string path = "/nodes/" + std::to_string(nodeIndex);
    auto allFinite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16 || !allFinite(node.matrix)) fail(path + "/matrix", "must be 16 finite numbers");
      Matrix m;
      std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
      return m;
    }
    Matrix translation = kIdentity, rotation = kIdentity, scale = kIdentity;
    if (!node.translation.empty()) {
      if (node.translation.size() != 3 || !allFinite(node.translation))
        fail(path + "/translation", "must be 3 finite numbers");
      translation[12] = node.translation[0];
      translation[13] = node.translation[1];
      translation[14] = node.translation[2];
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4 || !allFinite(node.rotation)) fail(path + "/rotation", "must be 4 finite numbers");
      double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
      const double len = std::sqrt(x * x + y * y + z * z + w * w);
      if (!(len > 0.0)) fail(path + "/rotation", "is not a unit quaternion (length 0)");
      x /= len, y /= len, z /= len, w /= len;
      rotation = {1 - 2 * (y * y + z * z),
                  2 * (x * y + z * w),
                  2 * (x * z - y * w),
                  0,
                  2 * (x * y - z * w),
                  1 - 2 * (x * x + z * z),
                  2 * (y * z + x * w),
                  0,
                  2 * (x * z + y * w),
                  2 * (y * z - x * w),
                  1 - 2 * (x * x + y * y),
                  0,
                  0,
                  0,
                  0,
                  1};
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3 || !allFinite(node.scale)) fail(path + "/scale", "must be 3 finite numbers");
      scale[0] = node.scale[0];
      scale[5] = node.scale[1];
      scale[10] = node.scale[2];
    }
    return multiply(translation, multiply(rotation, scale));
  }

  struct Visit {
    size_t node;
    Matrix world;
    std::string path;
    // The node whose extras name the entity this node's mesh belongs to: the node itself when
    // its extras carry a "classname", else the nearest such ancestor; none for world geometry.
    std::optional<size_t> entityNode;
    std::vector<std::pair<std::string, std::string>> keyValues;  // the node's own (entityKeyValues)
  };

  size_t chooseScene() {
    if (model_.scenes.empty()) fail("/scenes", "the file has no scene");
    if (options_.scene >= 0) {
      if (static_cast<size_t>(options_.scene) >= model_.scenes.size()) {
        fail("/scenes", "scene " + std::to_string(options_.scene) + " was asked for, the file has " +
                            std::to_string(model_.scenes.size()));
      }
      return static_cast<size_t>(options_.scene);
    }
    if (model_.defaultScene >= 0) {
      if (static_cast<size_t>(model_.defaultScene) >= model_.scenes.size()) {
        fail("/scene", "default scene " + std::to_string(model_.defaultScene) + " is out of range (" +
                           std::to_string(model_.scenes.size()) + " scenes)");
      }
      return static_cast<size_t>(model_.defaultScene);
    }
    return 0;
  }

  // The scene's nodes depth-first, children in order: the brush order is the document's node
  // order within the hierarchy. Each visit knows its world transform, its path and the entity
  // node its mesh belongs to.
  std::vector<Visit> sceneVisits(size_t sceneIndex) {
    const tinygltf::Scene& scene = model_.scenes[sceneIndex];
    const std::string sceneName = scene.name.empty() ? "scene" + std::to_string(sceneIndex) : scene.name;
    std::vector<Visit> visits;
    std::vector<bool> seen(model_.nodes.size(), false);
    std::vector<Visit> stack;
    for (size_t r = scene.nodes.size(); r-- > 0;) {
      const int root = scene.nodes[r];
      if (root < 0 || static_cast<size_t>(root) >= model_.nodes.size()) {
        fail("/scenes/" + std::to_string(sceneIndex) + "/nodes/" + std::to_string(r),
             "node " + std::to_string(root) + " is out of range (" + std::to_string(model_.nodes.size()) + " nodes)");
      }
      stack.push_back(Visit{static_cast<size_t>(root), kIdentity, sceneName, std::nullopt, {}});
    }
    while (!stack.empty()) {
      Visit visit = std::move(stack.back());
      stack.pop_back();
      const size_t n = visit.node;
      if (seen[n]) fail("/nodes/" + std::to_string(n), "node is reached twice (a cycle, or two parents)");
      seen[n] = true;
      const tinygltf::Node& node = model_.nodes[n];
      visit.world = multiply(visit.world, localMatrix(n));
      visit.path += "/" + (node.name.empty() ? "node" + std::to_string(n) : node.name);
      visit.keyValues = entityKeyValues(array("nodes")[n], n);
      if (!visit.keyValues.empty()) visit.entityNode = n;
      for (size_t c = node.children.size(); c-- > 0;) {
        const int child = node.children[c];
        if (child < 0 || static_cast<size_t>(child) >= model_.nodes.size()) {
          fail(
              "/nodes/" + std::to_string(n) + "/children/" + std::to_string(c),
              "node " + std::to_string(child) + " is out of range (" + std::to_string(model_.nodes.size()) + " nodes)");
        }
        stack.push_back(Visit{static_cast<size_t>(child), visit.world, visit.path, visit.entityNode, {}});
      }
      visits.push_back(std::move(visit));
    }
    return visits;
  }

  // Mesh nodes are brushes; a node whose extras carry a "classname" is an entity (numbered by
  // its node index), and the brushes of its own mesh and of its descendants without a
  // classname of their own are the entity's. An entity without brushes is a point entity at
  // its node's world position; a brush entity is placed by its "origin" key, if any
  // (docs/gltf.md).
  void walkScene() {
    const std::vector<Visit> visits = sceneVisits(chooseScene());

    // A name names a brush (or an entity) only when exactly one mesh node (mesh-less node)
    // carries it.
    std::map<std::string, int> meshNames, entityNames;
    for (const Visit& visit : visits) {
      const tinygltf::Node& node = model_.nodes[visit.node];
      if (node.name.empty()) continue;
      ++(node.mesh >= 0 ? meshNames : entityNames)[node.name];
    }
    std::set<std::string> usedNames;
    auto uniqueName = [&](const Visit& visit, const std::map<std::string, int>& counts) {
      const std::string& name = model_.nodes[visit.node].name;
      std::string chosen = (!name.empty() && counts.at(name) == 1) ? name : visit.path;
      if (!usedNames.insert(chosen).second) {
        chosen += "#" + std::to_string(visit.node);
        usedNames.insert(chosen);
      }
      return chosen;
    };

    std::map<size_t, size_t> entityOfNode;  // entity node -> its index in map_.entities
    const size_t firstEntity = map_.entities.size();
    std::vector<Vec3> nodePositions;  // each entity's node's world position, from firstEntity on
    for (const Visit& visit : visits) {
      const tinygltf::Node& node = model_.nodes[visit.node];
      const std::string name = (node.mesh >= 0 || !visit.keyValues.empty())
                                   ? uniqueName(visit, node.mesh >= 0 ? meshNames : entityNames)
                                   : std::string();
      if (!visit.keyValues.empty()) {
        MapEntity entity;
        entity.number = static_cast<uint32_t>(visit.node);
        entity.name = name;
        entity.location = SourceLocation{map_.sourceFile, 0};
        entity.keyValues = visit.keyValues;
        entityOfNode.emplace(visit.node, map_.entities.size());
        nodePositions.push_back(transformPoint(visit.world, Vec3{}));
        map_.entities.push_back(std::move(entity));
      }
      if (node.mesh >= 0)
        addMeshBrush(visit, name, visit.entityNode ? &map_.entities[entityOfNode.at(*visit.entityNode)] : nullptr);
    }
    for (size_t e = firstEntity; e < map_.entities.size(); ++e) {
      MapEntity& entity = map_.entities[e];
      if (entity.brushes.empty()) {
        entity.origin = nodePositions[e - firstEntity];
      } else {
        entity.place = "node '" + entity.name + "'";  // as the entity compiler names a node
        if (const std::string* origin = entity.find("origin")) entity.origin = parseOriginValue(*origin);
      }
    }
  }

  // The brush of a mesh node, added to `entity` (its classname the brush's group) when the
  // node belongs to one.
  void addMeshBrush(const Visit& visit, const std::string& name, MapEntity* entity) {
    const tinygltf::Node& node = model_.nodes[visit.node];
    if (static_cast<size_t>(node.mesh) >= model_.meshes.size()) {
      fail("/nodes/" + std::to_string(visit.node) + "/mesh", "mesh " + std::to_string(node.mesh) +
                                                                 " is out of range (" +
                                                                 std::to_string(model_.meshes.size()) + " meshes)");
    }
    Brush brush;
    brush.name = name;
    readMesh(static_cast<size_t>(node.mesh), visit, brush);
    if (brush.faces.empty()) {
      warn("/nodes/" + std::to_string(visit.node), "node \"" + brush.name + "\" has no triangles; ignored");
      return;
    }
    if (entity) {
      brush.group = entity->keyValues.front().second;  // the classname, as OBJ's "g classname"
      brush.entity = entity->number;
      entity->brushes.push_back(static_cast<uint32_t>(map_.brushes.size()));
    }
    brush.contents = static_cast<uint32_t>(brushContents(map_, brush));  // model/contents.h
    map_.brushes.push_back(std::move(brush));
  }

  // The node's extras as entity key/values when they are an object with a string
  // "classname": classname first, then the other members in document order. Numbers are
  // written in their shortest exact form, arrays of numbers as space-separated numbers
  // ("origin" style); other values are kept as JSON text.
  std::vector<std::pair<std::string, std::string>> entityKeyValues(const Json& node, size_t nodeIndex) {
    std::vector<std::pair<std::string, std::string>> out;
    if (!node.is_object()) return out;
    auto extras = node.find("extras");
    if (extras == node.end() || !extras->is_object()) return out;
    auto classname = extras->find("classname");
    if (classname == extras->end()) return out;
    if (!classname->is_string() || classname->get<std::string>().empty()) {
      warn("/nodes/" + std::to_string(nodeIndex) + "/extras/classname", "must be a non-empty string; extras ignored");
      return out;
    }
    out.emplace_back("classname", classname->get<std::string>());
    for (auto it = extras->begin(); it != extras->end(); ++it) {
      if (it.key() == "classname") continue;
      const Json& value = it.value();
      std::string text;
      if (value.is_string()) {
        text = value.get<std::string>();
      } else if (value.is_number()) {
        text = formatJsonNumber(value);
      } else if (value.is_array() &&
                 std::all_of(value.begin(), value.end(), [](const Json& v) { return v.is_number(); })) {
        for (const Json& v : value) text += (text.empty() ? "" : " ") + formatJsonNumber(v);
      } else {
        text = value.dump();
      }
      out.emplace_back(it.key(), std::move(text));
    }
    return out;
  }

  // ---- primitives ---------------------------------------------------------------------

  struct PrimitiveData {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<Vec2> uvs;
    std::vector<uint32_t> indices;  // empty: not indexed
    bool indexed = false;
  };

  int attributeAccessor(const tinygltf::Primitive& primitive, const char* name, const std::string& path,
                        const char* expectedType) {
    auto it = primitive.attributes.find(name);
    if (it == primitive.attributes.end()) return -1;
    const std::string place = path + "/attributes/" + name;
    if (it->second < 0 || static_cast<size_t>(it->second) >= accessors_.size()) {
      fail(place, "accessor " + std::to_string(it->second) + " is out of range (" + std::to_string(accessors_.size()) +
                      " accessors)");
    }
    const AccessorInfo& info = accessors_[it->second];
    if (info.type != expectedType) {
      fail(place,
           "accessor " + std::to_string(it->second) + " is " + info.type + ", " + name + " needs " + expectedType);
    }
    // The glTF spec (and KHR_mesh_quantization) never allows 32-bit integers for vertex
    // attributes: floats (5126), or bytes and shorts (5120-5123).
    if (info.componentType == kComponentUnsignedInt) {
      fail(place, "accessor " + std::to_string(it->second) +
                      " has componentType 5125 (unsigned int), which glTF "
                      "does not allow for " +
                      name + " (5126 float, or 5120-5123 with KHR_mesh_quantization)");
    }
    return it->second;
  }

  // The primitive's indices accessor from our own DOM, or -1.
  int64_t indicesAccessor(size_t meshIndex, size_t primitiveIndex, const std::string& path) {
    const Json& primitive = array("meshes")[meshIndex]["primitives"][primitiveIndex];
    return indexProperty(primitive, "indices", path, "accessors", false);
  }

  PrimitiveData readPlainPrimitive(const tinygltf::Primitive& primitive, int64_t indices, const std::string& path) {
    PrimitiveData data;
    const int position = attributeAccessor(primitive, "POSITION", path, "VEC3");
    const int normal = attributeAccessor(primitive, "NORMAL", path, "VEC3");
    const int uv = attributeAccessor(primitive, "TEXCOORD_0", path, "VEC2");
    if (position < 0) fail(path + "/attributes", "the primitive has no POSITION");
    const std::vector<double> p = readAccessor(position);
    data.positions.resize(p.size() / 3);
    for (size_t i = 0; i < data.positions.size(); ++i) data.positions[i] = Vec3{p[3 * i], p[3 * i + 1], p[3 * i + 2]};
    auto sameCount = [&](int accessor, const char* name) {
      if (accessors_[accessor].count != accessors_[position].count) {
        fail(path + "/attributes/" + name, "has " + std::to_string(accessors_[accessor].count) +
                                               " elements, POSITION has " + std::to_string(accessors_[position].count));
      }
    };
    if (normal >= 0) {
      sameCount(normal, "NORMAL");
      const std::vector<double> n = readAccessor(normal);
      data.normals.resize(n.size() / 3);
      for (size_t i = 0; i < data.normals.size(); ++i) data.normals[i] = Vec3{n[3 * i], n[3 * i + 1], n[3 * i + 2]};
    }
    if (uv >= 0) {
      sameCount(uv, "TEXCOORD_0");
      const std::vector<double> t = readAccessor(uv);
      data.uvs.resize(t.size() / 2);
      for (size_t i = 0; i < data.uvs.size(); ++i) data.uvs[i] = Vec2{t[2 * i], t[2 * i + 1]};
    }
    if (indices >= 0) {
      const std::string place = path + "/indices";
      const AccessorInfo& info = accessors_[indices];
      if (info.type != "SCALAR" || info.normalized ||
          (info.componentType != kComponentUnsignedByte && info.componentType != kComponentUnsignedShort &&
           info.componentType != kComponentUnsignedInt)) {
        fail(place, "accessor " + std::to_string(indices) +
                        " must be SCALAR of unsigned 8-, 16- or 32-bit integers, not normalized");
      }
      const std::vector<double> values = readAccessor(indices);
      data.indices.reserve(values.size());
      for (size_t i = 0; i < values.size(); ++i) {
        if (values[i] >= static_cast<double>(data.positions.size())) {
          fail(place, "index " + formatJsonNumber(Json(values[i])) + " at element " + std::to_string(i) +
                          " is out of range (" + std::to_string(data.positions.size()) + " vertices)");
        }
        data.indices.push_back(static_cast<uint32_t>(values[i]));
      }
      data.indexed = true;
    }
    return data;
  }

  PrimitiveData readDracoPrimitive(const tinygltf::Primitive& primitive, const tinygltf::Value& extension,
                                   const std::string& path) {
    const std::string place = path + "/extensions/KHR_draco_mesh_compression";
    if (!extension.IsObject() || !extension.Has("bufferView") || !extension.Get("bufferView").IsInt()) {
      fail(place, "needs an integer bufferView");
    }
    const int view = extension.Get("bufferView").GetNumberAsInt();
    if (view < 0 || static_cast<size_t>(view) >= views_.size()) {
      fail(place + "/bufferView",
           "index " + std::to_string(view) + " is out of range (" + std::to_string(views_.size()) + " bufferViews)");
    }
    const tinygltf::Value& attributes = extension.Get("attributes");
    if (!attributes.IsObject()) fail(place + "/attributes", "is required and must be an object");
    auto attributeId = [&](const char* name) {
      if (!attributes.Has(name)) return -1;
      const tinygltf::Value& id = attributes.Get(name);
      if (!id.IsInt() || id.GetNumberAsInt() < 0) fail(place + "/attributes/" + name, "must be a non-negative integer");
      if (primitive.attributes.find(name) == primitive.attributes.end()) return -1;
      return id.GetNumberAsInt();
    };
    const int position = attributeId("POSITION");
    if (position < 0) fail(place + "/attributes", "has no POSITION");
    DracoPrimitive decoded;
    const std::span<const uint8_t> stream(viewData(view), views_[view].byteLength);
    if (auto problem = decodeDracoPrimitive(stream, position, attributeId("NORMAL"), attributeId("TEXCOORD_0"),
                                            kMaxTriangles, decoded)) {
      fail(place, *problem);
    }
    PrimitiveData data;
    data.positions = std::move(decoded.positions);
    data.normals = std::move(decoded.normals);
    data.uvs = std::move(decoded.uvs);
    data.indexed = true;
    data.indices.reserve(decoded.triangles.size() * 3);
    for (const auto& triangle : decoded.triangles)
      data.indices.insert(data.indices.end(), triangle.begin(), triangle.end());
    return data;
  }

  // Triangles as vertex numbers, by mode; strips and fans alternate or pivot as glTF
  // specifies so that every triangle keeps the front-face winding.
  std::vector<std::array<uint32_t, 3>> triangles(const PrimitiveData& data, int mode, const std::string& path) {
    const size_t count = data.indexed ? data.indices.size() : data.positions.size();
    auto vertex = [&](size_t i) { return data.indexed ? data.indices[i] : static_cast<uint32_t>(i); };
    std::vector<std::array<uint32_t, 3>> out;
    if (mode == 4) {
      if (count % 3 != 0) warn(path, std::to_string(count % 3) + " vertices after the last whole triangle; ignored");
      for (size_t i = 0; i + 2 < count; i += 3) out.push_back({vertex(i), vertex(i + 1), vertex(i + 2)});
    } else if (mode == 5) {
      for (size_t i = 0; i + 2 < count; ++i) {
        std::array<uint32_t, 3> t = (i % 2 == 0) ? std::array<uint32_t, 3>{vertex(i), vertex(i + 1), vertex(i + 2)}
                                                 : std::array<uint32_t, 3>{vertex(i + 1), vertex(i), vertex(i + 2)};
        if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) out.push_back(t);  // strips stitch with repeats
      }
    } else if (mode == 6) {
      for (size_t i = 1; i + 1 < count; ++i) {
        std::array<uint32_t, 3> t{vertex(i), vertex(i + 1), vertex(0)};
        if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) out.push_back(t);
      }
    }
    if (out.size() > kMaxTriangles) fail(path, "more than " + std::to_string(kMaxTriangles) + " triangles");
    return out;
  }

  void readMesh(size_t meshIndex, const Visit& visit, Brush& brush) {
    const tinygltf::Mesh& mesh = model_.meshes[meshIndex];
    const bool mirrored = determinant3(visit.world) < 0.0;
    const std::array<double, 9> normalTransform = normalMatrix(visit.world);
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string path = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(p);
      const int mode = primitive.mode < 0 ? 4 : primitive.mode;
      if (mode < 4) {
        warn(path + "/mode", std::string("mode ") + std::to_string(mode) + " (" + modeName(mode) +
                                 ") is not brush geometry; primitive skipped");
        continue;
      }
      if (mode > 6) fail(path + "/mode", "mode " + std::to_string(mode) + " is not a glTF primitive mode");
      uint32_t material = kNoMaterial;
      if (primitive.material >= 0) {
        if (static_cast<size_t>(primitive.material) >= model_.materials.size()) {
          fail(path + "/material", "material " + std::to_string(primitive.material) + " is out of range (" +
                                       std::to_string(model_.materials.size()) + " materials)");
        }
        const std::string& name = model_.materials[primitive.material].name;
        material = map_.internMaterial(name.empty() ? "material_" + std::to_string(primitive.material) : name);
      }
      auto draco = primitive.extensions.find("KHR_draco_mesh_compression");
      const PrimitiveData data = draco != primitive.extensions.end()
                                     ? readDracoPrimitive(primitive, draco->second, path)
                                     : readPlainPrimitive(primitive, indicesAccessor(meshIndex, p, path), path);
      const uint32_t attributes = (data.normals.empty() ? 0u : kHasNormal) | (data.uvs.empty() ? 0u : kHasUv);
      // Binary32 positions that show rounding keep it through the node's transform, which
      // makes the world coordinates no binary32 values: the map says so (Map::float32Rounded).
      for (size_t v = 0; v < data.positions.size() && !map_.float32Rounded; ++v) {
        for (const double x : {data.positions[v].x, data.positions[v].y, data.positions[v].z}) {
          volatile float narrowed = static_cast<float>(x);  // see hasFloat32RoundedCoordinates
          const float single = narrowed;
          if (std::isfinite(x) && static_cast<double>(single) == x && showsFloat32Rounding(single))
            map_.float32Rounded = true;
        }
      }
      for (const std::array<uint32_t, 3>& t : triangles(data, mode, path)) {
        Face face;
        face.material = material;
        face.attributes = attributes;
        const std::array<uint32_t, 3> order = mirrored ? std::array<uint32_t, 3>{t[0], t[2], t[1]} : t;
        for (uint32_t v : order) {
          Vertex vertex;
          vertex.position = transformPoint(visit.world, data.positions[v]);
          if (!data.normals.empty()) vertex.normal = transformNormal(normalTransform, data.normals[v]);
          if (!data.uvs.empty()) vertex.uv = data.uvs[v];
          face.vertices.push_back(vertex);
        }
        brush.faces.push_back(std::move(face));
      }
    }
  }

  std::string file_;
  std::string folder_;
  GltfOptions options_;
  Diagnostics& diagnostics_;
  Map map_;
  Json document_;
  tinygltf::Model model_;
  FileAccess access_;
  std::vector<uint64_t> bufferLengths_;  // declared byteLength of each buffer
  uint64_t heldBytes_ = 0;               // the file's bytes and its external buffers'
  static constexpr uint64_t kZeroFillFactor = 16;
  static constexpr uint64_t kZeroFillSlack = 1u << 20;
  std::vector<ViewInfo> views_;
  std::vector<AccessorInfo> accessors_;
};

std::string folderOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

Map parseGltf(std::span<const uint8_t> bytes, const std::string& fileName, const std::string& folder,
              const GltfOptions& options, Diagnostics& diagnostics) {
  return GltfReader(fileName, folder, options, diagnostics).read(bytes);
}

Map readGltfFile(const std::string& path, const GltfOptions& options, Diagnostics& diagnostics) {
  FileRead read = readRegularFile(path, kMaxFileBytes);
  if (!read.problem.empty()) {
    throw Error(read.ioError ? ErrorKind::Io : ErrorKind::BadInput,
                Diagnostic{Severity::Error, path, 0, "", read.problem});
  }
  return parseGltf(read.bytes, path, folderOf(path), options, diagnostics);
}

}  // namespace gbsp
