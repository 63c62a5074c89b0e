// .gbsp version 4 encoder and validating decoder (which also reads versions 1 to 3). The on-disk records are written
// and read field by field in little-endian order here and nowhere else.
#include "gbsp/format/gbsp_format.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>

#include "gbsp/format/crc32.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp {

namespace {

constexpr uint8_t kMagic[4] = {'G', 'B', 'S', 'P'};
constexpr size_t kHeaderSize = 16;
constexpr size_t kDirectoryEntrySize = 32;
constexpr uint32_t kMaxLumps = 256;

constexpr uint32_t kInfoSize = 16;
constexpr uint32_t kPlaneSize = 32;
constexpr uint32_t kNodeSize = 24;
constexpr uint32_t kFragmentSize = 16;
constexpr uint32_t kHiddenFragmentSize = 20;
// Leaf record flags (version 4; versions 3 allows only the front bit).
constexpr uint32_t kLeafFront = 1u, kLeafOutside = 2u;
// Hidden fragment record flags.
constexpr uint32_t kHiddenOpposite = 1u, kHiddenFacedOutside = 2u;
constexpr uint32_t kVertexSize = 64;
constexpr uint32_t kSourcePolygonSize = 16;
constexpr uint32_t kBrushSize = 12;
constexpr uint32_t kMaterialSize = 4;
constexpr uint32_t kOutlineSize = 8;
constexpr uint32_t kOutlineVertexSize = 24;
constexpr uint32_t kBrushContentsSize = 4;
constexpr uint32_t kLeafSize = 12;

// Writes little-endian fixed-width fields into a sink through a fixed buffer, keeping the
// CRC-32 of everything written since the last restart.
class Writer {
 public:
  explicit Writer(ByteSink& sink) : sink_(sink), buffer_(kBufferSize) {}
  void u32(uint32_t v) { put(v); }
  void u64(uint64_t v) { put(v); }
  void f64(double v) {
    // -0.0 and +0.0 compare equal; write +0.0 so equal trees give equal bytes.
    if (v == 0.0) v = 0.0;
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    put(bits);
  }
  void vec3(const Vec3& v) {
    f64(v.x);
    f64(v.y);
    f64(v.z);
  }
  void bytes(std::span<const uint8_t> data) {
    while (!data.empty()) {
      if (used_ == buffer_.size()) flush();
      const size_t n = std::min(data.size(), buffer_.size() - used_);
      std::memcpy(buffer_.data() + used_, data.data(), n);
      used_ += n;
      data = data.subspan(n);
    }
  }
  void zeros(size_t count) {
    for (size_t i = 0; i < count; ++i) put(uint8_t(0));
  }
  // Bytes written so far, and the checksum of those since restartChecksum().
  uint64_t offset() const { return flushed_ + used_; }
  void restartChecksum() {
    flush();
    crc_ = 0;
  }
  uint32_t checksum() {
    flush();
    return crc_;
  }
  void flush() {
    const std::span<const uint8_t> data(buffer_.data(), used_);
    crc_ = crc32(data, crc_);
    sink_.append(data);
    flushed_ += used_;
    used_ = 0;
  }

 private:
  static constexpr size_t kBufferSize = size_t(1) << 20;
  template <typename T>
  void put(T v) {
    if (used_ + sizeof v > buffer_.size()) flush();
    if constexpr (std::endian::native == std::endian::big) v = byteswap(v);
    std::memcpy(buffer_.data() + used_, &v, sizeof v);
    used_ += sizeof v;
  }
  template <typename T>
  static T byteswap(T v) {
    T out = 0;
    for (size_t i = 0; i < sizeof v; ++i) out = T(out << 8) | T((v >> (8 * i)) & 0xFFu);
    return out;
  }
  ByteSink& sink_;
  std::vector<uint8_t> buffer_;
  size_t used_ = 0;
  uint64_t flushed_ = 0;
  uint32_t crc_ = 0;
};

// Little-endian fields into a small fixed array (a directory entry).
template <size_t N>
struct Record {
  uint8_t bytes[N] = {};
  size_t used = 0;
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[used++] = static_cast<uint8_t>(v >> (8 * i));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes[used++] = static_cast<uint8_t>(v >> (8 * i));
  }
};

class VectorSink final : public ByteSink {
 public:
  explicit VectorSink(std::vector<uint8_t>& bytes) : bytes_(bytes) {}
  void append(std::span<const uint8_t> data) override { bytes_.insert(bytes_.end(), data.begin(), data.end()); }
  void overwrite(uint64_t offset, std::span<const uint8_t> data) override {
    std::copy(data.begin(), data.end(), bytes_.begin() + static_cast<ptrdiff_t>(offset));
  }

 private:
  std::vector<uint8_t>& bytes_;
};

class FileSink final : public ByteSink {
 public:
  explicit FileSink(AtomicFileWriter& file) : file_(file) {}
  void append(std::span<const uint8_t> data) override { file_.append(data); }
  void overwrite(uint64_t offset, std::span<const uint8_t> data) override { file_.overwrite(offset, data); }

