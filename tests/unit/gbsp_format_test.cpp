// The .gbsp encoder and the validating decoder (lib/gbsp/gbspfile).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <tuple>

#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/crc32.h"
#include "gbsp/gbspfile/entity_lump.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/gbspfile/visibility_lump.h"
#include "gbsp/io/file_io.h"
#include "test_maps.h"

namespace gbsp {
namespace {

void expectSameTree(const Tree& a, const Tree& b) {
  EXPECT_EQ(a.epsilon, b.epsilon);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (size_t i = 0; i < a.planes.size(); ++i) EXPECT_EQ(a.planes[i], b.planes[i]);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.nodes[i], &b.nodes[i], sizeof(Node)), 0) << "node " << i;
  }
  ASSERT_EQ(a.fragments.size(), b.fragments.size());
  for (size_t i = 0; i < a.fragments.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.fragments[i], &b.fragments[i], sizeof(Fragment)), 0) << "fragment " << i;
  }
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertex(i), b.vertex(i));
  EXPECT_EQ(a.vertexAttributes.size(), b.vertexAttributes.size());
  ASSERT_EQ(a.sourcePolygons.size(), b.sourcePolygons.size());
  for (size_t i = 0; i < a.sourcePolygons.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.sourcePolygons[i], &b.sourcePolygons[i], sizeof(SourcePolygon)), 0);
  }
  ASSERT_EQ(a.brushes.size(), b.brushes.size());
  for (size_t i = 0; i < a.brushes.size(); ++i) {
    EXPECT_EQ(a.brushes[i].name, b.brushes[i].name);
    EXPECT_EQ(a.brushes[i].firstSourcePolygon, b.brushes[i].firstSourcePolygon);
    EXPECT_EQ(a.brushes[i].sourcePolygonCount, b.brushes[i].sourcePolygonCount);
  }
  EXPECT_EQ(a.materials, b.materials);
}

Tree hallTree() { return testing::compileFile(testing::sourcePath("maps/hall.obj")); }

TEST(gbspFormat, roundTripGivesIdenticalStructuresAndBytes) {
  const Tree tree = hallTree();
  const std::vector<uint8_t> bytes = encodeGbsp(tree);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  ASSERT_TRUE(status.ok) << status.message;
  expectSameTree(tree, file.tree);
  EXPECT_EQ(encodeGbsp(file.tree), bytes);
}

// The vertex and outline-vertex lumps are encoded in chunks of 4 MiB, the next chunk on a
// helper thread while the last one is written: a table of several chunks decodes (the lump's
// checksum from the chunks' matches its bytes) to the same records in the same order, -0.0
// written as +0.0 as record by record.
TEST(gbspFormat, largeVertexTablesEncodedInChunksDecodeToTheSameRecords) {
  Tree tree = hallTree();
  const size_t drawn = tree.vertices.size();
  tree.vertexAttributes.assign(drawn, VertexAttributes{});
  for (uint32_t i = 0; i < 150000; ++i) {  // 9.6 MB: three chunks
    const double x = double(i) * 0.25;
    tree.vertices.push_back({x, -x, i % 7 == 0 ? -0.0 : 1.0 + x});
    tree.vertexAttributes.push_back({{0, 0, 1}, {x * 0.5, -0.0}});
  }
  for (uint32_t i = 0; i < 200000; ++i) tree.outlineVertices.push_back({double(i), 2.0 * i, -0.0});  // 4.8 MB: two
  const std::vector<uint8_t> bytes = encodeGbsp(tree);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  ASSERT_TRUE(status.ok) << status.message;
  ASSERT_EQ(file.tree.vertices.size(), tree.vertices.size());
  for (size_t i = 0; i < tree.vertices.size(); ++i) ASSERT_EQ(file.tree.vertex(i), tree.vertex(i)) << i;
  EXPECT_FALSE(std::signbit(file.tree.vertices[drawn].z));
  EXPECT_FALSE(std::signbit(file.tree.vertex(drawn + 1).uv.v));
  ASSERT_EQ(file.tree.outlineVertices, tree.outlineVertices);
  EXPECT_FALSE(std::signbit(file.tree.outlineVertices.back().z));
  EXPECT_EQ(encodeGbsp(file.tree), bytes);
}

