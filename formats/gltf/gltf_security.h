// The checks that stand between untrusted glTF bytes and tinygltf 2.7, which by itself
// allocates 2^63 bytes for a buffer URI naming a directory, reads `../` paths outside the
// model's folder, accepts byte offsets near 2^64 and overflows the stack on JSON nested
// about 20,000 deep. Every function here is pure or reads one file, and reports problems as
// text for the caller to locate (file and JSON path).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gbsp::gltf {

// Limits (documented in docs/gltf.md).
inline constexpr uint64_t kMaxFileBytes = 512ull << 20;    // the .gltf/.glb and each buffer file
inline constexpr size_t kMaxJsonDepth = 64;                // nesting of arrays and objects
inline constexpr uint64_t kMaxAccessorCount = 1ull << 26;  // elements in one accessor
inline constexpr uint64_t kMaxTriangles = 1ull << 26;      // triangles in one primitive

// The deepest nesting of JSON arrays and objects in `text`, counting brackets outside
// strings (escapes honoured). Linear, no recursion: safe for any input.
size_t jsonNestingDepth(std::string_view text);

// %XX escapes decoded (as URIs in glTF are percent-encoded); malformed escapes kept as text.
std::string percentDecode(std::string_view uri);

// Why a (decoded) buffer URI may not be read as a file, or nothing when it is a plain
// relative path inside the model's folder: no scheme, no absolute path, no drive letter,
// no backslash, no NUL, no empty or ".." component.
std::optional<std::string> relativeUriProblem(std::string_view decodedUri);

// Why the file `full` (the model's folder joined with a relative URI) may not be read even
// though its URI is a plain relative path: its real path, with every symbolic link resolved
// (a linked file, a linked sub-folder), lies outside the real path of `folder`. Nothing when
// it is inside, or when it does not exist (the read reports that).
std::optional<std::string> outsideFolderProblem(const std::string& folder, const std::string& full);

// Reads a regular file of at most `maxBytes`; returns the reason on failure (not a regular
// file, too large, unreadable).
struct FileRead {
  std::vector<uint8_t> bytes;
  std::string problem;   // empty on success
  bool ioError = false;  // the problem is the system's (open/read failed), not the input's
};
FileRead readRegularFile(const std::string& path, uint64_t maxBytes);

// The two chunks of a binary glTF (GLB) container after checking its header: magic "glTF",
// version 2, total length equal to the file size, a JSON chunk first, an optional BIN chunk,
// every chunk inside the file.
struct GlbChunks {
  std::string_view json;
  std::span<const uint8_t> bin;
  bool hasBin = false;
};
std::optional<std::string> splitGlb(std::span<const uint8_t> bytes, GlbChunks& chunks);

// A GLB container holding `json` and, when `bin` is given, a BIN chunk (both padded to 4
// bytes as the format requires).
std::vector<uint8_t> makeGlb(std::string_view json, const std::span<const uint8_t>* bin);

// a + b and a * b when they fit in 64 bits.
bool checkedAdd(uint64_t a, uint64_t b, uint64_t& out);
bool checkedMul(uint64_t a, uint64_t b, uint64_t& out);

}  // namespace gbsp::gltf
