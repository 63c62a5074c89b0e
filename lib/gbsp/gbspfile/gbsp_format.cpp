// .gbsp version 4 encoder and validating decoder (which also reads versions 1 to 3). The on-disk records are written
// and read field by field in little-endian order here (through gbsp/gbspfile/byte_codec.h) and nowhere else.
//
// Decoding runs in three steps: the header and directory; one decoder per lump that only
// parses its records into the tree (and fails only on what the tree cannot hold: a record
// count that does not match the lump it parallels, a name that is not in the string lump,
// unknown flag bits); then validateGbsp, one pass over the decoded tree that checks what the
// records say (indices in range, finite values, the tree's shape, the leaf table).
#include "gbsp/gbspfile/gbsp_format.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/crc32.h"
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

// The encoder's output: a fixed buffer in front of a sink, keeping the CRC-32 of everything
// written since the last restart.
class BufferedSinkOutput {
 public:
  explicit BufferedSinkOutput(ByteSink& sink) : sink_(sink), buffer_(kBufferSize) {}
  void append(const uint8_t* data, size_t size) {
    while (size > 0) {
      if (used_ == buffer_.size()) flush();
      const size_t n = std::min(size, buffer_.size() - used_);
      std::memcpy(buffer_.data() + used_, data, n);
      used_ += n;
      data += n;
      size -= n;
    }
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
  ByteSink& sink_;
  std::vector<uint8_t> buffer_;
  size_t used_ = 0;
  uint64_t flushed_ = 0;
  uint32_t crc_ = 0;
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

// Calls visit(child, node, front) for every child slot that holds no node, in the pre-order
// of the tree's shape (node, back subtree, front subtree): the order the leaves lump stores
// them and attachLeaves numbers them. An empty tree has one slot, leaf 0 of no node. A link to
// a node out of range or already entered (a tree built by hand) is neither followed nor a slot.
template <typename Visit>
void forEachLeafSlot(const std::vector<Node>& nodes, Visit&& visit) {
  if (nodes.empty()) {
    visit(leafChild(0), kNoNode, false);
    return;
  }
  std::vector<uint8_t> reached(nodes.size(), 0);
  struct Step {
    uint32_t node;
    bool frontSlot;  // false: enter the node (its back slot or back subtree first)
  };
  std::vector<Step> steps{{0, false}};
  reached[0] = 1;
  auto slotOrEnter = [&](uint32_t child, uint32_t node, bool front) {
    if (isLeaf(child)) {
      visit(child, node, front);
    } else if (child < nodes.size() && !reached[child]) {
      reached[child] = 1;
      steps.push_back({child, false});
    }
  };
  while (!steps.empty()) {
    const Step step = steps.back();
    steps.pop_back();
    const Node& n = nodes[step.node];
    if (step.frontSlot) {
      slotOrEnter(n.front, step.node, true);
      continue;
    }
    steps.push_back({step.node, true});
    slotOrEnter(n.back, step.node, false);
  }
}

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
    case LumpType::ClusterVisibility:
      return "cluster_visibility";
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
  BasicByteWriter<BufferedSinkOutput> w(sink);
  BufferedSinkOutput& out = w.output();
  w.bytes(kMagic);
  w.u32(kGbspVersion);
  w.u32(static_cast<uint32_t>(lumpCount));
  w.u32(0);
  w.zeros(kDirectoryEntrySize * lumpCount);

  ByteWriter directory;
  uint64_t start = 0;
  auto beginLump = [&] {
    w.zeros(static_cast<size_t>(((out.offset() + 7) & ~uint64_t(7)) - out.offset()));  // 8-byte aligned
    out.restartChecksum();
    start = out.offset();
  };
  auto endLump = [&](uint32_t type, uint32_t elementSize) {
    directory.u32(type);
    directory.u32(elementSize);
    directory.u64(start);
    directory.u64(out.offset() - start);
    directory.u32(out.checksum());
    directory.u32(0);
  };
  auto lump = [&](LumpType type, uint32_t elementSize) { endLump(static_cast<uint32_t>(type), elementSize); };

  // Names are stored once each in the strings lump, NUL-terminated, by byte offset.
  StringTable strings;
  auto name = [&](const std::string& text) { return strings.offsetOf(strings.intern(text), true); };
  beginLump();
  w.f64Canonical(tree.epsilon);
  w.u32(tree.nodes.empty() ? kNoNode : 0u);
  w.u32(0);
  lump(LumpType::Info, kInfoSize);

  beginLump();
  for (const Plane& p : tree.planes) {
    w.vec3Canonical(p.normal);
    w.f64Canonical(p.distance);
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
    w.vec3Canonical(v.position);
    w.vec3Canonical(v.normal);
    w.f64Canonical(v.uv.u);
    w.f64Canonical(v.uv.v);
  }
  lump(LumpType::Vertices, kVertexSize);

  beginLump();
  for (const SourcePolygon& s : tree.sourcePolygons) {
    for (uint32_t v : {s.brush, s.material, s.plane, s.attributes}) w.u32(v);
  }
  lump(LumpType::SourcePolygons, kSourcePolygonSize);

  beginLump();
  for (const BrushRecord& b : tree.brushes) {
    w.u32(name(b.name));
    w.u32(b.firstSourcePolygon);
    w.u32(b.sourcePolygonCount);
  }
  lump(LumpType::Brushes, kBrushSize);

  beginLump();
  for (const std::string& m : tree.materials) w.u32(name(m));
  lump(LumpType::Materials, kMaterialSize);

  beginLump();
  strings.write(w, true);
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
    w.zeros(kOutlineSize * tree.sourcePolygons.size());
  }
  lump(LumpType::Outlines, kOutlineSize);

