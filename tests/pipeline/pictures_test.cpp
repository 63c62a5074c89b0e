// The pictures (lib/viz), the canonical bytes, SHA-256 and the depfile format
// (tools/common/pipeline.h), checked for what they mean on compiled sample maps.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstring>
#include <regex>
#include <set>

#include "bsp/compile.h"
#include "common/pipeline.h"
#include "gbsp/gbsp_format.h"
#include "map_input.h"
#include "viz/viz.h"

namespace gbsp {
namespace {

Tree compileSample(const std::string& name) {
  Diagnostics diagnostics;
  const Map map = readMapFile(std::string(GBSP_SOURCE_DIR) + "/maps/" + name, InputOptions{}, diagnostics);
  return compileMap(map, CompileOptions{}, diagnostics).tree;
}

size_t countOf(const std::string& text, const std::string& needle) {
  size_t count = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++count;
  return count;
}

TEST(nodeDepths, rootIsZeroAndChildrenOneDeeper) {
  const Tree tree = compileSample("hall.obj");
  const std::vector<uint32_t> depth = nodeDepths(tree);
  ASSERT_EQ(depth.size(), tree.nodes.size());
  EXPECT_EQ(depth[0], 0u);
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    for (uint32_t child : {tree.nodes[i].back, tree.nodes[i].front}) {
      if (!isLeaf(child)) {
        EXPECT_EQ(depth[child], depth[i] + 1) << "node " << i;
      }
    }
  }
}

TEST(partitionSvg, drawsEveryFragmentOnceAndOnlyVerticalPlanes) {
  const Tree tree = compileSample("hall.obj");
  SvgOptions everything;
  everything.cutHeight = 1e300;
  const std::string svg = partitionSvg(tree, everything);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(countOf(svg, "<polygon "), tree.fragments.size());
  // Every fragment index appears exactly once in the polygons' titles.
  std::set<std::string> seen;
  const std::regex title("<title>fragment ([0-9]+),");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), title); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(seen.insert((*it)[1]).second) << "fragment " << (*it)[1] << " drawn twice";
  }
  EXPECT_EQ(seen.size(), tree.fragments.size());
  size_t vertical = 0;
  for (const Node& node : tree.nodes) vertical += std::fabs(tree.planes[node.plane].normal.z) < 1e-6 ? 1 : 0;
  const size_t lines = countOf(svg, "<line ");
  EXPECT_GT(lines, 0u);
  EXPECT_LE(lines, vertical);  // a plane whose cell it misses is not drawn; none but vertical ones
  EXPECT_EQ(svg.find("-0.00"), std::string::npos);
  EXPECT_EQ(svg, partitionSvg(tree, everything)) << "not deterministic";
  SvgOptions noPlanes;
  noPlanes.planes = false;
  EXPECT_EQ(countOf(partitionSvg(tree, noPlanes), "<line "), 0u);
}

TEST(partitionSvg, theDefaultCutLeavesOutWhatLiesWhollyAboveMidHeight) {
  const Tree tree = compileSample("hall.obj");
  double minZ = 1e300, maxZ = -1e300;
  for (const Vertex& v : tree.vertices) minZ = std::min(minZ, v.position.z), maxZ = std::max(maxZ, v.position.z);
  size_t below = 0;
  for (const Fragment& f : tree.fragments) {
    double lowest = 1e300;
    for (uint32_t v = 0; v < f.vertexCount; ++v) lowest = std::min(lowest, tree.vertices[f.firstVertex + v].position.z);
    below += lowest <= (minZ + maxZ) / 2 ? 1 : 0;
  }
  ASSERT_LT(below, tree.fragments.size());  // the hall's ceiling lies above the cut
  EXPECT_EQ(countOf(partitionSvg(tree), "<polygon "), below);
}

TEST(partitionSvg, emptyTreeIsStillAPicture) {
  const std::string svg = partitionSvg(Tree{});
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(countOf(svg, "<polygon "), 0u);
}

TEST(treeDot, foldsSubtreesBelowTheLevelLimit) {
  const Tree tree = compileSample("hall.obj");
  const std::vector<uint32_t> depth = nodeDepths(tree);
  for (uint32_t levels : {0u, 1u, 3u, 1000u}) {
    const std::string dot = treeDot(tree, levels);
    size_t shown = 0, cut = 0;
    for (size_t i = 0; i < depth.size(); ++i) {
      shown += depth[i] <= levels ? 1 : 0;
      cut += depth[i] == levels + 1 ? 1 : 0;
    }
    EXPECT_EQ(countOf(dot, "\\nplane "), shown) << "levels " << levels;
    EXPECT_EQ(countOf(dot, "shape=ellipse"), cut) << "levels " << levels;
    EXPECT_EQ(dot.rfind("digraph bsp {", 0), 0u);
  }
  // The root's folded children account for every other node.
  const std::string rootOnly = treeDot(tree, 0);
  const std::regex folded("label=\"([0-9]+) nodes?\"");
  uint64_t total = 0;
  for (auto it = std::sregex_iterator(rootOnly.begin(), rootOnly.end(), folded); it != std::sregex_iterator(); ++it) {
    total += std::stoul((*it)[1]);
  }
  EXPECT_EQ(total + 1, tree.nodes.size());
}