 private:
  AtomicFileWriter& file_;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint32_t u32(size_t at) const {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(data_[at + i]) << (8 * i);
    return v;
  }
  uint64_t u64(size_t at) const {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t(data_[at + i]) << (8 * i);
    return v;
  }
  double f64(size_t at) const {
    const uint64_t bits = u64(at);
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  Vec3 vec3(size_t at) const { return {f64(at), f64(at + 8), f64(at + 16)}; }
  size_t size() const { return size_; }

 private:
  const uint8_t* data_;
  size_t size_;
};

struct StringTable {
  std::vector<uint8_t> bytes;
  std::map<std::string, uint32_t> offsets;
  uint32_t add(const std::string& s) {
    auto [it, added] = offsets.try_emplace(s, static_cast<uint32_t>(bytes.size()));
    if (added) {
      bytes.insert(bytes.end(), s.begin(), s.end());
      bytes.push_back(0);
    }
    return it->second;
  }
};

}  // namespace

const char* lumpName(uint32_t type) {
  switch (static_cast<LumpType>(type)) {
    case LumpType::Info:
      return "info";
    case LumpType::Planes:
      return "planes";
    case LumpType::Nodes:
      return "nodes";
    case LumpType::Fragments:
      return "fragments";
    case LumpType::Vertices:
      return "vertices";
    case LumpType::SourcePolygons:
      return "source_polygons";
    case LumpType::Brushes:
      return "brushes";
    case LumpType::Materials:
      return "materials";
    case LumpType::Strings:
      return "strings";
    case LumpType::Outlines:
      return "outlines";
    case LumpType::OutlineVertices:
      return "outline_vertices";
    case LumpType::BrushContents:
      return "brush_contents";
    case LumpType::Leaves:
      return "leaves";
    case LumpType::HiddenFragments:
      return "hidden_fragments";
    case LumpType::Entities:
      return "entities";
    case LumpType::Provenance:
      return "provenance";
    case LumpType::Visibility:
      return "visibility";
    case LumpType::Models:
      return "models";
  }
  return "unknown";
}