  beginLump();
  if (hasOutlines) {
    for (const Vec3& v : tree.outlineVertices) w.vec3Canonical(v);
  }
  lump(LumpType::OutlineVertices, kOutlineVertexSize);

  beginLump();
  for (const BrushRecord& b : tree.brushes) w.u32(b.contents);
  lump(LumpType::BrushContents, kBrushContentsSize);

  // Leaves in pre-order of the tree's shape (the decoder numbers the slots the same way):
  // contents from the leaf the slot names, empty for a slot naming none (a tree built by hand).
  beginLump();
  forEachLeafSlot(tree.nodes, [&](uint32_t child, uint32_t node, bool front) {
    const uint32_t index = leafIndex(child);
    const bool known = index < tree.leaves.size();
    w.u32(known ? tree.leaves[index].contents : 0u);
    w.u32(node);
    w.u32((front ? kLeafFront : 0u) | (known && tree.leaves[index].outside ? kLeafOutside : 0u));
  });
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
  out.flush();
  sink.overwrite(kHeaderSize, directory.buffer());
  return out.offset();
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

std::string at(const char* lump, uint64_t index) { return std::string(lump) + " record " + std::to_string(index); }

// One tree lump's payload, its size a whole number of records.
struct LumpView {
  std::span<const uint8_t> bytes;
  uint64_t count = 0;
};

// The reader's own message when a read ran short (the directory checks make every lump a
// whole number of records, so this is a guard, not an expected failure).
DecodeStatus readFailure(const char* lump, const ByteReader& reader) {
  return failure(std::string("lump ") + lump + ": " + reader.error());
}

// --- the header and the directory -------------------------------------------------------

// Reads the header and the directory, checks every entry (inside the file, past the
// directory, a whole number of elements, its checksum), keeps the optional lumps in
// `out.extra` and gives each tree lump of this version its view in `tree`.
DecodeStatus decodeDirectory(std::span<const uint8_t> bytes, GbspFile& out, std::map<uint32_t, LumpView>& tree) {
  if (bytes.size() < kHeaderSize) {
    return failure("file is " + std::to_string(bytes.size()) + " bytes, shorter than the 16-byte header");
  }
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) return failure("not a .gbsp file (the magic is not \"GBSP\")");
  ByteReader header(bytes, 4);
  const uint32_t version = header.u32();
  if (version < kGbspOldestReadableVersion || version > kGbspVersion) {
    return failure("unsupported .gbsp version " + std::to_string(version) + " (this reader knows versions " +
                   std::to_string(kGbspOldestReadableVersion) + " to " + std::to_string(kGbspVersion) + ")");
  }
  out.version = version;
  const LumpType lastTreeLump = version >= 4   ? LumpType::HiddenFragments
                                : version >= 3 ? LumpType::Leaves
                                : version >= 2 ? LumpType::BrushContents
                                               : LumpType::Strings;
  const uint32_t lumpCount = header.u32();
  if (header.u32() != 0) return failure("header: reserved field is not zero");
  if (lumpCount > kMaxLumps) {
    return failure("directory lists " + std::to_string(lumpCount) + " lumps (at most " + std::to_string(kMaxLumps) +
                   ")");
  }
  const uint64_t directoryEnd = kHeaderSize + uint64_t(kDirectoryEntrySize) * lumpCount;
  if (directoryEnd > bytes.size()) return failure("file is truncated inside the lump directory");