TEST(fragmentsGltf, countsMatchTheTreeAndBoundsAreTight) {
  const Tree tree = compileSample("hall.obj");
  const std::vector<uint8_t> bytes = fragmentsGltf(tree, GltfContainer::Text, "test");
  const nlohmann::json gltf = nlohmann::json::parse(bytes.begin(), bytes.end());
  EXPECT_EQ(gltf["asset"]["version"], "2.0");
  uint64_t vertices = 0, indices = 0;
  for (const Fragment& f : tree.fragments) {
    vertices += f.vertexCount;
    indices += 3 * (f.vertexCount - 2);
  }
  const auto& accessors = gltf["accessors"];
  EXPECT_EQ(accessors[0]["count"], vertices);
  EXPECT_EQ(accessors[2]["count"], vertices);
  EXPECT_EQ(accessors[3]["count"], indices);
  // Y-up: the map's z range is the glTF y range.
  double minZ = 1e300, maxZ = -1e300;
  for (const Vertex& v : tree.vertices) minZ = std::min(minZ, v.position.z), maxZ = std::max(maxZ, v.position.z);
  EXPECT_FLOAT_EQ(accessors[0]["min"][1].get<double>(), minZ);
  EXPECT_FLOAT_EQ(accessors[0]["max"][1].get<double>(), maxZ);
  size_t viewBytes = 0;
  for (const auto& view : gltf["bufferViews"]) viewBytes += view["byteLength"].get<size_t>();
  EXPECT_EQ(gltf["buffers"][0]["byteLength"], viewBytes);
  EXPECT_EQ(gltf["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
}

TEST(fragmentsGltf, glbHasHeaderAndAlignedChunks) {
  const Tree tree = compileSample("seed_example.obj");
  const std::vector<uint8_t> glb = fragmentsGltf(tree, GltfContainer::Binary, "test");
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  ASSERT_GE(glb.size(), 28u);
  EXPECT_EQ(u32(0), 0x46546C67u);
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), glb.size());
  const uint32_t jsonLength = u32(12);
  EXPECT_EQ(jsonLength % 4, 0u);
  EXPECT_EQ(u32(16), 0x4E4F534Au);
  const nlohmann::json gltf = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + jsonLength);
  EXPECT_FALSE(gltf["buffers"][0].contains("uri"));
  const uint32_t binLength = u32(20 + jsonLength);
  EXPECT_EQ(u32(24 + jsonLength), 0x004E4942u);
  EXPECT_EQ(binLength % 4, 0u);
  EXPECT_GE(binLength, gltf["buffers"][0]["byteLength"].get<uint32_t>());
  EXPECT_EQ(glb.size(), 28u + jsonLength + binLength);
}

TEST(sha256Hex, knownVectors) {
  auto hash = [](const std::string& s) {
    return tools::sha256Hex(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size()));
  };
  EXPECT_EQ(hash(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hash("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hash("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(hash(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(canonicalBytes, dropsOnlyTheProvenanceLump) {
  const Tree tree = compileSample("hall.obj");
  const ExtraLump provenance = tools::provenanceLump({{"tool", "bspc"}, {"version", "9.9"}});
  const ExtraLump other{1000, 1, {1, 2, 3}};
  const std::vector<uint8_t> plain = encodeGbsp(tree);
  const std::vector<uint8_t> withProvenance = encodeGbsp(tree, std::vector<ExtraLump>{provenance});
  ASSERT_NE(plain, withProvenance);
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(withProvenance, file).ok);
  EXPECT_EQ(tools::canonicalBytes(file), plain);
  // An unknown lump is kept: it may carry meaning.
  GbspFile both;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(tree, std::vector<ExtraLump>{provenance, other}), both).ok);
  EXPECT_EQ(tools::canonicalBytes(both), encodeGbsp(tree, std::vector<ExtraLump>{other}));
}

TEST(formatDepfile, escapesForMakeAndAddsEmptyRules) {
  EXPECT_EQ(tools::formatDepfile("out/a b.gbsp", {"maps/a b.obj", "x$y#z.json", "maps/a b.obj"}),
            "out/a\\ b.gbsp: \\\n  maps/a\\ b.obj \\\n  x$$y\\#z.json\n\nmaps/a\\ b.obj:\n\nx$$y\\#z.json:\n");
  EXPECT_EQ(tools::depfilePath("out/a.gbsp", ""), "out/a.gbsp.d");
  EXPECT_EQ(tools::depfilePath("out/a.gbsp", "deps/a.d"), "deps/a.d");
}

TEST(makeStyleArguments, rewritesMdAndMfOnly) {
  const char* argv[] = {"bspc", "-MD", "-MFdeps.d", "-MF", "x.d", "-q", "--", "-MD"};
  const std::vector<std::string> args = tools::makeStyleArguments(8, argv);
  const std::vector<std::string> expected = {"bspc", "--MD", "--MF", "deps.d", "--MF", "x.d", "-q", "--", "-MD"};
  EXPECT_EQ(args, expected);
}

}  // namespace
}  // namespace gbsp
