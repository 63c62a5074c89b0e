// The validating .gbsp decoder (which also reads versions 1 to 3), in three steps: the header
// and directory; one decoder per lump that only parses its records into the tree (and fails
// only on what the tree cannot hold: a record count that does not match the lump it
// parallels, a name that is not in the string lump, unknown flag bits); then validateGbsp
// (gbsp_validate.cpp), one pass over the decoded tree that checks what the records say. Then
// the optional lumps, each through its codec: the models (each a tree decoded the same way),
// the entity lump, the visibility, the provenance; lumps of other types are kept as bytes.
#include <algorithm>
#include <cstring>
#include <map>

#include "gbsp/gbspfile/areas_lump.h"
#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/crc32.h"
#include "gbsp/gbspfile/entity_lump.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/gbspfile/gbsp_records.h"
#include "gbsp/gbspfile/visibility_lump.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp {

using namespace gbspfile_detail;

namespace {

DecodeStatus failure(std::string message) { return decodeFailure(std::move(message)); }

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

// A lump other than the tree's, as it lies in the file.
struct OptionalLump {
  uint32_t type = 0;
  uint32_t elementSize = 1;
  std::span<const uint8_t> bytes;
};

// Reads the header and the directory, checks every entry (inside the file, past the
// directory, a whole number of elements, its checksum), lists the optional lumps in
// `optional` and gives each tree lump of this version its view in `tree`.
DecodeStatus decodeDirectory(std::span<const uint8_t> bytes, GbspFile& out, std::map<uint32_t, LumpView>& tree,
                             std::vector<OptionalLump>& optional) {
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
      optional.push_back(OptionalLump{info.type, info.elementSize, payload});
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

// The positions, and the attribute table only when some vertex has a normal or a UV (else it
// stays empty, as the compile leaves it for an attribute-free level).
DecodeStatus decodeVertices(LumpView lump, std::vector<Vec3>& positions, std::vector<VertexAttributes>& attributes) {
  ByteReader r(lump.bytes);
  positions.clear();
  attributes.clear();
  positions.reserve(size_t(lump.count));
  for (uint64_t i = 0; i < lump.count; ++i) {
    positions.push_back(r.vec3());
    VertexAttributes a;
    a.normal = r.vec3();
    const double u = r.f64();
    a.uv = Vec2{u, r.f64()};
    if (attributes.empty() && hasAttributes(a)) {
      attributes.reserve(size_t(lump.count));
      attributes.resize(size_t(i));
    }
    if (!attributes.empty() || hasAttributes(a)) attributes.push_back(a);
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
DecodeStatus decodeLumps(std::span<const uint8_t> bytes, GbspFile& out, std::vector<OptionalLump>& optional) {
  std::map<uint32_t, LumpView> lumps;
  DecodeStatus status = decodeDirectory(bytes, out, lumps, optional);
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
  if (status.ok) run(decodeVertices(view(LumpType::Vertices), tree.vertices, tree.vertexAttributes));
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

// The container and its tree lumps; the optional lumps are listed as they lie in the file.
DecodeStatus decodeContainer(std::span<const uint8_t> bytes, GbspFile& out, std::vector<OptionalLump>& optional) {
  out = GbspFile{};
  DecodeStatus status = decodeLumps(bytes, out, optional);
  if (status.ok) status = validateGbsp(out);
  if (status.ok) status = completeTree(out);
  return status;
}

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
    std::vector<OptionalLump> optional;
    const DecodeStatus status = decodeContainer(lump.bytes(size_t(size)), file, optional);
    if (!status.ok) return failure(name + ": " + status.message);
    if (file.version != version) {
      return failure(name + ": its tree is version " + std::to_string(file.version) + ", the file version " +
                     std::to_string(version));
    }
    if (!optional.empty()) {
      return failure(name + ": its tree holds optional lumps (" + lumpName(optional.front().type) +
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

// "lump NAME (type N)", as the directory names a lump.
std::string lumpLabel(uint32_t type) {
  return std::string("lump ") + lumpName(type) + " (type " + std::to_string(type) + ")";
}

// The optional lumps of a decoded tree, each through its codec into `out`; a lump of a type
// none knows is kept as bytes. A file holding both visibility lumps is read by its cluster
// lump (type 20); the leaf rows (type 18) are then left unread.
DecodeStatus decodeOptionalLumps(const std::vector<OptionalLump>& optional, GbspFile& out) {
  const bool hasClusterRows = std::any_of(optional.begin(), optional.end(),
                                          [](const OptionalLump& lump) { return lump.type == kClusterVisibilityLump; });
  bool seenModels = false, seenVisibility = false;
  for (const OptionalLump& lump : optional) {
    if (lump.type == kLeafVisibilityLump && hasClusterRows) continue;
    const LumpType type = static_cast<LumpType>(lump.type);
    const bool known = type == LumpType::Entities || type == LumpType::Provenance || type == LumpType::Models ||
                       type == LumpType::Areas || type == LumpType::BrushQuake2Contents ||
                       lump.type == kClusterVisibilityLump || lump.type == kLeafVisibilityLump;
    if (!known) {
      out.unknown.push_back(
          ExtraLump{lump.type, lump.elementSize, std::vector<uint8_t>(lump.bytes.begin(), lump.bytes.end())});
      continue;
    }
    if (type == LumpType::Models) {
      if (seenModels) return failure("lump models appears twice");
      seenModels = true;
    }
    if (lump.elementSize != 1) {
      return failure(type == LumpType::Models
                         ? "lump models has element size " + std::to_string(lump.elementSize) + ", expected 1"
                         : lumpLabel(lump.type) + " has element size " + std::to_string(lump.elementSize) +
                               ", expected 1");
    }
    DecodeStatus status;
    if (type == LumpType::Models) {
      status = decodeModels(lump.bytes, out.version, out.models);
    } else if (type == LumpType::Entities) {
      if (out.entities) return failure(lumpLabel(lump.type) + " appears twice");
      out.entities.emplace();
      status = entity::decodeEntityLump(lump.bytes, *out.entities);
    } else if (type == LumpType::Areas) {
      if (!out.areas.empty()) return failure(lumpLabel(lump.type) + " appears twice");
      status = decodeAreasLump(lump.bytes, static_cast<uint32_t>(out.tree.leaves.size()), out.areas);
      if (status.ok && out.areas.empty()) status = failure("holds no leaf");
      if (!status.ok) status.message = lumpLabel(lump.type) + ": " + status.message;
    } else if (type == LumpType::BrushQuake2Contents) {
      if (!out.brushQuake2Contents.empty()) return failure(lumpLabel(lump.type) + " appears twice");
      status = decodeBrushQuake2ContentsLump(lump.bytes, static_cast<uint32_t>(out.tree.brushes.size()),
                                             out.brushQuake2Contents);
      if (status.ok && out.brushQuake2Contents.empty()) status = failure("holds no brush");
      if (!status.ok) status.message = lumpLabel(lump.type) + ": " + status.message;
      for (size_t b = 0; status.ok && b < out.brushQuake2Contents.size(); ++b)
        out.tree.brushes[b].quake2Contents = out.brushQuake2Contents[b];
    } else if (type == LumpType::Provenance) {
      if (out.provenance) return failure(lumpLabel(lump.type) + " appears twice");
      out.provenance.emplace(lump.bytes.begin(), lump.bytes.end());
    } else {
      if (seenVisibility) return failure(lumpLabel(lump.type) + " appears twice");
      seenVisibility = true;
      status =
          decodeVisibilityLump(lump.type, lump.bytes, static_cast<uint32_t>(out.tree.leaves.size()), out.visibility);
      if (!status.ok) status.message = lumpLabel(lump.type) + ": " + status.message;
    }
    if (!status.ok) return status;
  }
  return {};
}

}  // namespace

std::vector<ModelView> fileModels(const GbspFile& file) {
  std::vector<ModelView> views;
  views.reserve(file.models.size() + 1);
  views.push_back({0, &file.tree, Vec3{}, kNoModelEntity});
  for (size_t k = 0; k < file.models.size(); ++k) {
    const Submodel& model = file.models[k];
    views.push_back({uint32_t(k + 1), &model.tree, model.origin, model.entity});
  }
  return views;
}

DecodeStatus decodeGbsp(std::span<const uint8_t> bytes, GbspFile& out) {
  std::vector<OptionalLump> optional;
  DecodeStatus status = decodeContainer(bytes, out, optional);
  if (!status.ok) return status;
  return decodeOptionalLumps(optional, out);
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