uint64_t encodeGbsp(const Tree& tree, std::span<const ExtraLump> extra, ByteSink& sink) {
  // One pass through a fixed buffer: the header and a zeroed directory, then each lump with
  // its checksum taken as it goes, then the directory written again over its place. No lump
  // is ever held twice, and the file is never held whole.
  constexpr size_t kTreeLumps = 14;
  const size_t lumpCount = kTreeLumps + extra.size();
  Writer w(sink);
  w.bytes(kMagic);
  w.u32(kGbspVersion);
  w.u32(static_cast<uint32_t>(lumpCount));
  w.u32(0);
  w.zeros(kDirectoryEntrySize * lumpCount);

  std::vector<uint8_t> directory;
  uint64_t start = 0;
  auto beginLump = [&] {
    w.zeros(static_cast<size_t>(((w.offset() + 7) & ~uint64_t(7)) - w.offset()));  // 8-byte aligned
    w.restartChecksum();
    start = w.offset();
  };
  auto endLump = [&](uint32_t type, uint32_t elementSize) {
    Record<kDirectoryEntrySize> entry;
    entry.u32(type);
    entry.u32(elementSize);
    entry.u64(start);
    entry.u64(w.offset() - start);
    entry.u32(w.checksum());
    entry.u32(0);
    directory.insert(directory.end(), entry.bytes, entry.bytes + kDirectoryEntrySize);
  };
  auto lump = [&](LumpType type, uint32_t elementSize) { endLump(static_cast<uint32_t>(type), elementSize); };

  StringTable strings;
  beginLump();
  w.f64(tree.epsilon);
  w.u32(tree.nodes.empty() ? kNoNode : 0u);
  w.u32(0);
  lump(LumpType::Info, kInfoSize);

  beginLump();
  for (const Plane& p : tree.planes) {
    w.vec3(p.normal);
    w.f64(p.distance);
  }
  lump(LumpType::Planes, kPlaneSize);

  beginLump();
  for (const Node& n : tree.nodes) {
    // On disk a leaf child is 0xFFFFFFFF (as in versions 1 and 2); the leaves lump numbers them.
    const uint32_t back = isLeaf(n.back) ? kNoNode : n.back, front = isLeaf(n.front) ? kNoNode : n.front;
    for (uint32_t v : {n.plane, back, front, n.firstFragment, n.sameCount, n.oppositeCount}) w.u32(v);
  }
  lump(LumpType::Nodes, kNodeSize);

  beginLump();
  for (const Fragment& f : tree.fragments) {
    for (uint32_t v : {f.firstVertex, f.vertexCount, f.sourcePolygon, f.node}) w.u32(v);
  }
  lump(LumpType::Fragments, kFragmentSize);

  beginLump();
  for (const Vertex& v : tree.vertices) {
    w.vec3(v.position);
    w.vec3(v.normal);
    w.f64(v.uv.u);
    w.f64(v.uv.v);
  }
  lump(LumpType::Vertices, kVertexSize);

  beginLump();
  for (const SourcePolygon& s : tree.sourcePolygons) {
    for (uint32_t v : {s.brush, s.material, s.plane, s.attributes}) w.u32(v);
  }
  lump(LumpType::SourcePolygons, kSourcePolygonSize);

  beginLump();
  for (const BrushRecord& b : tree.brushes) {
    w.u32(strings.add(b.name));
    w.u32(b.firstSourcePolygon);
    w.u32(b.sourcePolygonCount);
  }
  lump(LumpType::Brushes, kBrushSize);

  beginLump();
  for (const std::string& m : tree.materials) w.u32(strings.add(m));
  lump(LumpType::Materials, kMaterialSize);

  beginLump();
  w.bytes(strings.bytes);
  lump(LumpType::Strings, 1);

  // A tree without outlines (decoded from a version 1 file) is written with empty ones.
  const bool hasOutlines = tree.outlines.size() == tree.sourcePolygons.size();
  beginLump();
  if (hasOutlines) {
    for (const Outline& o : tree.outlines) {
      w.u32(o.firstVertex);
      w.u32(o.vertexCount);
    }
  } else {
    for (size_t i = 0; i < tree.sourcePolygons.size(); ++i) {
      w.u32(0);
      w.u32(0);
    }
  }
  lump(LumpType::Outlines, kOutlineSize);

  beginLump();
  if (hasOutlines) {
    for (const Vec3& v : tree.outlineVertices) w.vec3(v);
  }
  lump(LumpType::OutlineVertices, kOutlineVertexSize);

  beginLump();
  for (const BrushRecord& b : tree.brushes) w.u32(b.contents);
  lump(LumpType::BrushContents, kBrushContentsSize);

  // Leaves in pre-order of the tree's shape (the decoder numbers the slots the same way):
  // contents from the leaf the slot names, empty for a slot naming none (a tree built by hand).
  beginLump();
  auto leafRecord = [&](uint32_t child, uint32_t node, bool front) {
    const uint32_t index = isLeaf(child) ? leafIndex(child) : kNoNode;
    w.u32(index < tree.leaves.size() ? tree.leaves[index].contents : 0u);
    w.u32(node);
    const bool outside = index < tree.leaves.size() && tree.leaves[index].outside;
    w.u32((front ? kLeafFront : 0u) | (outside ? kLeafOutside : 0u));
  };
  if (tree.nodes.empty()) {
    leafRecord(tree.leaves.empty() ? kNoNode : leafChild(0), kNoNode, false);
  } else {
    std::vector<uint8_t> reached(tree.nodes.size(), 0);
    struct Visit {
      uint32_t node;
      bool frontSlot;
    };
    std::vector<Visit> visits{{0, false}};
    reached[0] = 1;
    auto enter = [&](uint32_t child) {
      if (child < tree.nodes.size() && !reached[child]) {
        reached[child] = 1;
        visits.push_back({child, false});
      }
    };
    while (!visits.empty()) {
      const Visit visit = visits.back();
      visits.pop_back();
      const Node& n = tree.nodes[visit.node];
      if (visit.frontSlot) {
        if (isLeaf(n.front))
          leafRecord(n.front, visit.node, true);
        else
          enter(n.front);
        continue;
      }
      visits.push_back({visit.node, true});
      if (isLeaf(n.back))
        leafRecord(n.back, visit.node, false);
      else
        enter(n.back);
    }
  }
  lump(LumpType::Leaves, kLeafSize);

  beginLump();
  for (const HiddenFragment& h : tree.hiddenFragments) {
    const Fragment& f = h.fragment;
    for (uint32_t v : {f.firstVertex, f.vertexCount, f.sourcePolygon, f.node}) w.u32(v);
    w.u32((h.opposite ? kHiddenOpposite : 0u) | (h.facedOutside ? kHiddenFacedOutside : 0u));
  }
  lump(LumpType::HiddenFragments, kHiddenFragmentSize);

  for (const ExtraLump& e : extra) {
    beginLump();
    w.bytes(e.bytes);
    endLump(e.type, e.elementSize);
  }
  w.flush();
  sink.overwrite(kHeaderSize, directory);
  return w.offset();
}

std::vector<uint8_t> encodeGbsp(const Tree& tree, std::span<const ExtraLump> extra) {
  std::vector<uint8_t> bytes;
  VectorSink sink(bytes);
  encodeGbsp(tree, extra, sink);
  return bytes;
}

uint64_t writeGbspFile(const std::string& path, const Tree& tree, std::span<const ExtraLump> extra) {
  AtomicFileWriter file(path);
  FileSink sink(file);
  const uint64_t size = encodeGbsp(tree, extra, sink);
  file.commit();
  return size;
}

