// Input hardening for the glTF reader (see gltf_security.h).
#include "gbsp/formats/gltf/gltf_security.h"

#include <cstdlib>

#include <sys/stat.h>

#include <cstdio>
#include <cstring>

namespace gbsp::gltf {

size_t jsonNestingDepth(std::string_view text) {
  size_t depth = 0, deepest = 0;
  bool inString = false, escaped = false;
  for (char c : text) {
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
      continue;
    }
    if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

std::string percentDecode(std::string_view uri) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size()) {
      const int hi = hex(uri[i + 1]);
      const int lo = hex(uri[i + 2]);
      if (hi >= 0 && lo >= 0) {
        out += static_cast<char>(hi * 16 + lo);
        i += 2;
        continue;
      }
    }
    out += uri[i];
  }
  return out;
}

std::optional<std::string> relativeUriProblem(std::string_view uri) {
  if (uri.empty()) return "the URI is empty";
  if (uri.find('\0') != std::string_view::npos) return "the URI contains a NUL character";
  if (uri.find('\\') != std::string_view::npos) return "the URI contains a backslash";
  if (uri.front() == '/') return "absolute paths are not read (only files inside the model's folder)";
  if (uri.find(':') != std::string_view::npos) {
    return "only data: URIs and relative paths are read (found a scheme or drive letter)";
  }
  size_t start = 0;
  while (start <= uri.size()) {
    size_t end = uri.find('/', start);
    if (end == std::string_view::npos) end = uri.size();
    const std::string_view part = uri.substr(start, end - start);
    if (part == "..") return "'..' would leave the model's folder";
    if (part.empty() && end != uri.size()) return "the URI has an empty path component";
    if (part.empty() && end == uri.size()) return "the URI names a folder";
    start = end + 1;
  }
  return std::nullopt;
}

std::optional<std::string> outsideFolderProblem(const std::string& folder, const std::string& full) {
  char* realFolder = ::realpath(folder.empty() ? "." : folder.c_str(), nullptr);
  if (!realFolder) return std::nullopt;
  std::string base = realFolder;
  std::free(realFolder);
  char* realFile = ::realpath(full.c_str(), nullptr);
  if (!realFile) return std::nullopt;
  const std::string resolved = realFile;
  std::free(realFile);
  if (base.back() != '/') base += '/';
  if (resolved.compare(0, base.size(), base) == 0 && resolved.size() > base.size()) return std::nullopt;
  if (resolved + "/" == base) return std::nullopt;  // the folder itself: the caller says it is no file
  return "resolves through a symbolic link to " + resolved + ", outside the model's folder " +
         base.substr(0, base.size() > 1 ? base.size() - 1 : base.size()) + " (only files inside it are read)";
}

FileRead readRegularFile(const std::string& path, uint64_t maxBytes) {
  FileRead result;
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    result.problem = std::string("cannot open: ") + std::strerror(errno);
    result.ioError = true;
    return result;
  }
  if (S_ISDIR(info.st_mode)) {
    result.problem = "names a folder, not a file";
    return result;
  }
  if (!S_ISREG(info.st_mode)) {
    result.problem = "is not a regular file";
    return result;
  }
  if (static_cast<uint64_t>(info.st_size) > maxBytes) {
    result.problem =
        "is " + std::to_string(info.st_size) + " bytes, more than the limit of " + std::to_string(maxBytes);
    return result;
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    result.problem = std::string("cannot open: ") + std::strerror(errno);
    result.ioError = true;
    return result;
  }
  result.bytes.resize(static_cast<size_t>(info.st_size));
  const size_t got = result.bytes.empty() ? 0 : std::fread(result.bytes.data(), 1, result.bytes.size(), file);
  // One more byte would mean the file grew after stat: refuse rather than read past the cap.
  const bool grew = std::fgetc(file) != EOF;
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed || got != result.bytes.size() || grew) {
    result.bytes.clear();
    result.problem = failed ? "read error" : "the file changed while it was read";
    result.ioError = true;
  }
  return result;
}

namespace {
uint32_t readLe32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
void appendLe32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
constexpr uint32_t kGlbMagic = 0x46546C67u;   // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534Au;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942u;   // "BIN\0"
}  // namespace