  ByteReader directory(bytes.first(size_t(directoryEnd)), kHeaderSize);
  for (uint32_t i = 0; i < lumpCount; ++i) {
    LumpInfo info;
    info.type = directory.u32();
    info.elementSize = directory.u32();
    info.offset = directory.u64();
    info.size = directory.u64();
    info.checksum = directory.u32();
    const uint32_t reserved = directory.u32();
    if (!directory.ok()) return readFailure("directory", directory);
    // Named by its type, as everywhere else; the directory entry says which record it is.
    const std::string name = std::string("lump ") + lumpName(info.type) + " (type " + std::to_string(info.type) +
                             ", directory entry " + std::to_string(i) + ")";
    if (reserved != 0) return failure(name + ": reserved directory field is not zero");
    if (info.offset > bytes.size() || info.size > bytes.size() - info.offset) {
      return failure(name + " lies outside the file (offset " + std::to_string(info.offset) + ", size " +
                     std::to_string(info.size) + ", file " + std::to_string(bytes.size()) + " bytes)");
    }
    if (info.offset < directoryEnd && info.size > 0) return failure(name + " overlaps the header or directory");
    if (info.elementSize == 0 || info.size % info.elementSize != 0) {
      return failure(name + " size " + std::to_string(info.size) + " is not a multiple of its element size " +
                     std::to_string(info.elementSize));
    }
    const std::span<const uint8_t> payload = bytes.subspan(size_t(info.offset), size_t(info.size));
    if (crc32(payload) != info.checksum) return failure(name + " checksum mismatch (the file is corrupted)");
    out.lumps.push_back(info);
    const bool isTreeLump = info.type >= uint32_t(LumpType::Info) && info.type <= uint32_t(lastTreeLump);
    // A type that a later version gives to the tree is no extra lump of an older file: kept
    // as one, it would collide with the tree lump of that type when the tree is written again.
    if (!isTreeLump && info.type > uint32_t(lastTreeLump) && info.type <= uint32_t(LumpType::HiddenFragments)) {
      return failure(name + " is not defined in version " + std::to_string(version));
    }
    if (isTreeLump) {
      if (tree.count(info.type)) return failure(name + " appears twice");
      tree[info.type] = LumpView{payload, info.size / info.elementSize};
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
    if (!tree.count(uint32_t(type))) {
      return failure(std::string("required lump ") + lumpName(uint32_t(type)) + " is missing");
    }
    for (const LumpInfo& info : out.lumps) {
      if (info.type == uint32_t(type) && info.elementSize != elementSize) {
        return failure(std::string("lump ") + lumpName(info.type) + " has element size " +
                       std::to_string(info.elementSize) + ", expected " + std::to_string(elementSize));
      }
    }
  }
  return DecodeStatus{};
}

// --- one decoder per tree lump: records into the tree, nothing checked between them ------

DecodeStatus decodeInfo(LumpView lump, uint64_t nodeCount, Tree& tree) {
  if (lump.count != 1) return failure("info lump must hold exactly one record");
  ByteReader r(lump.bytes);
  tree.epsilon = r.f64();
  const uint32_t root = r.u32();
  if (!r.ok()) return readFailure("info", r);
  // The root is implied by the nodes lump; the field only confirms it.
  if (nodeCount == 0 ? root != kNoNode : root != 0)
    return failure("info: root node must be 0 (or none for an empty tree)");
  return DecodeStatus{};
}

DecodeStatus decodePlanes(LumpView lump, std::vector<Plane>& planes) {
  ByteReader r(lump.bytes);
  planes.clear();
  planes.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    const Vec3 normal = r.vec3();
    planes.push_back(Plane{normal, r.f64()});
  }
  return r.ok() ? DecodeStatus{} : readFailure("planes", r);
}

DecodeStatus decodeVertices(LumpView lump, std::vector<Vertex>& vertices) {
  ByteReader r(lump.bytes);
  vertices.clear();
  vertices.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    Vertex& v = vertices.emplace_back();
    v.position = r.vec3();
    v.normal = r.vec3();
    const double u = r.f64();
    v.uv = Vec2{u, r.f64()};
  }
  return r.ok() ? DecodeStatus{} : readFailure("vertices", r);
}

DecodeStatus decodeMaterials(LumpView lump, std::span<const uint8_t> strings, std::vector<std::string>& materials) {
  ByteReader r(lump.bytes);
  materials.resize(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    if (!readTerminatedString(strings, r.u32(), materials[i])) {
      return failure(at("materials", i) + ": name offset is outside the string lump or unterminated");
    }
  }
  return r.ok() ? DecodeStatus{} : readFailure("materials", r);
}

