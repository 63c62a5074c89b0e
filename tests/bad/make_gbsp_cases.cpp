// Writes the .gbsp files of the bad-input corpus (tests/bad/gbsp/) and the .gbsp seeds of the
// decoder's fuzzer (tests/fuzz/corpus/gbsp/). Each bad file is a valid file compiled from a
// small map with one defect put in: a truncation, a wrong header field, a directory entry
// out of range, a corrupted payload, or a record whose index breaks a rule (with the lump's
// checksum recomputed, so that the decoder's later checks are the ones that fire).
// The expected exit codes and messages are in tests/bad/cases.tsv.
//
// Usage: make_gbsp_cases <tests/bad/gbsp folder> <tests/fuzz/corpus/gbsp folder>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/gbspfile/crc32.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/gbspfile/visibility_lump.h"
#include "gbsp/vis/vis.h"

namespace {

using Bytes = std::vector<uint8_t>;

// Two boxes side by side, with a material and texture coordinates: a tree of several nodes
// with fragments, brushes, materials and strings in every lump.
constexpr const char* kSmallMap = R"(o left
v 0 0 0
v 2 0 0
v 2 2 0
v 0 2 0
v 0 0 2
v 2 0 2
v 2 2 2
v 0 2 2
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl stone
f 1/1 4/2 3/3 2/4
f 5/1 6/2 7/3 8/4
f 1/1 2/2 6/3 5/4
f 2/1 3/2 7/3 6/4
f 3/1 4/2 8/3 7/4
f 4/1 1/2 5/3 8/4
o right
v 3 0 0
v 4 0 0
v 4 1 0
v 3 1 0
v 3 0 1
v 4 0 1
v 4 1 1
v 3 1 1
usemtl metal
f 9 12 11 10
f 13 14 15 16
f 9 10 14 13
f 10 11 15 14
f 11 12 16 15
f 12 9 13 16
)";

uint32_t getU32(const Bytes& b, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(b[at + i]) << (8 * i);
  return v;
}
uint64_t getU64(const Bytes& b, size_t at) { return getU32(b, at) | (uint64_t(getU32(b, at + 4)) << 32); }
void putU32(Bytes& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = uint8_t(v >> (8 * i));
}
void putU64(Bytes& b, size_t at, uint64_t v) {
  putU32(b, at, uint32_t(v));
  putU32(b, at + 4, uint32_t(v >> 32));
}
void putF64(Bytes& b, size_t at, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  putU64(b, at, bits);
}

// The file as a list of lumps, to change payloads and write a consistent file again.
struct Lump {
  uint32_t type;
  uint32_t elementSize;
  Bytes payload;
};

constexpr size_t kHeader = 16, kEntry = 32;

std::vector<Lump> splitLumps(const Bytes& file) {
  std::vector<Lump> lumps;
  const uint32_t count = getU32(file, 8);
  for (uint32_t i = 0; i < count; ++i) {
    const size_t e = kHeader + kEntry * i;
    const uint64_t offset = getU64(file, e + 8), size = getU64(file, e + 16);
    lumps.push_back(Lump{getU32(file, e), getU32(file, e + 4),
                         Bytes(file.begin() + std::ptrdiff_t(offset), file.begin() + std::ptrdiff_t(offset + size))});
  }
  return lumps;
}

// Lays the lumps out as the encoder does (8-byte aligned, checksums computed).
Bytes joinLumps(const std::vector<Lump>& lumps, uint32_t version = gbsp::kGbspVersion) {
  Bytes out(kHeader + kEntry * lumps.size(), 0);
  std::memcpy(out.data(), "GBSP", 4);
  putU32(out, 4, version);
  putU32(out, 8, uint32_t(lumps.size()));
  for (size_t i = 0; i < lumps.size(); ++i) {
    out.resize((out.size() + 7) & ~size_t(7), 0);
    const size_t e = kHeader + kEntry * i;
    putU32(out, e, lumps[i].type);
    putU32(out, e + 4, lumps[i].elementSize);
    putU64(out, e + 8, out.size());
    putU64(out, e + 16, lumps[i].payload.size());
    putU32(out, e + 24, gbsp::crc32(lumps[i].payload));
    out.insert(out.end(), lumps[i].payload.begin(), lumps[i].payload.end());
  }
  return out;
}

