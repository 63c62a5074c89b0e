// The pictures (lib/gbsp/viz), the canonical bytes, SHA-256 and the depfile format
// (tools/common/pipeline.h), checked for what they mean on compiled sample maps.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <regex>
#include <set>

#include "common/pipeline.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/viz/viz.h"

namespace gbsp {
namespace {

Tree compileSample(const std::string& name) {
  Diagnostics diagnostics;
  const Map map = readMapFile(std::string(GBSP_SOURCE_DIR) + "/maps/" + name, InputOptions{}, diagnostics);
  return compileMap(map, unmergedOptions(), diagnostics).world().tree;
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
  // Floors, ceilings and slopes are polygons, walls the segments they make seen from above.
  EXPECT_EQ(countOf(svg, "<polygon ") + countOf(svg, "<polyline "), tree.fragments.size());
  EXPECT_GT(countOf(svg, "<polyline "), 0u);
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
  for (const Vec3& p : tree.vertices) minZ = std::min(minZ, p.z), maxZ = std::max(maxZ, p.z);
  size_t below = 0;
  for (const Fragment& f : tree.fragments) {
    double lowest = 1e300;
    for (uint32_t v = 0; v < f.vertexCount; ++v) lowest = std::min(lowest, tree.vertices[f.firstVertex + v].z);
    below += lowest <= (minZ + maxZ) / 2 ? 1 : 0;
  }
  ASSERT_LT(below, tree.fragments.size());  // the hall's ceiling lies above the cut
  const std::string svg = partitionSvg(tree);
  EXPECT_EQ(countOf(svg, "<polygon ") + countOf(svg, "<polyline "), below);
  EXPECT_NE(svg.find("cut at z = " + std::to_string(int((minZ + maxZ) / 2))), std::string::npos)
      << "the picture states its cut height";
}

// The seed's example is four vertical walls: seen from above they have no area, so each
// fragment is drawn as the segment it makes in the plan, on its wall's line.
TEST(partitionSvg, aMapOfWallsShowsEveryWallFragment) {
  const Tree tree = compileSample("seed_example.obj");
  const std::string svg = partitionSvg(tree);
  EXPECT_EQ(countOf(svg, "<polygon "), 0u);
  ASSERT_EQ(countOf(svg, "<polyline "), tree.fragments.size());
  const std::regex segment("<polyline points=\"([-0-9.]+),([-0-9.]+) ([-0-9.]+),([-0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), segment); it != std::sregex_iterator(); ++it) {
    const double x0 = std::stod((*it)[1]), y0 = -std::stod((*it)[2]);
    const double x1 = std::stod((*it)[3]), y1 = -std::stod((*it)[4]);
    EXPECT_GT(std::hypot(x1 - x0, y1 - y0), 0.5) << (*it)[0];
    // On one of the walls x = ±2 or y = 0, -4.
    const bool onX = (std::fabs(std::fabs(x0) - 2) < 1e-6 && x0 == x1);
    const bool onY = (std::fabs(y0) < 1e-6 || std::fabs(y0 + 4) < 1e-6) && y0 == y1;
    EXPECT_TRUE(onX || onY) << (*it)[0];
  }
}

// Each legend label is black or white, whichever contrasts more with its cell: at least
// 4.5:1 (WCAG 2), so no black "0" on dark blue.
TEST(partitionSvg, legendLabelsAreReadable) {
  const std::string svg = partitionSvg(compileSample("hall.obj"));
  auto luminance = [](const std::string& hex) {
    double l = 0.0;
    const double weight[3] = {0.2126, 0.7152, 0.0722};
    for (int i = 0; i < 3; ++i) {
      const double c = std::stoi(hex.substr(1 + 2 * i, 2), nullptr, 16) / 255.0;
      l += weight[i] * (c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return l;
  };
  const size_t legend = svg.find("<g id=\"legend\"");
  ASSERT_NE(legend, std::string::npos);
  const std::string part = svg.substr(legend);
  const std::regex cell("fill=\"(#[0-9a-f]{6})\"/>\n<text [^>]*fill=\"(#[0-9a-f]{6})\">([0-9]+)<");
  size_t cells = 0;
  for (auto it = std::sregex_iterator(part.begin(), part.end(), cell); it != std::sregex_iterator(); ++it, ++cells) {
    const double a = luminance((*it)[1]), b = luminance((*it)[2]);
    EXPECT_GE((std::max(a, b) + 0.05) / (std::min(a, b) + 0.05), 4.5) << "depth " << (*it)[3] << ": " << (*it)[0];
  }
  EXPECT_GE(cells, 2u);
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
  // Summed over every brush's primitives; the POSITION bounds over all of them are tight.
  const auto& accessors = gltf["accessors"];
  uint64_t positionCount = 0, colorCount = 0, indexCount = 0, triangles = 0;
  double minY = 1e300, maxY = -1e300;
  for (const auto& mesh : gltf["meshes"]) {
    for (const auto& primitive : mesh["primitives"]) {
      const auto& position = accessors[primitive["attributes"]["POSITION"].get<size_t>()];
      positionCount += position["count"].get<uint64_t>();
      colorCount += accessors[primitive["attributes"]["COLOR_0"].get<size_t>()]["count"].get<uint64_t>();
      indexCount += accessors[primitive["indices"].get<size_t>()]["count"].get<uint64_t>();
      triangles += primitive["extras"]["fragments"].size();
      minY = std::min(minY, position["min"][1].get<double>());
      maxY = std::max(maxY, position["max"][1].get<double>());
    }
  }
  EXPECT_EQ(positionCount, vertices);
  EXPECT_EQ(colorCount, vertices);
  EXPECT_EQ(indexCount, indices);
  EXPECT_EQ(triangles * 3, indices) << "one fragment index per triangle";
  // Y-up: the map's z range is the glTF y range.
  double minZ = 1e300, maxZ = -1e300;
  for (const Vec3& p : tree.vertices) minZ = std::min(minZ, p.z), maxZ = std::max(maxZ, p.z);
  EXPECT_FLOAT_EQ(minY, minZ);
  EXPECT_FLOAT_EQ(maxY, maxZ);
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
  const ExtraLump provenance = provenanceLump({{"tool", "bspc"}, {"version", "9.9"}});
  const ExtraLump other{1000, 1, {1, 2, 3}};
  const std::vector<uint8_t> plain = encodeGbsp(tree);
  const std::vector<uint8_t> withProvenance = encodeGbsp(tree, std::vector<ExtraLump>{provenance});
  ASSERT_NE(plain, withProvenance);
  GbspFile file;
  ASSERT_TRUE(decodeGbsp(withProvenance, file).ok);
  EXPECT_EQ(canonicalBytes(file), plain);
  // An unknown lump is kept: it may carry meaning.
  GbspFile both;
  ASSERT_TRUE(decodeGbsp(encodeGbsp(tree, std::vector<ExtraLump>{provenance, other}), both).ok);
  EXPECT_EQ(canonicalBytes(both), encodeGbsp(tree, std::vector<ExtraLump>{other}));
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

TEST(partitionSvg, drawsALeakPathFromItsEntityOnTop) {
  const Tree tree = compileSample("hall.obj");
  SvgOptions options;
  EXPECT_EQ(countOf(partitionSvg(tree, options), "id=\"leak\""), 0u);
  options.leakPath = {{1, 2, 3}, {10, 2, 3}, {10, 40, 3}};
  const std::string svg = partitionSvg(tree, options);
  ASSERT_EQ(countOf(svg, "id=\"leak\""), 1u);
  // After the partition and the planes (on top), before the caption; from the entity's circle.
  EXPECT_GT(svg.find("id=\"leak\""), svg.find("id=\"grid\""));
  EXPECT_LT(svg.find("id=\"leak\""), svg.find("id=\"caption\""));
  EXPECT_NE(svg.find("<circle cx=\"1"), std::string::npos);
  EXPECT_NE(svg.find("points=\"1.0000,-2.0000 10.0000,-2.0000 10.0000,-40.0000\""), std::string::npos)
      << svg.substr(svg.find("id=\"leak\""), 400);
}

TEST(fragmentsGltf, aLeakPathIsANodeOfItsOwn) {
  const Tree tree = compileSample("hall.obj");
  const std::vector<Vec3> path = {{1, 2, 3}, {10, 2, 3}, {10, 40, 3}};
  const std::vector<uint8_t> bytes = fragmentsGltf(tree, GltfContainer::Text, "test", path);
  const nlohmann::json gltf = nlohmann::json::parse(bytes.begin(), bytes.end());
  const nlohmann::json& node = gltf["nodes"].back();
  EXPECT_EQ(node["name"], "leak_path");
  const nlohmann::json& primitive = gltf["meshes"][node["mesh"].get<size_t>()]["primitives"][0];
  EXPECT_EQ(primitive["mode"], 3);  // a line strip
  const nlohmann::json& accessor = gltf["accessors"][primitive["attributes"]["POSITION"].get<size_t>()];
  EXPECT_EQ(accessor["count"], 3);
  // Y-up: (x, y, z) → (x, z, −y).
  EXPECT_EQ(accessor["min"], nlohmann::json::array({1.0, 3.0, -40.0}));
  EXPECT_EQ(accessor["max"], nlohmann::json::array({10.0, 3.0, -2.0}));
  EXPECT_EQ(gltf["materials"][primitive["material"].get<size_t>()]["name"], "leak path");
  // Without a path, no such node.
  const std::vector<uint8_t> plain = fragmentsGltf(tree, GltfContainer::Text, "test");
  EXPECT_EQ(std::string(plain.begin(), plain.end()).find("leak_path"), std::string::npos);
}

}  // namespace
}  // namespace gbsp