DecodeStatus decodeBrushes(LumpView lump, std::span<const uint8_t> strings, std::vector<BrushRecord>& brushes) {
  ByteReader r(lump.bytes);
  brushes.resize(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    BrushRecord& b = brushes[i];
    if (!readTerminatedString(strings, r.u32(), b.name)) {
      return failure(at("brushes", i) + ": name offset is outside the string lump or unterminated");
    }
    b.firstSourcePolygon = r.u32();
    b.sourcePolygonCount = r.u32();
  }
  return r.ok() ? DecodeStatus{} : readFailure("brushes", r);
}

// Version 2: one record per brush.
DecodeStatus decodeBrushContents(LumpView lump, std::vector<BrushRecord>& brushes) {
  if (lump.count != brushes.size()) {
    return failure("brush_contents lump holds " + std::to_string(lump.count) + " records for " +
                   std::to_string(brushes.size()) + " brushes");
  }
  ByteReader r(lump.bytes);
  for (BrushRecord& b : brushes) b.contents = r.u32();
  return r.ok() ? DecodeStatus{} : readFailure("brush_contents", r);
}

// Version 2: one record per source polygon.
DecodeStatus decodeOutlines(LumpView lump, uint64_t sourceCount, std::vector<Outline>& outlines) {
  if (lump.count != sourceCount) {
    return failure("outlines lump holds " + std::to_string(lump.count) + " records for " + std::to_string(sourceCount) +
                   " source polygons");
  }
  ByteReader r(lump.bytes);
  outlines.clear();
  outlines.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    const uint32_t first = r.u32();
    outlines.push_back(Outline{first, r.u32()});
  }
  return r.ok() ? DecodeStatus{} : readFailure("outlines", r);
}

DecodeStatus decodeOutlineVertices(LumpView lump, std::vector<Vec3>& positions) {
  ByteReader r(lump.bytes);
  positions.clear();
  positions.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) positions.push_back(r.vec3());
  return r.ok() ? DecodeStatus{} : readFailure("outline_vertices", r);
}

DecodeStatus decodeSourcePolygons(LumpView lump, std::vector<SourcePolygon>& sources) {
  ByteReader r(lump.bytes);
  sources.clear();
  sources.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    SourcePolygon& s = sources.emplace_back();
    s.brush = r.u32();
    s.material = r.u32();
    s.plane = r.u32();
    s.attributes = r.u32();
  }
  return r.ok() ? DecodeStatus{} : readFailure("source_polygons", r);
}

DecodeStatus decodeNodes(LumpView lump, std::vector<Node>& nodes) {
  ByteReader r(lump.bytes);
  nodes.clear();
  nodes.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    Node& n = nodes.emplace_back();
    n.plane = r.u32();
    n.back = r.u32();
    n.front = r.u32();
    n.firstFragment = r.u32();
    n.sameCount = r.u32();
    n.oppositeCount = r.u32();
  }
  return r.ok() ? DecodeStatus{} : readFailure("nodes", r);
}

Fragment readFragment(ByteReader& r) {
  Fragment f;
  f.firstVertex = r.u32();
  f.vertexCount = r.u32();
  f.sourcePolygon = r.u32();
  f.node = r.u32();
  return f;
}

DecodeStatus decodeFragments(LumpView lump, std::vector<Fragment>& fragments) {
  ByteReader r(lump.bytes);
  fragments.clear();
  fragments.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) fragments.push_back(readFragment(r));
  return r.ok() ? DecodeStatus{} : readFailure("fragments", r);
}

// Version 3: the records as stored (contents, the slot they name); validateGbsp compares
// them with the tree's slots.
DecodeStatus decodeLeaves(LumpView lump, uint32_t version, std::vector<Leaf>& leaves) {
  ByteReader r(lump.bytes);
  leaves.resize(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    Leaf& leaf = leaves[i];
    leaf.contents = r.u32();
    leaf.node = r.u32();
    const uint32_t flags = r.u32();
    if (flags & ~(version >= 4 ? kLeafFront | kLeafOutside : kLeafFront)) {
      return failure(
          at("leaves", i) + ": flags " + std::to_string(flags) +
          (version >= 4 ? " set bits other than 1 (front) and 2 (outside)" : " is neither 0 (back) nor 1 (front)"));
    }
    leaf.front = (flags & kLeafFront) != 0;
    leaf.outside = (flags & kLeafOutside) != 0;
  }
  return r.ok() ? DecodeStatus{} : readFailure("leaves", r);
}