Lump& lumpOf(std::vector<Lump>& lumps, gbsp::LumpType type) {
  for (Lump& l : lumps) {
    if (l.type == uint32_t(type)) return l;
  }
  std::fprintf(stderr, "make_gbsp_cases: the base file has no lump %u\n", unsigned(type));
  std::exit(1);
}

// Offset of directory entry field for the lump of `type` in the encoded file.
size_t entryOf(const Bytes& file, gbsp::LumpType type) {
  const uint32_t count = getU32(file, 8);
  for (uint32_t i = 0; i < count; ++i) {
    if (getU32(file, kHeader + kEntry * i) == uint32_t(type)) return kHeader + kEntry * i;
  }
  std::fprintf(stderr, "make_gbsp_cases: no directory entry for lump %u\n", unsigned(type));
  std::exit(1);
}

// A payload change with checksums recomputed.
Bytes withLumps(const Bytes& base, const std::function<void(std::vector<Lump>&)>& change) {
  std::vector<Lump> lumps = splitLumps(base);
  change(lumps);
  return joinLumps(lumps);
}

// A world box and a func_wall box: a file with one submodel.
constexpr const char* kSubmodelMap = R"({
"classname" "worldspawn"
{
( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1
( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) a 0 0 0 1 1
( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) a 0 0 0 1 1
( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) a 0 0 0 1 1
( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) a 0 0 0 1 1
( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) a 0 0 0 1 1
}
}
{
"classname" "func_wall"
{
( 100 0 0 ) ( 100 1 0 ) ( 100 0 1 ) b 0 0 0 1 1
( 116 0 0 ) ( 116 0 1 ) ( 116 1 0 ) b 0 0 0 1 1
( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) b 0 0 0 1 1
( 0 16 0 ) ( 1 16 0 ) ( 0 16 1 ) b 0 0 0 1 1
( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) b 0 0 0 1 1
( 0 0 16 ) ( 0 1 16 ) ( 1 0 16 ) b 0 0 0 1 1
}
}
)";

// A change of the raw bytes (header, directory, payload without fixing the checksum).
Bytes withBytes(const Bytes& base, const std::function<void(Bytes&)>& change) {
  Bytes copy = base;
  change(copy);
  return copy;
}