// The tree keeps its positions in one table and the normals and UVs in a second one, which
// exists only when the level has any: an OBJ without them compiles to a tree with no attribute
// table, and the file's records (zeros there) decode to none; a level with them keeps one
// record per position through the compile (splits, fill, T-junctions) and the file.
TEST(gbspFormat, vertexAttributesSurviveCompileEncodeDecodeAndAnAttributeFreeTreeHoldsNone) {
  auto roundTrip = [](const Tree& tree) {
    const std::vector<uint8_t> bytes = encodeGbsp(tree);
    GbspFile file;
    const DecodeStatus status = decodeGbsp(bytes, file);
    EXPECT_TRUE(status.ok) << status.message;
    EXPECT_EQ(file.tree.vertices, tree.vertices);
    EXPECT_EQ(file.tree.vertexAttributes, tree.vertexAttributes);
    EXPECT_EQ(encodeGbsp(file.tree), bytes);
    return file.tree;
  };

  const Tree plain = hallTree();
  ASSERT_FALSE(plain.vertices.empty());
  EXPECT_FALSE(plain.hasVertexAttributes());
  EXPECT_EQ(plain.vertexAttributes.capacity(), 0u);  // not even room reserved
  EXPECT_FALSE(roundTrip(plain).hasVertexAttributes());

  // The same level with a normal per face (the face's number in it, so each vertex says which
  // face it came from) and UVs an affine function of the position, which a split or a
  // T-junction interpolates to the same function of the new position.
  Diagnostics diagnostics;
  Map map = readMapFile(testing::sourcePath("maps/hall.obj"), InputOptions{}, diagnostics);
  auto uvAt = [](const Vec3& p) { return Vec2{0.25 * p.x + 0.5 * p.y, p.y - p.z + 3.0}; };
  // A face is known by its corners (the outline its source polygon keeps in the tree).
  auto cornersKey = [](std::vector<Vec3> corners) {
    std::sort(corners.begin(), corners.end(),
              [](const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
    std::vector<double> key;
    for (const Vec3& p : corners) key.insert(key.end(), {p.x, p.y, p.z});
    return key;
  };
  std::map<std::vector<double>, double> faceNumber;
  for (Brush& brush : map.brushes) {
    for (Face& face : brush.faces) {
      const double number = double(faceNumber.size()) + 1.0;
      std::vector<Vec3> corners;
      for (Vertex& v : face.vertices) {
        v.normal = Vec3{number, 0.5, -0.25};
        v.uv = uvAt(v.position);
        corners.push_back(v.position);
      }
      ASSERT_TRUE(faceNumber.emplace(cornersKey(corners), number).second);
    }
  }
  CompileOptions options = unmergedOptions();
  options.vis = "none";
  const Tree attributed = compileMap(map, options, diagnostics).world().tree;
  ASSERT_TRUE(attributed.hasVertexAttributes());
  ASSERT_EQ(attributed.vertexAttributes.size(), attributed.vertices.size());
  ASSERT_EQ(attributed.fragments.size(), plain.fragments.size());
  std::vector<Fragment> every(attributed.fragments.begin(), attributed.fragments.end());
  for (const HiddenFragment& h : attributed.hiddenFragments) every.push_back(h.fragment);
  for (const Fragment& f : every) {
    const Outline& outline = attributed.outlines[f.sourcePolygon];
    const auto face = faceNumber.find(
        cornersKey(std::vector<Vec3>(attributed.outlineVertices.begin() + outline.firstVertex,
                                     attributed.outlineVertices.begin() + outline.firstVertex + outline.vertexCount)));
    ASSERT_NE(face, faceNumber.end());
    for (uint32_t k = 0; k < f.vertexCount; ++k) {
      const Vertex v = attributed.vertex(f.firstVertex + k);
      EXPECT_EQ(v.normal, (Vec3{face->second, 0.5, -0.25})) << "vertex " << f.firstVertex + k;
      const Vec2 uv = uvAt(v.position);
      EXPECT_NEAR(v.uv.u, uv.u, 1e-9 * (1.0 + std::abs(uv.u)));
      EXPECT_NEAR(v.uv.v, uv.v, 1e-9 * (1.0 + std::abs(uv.v)));
    }
  }
  const Tree decoded = roundTrip(attributed);
  for (size_t i = 0; i < attributed.vertices.size(); ++i) ASSERT_EQ(decoded.vertex(i), attributed.vertex(i)) << i;

  // A Quake map's UVs come from its texture axes: its tree keeps them.
  const Tree quake = testing::compileFile(testing::sourcePath("maps/hall.map"));
  ASSERT_TRUE(quake.hasVertexAttributes());
  ASSERT_EQ(quake.vertexAttributes.size(), quake.vertices.size());
  EXPECT_TRUE(roundTrip(quake).hasVertexAttributes());
}

TEST(readGbspFile, readsAWrittenFileAndNamesThePathInEveryFailure) {
  const Tree tree = hallTree();
  const std::string path = ::testing::TempDir() + "/read_gbsp_file.gbsp";
  writeGbspFile(path, tree);
  GbspFile file;
  const DecodeStatus status = readGbspFile(path, file);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(encodeGbsp(file.tree), encodeGbsp(tree));

  GbspFile missing;
  const std::string none = ::testing::TempDir() + "/no_such_file.gbsp";
  const DecodeStatus absent = readGbspFile(none, missing);
  EXPECT_FALSE(absent.ok);
  EXPECT_NE(absent.message.find(none), std::string::npos) << absent.message;

  const std::string junk = ::testing::TempDir() + "/junk.gbsp";
  std::ofstream(junk) << "not a gbsp file";
  GbspFile bad;
  const DecodeStatus corrupt = readGbspFile(junk, bad);
  EXPECT_FALSE(corrupt.ok);
  EXPECT_EQ(corrupt.message.rfind(junk + ": ", 0), 0u) << corrupt.message;
}

// A file holding every kind of optional lump: an entity lump, the cluster visibility, a model,
// provenance and a lump of a type the codec does not know.
GbspFile fullFile() {
  GbspFile file;
  file.tree = hallTree();
  entity::EntityLump entities;
  entity::Entity player;
  player.classname = "info_player_start";
  player.origin = {1.0, 2.0, 3.0};
  player.keys = {{"angle", "90"}};
  entities.entities.push_back(player);
  file.entities = entities;
  Visibility& vis = file.visibility;
  vis.mode = VisMode::Fast;
  vis.leafCount = uint32_t(file.tree.leaves.size());
  vis.clusterCount = 1;
  vis.leafCluster.assign(vis.leafCount, kNoCluster);
  vis.leafCluster[0] = 0;
  vis.setRows(std::vector<uint8_t>{1});
  file.models.push_back(Submodel{0, Vec3{0, 0, 8}, hallTree()});
  file.provenance = provenanceText({{"tool", "bspc"}, {"version", "9.9"}});
  file.unknown.push_back(ExtraLump{900, 4, {1, 2, 3, 4}});
  return file;
}

TEST(gbspFile, everyLumpDecodesToWhatWasEncodedAndEncodesToTheSameBytes) {
  const GbspFile written = fullFile();
  const std::vector<uint8_t> bytes = encodeGbsp(written);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  ASSERT_TRUE(status.ok) << status.message;
  ASSERT_TRUE(file.entities.has_value());
  EXPECT_EQ(*file.entities, *written.entities);
  EXPECT_EQ(file.visibility.mode, VisMode::Fast);
  EXPECT_EQ(file.visibility.leafCluster, written.visibility.leafCluster);
  EXPECT_TRUE(file.visibility.visible(0, 0));
  ASSERT_EQ(file.models.size(), 1u);
  EXPECT_EQ(file.models[0].origin.z, 8.0);
  EXPECT_EQ(encodeGbsp(file.models[0].tree), encodeGbsp(written.models[0].tree));
  EXPECT_EQ(file.provenance, written.provenance);
  ASSERT_EQ(file.unknown.size(), 1u);
  EXPECT_EQ(file.unknown[0].bytes, written.unknown[0].bytes);
  EXPECT_EQ(encodeGbsp(file), bytes);
  // The optional lumps in their order: entities, visibility, models, provenance, the rest.
  std::vector<uint32_t> order;
  for (const LumpInfo& lump : file.lumps) {
    if (lump.type > uint32_t(LumpType::HiddenFragments)) order.push_back(lump.type);
  }
  EXPECT_EQ(order, (std::vector<uint32_t>{16, 20, 19, 17, 900}));
  // The canonical bytes leave out the provenance and nothing else.
  GbspFile withoutProvenance = file;
  withoutProvenance.provenance.reset();
  EXPECT_EQ(canonicalBytes(file), encodeGbsp(withoutProvenance));
}

TEST(gbspFile, theQuake2LumpsRoundTripAndABadOneFailsNamingIt) {
  GbspFile written;
  written.tree = hallTree();
  const size_t leaves = written.tree.leaves.size();
  ASSERT_GE(leaves, 2u);
  ASSERT_FALSE(written.tree.brushes.empty());
  written.areas.count = 1;
  written.areas.leafAreas.assign(leaves, kNoArea);
  written.areas.leafAreas[1] = 1;
  written.areas.portals = {{1, kNoArea}};
  written.brushQuake2Contents.assign(written.tree.brushes.size(), 0);
  written.brushQuake2Contents[0] = 0x80001;  // solid and a bit no rule knows
  const std::vector<uint8_t> bytes = encodeGbsp(written);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(file.areas, written.areas);
  EXPECT_EQ(file.areas.areaOfLeaf(1), 1u);
  EXPECT_EQ(file.brushQuake2Contents, written.brushQuake2Contents);
  EXPECT_EQ(file.tree.brushes[0].quake2Contents, 0x80001u);
  EXPECT_EQ(encodeGbsp(file), bytes);
  // A file without them decodes with neither.
  GbspFile plain;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(hallTree()), plain).ok);
  EXPECT_TRUE(plain.areas.empty());
  EXPECT_TRUE(plain.brushQuake2Contents.empty());
  auto messageOf = [&](const GbspFile& f) {
    GbspFile out;
    return decodeGbsp(encodeGbsp(f), out).message;
  };
  GbspFile beyond = written;
  beyond.areas.leafAreas[0] = 2;
  EXPECT_EQ(messageOf(beyond), "lump areas (type 21): leaf 0 is in area 2 of 1");
  GbspFile longer = written;
  longer.areas.leafAreas.push_back(0);
  EXPECT_EQ(messageOf(longer), "lump areas (type 21): lists " + std::to_string(leaves + 1) + " leaves, the tree has " +
                                   std::to_string(leaves));
  GbspFile empty = written;
  empty.areas.count = 2;
  EXPECT_EQ(messageOf(empty), "lump areas (type 21): area 2 holds no leaf");
  GbspFile brushes = written;
  brushes.brushQuake2Contents.push_back(0);
  EXPECT_EQ(messageOf(brushes), "lump brush_quake2_contents (type 22): lists " +
                                    std::to_string(written.tree.brushes.size() + 1) + " brushes, the tree has " +
                                    std::to_string(written.tree.brushes.size()));
}