namespace {

DecodeStatus failure(std::string message) { return DecodeStatus{false, std::move(message)}; }

struct LumpView {
  const uint8_t* data = nullptr;
  uint64_t size = 0;
  uint64_t count = 0;
};

std::string at(const char* lump, uint64_t index) { return std::string(lump) + " record " + std::to_string(index); }

}  // namespace

namespace {

// The container and its tree lumps; the optional lumps are kept as they are.
DecodeStatus decodeContainer(std::span<const uint8_t> bytes, GbspFile& out) {
  out = GbspFile{};
  if (bytes.size() < kHeaderSize) {
    return failure("file is " + std::to_string(bytes.size()) + " bytes, shorter than the 16-byte header");
  }
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) return failure("not a .gbsp file (the magic is not \"GBSP\")");
  const Reader file(bytes.data(), bytes.size());
  const uint32_t version = file.u32(4);
  if (version < kGbspOldestReadableVersion || version > kGbspVersion) {
    return failure("unsupported .gbsp version " + std::to_string(version) + " (this reader knows versions " +
                   std::to_string(kGbspOldestReadableVersion) + " to " + std::to_string(kGbspVersion) + ")");
  }
  out.version = version;
  const LumpType lastTreeLump = version >= 4   ? LumpType::HiddenFragments
                                : version >= 3 ? LumpType::Leaves
                                : version >= 2 ? LumpType::BrushContents
                                               : LumpType::Strings;
  const uint32_t lumpCount = file.u32(8);
  if (file.u32(12) != 0) return failure("header: reserved field is not zero");
  if (lumpCount > kMaxLumps) {
    return failure("directory lists " + std::to_string(lumpCount) + " lumps (at most " + std::to_string(kMaxLumps) +
                   ")");
  }
  const uint64_t directoryEnd = kHeaderSize + uint64_t(kDirectoryEntrySize) * lumpCount;
  if (directoryEnd > bytes.size()) return failure("file is truncated inside the lump directory");

  std::map<uint32_t, LumpView> known;
  for (uint32_t i = 0; i < lumpCount; ++i) {
    const size_t e = kHeaderSize + size_t(kDirectoryEntrySize) * i;
    LumpInfo info{file.u32(e), file.u32(e + 4), file.u64(e + 8), file.u64(e + 16), file.u32(e + 24)};
    // Named by its type, as everywhere else; the directory entry says which record it is.
    const std::string name = std::string("lump ") + lumpName(info.type) + " (type " + std::to_string(info.type) +
                             ", directory entry " + std::to_string(i) + ")";
    if (file.u32(e + 28) != 0) return failure(name + ": reserved directory field is not zero");
    if (info.offset > bytes.size() || info.size > bytes.size() - info.offset) {
      return failure(name + " lies outside the file (offset " + std::to_string(info.offset) + ", size " +
                     std::to_string(info.size) + ", file " + std::to_string(bytes.size()) + " bytes)");
    }
    if (info.offset < directoryEnd && info.size > 0) return failure(name + " overlaps the header or directory");
    if (info.elementSize == 0 || info.size % info.elementSize != 0) {
      return failure(name + " size " + std::to_string(info.size) + " is not a multiple of its element size " +
                     std::to_string(info.elementSize));
    }
    const std::span<const uint8_t> payload = bytes.subspan(info.offset, info.size);
    if (crc32(payload) != info.checksum) return failure(name + " checksum mismatch (the file is corrupted)");
    out.lumps.push_back(info);
    const bool isTreeLump = info.type >= uint32_t(LumpType::Info) && info.type <= uint32_t(lastTreeLump);
    // A type that a later version gives to the tree is no extra lump of an older file: kept
    // as one, it would collide with the tree lump of that type when the tree is written again.
    if (!isTreeLump && info.type > uint32_t(lastTreeLump) && info.type <= uint32_t(LumpType::HiddenFragments)) {
      return failure(name + " is not defined in version " + std::to_string(version));
    }
    if (isTreeLump) {
      if (known.count(info.type)) return failure(name + " appears twice");
      known[info.type] = LumpView{payload.data(), info.size, info.size / info.elementSize};
    } else {
      out.extra.push_back(ExtraLump{info.type, info.elementSize, std::vector<uint8_t>(payload.begin(), payload.end())});
    }
  }