// Version 4.
DecodeStatus decodeHiddenFragments(LumpView lump, std::vector<HiddenFragment>& hidden) {
  ByteReader r(lump.bytes);
  hidden.resize(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    HiddenFragment& h = hidden[i];
    h.fragment = readFragment(r);
    const uint32_t flags = r.u32();
    if (flags & ~(kHiddenOpposite | kHiddenFacedOutside)) {
      return failure(at("hidden_fragments", i) + ": flags " + std::to_string(flags) +
                     " set bits other than 1 (opposite) and 2 (faced outside)");
    }
    h.opposite = (flags & kHiddenOpposite) != 0;
    h.facedOutside = (flags & kHiddenFacedOutside) != 0;
  }
  return r.ok() ? DecodeStatus{} : readFailure("hidden_fragments", r);
}

// The tree lumps of `bytes`, parsed into `out` (leaves as their stored records).
DecodeStatus decodeLumps(std::span<const uint8_t> bytes, GbspFile& out) {
  std::map<uint32_t, LumpView> lumps;
  DecodeStatus status = decodeDirectory(bytes, out, lumps);
  if (!status.ok) return status;
  auto view = [&](LumpType t) { return lumps[uint32_t(t)]; };
  const uint32_t version = out.version;
  Tree& tree = out.tree;
  const std::span<const uint8_t> strings = view(LumpType::Strings).bytes;
  auto run = [&](DecodeStatus next) {
    if (status.ok) status = std::move(next);
  };
  run(decodeInfo(view(LumpType::Info), view(LumpType::Nodes).count, tree));
  if (status.ok) run(decodePlanes(view(LumpType::Planes), tree.planes));
  if (status.ok) run(decodeVertices(view(LumpType::Vertices), tree.vertices));
  if (status.ok) run(decodeMaterials(view(LumpType::Materials), strings, tree.materials));
  if (status.ok) run(decodeBrushes(view(LumpType::Brushes), strings, tree.brushes));
  if (version >= 2) {
    if (status.ok) run(decodeBrushContents(view(LumpType::BrushContents), tree.brushes));
    if (status.ok) run(decodeOutlines(view(LumpType::Outlines), view(LumpType::SourcePolygons).count, tree.outlines));
    if (status.ok) run(decodeOutlineVertices(view(LumpType::OutlineVertices), tree.outlineVertices));
  }
  if (status.ok) run(decodeSourcePolygons(view(LumpType::SourcePolygons), tree.sourcePolygons));
  if (status.ok) run(decodeNodes(view(LumpType::Nodes), tree.nodes));
  if (status.ok) run(decodeFragments(view(LumpType::Fragments), tree.fragments));
  if (version >= 3 && status.ok) run(decodeLeaves(view(LumpType::Leaves), version, tree.leaves));
  if (version >= 4 && status.ok) run(decodeHiddenFragments(view(LumpType::HiddenFragments), tree.hiddenFragments));
  return status;
}

// A validated tree made whole: the leaves numbered from its shape (their stored contents
// kept), and outlines that are all empty (written from a version 1 tree) read as none.
DecodeStatus completeTree(GbspFile& file) {
  Tree& tree = file.tree;
  std::vector<Leaf> stored = std::move(tree.leaves);
  if (!attachLeaves(tree)) return failure("nodes: too many nodes for the leaf numbering");
  if (file.version >= 3) {
    for (size_t i = 0; i < tree.leaves.size(); ++i) {
      tree.leaves[i].contents = stored[i].contents;
      tree.leaves[i].outside = stored[i].outside;
    }
  }
  const bool anyOutline =
      std::any_of(tree.outlines.begin(), tree.outlines.end(), [](const Outline& o) { return o.vertexCount > 0; });
  if (!anyOutline) {
    tree.outlines.clear();
    tree.outlineVertices.clear();
  }
  return DecodeStatus{};
}

// The container and its tree lumps; the optional lumps are kept as they are.
DecodeStatus decodeContainer(std::span<const uint8_t> bytes, GbspFile& out) {
  out = GbspFile{};
  DecodeStatus status = decodeLumps(bytes, out);
  if (status.ok) status = validateGbsp(out);
  if (status.ok) status = completeTree(out);
  return status;
}

constexpr size_t kModelsHeaderSize = 8;  // u32 model_count, u32 reserved
constexpr size_t kModelRecordSize = 40;  // u32 entity, u32 reserved, f64 origin[3], u64 size
constexpr uint32_t kMaxModels = 1u << 20;

size_t paddedTo8(size_t size) { return (size + 7) & ~size_t(7); }