std::optional<std::string> splitGlb(std::span<const uint8_t> bytes, GlbChunks& chunks) {
  if (bytes.size() < 12) return "the GLB header needs 12 bytes, the file has " + std::to_string(bytes.size());
  if (readLe32(bytes.data()) != kGlbMagic) {
    std::string shown;
    for (int i = 0; i < 4; ++i) {
      const char c = static_cast<char>(bytes[i]);
      shown += (c >= 32 && c < 127) ? std::string(1, c) : "\\x" + std::to_string(bytes[i]);
    }
    return "wrong magic '" + shown + "' (a GLB file starts with 'glTF')";
  }
  const uint32_t version = readLe32(bytes.data() + 4);
  if (version != 2) return "GLB version " + std::to_string(version) + " (only version 2 is read)";
  const uint32_t length = readLe32(bytes.data() + 8);
  if (length != bytes.size()) {
    return "the GLB header gives a length of " + std::to_string(length) + " bytes but the file has " +
           std::to_string(bytes.size()) + (length > bytes.size() ? " (truncated)" : "");
  }
  uint64_t offset = 12;
  int index = 0;
  chunks = GlbChunks{};
  bool haveJson = false;
  while (offset < bytes.size()) {
    if (bytes.size() - offset < 8) {
      return "chunk " + std::to_string(index) + " header at byte " + std::to_string(offset) + " is cut off";
    }
    const uint32_t chunkLength = readLe32(bytes.data() + offset);
    const uint32_t chunkType = readLe32(bytes.data() + offset + 4);
    const uint64_t dataStart = offset + 8;
    if (chunkLength > bytes.size() - dataStart) {
      return "chunk " + std::to_string(index) + " at byte " + std::to_string(offset) + " claims " +
             std::to_string(chunkLength) + " bytes, only " + std::to_string(bytes.size() - dataStart) +
             " remain (truncated)";
    }
    if (index == 0) {
      if (chunkType != kChunkJson) return "the first chunk is not a JSON chunk";
      chunks.json = std::string_view(reinterpret_cast<const char*>(bytes.data() + dataStart), chunkLength);
      haveJson = true;
    } else if (index == 1 && chunkType == kChunkBin) {
      chunks.bin = bytes.subspan(dataStart, chunkLength);
      chunks.hasBin = true;
    } else if (chunkType == kChunkJson || chunkType == kChunkBin) {
      return "chunk " + std::to_string(index) + " repeats a JSON or BIN chunk";
    }
    // Other chunk types are skipped, as the specification asks.
    offset = dataStart + chunkLength;
    ++index;
  }
  if (!haveJson) return "the GLB file has no JSON chunk";
  return std::nullopt;
}

std::vector<uint8_t> makeGlb(std::string_view json, const std::span<const uint8_t>* bin) {
  const uint32_t jsonLength = static_cast<uint32_t>((json.size() + 3) & ~size_t{3});
  const uint32_t binLength = bin ? static_cast<uint32_t>((bin->size() + 3) & ~size_t{3}) : 0;
  std::vector<uint8_t> out;
  out.reserve(12 + 8 + jsonLength + (bin ? 8 + binLength : 0));
  appendLe32(out, kGlbMagic);
  appendLe32(out, 2);
  appendLe32(out, static_cast<uint32_t>(12 + 8 + jsonLength + (bin ? 8 + binLength : 0)));
  appendLe32(out, jsonLength);
  appendLe32(out, kChunkJson);
  out.insert(out.end(), json.begin(), json.end());
  out.resize(out.size() + (jsonLength - json.size()), ' ');
  if (bin) {
    appendLe32(out, binLength);
    appendLe32(out, kChunkBin);
    out.insert(out.end(), bin->begin(), bin->end());
    out.resize(out.size() + (binLength - bin->size()), 0);
  }
  return out;
}

bool checkedAdd(uint64_t a, uint64_t b, uint64_t& out) { return !__builtin_add_overflow(a, b, &out); }
bool checkedMul(uint64_t a, uint64_t b, uint64_t& out) { return !__builtin_mul_overflow(a, b, &out); }

}  // namespace gbsp::gltf