  const std::pair<LumpType, uint32_t> required[] = {{LumpType::Info, kInfoSize},
                                                    {LumpType::Planes, kPlaneSize},
                                                    {LumpType::Nodes, kNodeSize},
                                                    {LumpType::Fragments, kFragmentSize},
                                                    {LumpType::Vertices, kVertexSize},
                                                    {LumpType::SourcePolygons, kSourcePolygonSize},
                                                    {LumpType::Brushes, kBrushSize},
                                                    {LumpType::Materials, kMaterialSize},
                                                    {LumpType::Strings, 1},
                                                    {LumpType::Outlines, kOutlineSize},
                                                    {LumpType::OutlineVertices, kOutlineVertexSize},
                                                    {LumpType::BrushContents, kBrushContentsSize},
                                                    {LumpType::Leaves, kLeafSize},
                                                    {LumpType::HiddenFragments, kHiddenFragmentSize}};
  for (const auto& [type, elementSize] : required) {
    if (type > lastTreeLump) continue;  // not in this version
    auto it = known.find(uint32_t(type));
    if (it == known.end()) return failure(std::string("required lump ") + lumpName(uint32_t(type)) + " is missing");
    for (const LumpInfo& info : out.lumps) {
      if (info.type == uint32_t(type) && info.elementSize != elementSize) {
        return failure(std::string("lump ") + lumpName(info.type) + " has element size " +
                       std::to_string(info.elementSize) + ", expected " + std::to_string(elementSize));
      }
    }
  }
  auto view = [&](LumpType t) { return known[uint32_t(t)]; };
  Tree& tree = out.tree;

  const LumpView infoLump = view(LumpType::Info);
  if (infoLump.count != 1) return failure("info lump must hold exactly one record");
  const Reader info(infoLump.data, infoLump.size);
  tree.epsilon = info.f64(0);
  const uint32_t root = info.u32(8);
  if (!(tree.epsilon > 0.0) || !std::isfinite(tree.epsilon))
    return failure("info: epsilon is not a positive finite number");

  const LumpView strings = view(LumpType::Strings);
  auto readString = [&](uint32_t offset, std::string& s) -> bool {
    if (offset >= strings.size) return false;
    const void* end = std::memchr(strings.data + offset, 0, strings.size - offset);
    if (!end) return false;
    s.assign(reinterpret_cast<const char*>(strings.data + offset),
             static_cast<const uint8_t*>(end) - (strings.data + offset));
    return true;
  };

  const LumpView planes = view(LumpType::Planes);
  const Reader planeReader(planes.data, planes.size);
  tree.planes.resize(planes.count);
  for (uint64_t i = 0; i < planes.count; ++i) {
    Plane& p = tree.planes[i];
    p.normal = planeReader.vec3(i * kPlaneSize);
    p.distance = planeReader.f64(i * kPlaneSize + 24);
    const double len = length(p.normal);
    if (!isFinite(p.normal) || !std::isfinite(p.distance) || !(std::abs(len - 1.0) < 1e-6)) {
      return failure(at("planes", i) + ": not a finite plane with a unit normal");
    }
  }

  const LumpView vertices = view(LumpType::Vertices);
  const Reader vertexReader(vertices.data, vertices.size);
  tree.vertices.resize(vertices.count);
  for (uint64_t i = 0; i < vertices.count; ++i) {
    const size_t o = i * kVertexSize;
    Vertex& v = tree.vertices[i];
    v.position = vertexReader.vec3(o);
    v.normal = vertexReader.vec3(o + 24);
    v.uv = Vec2{vertexReader.f64(o + 48), vertexReader.f64(o + 56)};
    if (!isFinite(v.position)) return failure(at("vertices", i) + ": position is not finite");
  }

  const LumpView materials = view(LumpType::Materials);
  const Reader materialReader(materials.data, materials.size);
  tree.materials.resize(materials.count);
  for (uint64_t i = 0; i < materials.count; ++i) {
    if (!readString(materialReader.u32(i * kMaterialSize), tree.materials[i])) {
      return failure(at("materials", i) + ": name offset is outside the string lump or unterminated");
    }
  }

  const LumpView sources = view(LumpType::SourcePolygons);
  const LumpView brushes = view(LumpType::Brushes);
  const Reader brushReader(brushes.data, brushes.size);
  tree.brushes.resize(brushes.count);
  for (uint64_t i = 0; i < brushes.count; ++i) {
    BrushRecord& b = tree.brushes[i];
    const size_t o = i * kBrushSize;
    if (!readString(brushReader.u32(o), b.name)) {
      return failure(at("brushes", i) + ": name offset is outside the string lump or unterminated");
    }
    b.firstSourcePolygon = brushReader.u32(o + 4);
    b.sourcePolygonCount = brushReader.u32(o + 8);
    if (uint64_t(b.firstSourcePolygon) + b.sourcePolygonCount > sources.count) {
      return failure(at("brushes", i) + ": source polygon range is out of bounds");
    }
  }