DecodeStatus decodeModels(std::span<const uint8_t> bytes, uint32_t version, std::vector<Submodel>& models) {
  if (bytes.size() < kModelsHeaderSize) {
    return failure("lump models is " + std::to_string(bytes.size()) + " bytes, shorter than its 8-byte header");
  }
  ByteReader lump(bytes);
  const uint32_t count = lump.u32();
  if (lump.u32() != 0) return failure("lump models: reserved header field is not zero");
  if (count > kMaxModels || uint64_t(count) * kModelRecordSize > bytes.size() - kModelsHeaderSize) {
    return failure("lump models lists " + std::to_string(count) + " models, more than its " +
                   std::to_string(bytes.size()) + " bytes can hold");
  }
  for (uint32_t k = 0; k < count; ++k) {
    const std::string name = "lump models, model " + std::to_string(k + 1);
    if (lump.remaining() < kModelRecordSize) return failure(name + ": the lump ends inside its record");
    Submodel model;
    model.entity = lump.u32();
    if (lump.u32() != 0) return failure(name + ": reserved field is not zero");
    model.origin = lump.vec3();
    if (!isFinite(model.origin)) return failure(name + ": origin is not finite");
    const uint64_t size = lump.u64();
    if (size > lump.remaining()) {
      return failure(name + ": its tree of " + std::to_string(size) + " bytes runs past the lump's end");
    }
    GbspFile file;
    const DecodeStatus status = decodeContainer(lump.bytes(size_t(size)), file);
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
    const size_t end = lump.offset();
    for (uint8_t padding : lump.bytes(std::min(paddedTo8(end), bytes.size()) - end)) {
      if (padding != 0) return failure(name + ": padding after its tree is not zero");
    }
  }
  if (!lump.ok()) return readFailure("models", lump);
  if (lump.remaining() != 0) {
    return failure("lump models holds " + std::to_string(lump.remaining()) + " bytes after its last model");
  }
  return DecodeStatus{};
}

}  // namespace

bool walkTreeLinks(std::span<const Node> nodes, TreeLinks* links,
                   const std::function<bool(const LinkIssue&)>& onIssue) {
  const size_t n = nodes.size();
  if (links) {
    links->order.clear();
    links->order.reserve(n);
    links->back.assign(n, kNoNode);
    links->front.assign(n, kNoNode);
    links->parent.assign(n, kNoNode);
    links->entry.assign(n, kNoNode);
  }
  if (n == 0) return true;
  bool clean = true;
  auto report = [&](const LinkIssue& issue) {
    clean = false;
    return onIssue(issue);
  };
  std::vector<uint8_t> reached(n, 0);
  std::vector<uint32_t> stack{0};
  reached[0] = 1;
  uint32_t position = 0;
  while (!stack.empty()) {
    const uint32_t x = stack.back();
    stack.pop_back();
    if (links) {
      links->entry[x] = position;
      links->order.push_back(x);
    }
    if (position != x && !report({LinkIssueKind::NotPreOrder, x, kNoNode, false, position})) return false;
    ++position;
    uint32_t accepted[2] = {kNoNode, kNoNode};
    const uint32_t children[2] = {nodes[x].back, nodes[x].front};
    for (int k = 0; k < 2; ++k) {
      const uint32_t c = children[k];
      if (isLeaf(c)) continue;
      const bool front = k == 1;
      if (c >= n) {
        if (!report({LinkIssueKind::ChildOutOfRange, x, c, front, 0})) return false;
        continue;
      }
      if (reached[c]) {
        if (!report({LinkIssueKind::ChildReachedTwice, x, c, front, 0})) return false;
        continue;
      }
      if (c < x && !report({LinkIssueKind::ChildBeforeParent, x, c, front, 0})) return false;
      reached[c] = 1;
      accepted[k] = c;
      if (links) links->parent[c] = x;
    }
    if (links) {
      links->back[x] = accepted[0];
      links->front[x] = accepted[1];
    }
    if (accepted[1] != kNoNode) stack.push_back(accepted[1]);
    if (accepted[0] != kNoNode) stack.push_back(accepted[0]);
  }
  for (uint32_t x = 0; x < n; ++x) {
    if (!reached[x] && !report({LinkIssueKind::Unreachable, x, kNoNode, false, 0})) return false;
  }
  return clean;
}