TEST(gbspFile, aDamagedOptionalLumpFailsTheDecodeNamingTheLump) {
  GbspFile written = fullFile();
  const Tree tree = written.tree;
  std::vector<ExtraLump> lumps = encodeOptionalLumps(written);
  auto decodeWith = [&](const std::vector<ExtraLump>& extra) {
    GbspFile file;
    return decodeGbsp(encodeGbsp(tree, extra), file).message;
  };
  std::vector<ExtraLump> brokenEntities = lumps;
  brokenEntities[0].bytes[0] ^= 1;  // the entity lump's magic
  EXPECT_EQ(decodeWith(brokenEntities), "entity lump: bad magic (not \"GENT\")");
  std::vector<ExtraLump> brokenVisibility = lumps;
  brokenVisibility[1].bytes[4] = 7;  // the mode
  EXPECT_EQ(decodeWith(brokenVisibility),
            "lump cluster_visibility (type 20): unknown mode 7 (expected 1, fast, or 2, full)");
  std::vector<ExtraLump> twice = lumps;
  twice.push_back(lumps[0]);
  EXPECT_EQ(decodeWith(twice), "lump entities (type 16) appears twice");
  std::vector<ExtraLump> wideProvenance = lumps;
  wideProvenance[3].elementSize = 2;
  wideProvenance[3].bytes.resize(wideProvenance[3].bytes.size() & ~size_t(1));
  EXPECT_EQ(decodeWith(wideProvenance), "lump provenance (type 17) has element size 2, expected 1");
}