  if (version >= 2) {
    const LumpView contents = view(LumpType::BrushContents);
    if (contents.count != brushes.count) {
      return failure("brush_contents lump holds " + std::to_string(contents.count) + " records for " +
                     std::to_string(brushes.count) + " brushes");
    }
    const Reader contentsReader(contents.data, contents.size);
    for (uint64_t i = 0; i < brushes.count; ++i) {
      tree.brushes[i].contents = contentsReader.u32(i * kBrushContentsSize);
      if (tree.brushes[i].contents >= kContentsCount) {
        return failure(at("brush_contents", i) + ": unknown contents " + std::to_string(tree.brushes[i].contents));
      }
    }
    const LumpView outlines = view(LumpType::Outlines);
    const LumpView outlineVertices = view(LumpType::OutlineVertices);
    if (outlines.count != sources.count) {
      return failure("outlines lump holds " + std::to_string(outlines.count) + " records for " +
                     std::to_string(sources.count) + " source polygons");
    }
    const Reader outlineReader(outlines.data, outlines.size);
    const Reader outlineVertexReader(outlineVertices.data, outlineVertices.size);
    tree.outlines.resize(outlines.count);
    bool anyOutline = false;
    for (uint64_t i = 0; i < outlines.count; ++i) {
      Outline& o = tree.outlines[i];
      o.firstVertex = outlineReader.u32(i * kOutlineSize);
      o.vertexCount = outlineReader.u32(i * kOutlineSize + 4);
      anyOutline |= o.vertexCount > 0;
      if (uint64_t(o.firstVertex) + o.vertexCount > outlineVertices.count) {
        return failure(at("outlines", i) + ": vertex range is out of bounds");
      }
    }
    tree.outlineVertices.resize(outlineVertices.count);
    for (uint64_t i = 0; i < outlineVertices.count; ++i) {
      tree.outlineVertices[i] = outlineVertexReader.vec3(i * kOutlineVertexSize);
      if (!isFinite(tree.outlineVertices[i])) return failure(at("outline_vertices", i) + ": position is not finite");
    }
    // A file written from a version 1 tree stores empty outlines: read as none.
    if (!anyOutline) {
      tree.outlines.clear();
      tree.outlineVertices.clear();
    }
  }

  const Reader sourceReader(sources.data, sources.size);
  tree.sourcePolygons.resize(sources.count);
  for (uint64_t i = 0; i < sources.count; ++i) {
    SourcePolygon& s = tree.sourcePolygons[i];
    const size_t o = i * kSourcePolygonSize;
    s.brush = sourceReader.u32(o);
    s.material = sourceReader.u32(o + 4);
    s.plane = sourceReader.u32(o + 8);
    s.attributes = sourceReader.u32(o + 12);
    if (s.brush >= brushes.count) return failure(at("source_polygons", i) + ": brush index out of range");
    if (s.material != 0xFFFFFFFFu && s.material >= materials.count) {
      return failure(at("source_polygons", i) + ": material index out of range");
    }
    if (s.plane >= planes.count) return failure(at("source_polygons", i) + ": plane index out of range");
  }

  const LumpView nodes = view(LumpType::Nodes);
  const LumpView fragments = view(LumpType::Fragments);
  const Reader nodeReader(nodes.data, nodes.size);
  tree.nodes.resize(nodes.count);
  if (nodes.count == 0 ? root != kNoNode : root != 0)
    return failure("info: root node must be 0 (or none for an empty tree)");
  std::vector<uint8_t> hasParent(nodes.count, 0);
  for (uint64_t i = 0; i < nodes.count; ++i) {
    Node& n = tree.nodes[i];
    const size_t o = i * kNodeSize;
    n.plane = nodeReader.u32(o);
    n.back = nodeReader.u32(o + 4);
    n.front = nodeReader.u32(o + 8);
    n.firstFragment = nodeReader.u32(o + 12);
    n.sameCount = nodeReader.u32(o + 16);
    n.oppositeCount = nodeReader.u32(o + 20);
    if (n.plane >= planes.count) return failure(at("nodes", i) + ": plane index out of range");
    for (uint32_t child : {n.back, n.front}) {
      if (child == kNoNode) continue;
      // Pre-order: children come after their parent, so the tree cannot have cycles.
      if (child <= i || child >= nodes.count) {
        return failure(at("nodes", i) + ": child " + std::to_string(child) + " is not a later node (pre-order)");
      }
      if (hasParent[child]) return failure(at("nodes", i) + ": child " + std::to_string(child) + " has two parents");
      hasParent[child] = 1;
    }
    if (uint64_t(n.firstFragment) + n.sameCount + n.oppositeCount > fragments.count) {
      return failure(at("nodes", i) + ": fragment range is out of bounds");
    }
  }
  for (uint64_t i = 1; i < nodes.count; ++i) {
    if (!hasParent[i]) return failure(at("nodes", i) + ": not reachable from the root");
  }