DecodeStatus validateGbsp(const GbspFile& file) {
  const Tree& tree = file.tree;
  if (!(tree.epsilon > 0.0) || !std::isfinite(tree.epsilon))
    return failure("info: epsilon is not a positive finite number");

  for (size_t i = 0; i < tree.planes.size(); ++i) {
    const Plane& p = tree.planes[i];
    if (!isFinite(p.normal) || !std::isfinite(p.distance) || !(std::abs(length(p.normal) - 1.0) < 1e-6)) {
      return failure(at("planes", i) + ": not a finite plane with a unit normal");
    }
  }
  // Coordinates within ±kMaxCoordinateMagnitude (every reader keeps to it), so that volumes,
  // box traces and the glTF export's 32-bit floats stay finite.
  auto withinLimit = [](const Vec3& p) {
    return std::abs(p.x) <= kMaxCoordinateMagnitude && std::abs(p.y) <= kMaxCoordinateMagnitude &&
           std::abs(p.z) <= kMaxCoordinateMagnitude;
  };
  const std::string beyond = " is beyond ±" + formatNumber(kMaxCoordinateMagnitude) + " (the coordinate limit)";
  for (size_t i = 0; i < tree.vertices.size(); ++i) {
    const Vertex& v = tree.vertices[i];
    if (!isFinite(v.position)) return failure(at("vertices", i) + ": position is not finite");
    if (!withinLimit(v.position)) return failure(at("vertices", i) + ": position" + beyond);
    if (!isFinite(v.normal)) return failure(at("vertices", i) + ": normal is not finite");
    if (!std::isfinite(v.uv.u) || !std::isfinite(v.uv.v)) {
      return failure(at("vertices", i) + ": texture coordinate is not finite");
    }
    if (!(std::abs(v.uv.u) <= kMaxCoordinateMagnitude && std::abs(v.uv.v) <= kMaxCoordinateMagnitude)) {
      return failure(at("vertices", i) + ": texture coordinate" + beyond);
    }
  }

  const uint64_t sourceCount = tree.sourcePolygons.size();
  for (size_t i = 0; i < tree.brushes.size(); ++i) {
    const BrushRecord& b = tree.brushes[i];
    if (uint64_t(b.firstSourcePolygon) + b.sourcePolygonCount > sourceCount) {
      return failure(at("brushes", i) + ": source polygon range is out of bounds");
    }
  }
  for (size_t i = 0; i < tree.brushes.size(); ++i) {
    if (tree.brushes[i].contents >= kContentsCount) {
      return failure(at("brush_contents", i) + ": unknown contents " + std::to_string(tree.brushes[i].contents));
    }
  }
  for (size_t i = 0; i < tree.outlines.size(); ++i) {
    const Outline& o = tree.outlines[i];
    if (uint64_t(o.firstVertex) + o.vertexCount > tree.outlineVertices.size()) {
      return failure(at("outlines", i) + ": vertex range is out of bounds");
    }
  }
  for (size_t i = 0; i < tree.outlineVertices.size(); ++i) {
    if (!isFinite(tree.outlineVertices[i])) return failure(at("outline_vertices", i) + ": position is not finite");
    if (!withinLimit(tree.outlineVertices[i])) return failure(at("outline_vertices", i) + ": position" + beyond);
  }

  for (size_t i = 0; i < tree.sourcePolygons.size(); ++i) {
    const SourcePolygon& s = tree.sourcePolygons[i];
    if (s.brush >= tree.brushes.size()) return failure(at("source_polygons", i) + ": brush index out of range");
    if (s.material != 0xFFFFFFFFu && s.material >= tree.materials.size()) {
      return failure(at("source_polygons", i) + ": material index out of range");
    }
    if (s.plane >= tree.planes.size()) return failure(at("source_polygons", i) + ": plane index out of range");
  }

  // Nodes: each names a plane and a fragment range; the links must make a tree rooted at
  // node 0 in which every child comes after its parent (the numbering need not be exactly
  // pre-order; the oracle reports that).
  const uint64_t fragmentCount = tree.fragments.size();
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    const Node& n = tree.nodes[i];
    if (n.plane >= tree.planes.size()) return failure(at("nodes", i) + ": plane index out of range");
    if (uint64_t(n.firstFragment) + n.sameCount + n.oppositeCount > fragmentCount) {
      return failure(at("nodes", i) + ": fragment range is out of bounds");
    }
  }
  std::string linkError;
  walkTreeLinks(tree.nodes, nullptr, [&](const LinkIssue& issue) {
    switch (issue.kind) {
      case LinkIssueKind::NotPreOrder:
        return true;
      case LinkIssueKind::Unreachable:
        linkError = at("nodes", issue.node) + ": not reachable from the root";
        return false;
      case LinkIssueKind::ChildReachedTwice:
        if (issue.child > issue.node) {
          linkError = at("nodes", issue.node) + ": child " + std::to_string(issue.child) + " has two parents";
          return false;
        }
        break;
      case LinkIssueKind::ChildOutOfRange:
      case LinkIssueKind::ChildBeforeParent:
        break;
    }
    linkError = at("nodes", issue.node) + ": child " + std::to_string(issue.child) + " is not a later node (pre-order)";
    return false;
  });
  if (!linkError.empty()) return failure(linkError);

  for (size_t i = 0; i < tree.fragments.size(); ++i) {
    const Fragment& f = tree.fragments[i];
    if (f.vertexCount < 3) return failure(at("fragments", i) + ": has fewer than 3 vertices");
    if (uint64_t(f.firstVertex) + f.vertexCount > tree.vertices.size()) {
      return failure(at("fragments", i) + ": vertex range is out of bounds");
    }
    if (f.sourcePolygon >= sourceCount) return failure(at("fragments", i) + ": source polygon index out of range");
    if (f.node >= tree.nodes.size()) return failure(at("fragments", i) + ": node index out of range");
    const Node& n = tree.nodes[f.node];
    if (i < n.firstFragment || i >= uint64_t(n.firstFragment) + n.sameCount + n.oppositeCount) {
      return failure(at("fragments", i) + ": not inside the fragment range of its node " + std::to_string(f.node));
    }
  }

  // Leaves: every empty child slot, numbered in pre-order of the shape checked above. From
  // version 3 each record gives its contents and names its slot; versions 1 and 2 have no
  // records (their leaves read as empty).
  if (tree.nodes.size() >= kMaxTreeIndex) return failure("nodes: too many nodes for the leaf numbering");
  if (file.version >= 3 || !tree.leaves.empty()) {
    const uint64_t slots = tree.nodes.size() + 1;  // a tree of n nodes has n + 1 empty child slots
    if (tree.leaves.size() != slots) {
      return failure("leaves lump holds " + std::to_string(tree.leaves.size()) + " records for the tree's " +
                     std::to_string(slots) + " empty child slots");
    }
    std::string leafError;
    uint64_t i = 0;
    forEachLeafSlot(tree.nodes, [&](uint32_t, uint32_t node, bool front) {
      const Leaf& leaf = tree.leaves[i];
      if (leafError.empty() && leaf.contents >= kContentsCount) {
        leafError = at("leaves", i) + ": unknown contents " + std::to_string(leaf.contents);
      }
      if (leafError.empty() && (leaf.node != node || leaf.front != front)) {
        auto nodeName = [](uint32_t x) { return x == kNoNode ? std::string("none") : std::to_string(x); };
        leafError = at("leaves", i) + ": names the " + (leaf.front ? "front" : "back") + " slot of node " +
                    nodeName(leaf.node) + ", but pre-order leaf " + std::to_string(i) + " is the " +
                    (front ? "front" : "back") + " slot of node " + nodeName(node);
      }
      ++i;
    });
    if (!leafError.empty()) return failure(leafError);
  }

  // Hidden fragments: the same checks as drawn ones, ordered by node (the oracle puts each
  // back into the part of its node its flag names).
  for (size_t i = 0; i < tree.hiddenFragments.size(); ++i) {
    const Fragment& f = tree.hiddenFragments[i].fragment;
    if (f.vertexCount < 3) return failure(at("hidden_fragments", i) + ": has fewer than 3 vertices");
    if (uint64_t(f.firstVertex) + f.vertexCount > tree.vertices.size()) {
      return failure(at("hidden_fragments", i) + ": vertex range is out of bounds");
    }
    if (f.sourcePolygon >= sourceCount) {
      return failure(at("hidden_fragments", i) + ": source polygon index out of range");
    }
    if (f.node >= tree.nodes.size()) return failure(at("hidden_fragments", i) + ": node index out of range");
    if (i > 0 && f.node < tree.hiddenFragments[i - 1].fragment.node) {
      return failure(at("hidden_fragments", i) + ": not in node order");
    }
  }
  return DecodeStatus{};
}

ExtraLump encodeModelsLump(std::span<const Submodel> models) {
  ByteWriter w;
  w.u32(static_cast<uint32_t>(models.size()));
  w.u32(0);
  for (const Submodel& model : models) {
    const std::vector<uint8_t> tree = encodeGbsp(model.tree);
    w.u32(model.entity);
    w.u32(0);
    w.vec3Canonical(model.origin);
    w.u64(tree.size());
    w.bytes(tree);
    w.zeros(paddedTo8(w.size()) - w.size());
  }
  return ExtraLump{uint32_t(LumpType::Models), 1, w.take()};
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