TEST(gbspFile, theLeafRowsOfAnOlderFileAreReadUnlessClusterRowsAreThereToo) {
  const Tree tree = hallTree();
  const uint32_t leaves = uint32_t(tree.leaves.size());
  // The leaf rows (type 18): leaf 0 alone has a row, which holds itself.
  std::vector<uint8_t> leafRows;
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) leafRows.push_back(uint8_t(v >> (8 * i)));
  };
  u32(leaves);
  u32(uint32_t(VisMode::Full));
  u32(0);
  for (uint32_t leaf = 1; leaf < leaves; ++leaf) u32(kNoVisRow);
  std::vector<uint8_t> row((leaves + 7) / 8, 0);
  row[0] = 1;
  compressRow(row, leafRows);
  GbspFile old;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(tree, std::vector<ExtraLump>{{kLeafVisibilityLump, 1, leafRows}}), old).ok);
  EXPECT_EQ(old.visibility.mode, VisMode::Full);
  EXPECT_EQ(old.visibility.clusterCount, 1u);
  EXPECT_TRUE(old.visibility.visible(0, 0));
  // Both: the cluster rows are the file's PVS.
  GbspFile cluster = fullFile();
  std::vector<ExtraLump> both = encodeOptionalLumps(cluster);
  both.push_back({kLeafVisibilityLump, 1, leafRows});
  GbspFile file;
  const DecodeStatus status = decodeGbsp(encodeGbsp(cluster.tree, both), file);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(file.visibility.mode, VisMode::Fast);
}

TEST(gbspFormat, unknownLumpsAreSkippedAndKept) {
  const Tree tree = hallTree();
  const ExtraLump future{900, 4, {1, 2, 3, 4, 5, 6, 7, 8}};
  const std::vector<uint8_t> bytes = encodeGbsp(tree, std::span<const ExtraLump>(&future, 1));
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(bytes, file).ok);
  ASSERT_EQ(file.unknown.size(), 1u);
  EXPECT_EQ(file.unknown[0].type, 900u);
  EXPECT_EQ(file.unknown[0].elementSize, 4u);
  EXPECT_EQ(file.unknown[0].bytes, future.bytes);
  expectSameTree(tree, file.tree);
  EXPECT_EQ(encodeGbsp(file), bytes);
}