  const Reader fragmentReader(fragments.data, fragments.size);
  tree.fragments.resize(fragments.count);
  for (uint64_t i = 0; i < fragments.count; ++i) {
    Fragment& f = tree.fragments[i];
    const size_t o = i * kFragmentSize;
    f.firstVertex = fragmentReader.u32(o);
    f.vertexCount = fragmentReader.u32(o + 4);
    f.sourcePolygon = fragmentReader.u32(o + 8);
    f.node = fragmentReader.u32(o + 12);
    if (f.vertexCount < 3) return failure(at("fragments", i) + ": has fewer than 3 vertices");
    if (uint64_t(f.firstVertex) + f.vertexCount > vertices.count) {
      return failure(at("fragments", i) + ": vertex range is out of bounds");
    }
    if (f.sourcePolygon >= sources.count) return failure(at("fragments", i) + ": source polygon index out of range");
    if (f.node >= nodes.count) return failure(at("fragments", i) + ": node index out of range");
    const Node& n = tree.nodes[f.node];
    if (i < n.firstFragment || i >= uint64_t(n.firstFragment) + n.fragmentCount()) {
      return failure(at("fragments", i) + ": not inside the fragment range of its node " + std::to_string(f.node));
    }
  }

  // Leaves: every empty child slot, numbered in pre-order (the checks above make the links a
  // tree rooted at node 0). Version 3 gives each its contents and names its slot; versions 1
  // and 2 have no contents: their leaves read as empty.
  if (nodes.count >= kMaxTreeIndex || !attachLeaves(tree))
    return failure("nodes: too many nodes for the leaf numbering");
  if (version >= 3) {
    const LumpView leaves = view(LumpType::Leaves);
    if (leaves.count != tree.leaves.size()) {
      return failure("leaves lump holds " + std::to_string(leaves.count) + " records for the tree's " +
                     std::to_string(tree.leaves.size()) + " empty child slots");
    }
    const Reader leafReader(leaves.data, leaves.size);
    for (uint64_t i = 0; i < leaves.count; ++i) {
      Leaf& leaf = tree.leaves[i];
      const size_t o = i * kLeafSize;
      const uint32_t contents = leafReader.u32(o), node = leafReader.u32(o + 4), flags = leafReader.u32(o + 8);
      const uint32_t side = flags & kLeafFront;
      if (contents >= kContentsCount)
        return failure(at("leaves", i) + ": unknown contents " + std::to_string(contents));
      if (flags & ~(version >= 4 ? kLeafFront | kLeafOutside : kLeafFront)) {
        return failure(
            at("leaves", i) + ": flags " + std::to_string(flags) +
            (version >= 4 ? " set bits other than 1 (front) and 2 (outside)" : " is neither 0 (back) nor 1 (front)"));
      }
      if (node != leaf.node || (side == 1) != leaf.front) {
        return failure(at("leaves", i) + ": names the " + (side ? "front" : "back") + " slot of node " +
                       (node == kNoNode ? std::string("none") : std::to_string(node)) + ", but pre-order leaf " +
                       std::to_string(i) + " is the " + (leaf.front ? "front" : "back") + " slot of node " +
                       (leaf.node == kNoNode ? std::string("none") : std::to_string(leaf.node)));
      }
      leaf.contents = contents;
      leaf.outside = (flags & kLeafOutside) != 0;
    }
  }
  if (version >= 4) {
    // Hidden fragments: the same checks as drawn ones, ordered by node, each a fragment of
    // the part of its node its flag names (the oracle puts them back there).
    const LumpView hidden = view(LumpType::HiddenFragments);
    const Reader hiddenReader(hidden.data, hidden.size);
    tree.hiddenFragments.resize(hidden.count);
    for (uint64_t i = 0; i < hidden.count; ++i) {
      HiddenFragment& h = tree.hiddenFragments[i];
      Fragment& f = h.fragment;
      const size_t o = i * kHiddenFragmentSize;
      f.firstVertex = hiddenReader.u32(o);
      f.vertexCount = hiddenReader.u32(o + 4);
      f.sourcePolygon = hiddenReader.u32(o + 8);
      f.node = hiddenReader.u32(o + 12);
      const uint32_t flags = hiddenReader.u32(o + 16);
      if (f.vertexCount < 3) return failure(at("hidden_fragments", i) + ": has fewer than 3 vertices");
      if (uint64_t(f.firstVertex) + f.vertexCount > vertices.count) {
        return failure(at("hidden_fragments", i) + ": vertex range is out of bounds");
      }
      if (f.sourcePolygon >= sources.count) {
        return failure(at("hidden_fragments", i) + ": source polygon index out of range");
      }
      if (f.node >= nodes.count) return failure(at("hidden_fragments", i) + ": node index out of range");
      if (i > 0 && f.node < tree.hiddenFragments[i - 1].fragment.node) {
        return failure(at("hidden_fragments", i) + ": not in node order");
      }
      if (flags & ~(kHiddenOpposite | kHiddenFacedOutside)) {
        return failure(at("hidden_fragments", i) + ": flags " + std::to_string(flags) +
                       " set bits other than 1 (opposite) and 2 (faced outside)");
      }
      h.opposite = (flags & kHiddenOpposite) != 0;
      h.facedOutside = (flags & kHiddenFacedOutside) != 0;
    }
  }
  return DecodeStatus{};
}