void writeFile(const std::filesystem::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "make_gbsp_cases: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

// The tree with fragments `hide` moved out of their nodes' ranges into the hidden fragments
// (a valid file: the decoder checks the records, the oracle checks what they face).
gbsp::Tree withHidden(const gbsp::Tree& tree, std::initializer_list<uint32_t> hide) {
  gbsp::Tree out = tree;
  out.fragments.clear();
  for (size_t n = 0; n < tree.nodes.size(); ++n) {
    const gbsp::Node& node = tree.nodes[n];
    gbsp::Node& changed = out.nodes[n];
    changed.firstFragment = uint32_t(out.fragments.size());
    changed.sameCount = changed.oppositeCount = 0;
    for (uint32_t k = 0; k < node.fragmentCount(); ++k) {
      const uint32_t f = node.firstFragment + k;
      if (std::find(hide.begin(), hide.end(), f) != hide.end()) {
        out.hiddenFragments.push_back({tree.fragments[f], k >= node.sameCount, false});
        continue;
      }
      out.fragments.push_back(tree.fragments[f]);
      ++(k < node.sameCount ? changed.sameCount : changed.oppositeCount);
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_gbsp_cases <tests/bad/gbsp> <tests/fuzz/corpus/gbsp>\n");
    return 2;
  }
  const std::filesystem::path badDir = argv[1], seedDir = argv[2];
  std::filesystem::create_directories(badDir);
  std::filesystem::create_directories(seedDir);

  gbsp::Diagnostics diagnostics;
  const gbsp::Map map = gbsp::parseObj(kSmallMap, "small.obj", diagnostics);
  const gbsp::Tree tree = gbsp::compileMap(map, gbsp::unmergedOptions(), diagnostics).world().tree;
  if (tree.nodes.size() < 3 || tree.fragments.size() < 3) {
    std::fprintf(stderr, "make_gbsp_cases: the small map gave too small a tree\n");
    return 1;
  }
  const Bytes base = gbsp::encodeGbsp(tree);
  using gbsp::LumpType;
  const size_t nodes = entryOf(base, LumpType::Nodes);
  const size_t vertices = entryOf(base, LumpType::Vertices);
  const size_t planes = entryOf(base, LumpType::Planes);
  const uint32_t nodeCount = uint32_t(tree.nodes.size());
  const uint32_t fragmentCount = uint32_t(tree.fragments.size());

  // Seeds for the fuzzer: valid files (the small map, an empty tree, one with an extra lump; and
  // below, one with a submodel).
  writeFile(seedDir / "small.gbsp", base);
  gbsp::Tree emptyTree;
  emptyTree.epsilon = 1e-9;
  writeFile(seedDir / "empty_tree.gbsp", gbsp::encodeGbsp(emptyTree));
  const gbsp::ExtraLump extra{42, 4, {1, 2, 3, 4, 5, 6, 7, 8}};
  writeFile(seedDir / "extra_lump.gbsp", gbsp::encodeGbsp(tree, std::span<const gbsp::ExtraLump>(&extra, 1)));

  struct Case {
    const char* name;
    Bytes bytes;
  };
  const auto node = [](size_t index, size_t field) { return index * 24 + field * 4; };
  const auto fragment = [](size_t index, size_t field) { return index * 16 + field * 4; };
  const Bytes hiddenBase = gbsp::encodeGbsp(withHidden(tree, {0, fragmentCount - 1}));
  const auto hiddenField = [](size_t index, size_t field) { return index * 20 + field * 4; };
  std::vector<Case> cases = {
      {"valid_extra_lump", gbsp::encodeGbsp(tree, std::span<const gbsp::ExtraLump>(&extra, 1))},
      {"empty", Bytes{}},
      {"truncated_header", Bytes(base.begin(), base.begin() + 10)},
      {"wrong_magic", withBytes(base, [](Bytes& b) { b[3] = 'X'; })},
      {"text_file", Bytes{'o', ' ', 'b', 'o', 'x', '\n', 'v', ' ', '0', ' ', '0', ' ', '0', '\n', 'v', ' ', '1'}},
      {"version_0", withBytes(base, [](Bytes& b) { putU32(b, 4, 0); })},
      {"version_5", withBytes(base, [](Bytes& b) { putU32(b, 4, 5); })},
      // Version 1 (no outlines, no brush contents, no leaves) is still read.
      {"valid_version_1",
       [&] {
         std::vector<Lump> lumps = splitLumps(base);
         std::erase_if(lumps, [](const Lump& l) { return l.type >= 10 && l.type <= 14; });
         return joinLumps(lumps, 1);
       }()},
      // Version 2 (no leaves lump) is still read: its leaves decode as empty.
      {"valid_version_2",
       [&] {
         std::vector<Lump> lumps = splitLumps(base);
         std::erase_if(lumps, [](const Lump& l) { return l.type == 13 || l.type == 14; });
         return joinLumps(lumps, 2);
       }()},
      // Version 3 (no hidden fragments, no leaf flags) is still read.
      {"valid_version_3",
       [&] {
         std::vector<Lump> lumps = splitLumps(base);
         std::erase_if(lumps, [](const Lump& l) { return l.type == 14; });
         return joinLumps(lumps, 3);
       }()},
      {"version_3_with_hidden_fragments", joinLumps(splitLumps(base), 3)},
      {"version_3_leaf_outside",
       [&] {
         std::vector<Lump> lumps = splitLumps(base);
         std::erase_if(lumps, [](const Lump& l) { return l.type == 14; });
         putU32(lumpOf(lumps, LumpType::Leaves).payload, 8, 2);
         return joinLumps(lumps, 3);
       }()},
      {"valid_hidden_fragments", hiddenBase},
      {"hidden_fragments_missing", withLumps(base,
                                             [](std::vector<Lump>& l) {
                                               std::erase_if(l, [](const Lump& lump) {
                                                 return lump.type == uint32_t(LumpType::HiddenFragments);
                                               });
                                             })},
      {"hidden_fragment_two_vertices", withLumps(hiddenBase,
                                                 [&](std::vector<Lump>& l) {
                                                   putU32(lumpOf(l, LumpType::HiddenFragments).payload,
                                                          hiddenField(0, 1), 2);
                                                 })},
      {"hidden_fragment_vertex_range_out_of_bounds", withLumps(hiddenBase,
                                                               [&](std::vector<Lump>& l) {
                                                                 putU32(lumpOf(l, LumpType::HiddenFragments).payload,
                                                                        hiddenField(0, 0), 0xFFFFFFF0u);
                                                               })},
      {"hidden_fragment_source_out_of_range", withLumps(hiddenBase,
                                                        [&](std::vector<Lump>& l) {
                                                          putU32(lumpOf(l, LumpType::HiddenFragments).payload,
                                                                 hiddenField(0, 2), 100000);
                                                        })},
      {"hidden_fragment_node_out_of_range", withLumps(hiddenBase,
                                                      [&](std::vector<Lump>& l) {
                                                        putU32(lumpOf(l, LumpType::HiddenFragments).payload,
                                                               hiddenField(0, 3), nodeCount);
                                                      })},
      {"hidden_fragments_not_in_node_order",
       withLumps(hiddenBase,
                 [&](std::vector<Lump>& l) {
                   putU32(lumpOf(l, LumpType::HiddenFragments).payload, hiddenField(1, 3), 0);
                   putU32(lumpOf(l, LumpType::HiddenFragments).payload, hiddenField(0, 3), 1);
                 })},
      {"hidden_fragment_flags_unknown", withLumps(hiddenBase,
                                                  [&](std::vector<Lump>& l) {
                                                    putU32(lumpOf(l, LumpType::HiddenFragments).payload,
                                                           hiddenField(0, 4), 4);
                                                  })},
      {"version_2_with_leaves", joinLumps(splitLumps(base), 2)},
      {"leaves_missing", withLumps(base,
                                   [](std::vector<Lump>& l) {
                                     std::erase_if(
                                         l, [](const Lump& lump) { return lump.type == uint32_t(LumpType::Leaves); });
                                   })},
      {"leaves_count_mismatch", withLumps(base,
                                          [](std::vector<Lump>& l) {
                                            Bytes& p = lumpOf(l, LumpType::Leaves).payload;
                                            p.resize(p.size() - 12);
                                          })},
      {"leaf_contents_unknown",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Leaves).payload, 0, 99); })},
      {"leaf_flags_unknown",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Leaves).payload, 8, 4); })},
      {"leaf_wrong_node",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Leaves).payload, 4, 0xFFFFFFFEu); })},
      {"outlines_count_mismatch", withLumps(base,
                                            [](std::vector<Lump>& l) {
                                              Bytes& p = lumpOf(l, LumpType::Outlines).payload;
                                              p.resize(p.size() - 8);
                                            })},
      {"outline_range_out_of_bounds",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Outlines).payload, 4, 0x7FFFFFFFu); })},
      {"outline_vertex_nan",
       withLumps(base,
                 [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::OutlineVertices).payload, 8, std::nan("")); })},
      {"brush_contents_unknown",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::BrushContents).payload, 0, 99); })},
      {"brush_contents_missing", withLumps(base,
                                           [](std::vector<Lump>& l) {
                                             std::erase_if(l, [](const Lump& lump) {
                                               return lump.type == uint32_t(LumpType::BrushContents);
                                             });
                                           })},
      {"too_many_lumps", withBytes(base, [](Bytes& b) { putU32(b, 8, 100000); })},
      {"no_lumps", withBytes(base, [](Bytes& b) { putU32(b, 8, 0); })},
      {"truncated_directory", Bytes(base.begin(), base.begin() + kHeader + kEntry * 3 + 5)},
      {"truncated_payload", Bytes(base.begin(), base.begin() + std::ptrdiff_t(base.size() / 2))},
      {"truncated_last_byte", Bytes(base.begin(), base.end() - 1)},
      {"lump_offset_out_of_range", withBytes(base, [&](Bytes& b) { putU64(b, nodes + 8, uint64_t(1) << 40); })},
      {"lump_size_out_of_range", withBytes(base, [&](Bytes& b) { putU64(b, nodes + 16, ~uint64_t(0)); })},
      {"lump_offset_plus_size_wraps", withBytes(base,
                                                [&](Bytes& b) {
                                                  putU64(b, nodes + 8, ~uint64_t(0) - 7);
                                                  putU64(b, nodes + 16, 16);
                                                })},
      {"lump_overlaps_directory", withBytes(base, [&](Bytes& b) { putU64(b, planes + 8, 8); })},
      {"element_size_zero", withBytes(base, [&](Bytes& b) { putU32(b, vertices + 4, 0); })},
      {"size_not_multiple", withBytes(base, [&](Bytes& b) { putU64(b, vertices + 16, getU64(b, vertices + 16) - 1); })},
      {"checksum_payload_changed", withBytes(base, [&](Bytes& b) { b[size_t(getU64(b, vertices + 8)) + 3] ^= 0x40; })},
      {"checksum_field_changed", withBytes(base, [&](Bytes& b) { putU32(b, nodes + 24, getU32(b, nodes + 24) ^ 1); })},
      {"missing_nodes_lump", withBytes(base, [&](Bytes& b) { putU32(b, nodes, 99); })},
      {"duplicate_lump", withLumps(base, [](std::vector<Lump>& l) { l.push_back(l[1]); })},
      {"wrong_element_size", withBytes(base, [&](Bytes& b) { putU32(b, nodes + 4, 12); })},
      {"info_two_records", withLumps(base,
                                     [](std::vector<Lump>& l) {
                                       Lump& info = lumpOf(l, LumpType::Info);
                                       const Bytes copy = info.payload;
                                       info.payload.insert(info.payload.end(), copy.begin(), copy.end());
                                     })},
      {"epsilon_nan",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Info).payload, 0, std::nan("")); })},
      {"epsilon_negative",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Info).payload, 0, -1e-9); })},
      {"epsilon_infinite",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Info).payload, 0, HUGE_VAL); })},
      {"root_not_zero", withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Info).payload, 8, 2); })},
      {"plane_not_unit",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Planes).payload, 0, 2.0); })},
      {"plane_nan",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Planes).payload, 24, std::nan("")); })},
      {"vertex_nan", withLumps(base,
                               [](std::vector<Lump>& l) {
                                 putF64(lumpOf(l, LumpType::Vertices).payload, 64 * 3 + 8, std::nan(""));
                               })},
      {"vertex_infinite",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Vertices).payload, 16, -HUGE_VAL); })},
      // A vertex of 1.7e308 (finite, but its volumes overflow), a NaN texture coordinate, an
      // infinite normal: refused, so no statistic or glTF export meets them.
      {"vertex_beyond_limit",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Vertices).payload, 0, 1.7e308); })},
      {"vertex_uv_nan",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Vertices).payload, 48, std::nan("")); })},
      {"vertex_normal_infinite",
       withLumps(base, [](std::vector<Lump>& l) { putF64(lumpOf(l, LumpType::Vertices).payload, 24, HUGE_VAL); })},
      {"material_name_out_of_range",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Materials).payload, 0, 100000); })},
      {"strings_unterminated",
       withLumps(base, [](std::vector<Lump>& l) { lumpOf(l, LumpType::Strings).payload.back() = 'x'; })},
      {"brush_name_out_of_range",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Brushes).payload, 0, 0xFFFFFFF0u); })},
      {"brush_range_out_of_bounds",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Brushes).payload, 8, 0xFFFFFFFFu); })},
      {"source_brush_out_of_range",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::SourcePolygons).payload, 0, 7); })},
      {"source_material_out_of_range",
       withLumps(base, [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::SourcePolygons).payload, 4, 2); })},
      {"source_plane_out_of_range",
       withLumps(base,
                 [](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::SourcePolygons).payload, 8, 0x7FFFFFFFu); })},
      {"node_plane_out_of_range",
       withLumps(base, [&](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Nodes).payload, node(0, 0), 100000); })},
      {"node_child_self",
       withLumps(base, [&](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Nodes).payload, node(1, 1), 1); })},
      {"node_child_cycle", withLumps(base,
                                     [&](std::vector<Lump>& l) {
                                       // The last node points back at the root: a cycle through the whole tree.
                                       putU32(lumpOf(l, LumpType::Nodes).payload, node(nodeCount - 1, 2), 0);
                                     })},
      {"node_child_out_of_range",
       withLumps(base,
                 [&](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Nodes).payload, node(0, 2), nodeCount); })},
      {"node_two_parents", withLumps(base,
                                     [&](std::vector<Lump>& l) {
                                       Bytes& p = lumpOf(l, LumpType::Nodes).payload;
                                       putU32(p, node(0, 2),
                                              getU32(p, node(0, 1)) == 0xFFFFFFFFu ? 1 : getU32(p, node(0, 1)));
                                       putU32(p, node(0, 1), getU32(p, node(0, 2)));
                                     })},
      {"node_unreachable", withLumps(base,
                                     [&](std::vector<Lump>& l) {
                                       Bytes& p = lumpOf(l, LumpType::Nodes).payload;
                                       putU32(p, node(0, 1), 0xFFFFFFFFu);
                                       putU32(p, node(0, 2), 0xFFFFFFFFu);
                                     })},
      {"node_fragment_range_out_of_bounds", withLumps(base,
                                                      [&](std::vector<Lump>& l) {
                                                        putU32(lumpOf(l, LumpType::Nodes).payload, node(0, 4),
                                                               fragmentCount + 1);
                                                      })},
      {"node_fragment_count_wraps", withLumps(base,
                                              [&](std::vector<Lump>& l) {
                                                Bytes& p = lumpOf(l, LumpType::Nodes).payload;
                                                putU32(p, node(0, 4), 0xFFFFFFFFu);
                                                putU32(p, node(0, 5), 2);
                                              })},
      {"fragment_two_vertices",
       withLumps(base,
                 [&](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Fragments).payload, fragment(0, 1), 2); })},
      {"fragment_vertex_range_out_of_bounds", withLumps(base,
                                                        [&](std::vector<Lump>& l) {
                                                          putU32(lumpOf(l, LumpType::Fragments).payload, fragment(1, 0),
                                                                 0xFFFFFFFEu);
                                                        })},
      {"fragment_source_out_of_range",
       withLumps(base,
                 [&](std::vector<Lump>& l) { putU32(lumpOf(l, LumpType::Fragments).payload, fragment(0, 2), 1000); })},
      {"fragment_node_out_of_range", withLumps(base,
                                               [&](std::vector<Lump>& l) {
                                                 putU32(lumpOf(l, LumpType::Fragments).payload, fragment(0, 3),
                                                        nodeCount);
                                               })},
      {"fragment_wrong_node", withLumps(base,
                                        [&](std::vector<Lump>& l) {
                                          putU32(lumpOf(l, LumpType::Fragments).payload, fragment(0, 3), nodeCount - 1);
                                        })},
  };
  // A Quake map with a brush entity: the world and one submodel in the models lump (a seed),
  // and that lump damaged.
  const gbsp::CompileOutput withModels = gbsp::compileMap(
      gbsp::parseQuakeMap(kSubmodelMap, "submodel.map", diagnostics), gbsp::unmergedOptions(), diagnostics);
  if (withModels.models.size() != 2) {  // the world and the submodel
    std::fprintf(stderr, "make_gbsp_cases: the submodel map gave %zu models\n", withModels.models.size());
    return 1;
  }
  const Bytes modelsBase = gbsp::encodeGbsp(withModels.world().tree, withModels.lumps);
  writeFile(seedDir / "submodel.gbsp", modelsBase);
  const auto modelsLump = [](std::vector<Lump>& l) -> Bytes& { return lumpOf(l, LumpType::Models).payload; };
  cases.push_back({"valid_submodel", modelsBase});
  cases.push_back({"models_count_too_large",
                   withLumps(modelsBase, [&](std::vector<Lump>& l) { putU32(modelsLump(l), 0, 1000000); })});
  cases.push_back({"models_tree_past_end", withLumps(modelsBase, [&](std::vector<Lump>& l) {
                     putU64(modelsLump(l), 8 + 32, uint64_t(1) << 40);
                   })});
  cases.push_back({"models_tree_not_gbsp", withLumps(modelsBase, [&](std::vector<Lump>& l) {
                     modelsLump(l)[8 + 40] = 'X';  // the first model's tree starts after its 40-byte record
                   })});
  cases.push_back({"models_trailing_bytes", withLumps(modelsBase, [&](std::vector<Lump>& l) {
                     Bytes& p = modelsLump(l);
                     p.resize(p.size() + 8, 0);
                   })});
  // A cluster visibility lump (type 20) beside the tree: leaves 0 and 8 are clusters 0 and 1,
  // which see each other; every other leaf has no cluster. Each row is one non-zero byte (bits
  // 0 and 1), so the row data is 2 bytes: cluster 0's row at offset 0, cluster 1's at offset 1.
  // (The leaf-row visibility lumps, type 18, older files hold are kept as the
  // leaf_visibility_* cases, which this program no longer writes.) Then that lump damaged.
  gbsp::Visibility visibility;
  visibility.mode = gbsp::VisMode::Fast;
  visibility.leafCount = uint32_t(tree.leaves.size());
  if (visibility.leafCount < 9 || visibility.leafCount > 16) {
    std::fprintf(stderr, "make_gbsp_cases: the small map gave %u leaves, not 9 to 16\n", visibility.leafCount);
    return 1;
  }
  visibility.clusterCount = 2;
  visibility.leafCluster.assign(visibility.leafCount, gbsp::kNoCluster);
  visibility.leafCluster[0] = 0;
  visibility.leafCluster[8] = 1;
  visibility.setRows(std::vector<uint8_t>{3, 3});
  const gbsp::ExtraLump visibilityLump{uint32_t(LumpType::ClusterVisibility), 1,
                                       gbsp::encodeVisibilityLump(visibility)};
  const Bytes visibilityBase = gbsp::encodeGbsp(tree, std::span<const gbsp::ExtraLump>(&visibilityLump, 1));
  writeFile(seedDir / "visibility.gbsp", visibilityBase);
  // A seed with every optional lump the codec knows (the submodel map's entity lump and model,
  // a cluster visibility lump over its world, provenance) and one it does not.
  {
    gbsp::GbspFile all;
    if (!gbsp::decodeGbsp(modelsBase, all).ok) {
      std::fprintf(stderr, "make_gbsp_cases: the submodel seed does not decode\n");
      return 1;
    }
    gbsp::Visibility& vis = all.visibility;
    vis.mode = gbsp::VisMode::Full;
    vis.leafCount = uint32_t(all.tree.leaves.size());
    vis.clusterCount = 1;
    vis.leafCluster.assign(vis.leafCount, gbsp::kNoCluster);
    vis.leafCluster[0] = 0;
    vis.setRows(std::vector<uint8_t>{1});
    all.provenance = gbsp::provenanceText({{"tool", "make_gbsp_cases"}});
    all.unknown.push_back(extra);
    writeFile(seedDir / "all_lumps.gbsp", gbsp::encodeGbsp(all));
  }
  const auto visibilityData = [](std::vector<Lump>& l) -> Bytes& {
    return lumpOf(l, LumpType::ClusterVisibility).payload;
  };
  // After the leaf count, mode and cluster count: a cluster per leaf, then an offset per cluster.
  const size_t clusterOfLeaf8 = 12 + 4 * 8;
  const size_t offsetOfCluster1 = 12 + 4 * size_t(visibility.leafCount) + 4;
  cases.push_back({"valid_cluster_visibility", visibilityBase});
  cases.push_back({"cluster_visibility_row_past_end",
                   withLumps(visibilityBase, [&](std::vector<Lump>& l) { visibilityData(l).pop_back(); })});
  cases.push_back({"cluster_visibility_row_offset_past_end", withLumps(visibilityBase, [&](std::vector<Lump>& l) {
                     putU32(visibilityData(l), offsetOfCluster1, 100);
                   })});
  cases.push_back({"cluster_visibility_wrong_leaf_count", withLumps(visibilityBase, [&](std::vector<Lump>& l) {
                     putU32(visibilityData(l), 0, visibility.leafCount + 1);
                   })});
  cases.push_back({"cluster_visibility_unknown_mode",
                   withLumps(visibilityBase, [&](std::vector<Lump>& l) { putU32(visibilityData(l), 4, 7); })});
  cases.push_back({"cluster_visibility_cluster_out_of_range", withLumps(visibilityBase, [&](std::vector<Lump>& l) {
                     putU32(visibilityData(l), clusterOfLeaf8, 2);
                   })});
  cases.push_back({"cluster_visibility_cluster_without_leaves", withLumps(visibilityBase, [&](std::vector<Lump>& l) {
                     putU32(visibilityData(l), clusterOfLeaf8, 0);
                   })});
  cases.push_back({"cluster_visibility_too_many_clusters", withLumps(visibilityBase, [&](std::vector<Lump>& l) {
                     putU32(visibilityData(l), 8, visibility.leafCount + 1);
                   })});
  for (const Case& c : cases) writeFile(badDir / (std::string(c.name) + ".gbsp"), c.bytes);
  std::printf("make_gbsp_cases: %zu bad files in %s, 6 seeds in %s (base tree: %u nodes, %u fragments)\n", cases.size(),
              badDir.c_str(), seedDir.c_str(), nodeCount, fragmentCount);
  return 0;
}
