// The .gbsp encoder: the container (header, directory, the tree's lumps, checksums), the
// models lump, the optional lumps of a GbspFile through their codecs, and the canonical bytes.
// The on-disk records are written field by field in little-endian order here (through
// gbsp/gbspfile/byte_codec.h) and in the other sources of this folder, nowhere else.
#include <algorithm>
#include <cstring>
#include <future>

#include "gbsp/gbspfile/areas_lump.h"
#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/crc32.h"
#include "gbsp/gbspfile/entity_lump.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/gbspfile/gbsp_records.h"
#include "gbsp/gbspfile/visibility_lump.h"
#include "gbsp/io/file_io.h"

namespace gbsp {

using namespace gbspfile_detail;

namespace {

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
  // Bytes whose CRC-32 the caller computed (`checksum`), written straight to the sink.
  void appendChecksummed(std::span<const uint8_t> data, uint32_t checksum) {
    flush();
    crc_ = crc32Combine(crc_, checksum, data.size());
    sink_.append(data);
    flushed_ += data.size();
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

// A writer into memory the caller sized.
struct RawOutput {
  uint8_t* at;
  void append(const uint8_t* data, size_t size) {
    std::memcpy(at, data, size);
    at += size;
  }
};

// Writes `records`, each `recordSize` bytes by `encode(writer, record)`, in chunks: a helper
// thread encodes the next chunk and takes its checksum while this one hands the last one to the
// sink (for the large lumps, the vertices: the encoding and the sink's copy overlap). The
// bytes are those of encoding the records one by one.
template <class Record, class Encode>
void writeRecords(BufferedSinkOutput& out, std::span<const Record> records, size_t recordSize, Encode encode) {
  constexpr size_t kChunkBytes = size_t(4) << 20;
  const size_t perChunk = std::max<size_t>(1, kChunkBytes / recordSize);
  const size_t chunks = (records.size() + perChunk - 1) / perChunk;
  std::vector<uint8_t> buffers[2];
  auto encodeChunk = [&](size_t chunk) {
    const size_t first = chunk * perChunk, count = std::min(perChunk, records.size() - first);
    std::vector<uint8_t>& bytes = buffers[chunk % 2];
    bytes.resize(count * recordSize);
    BasicByteWriter<RawOutput> w(RawOutput{bytes.data()});
    for (const Record& record : records.subspan(first, count)) encode(w, record);
    return crc32(bytes);
  };
  if (chunks == 0) return;
  uint32_t checksum = encodeChunk(0);
  for (size_t chunk = 0; chunk < chunks; ++chunk) {
    std::future<uint32_t> next;  // none for the last chunk: a one-chunk lump stays on this thread
    if (chunk + 1 < chunks) next = std::async(std::launch::async, encodeChunk, chunk + 1);
    out.appendChecksummed(buffers[chunk % 2], checksum);
    if (next.valid()) checksum = next.get();
  }
}

// Calls visit(child, node, front) for every child slot that holds no node, in the pre-order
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
    case LumpType::Areas:
      return "areas";
    case LumpType::BrushQuake2Contents:
      return "brush_quake2_contents";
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
  // A record per position, its normal and UV from the attribute table (zeros when it is empty);
  // the records are the table's own elements, so a record's address gives its index.
  const Vec3* const firstPosition = tree.vertices.data();
  const std::span<const VertexAttributes> attributes(tree.vertexAttributes);
  writeRecords(out, std::span<const Vec3>(tree.vertices), kVertexSize, [&](auto& writer, const Vec3& position) {
    const VertexAttributes a = attributes.empty() ? VertexAttributes{} : attributes[&position - firstPosition];
    writer.vec3Canonical(position);
    writer.vec3Canonical(a.normal);
    writer.f64Canonical(a.uv.u);
    writer.f64Canonical(a.uv.v);
  });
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
    writeRecords(out, std::span<const Vec3>(tree.outlineVertices), kOutlineVertexSize,
                 [](auto& writer, const Vec3& v) { writer.vec3Canonical(v); });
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

std::vector<ExtraLump> encodeOptionalLumps(const GbspFile& file) {
  std::vector<ExtraLump> lumps;
  if (file.entities) lumps.push_back({uint32_t(LumpType::Entities), 1, entity::encodeEntityLump(*file.entities)});
  if (!file.visibility.empty()) {
    lumps.push_back({uint32_t(LumpType::ClusterVisibility), 1, encodeVisibilityLump(file.visibility)});
  }
  if (!file.models.empty()) lumps.push_back(encodeModelsLump(file.models));
  if (!file.areas.empty()) lumps.push_back({uint32_t(LumpType::Areas), 1, encodeAreasLump(file.areas)});
  if (!file.brushQuake2Contents.empty()) {
    lumps.push_back(
        {uint32_t(LumpType::BrushQuake2Contents), 1, encodeBrushQuake2ContentsLump(file.brushQuake2Contents)});
  }
  if (file.provenance) {
    lumps.push_back(
        {uint32_t(LumpType::Provenance), 1, std::vector<uint8_t>(file.provenance->begin(), file.provenance->end())});
  }
  lumps.insert(lumps.end(), file.unknown.begin(), file.unknown.end());
  return lumps;
}

uint64_t encodeGbsp(const GbspFile& file, ByteSink& sink) {
  return encodeGbsp(file.tree, encodeOptionalLumps(file), sink);
}

std::vector<uint8_t> encodeGbsp(const GbspFile& file) { return encodeGbsp(file.tree, encodeOptionalLumps(file)); }

std::vector<uint8_t> canonicalBytes(const GbspFile& file) {
  std::vector<ExtraLump> lumps = encodeOptionalLumps(file);
  std::erase_if(lumps, [](const ExtraLump& lump) { return lump.type == uint32_t(LumpType::Provenance); });
  return encodeGbsp(file.tree, lumps);
}

std::string provenanceText(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::string text;
  for (const auto& [key, value] : entries) text += key + "=" + value + "\n";
  return text;
}

}  // namespace gbsp