TEST(gbspFormat, everyTruncatedPrefixIsRejected) {
  const std::vector<uint8_t> bytes = encodeGbsp(testing::compileFile(testing::sourcePath("maps/seed_example.obj")));
  for (size_t size = 0; size < bytes.size(); ++size) {
    GbspFile file;
    const DecodeStatus status = decodeGbsp(std::span<const uint8_t>(bytes.data(), size), file);
    EXPECT_FALSE(status.ok) << "prefix of " << size << " bytes accepted";
    EXPECT_FALSE(status.message.empty());
  }
}

TEST(gbspFormat, everySingleByteCorruptionOutsidePaddingIsRejected) {
  const std::vector<uint8_t> bytes = encodeGbsp(testing::compileFile(testing::sourcePath("maps/seed_example.obj")));
  GbspFile original;
  ASSERT_TRUE(decodeGbsp(bytes, original).ok);
  std::vector<bool> covered(bytes.size(), false);
  for (size_t i = 0; i < 16 + 32 * original.lumps.size(); ++i) covered[i] = true;
  for (const LumpInfo& lump : original.lumps) {
    for (uint64_t i = lump.offset; i < lump.offset + lump.size; ++i) covered[i] = true;
  }
  size_t tried = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (!covered[i]) continue;
    std::vector<uint8_t> corrupted = bytes;
    corrupted[i] ^= 0x5A;
    GbspFile file;
    EXPECT_FALSE(decodeGbsp(corrupted, file).ok) << "byte " << i << " flipped and accepted";
    ++tried;
  }
  EXPECT_GT(tried, 500u);
}

// A file with valid checksums but bad cross-references is still rejected (the checks do
// not rely on the checksum): rewrite the node lump with a cycle and fix up the CRC.
TEST(gbspFormat, rejectsAChildPointingBackEvenWithAValidChecksum) {
  std::vector<uint8_t> bytes = encodeGbsp(hallTree());
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(bytes, file).ok);
  for (size_t i = 0; i < file.lumps.size(); ++i) {
    const LumpInfo& lump = file.lumps[i];
    if (lump.type != uint32_t(LumpType::Nodes)) continue;
    // Node 1's back child := 0 (the root): a cycle.
    uint8_t* back = bytes.data() + lump.offset + 24 + 4;
    std::memset(back, 0, 4);
    const uint32_t crc = crc32(std::span<const uint8_t>(bytes.data() + lump.offset, lump.size));
    uint8_t* entry = bytes.data() + 16 + 32 * i + 24;
    for (int k = 0; k < 4; ++k) entry[k] = uint8_t(crc >> (8 * k));
  }
  const DecodeStatus status = decodeGbsp(bytes, file);
  EXPECT_FALSE(status.ok);
  EXPECT_NE(status.message.find("nodes record 1"), std::string::npos) << status.message;
}

TEST(gbspFormat, rejectsWrongMagicAndVersionWithAMessage) {
  std::vector<uint8_t> bytes = encodeGbsp(hallTree());
  GbspFile file;
  std::vector<uint8_t> magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(decodeGbsp(magic, file).message.find("magic"), std::string::npos);
  std::vector<uint8_t> version = bytes;
  version[4] = uint8_t(kGbspVersion + 1);
  EXPECT_NE(decodeGbsp(version, file).message.find("version " + std::to_string(kGbspVersion + 1)), std::string::npos);
}

// Drops the lumps of types [first, last] from an encoded file and stamps it `version`.
std::vector<uint8_t> asOlderVersion(std::vector<uint8_t> bytes, uint8_t first, uint8_t last, uint8_t version) {
  const uint32_t count = bytes[8];
  std::vector<uint8_t> directory;
  uint32_t kept = 0;
  for (uint32_t i = 0; i < count; ++i) {
    const uint8_t* entry = bytes.data() + 16 + 32 * i;
    if (entry[0] >= first && entry[0] <= last) continue;
    directory.insert(directory.end(), entry, entry + 32);
    ++kept;
  }
  std::copy(directory.begin(), directory.end(), bytes.begin() + 16);
  std::fill(bytes.begin() + 16 + directory.size(), bytes.begin() + 16 + 32 * count, uint8_t(0));
  bytes[4] = version;
  bytes[8] = uint8_t(kept);
  return bytes;
}