constexpr size_t kModelsHeaderSize = 8;  // u32 model_count, u32 reserved
constexpr size_t kModelRecordSize = 40;  // u32 entity, u32 reserved, f64 origin[3], u64 size
constexpr uint32_t kMaxModels = 1u << 20;

size_t paddedTo8(size_t size) { return (size + 7) & ~size_t(7); }

DecodeStatus decodeModels(std::span<const uint8_t> bytes, uint32_t version, std::vector<Submodel>& models) {
  const Reader lump(bytes.data(), bytes.size());
  if (bytes.size() < kModelsHeaderSize) {
    return failure("lump models is " + std::to_string(bytes.size()) + " bytes, shorter than its 8-byte header");
  }
  const uint32_t count = lump.u32(0);
  if (lump.u32(4) != 0) return failure("lump models: reserved header field is not zero");
  if (count > kMaxModels || uint64_t(count) * kModelRecordSize > bytes.size() - kModelsHeaderSize) {
    return failure("lump models lists " + std::to_string(count) + " models, more than its " +
                   std::to_string(bytes.size()) + " bytes can hold");
  }
  size_t offset = kModelsHeaderSize;
  for (uint32_t k = 0; k < count; ++k) {
    const std::string name = "lump models, model " + std::to_string(k + 1);
    if (bytes.size() - offset < kModelRecordSize) return failure(name + ": the lump ends inside its record");
    Submodel model;
    model.entity = lump.u32(offset);
    if (lump.u32(offset + 4) != 0) return failure(name + ": reserved field is not zero");
    model.origin = lump.vec3(offset + 8);
    if (!std::isfinite(model.origin.x) || !std::isfinite(model.origin.y) || !std::isfinite(model.origin.z)) {
      return failure(name + ": origin is not finite");
    }
    const uint64_t size = lump.u64(offset + 32);
    offset += kModelRecordSize;
    if (size > bytes.size() - offset) {
      return failure(name + ": its tree of " + std::to_string(size) + " bytes runs past the lump's end");
    }
    GbspFile file;
    const DecodeStatus status = decodeContainer(bytes.subspan(offset, size_t(size)), file);
    if (!status.ok) return failure(name + ": " + status.message);
    if (file.version != version) {
      return failure(name + ": its tree is version " + std::to_string(file.version) + ", the file version " +
                     std::to_string(version));
    }
    if (!file.extra.empty()) {
      return failure(name + ": its tree holds optional lumps (" + lumpName(file.extra.front().type) +
                     "); a model is a tree alone");
    }
    model.tree = std::move(file.tree);
    models.push_back(std::move(model));
    const size_t end = offset + size_t(size);
    offset = std::min(paddedTo8(end), bytes.size());
    for (size_t i = end; i < offset; ++i) {
      if (bytes[i] != 0) return failure(name + ": padding after its tree is not zero");
    }
  }
  if (offset != bytes.size()) {
    return failure("lump models holds " + std::to_string(bytes.size() - offset) + " bytes after its last model");
  }
  return DecodeStatus{};
}

}  // namespace

ExtraLump encodeModelsLump(std::span<const Submodel> models) {
  std::vector<uint8_t> bytes;
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  auto u64 = [&](uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  auto f64 = [&](double v) {
    if (v == 0.0) v = 0.0;  // -0 as +0
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  };
  u32(static_cast<uint32_t>(models.size()));
  u32(0);
  for (const Submodel& model : models) {
    const std::vector<uint8_t> tree = encodeGbsp(model.tree);
    u32(model.entity);
    u32(0);
    f64(model.origin.x);
    f64(model.origin.y);
    f64(model.origin.z);
    u64(tree.size());
    bytes.insert(bytes.end(), tree.begin(), tree.end());
    bytes.resize(paddedTo8(bytes.size()), 0);
  }
  return ExtraLump{uint32_t(LumpType::Models), 1, std::move(bytes)};
}

DecodeStatus decodeGbsp(std::span<const uint8_t> bytes, GbspFile& out) {
  DecodeStatus status = decodeContainer(bytes, out);
  if (!status.ok) return status;
  bool seen = false;
  for (const ExtraLump& lump : out.extra) {
    if (lump.type != uint32_t(LumpType::Models)) continue;
    if (seen) return failure("lump models appears twice");
    seen = true;
    if (lump.elementSize != 1) {
      return failure("lump models has element size " + std::to_string(lump.elementSize) + ", expected 1");
    }
    status = decodeModels(lump.bytes, out.version, out.models);
    if (!status.ok) return status;
  }
  return status;
}

DecodeStatus readGbspFile(const std::string& path, GbspFile& out) {
  std::vector<uint8_t> bytes;
  try {
    bytes = readFileBytes(path);
  } catch (const Error& error) {
    return {false, error.diagnostic().format()};
  }
  DecodeStatus status = decodeGbsp(bytes, out);
  if (!status.ok) status.message = path + ": " + status.message;
  return status;
}

}  // namespace gbsp