// Version 3 adds the leaves lump; a version 2 file (the same tree without it) still decodes,
// its leaves numbered the same way and empty. The nodes lump is the same in both.
TEST(gbspFormat, version3KeepsLeafContentsAndVersion2ReadsTheSameLeavesAsEmpty) {
  const Tree tree = hallTree();
  ASSERT_FALSE(tree.leaves.empty());
  bool anySolid = false;
  for (const Leaf& leaf : tree.leaves) anySolid |= leaf.contents != 0;
  ASSERT_TRUE(anySolid);
  const std::vector<uint8_t> bytes = encodeGbsp(tree);
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(bytes, file).ok);
  EXPECT_EQ(file.version, kGbspVersion);
  ASSERT_EQ(file.tree.leaves.size(), tree.leaves.size());
  for (size_t k = 0; k < tree.leaves.size(); ++k) EXPECT_EQ(file.tree.leaves[k].contents, tree.leaves[k].contents);

  GbspFile old;
  const DecodeStatus status = decodeGbsp(asOlderVersion(bytes, 13, 14, 2), old);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(old.version, 2u);
  ASSERT_EQ(old.tree.leaves.size(), tree.leaves.size());
  for (size_t k = 0; k < tree.leaves.size(); ++k) {
    EXPECT_EQ(old.tree.leaves[k].contents, 0u);
    EXPECT_EQ(old.tree.leaves[k].node, tree.leaves[k].node);
  }
  for (size_t x = 0; x < tree.nodes.size(); ++x) {
    EXPECT_EQ(old.tree.nodes[x].back, tree.nodes[x].back);
    EXPECT_EQ(old.tree.nodes[x].front, tree.nodes[x].front);
  }
}

// Version 2 keeps each source polygon's outline and each brush's contents; they round-trip,
// and a version 1 file (no such lumps) still decodes, without them.
TEST(gbspFormat, version2KeepsOutlinesAndContentsAndVersion1StillReads) {
  Tree tree = hallTree();
  ASSERT_EQ(tree.outlines.size(), tree.sourcePolygons.size());
  ASSERT_FALSE(tree.outlineVertices.empty());
  tree.brushes[0].contents = 2;
  const std::vector<uint8_t> bytes = encodeGbsp(tree);
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(bytes, file).ok);
  EXPECT_EQ(file.version, kGbspVersion);
  EXPECT_EQ(file.tree.outlineVertices, tree.outlineVertices);
  ASSERT_EQ(file.tree.outlines.size(), tree.outlines.size());
  for (size_t i = 0; i < tree.outlines.size(); ++i) {
    EXPECT_EQ(file.tree.outlines[i].firstVertex, tree.outlines[i].firstVertex);
    EXPECT_EQ(file.tree.outlines[i].vertexCount, tree.outlines[i].vertexCount);
  }
  EXPECT_EQ(file.tree.brushes[0].contents, 2u);

  // The same tree as version 1 would have written it: drop lumps 10-13, say version 1.
  // The payloads stay where they are; the directory shrinks in place and the gap is unused.
  Tree old = tree;
  old.outlines.clear();
  old.outlineVertices.clear();
  const std::vector<uint8_t> v1 = asOlderVersion(encodeGbsp(old), 10, 14, 1);
  GbspFile oldFile;
  const DecodeStatus status = decodeGbsp(v1, oldFile);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(oldFile.version, 1u);
  EXPECT_TRUE(oldFile.tree.outlines.empty());
  EXPECT_EQ(oldFile.tree.brushes[0].contents, 0u);
  EXPECT_EQ(oldFile.tree.fragments.size(), tree.fragments.size());
}

TEST(crc32, matchesTheStandardCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc32(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text), 9)), 0xCBF43926u);
}

TEST(crc32, continuesAcrossPieces) {
  const char* text = "123456789";
  const std::span<const uint8_t> all(reinterpret_cast<const uint8_t*>(text), 9);
  for (size_t cut = 0; cut <= all.size(); ++cut) {
    EXPECT_EQ(crc32(all.subspan(cut), crc32(all.first(cut))), 0xCBF43926u) << "cut at " << cut;
  }
}

std::filesystem::path scratchFolder(const std::string& name) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("gbsp_format_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

std::vector<uint8_t> fileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(gbspFormat, streamedFileEqualsTheEncodedBytes) {
  // Extra lumps of several MiB and odd sizes cross the encoder's 1 MiB buffer many times,
  // so checksums, padding and the directory written last are all exercised.
  const Tree tree = hallTree();
  std::mt19937 random(7);
  std::vector<ExtraLump> extra;
  for (size_t size : {size_t(3) << 20, size_t(5), (size_t(1) << 20) + 3}) {
    ExtraLump lump{900 + static_cast<uint32_t>(extra.size()), 1, std::vector<uint8_t>(size)};
    for (uint8_t& b : lump.bytes) b = static_cast<uint8_t>(random());
    extra.push_back(std::move(lump));
  }
  const std::vector<uint8_t> expected = encodeGbsp(tree, extra);
  const std::filesystem::path folder = scratchFolder("stream");
  const std::filesystem::path path = folder / "out.gbsp";
  EXPECT_EQ(writeGbspFile(path.string(), tree, extra), expected.size());
  const std::vector<uint8_t> written = fileBytes(path);
  EXPECT_EQ(written, expected);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(written, file);
  ASSERT_TRUE(status.ok) << status.message;
  expectSameTree(tree, file.tree);
  ASSERT_EQ(file.unknown.size(), extra.size());
  for (size_t i = 0; i < extra.size(); ++i) EXPECT_EQ(file.unknown[i].bytes, extra[i].bytes) << "lump " << i;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator()), 1)
      << "only the output is left in the folder";
  std::filesystem::remove_all(folder);
}

TEST(atomicFileWriter, withoutCommitLeavesTheOldFileAndNoTemporary) {
  const std::filesystem::path folder = scratchFolder("abandon");
  const std::filesystem::path path = folder / "out.bin";
  writeFileAtomically(path.string(), std::string("old contents"));
  {
    AtomicFileWriter file(path.string());
    const uint8_t some[3] = {1, 2, 3};
    file.append(some);
    file.overwrite(0, std::span<const uint8_t>(some, 1));
    EXPECT_EQ(file.size(), 3u);
  }  // abandoned, as when encoding throws
  const std::vector<uint8_t> kept = fileBytes(path);
  EXPECT_EQ(std::string(kept.begin(), kept.end()), "old contents");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator()), 1);

  {
    AtomicFileWriter file(path.string());
    const uint8_t first[4] = {'a', 'b', 'c', 'd'};
    const uint8_t patch[2] = {'X', 'Y'};
    file.append(first);
    file.overwrite(1, patch);
    file.commit();
  }
  const std::vector<uint8_t> replaced = fileBytes(path);
  EXPECT_EQ(std::string(replaced.begin(), replaced.end()), "aXYd");
  std::filesystem::remove_all(folder);
}

TEST(atomicFileWriter, anUnwritableFolderIsAnIoErrorNamingThePath) {
  try {
    AtomicFileWriter file("/nonexistent-folder/for/gbsp/out.gbsp");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/for/gbsp/out.gbsp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gbsp

namespace gbsp {
namespace {

TEST(byteCodec, writesLittleEndianFieldsAndReadsThemBack) {
  ByteWriter w;
  w.u32(0x04030201u);
  w.i32(-2);
  w.u64(0x0807060504030201ull);
  w.f64(-0.0);
  w.f64Canonical(-0.0);
  w.chars("ab");
  w.zeros(2);
  const std::vector<uint8_t>& b = w.buffer();
  ASSERT_EQ(b.size(), 4u + 4 + 8 + 8 + 8 + 2 + 2);
  EXPECT_EQ(std::vector<uint8_t>(b.begin(), b.begin() + 4), (std::vector<uint8_t>{1, 2, 3, 4}));
  EXPECT_EQ(std::vector<uint8_t>(b.begin() + 4, b.begin() + 8), (std::vector<uint8_t>{0xFE, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(b[16 + 7], 0x80u);  // -0.0 keeps its sign bit
  EXPECT_EQ(b[24 + 7], 0x00u);  // the canonical form writes +0.0
  ByteReader r(b);
  EXPECT_EQ(r.u32(), 0x04030201u);
  EXPECT_EQ(r.i32(), -2);
  EXPECT_EQ(r.u64(), 0x0807060504030201ull);
  EXPECT_TRUE(std::signbit(r.f64()));
  EXPECT_FALSE(std::signbit(r.f64()));
  const std::span<const uint8_t> chars = r.bytes(2);
  EXPECT_EQ(std::string(chars.begin(), chars.end()), "ab");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.remaining(), 2u);
}

TEST(byteCodec, aShortReadReadsNothingAndSaysWhere) {
  const std::vector<uint8_t> b = {1, 2, 3, 4, 5, 6};
  ByteReader r(b);
  EXPECT_EQ(r.u32(), 0x04030201u);
  EXPECT_EQ(r.u32(), 0u);  // two bytes left: nothing read
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.offset(), 4u);
  EXPECT_EQ(r.error(), "truncated at offset 4 (a read of 4 bytes, 2 left)");
  EXPECT_EQ(r.u8(), 0u);  // and every later read fails too
  EXPECT_TRUE(r.bytes(1).empty());
  ByteReader past(b, 7);
  EXPECT_FALSE(past.ok());
}

TEST(stringTable, numbersInFirstUseOrderAndLaysOutBothForms) {
  StringTable table;
  EXPECT_EQ(table.intern("stone"), 0u);
  EXPECT_EQ(table.intern(""), 1u);
  EXPECT_EQ(table.intern("metal"), 2u);
  EXPECT_EQ(table.intern("stone"), 0u);
  EXPECT_EQ(table.size(), 3u);
  // Terminated (the container): "stone\0" "\0" "metal\0"; bare (the entity lump): "stonemetal".
  EXPECT_EQ(table.offsetOf(2, true), 7u);
  EXPECT_EQ(table.offsetOf(2, false), 5u);
  EXPECT_EQ(table.byteSize(true), 13u);
  EXPECT_EQ(table.byteSize(false), 10u);
  ByteWriter w;
  table.write(w, true);
  std::string name;
  ASSERT_TRUE(readTerminatedString(w.buffer(), table.offsetOf(2, true), name));
  EXPECT_EQ(name, "metal");
  ASSERT_TRUE(readTerminatedString(w.buffer(), table.offsetOf(1, true), name));
  EXPECT_EQ(name, "");
  EXPECT_FALSE(readTerminatedString(w.buffer(), 13, name));
  w.buffer().back() = 'x';
  EXPECT_FALSE(readTerminatedString(w.buffer(), 7, name));  // no NUL after it
}

TEST(walkTreeLinks, reportsEachIssueInWalkOrderAndFollowsEachNodeOnce) {
  // 0 -> (1, 2); 1's front names 2 again (a shared subtree); 3 is unreachable; 2's back names
  // node 9 (out of range).
  std::vector<Node> nodes(4);
  nodes[0].back = 1;
  nodes[0].front = 2;
  nodes[1].front = 2;
  nodes[2].back = 9;
  TreeLinks links;
  std::vector<LinkIssue> issues;
  EXPECT_FALSE(walkTreeLinks(nodes, &links, [&](const LinkIssue& issue) {
    issues.push_back(issue);
    return true;
  }));
  ASSERT_EQ(issues.size(), 3u);
  EXPECT_EQ(issues[0].kind, LinkIssueKind::ChildReachedTwice);
  EXPECT_EQ(issues[0].node, 1u);
  EXPECT_EQ(issues[0].child, 2u);
  EXPECT_TRUE(issues[0].front);
  EXPECT_EQ(issues[1].kind, LinkIssueKind::ChildOutOfRange);
  EXPECT_EQ(issues[1].node, 2u);
  EXPECT_EQ(issues[2].kind, LinkIssueKind::Unreachable);
  EXPECT_EQ(issues[2].node, 3u);
  EXPECT_EQ(links.order, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(links.front[1], kNoNode);  // the second link to 2 is not followed
  EXPECT_EQ(links.parent[2], 0u);
  EXPECT_EQ(links.entry[3], kNoNode);
  // Stopping at the first issue.
  issues.clear();
  walkTreeLinks(nodes, nullptr, [&](const LinkIssue& issue) {
    issues.push_back(issue);
    return false;
  });
  EXPECT_EQ(issues.size(), 1u);
}

TEST(walkTreeLinks, aTreeNumberedOutOfPreOrderIsATreeWithPositionsReported) {
  // 0 -> (2, 1): a tree whose children come after their parents, but pre-order (back first)
  // meets node 2 second.
  std::vector<Node> nodes(3);
  nodes[0].back = 2;
  nodes[0].front = 1;
  std::vector<LinkIssue> issues;
  walkTreeLinks(nodes, nullptr, [&](const LinkIssue& issue) {
    issues.push_back(issue);
    return true;
  });
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].kind, LinkIssueKind::NotPreOrder);
  EXPECT_EQ(issues[0].node, 2u);
  EXPECT_EQ(issues[0].position, 1u);
  // A child numbered before its parent is followed and reported.
  nodes[0] = Node{};
  nodes[0].back = 2;
  nodes[2].back = 1;
  issues.clear();
  EXPECT_FALSE(walkTreeLinks(nodes, nullptr, [&](const LinkIssue& issue) {
    issues.push_back(issue);
    return true;
  }));
  ASSERT_FALSE(issues.empty());
  EXPECT_TRUE(std::any_of(issues.begin(), issues.end(), [](const LinkIssue& issue) {
    return issue.kind == LinkIssueKind::ChildBeforeParent && issue.node == 2 && issue.child == 1;
  }));
}

TEST(validateGbsp, aDecodedFilePassesAndEachBrokenRuleIsNamed) {
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(hallTree()), file).ok);
  EXPECT_TRUE(validateGbsp(file).ok) << validateGbsp(file).message;
  {
    GbspFile broken = file;
    broken.tree.nodes[1].front = 0;
    EXPECT_EQ(validateGbsp(broken).message, "nodes record 1: child 0 is not a later node (pre-order)");
  }
  {
    GbspFile broken = file;
    broken.tree.fragments[0].sourcePolygon = 1u << 30;
    EXPECT_EQ(validateGbsp(broken).message, "fragments record 0: source polygon index out of range");
  }
  {
    GbspFile broken = file;
    broken.tree.leaves[0].front = !broken.tree.leaves[0].front;
    EXPECT_NE(validateGbsp(broken).message.find("leaves record 0: names the "), std::string::npos);
  }
  {
    GbspFile broken = file;
    broken.tree.leaves.pop_back();
    EXPECT_NE(validateGbsp(broken).message.find("leaves lump holds"), std::string::npos);
  }
}

}  // namespace
}  // namespace gbsp
