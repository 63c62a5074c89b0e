// The viewer page's tables and its assembly (lib/gbsp/viz/html_viewer.h), on compiled sample
// maps: what the page draws is the file's, the leaves a fragment faces are those the fill saw,
// and the page is one self-contained, deterministic document.
#include <gtest/gtest.h>
#include <zlib.h>

#include <nlohmann/json.hpp>

#include <set>

#include "gbsp/bsp/traverse.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"
#include "gbsp/space/fill.h"
#include "gbsp/viz/html_viewer.h"

namespace gbsp {
namespace {

Tree compileSample(const std::string& name) {
  Diagnostics diagnostics;
  const Map map = readMapFile(std::string(GBSP_SOURCE_DIR) + "/maps/" + name, InputOptions{}, diagnostics);
  return compileMap(map, CompileOptions{}, diagnostics).world().tree;
}

size_t countOf(const std::string& text, const std::string& needle) {
  size_t count = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++count;
  return count;
}

TEST(base64Encode, matchesTheRfc4648Vectors) {
  const auto encode = [](const std::string& text) {
    return base64Encode(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  };
  EXPECT_EQ(encode(""), "");
  EXPECT_EQ(encode("f"), "Zg==");
  EXPECT_EQ(encode("fo"), "Zm8=");
  EXPECT_EQ(encode("foo"), "Zm9v");
  EXPECT_EQ(encode("foob"), "Zm9vYg==");
  EXPECT_EQ(encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encode("foobar"), "Zm9vYmFy");
  const uint8_t high[] = {0xFB, 0xFF, 0xBF};
  EXPECT_EQ(base64Encode(high), "+/+/");
}

TEST(zlibCompress, inflatesBackToTheSameBytes) {
  std::vector<uint8_t> bytes;
  for (uint32_t i = 0; i < 100000; ++i) bytes.push_back(uint8_t((i * 2654435761u) >> 24 & (i % 7 == 0 ? 0xFF : 0x0F)));
  const std::vector<uint8_t> packed = zlibCompress(bytes);
  EXPECT_LT(packed.size(), bytes.size());
  std::vector<uint8_t> back(bytes.size());
  uLongf size = uLongf(back.size());
  ASSERT_EQ(uncompress(back.data(), &size, packed.data(), uLong(packed.size())), Z_OK);
  EXPECT_EQ(size, bytes.size());
  EXPECT_EQ(back, bytes);
}

// Every drawn fragment of a filled level faces a leaf one can see into (else the fill would
// have hidden it), and the leaf just in front of its centroid is among those it faces.
TEST(fragmentFacedLeaves, agreeWithTheFillAndWithThePointQuery) {
  const Tree tree = compileSample("hall.map");
  bool sealed = false;
  for (const Leaf& leaf : tree.leaves) sealed = sealed || leaf.outside;
  ASSERT_TRUE(sealed) << "hall.map compiles to a sealed, filled level";
  ASSERT_FALSE(tree.fragments.empty());
  for (uint32_t f = 0; f < tree.fragments.size(); ++f) {
    const std::vector<uint32_t> leaves = fragmentFacedLeaves(tree, f);
    ASSERT_FALSE(leaves.empty()) << "fragment " << f;
    EXPECT_TRUE(std::is_sorted(leaves.begin(), leaves.end()));
    bool seeThrough = false;
    for (const uint32_t leaf : leaves) {
      ASSERT_LT(leaf, tree.leaves.size());
      seeThrough = seeThrough || leafSeeThrough(tree.leaves[leaf]);
    }
    EXPECT_TRUE(seeThrough) << "drawn fragment " << f << " faces only opaque or outside leaves";
    const Fragment& fragment = tree.fragments[f];
    const Node& node = tree.nodes[fragment.node];
    const bool same = f < node.firstFragment + node.sameCount;
    const Vec3 normal = same ? tree.planes[node.plane].normal : -tree.planes[node.plane].normal;
    Vec3 centre;
    for (uint32_t v = 0; v < fragment.vertexCount; ++v) centre = centre + tree.vertices[fragment.firstVertex + v];
    centre = centre * (1.0 / fragment.vertexCount);
    const uint32_t front = pointContents(tree, centre + normal * 0.25).leaf;
    EXPECT_TRUE(std::binary_search(leaves.begin(), leaves.end(), front))
        << "fragment " << f << ": the leaf in front of its centre, " << front << ", is not among those it faces";
  }
}

TEST(viewerTables, holdEveryFragmentTheTreeAndThePvsRows) {
  const Tree tree = compileSample("hall.map");
  ViewerInput input;
  input.title = "hall.gbsp";
  input.world = &tree;
  input.visibility.mode = "fast";
  input.visibility.rowOfLeaf.assign(tree.leaves.size(), kNoViewerRow);
  input.visibility.rows = {{1, 2, 3}, {2, 5}};
  input.visibility.rowOfLeaf[2] = 0;
  input.visibility.rowOfLeaf[5] = 1;
  const ViewerTables tables = viewerTables(input);
  const nlohmann::json meta = nlohmann::json::parse(tables.meta);
  EXPECT_EQ(meta["format"], 1);
  EXPECT_EQ(meta["data_bytes"], tables.data.size());
  const auto section = [&](const char* name) {
    const nlohmann::json& s = meta["sections"][name];
    EXPECT_EQ(s["offset"].get<size_t>() % 8, 0u) << name;
    const size_t size = s["count"].get<size_t>() * (s["type"] == "f64" ? 8 : s["type"] == "u8" ? 1 : 4);
    EXPECT_LE(s["offset"].get<size_t>() + size, tables.data.size()) << name;
    return std::span<const uint8_t>(tables.data.data() + s["offset"].get<size_t>(), size);
  };
  const auto words = [&](const char* name) {
    const std::span<const uint8_t> bytes = section(name);
    std::vector<uint32_t> out(bytes.size() / 4);
    std::memcpy(out.data(), bytes.data(), bytes.size());
    return out;
  };
  const std::vector<uint32_t> polygons = words("polygons");
  ASSERT_EQ(polygons.size(), 6 * (tree.fragments.size() + tree.hiddenFragments.size()));
  // The world's drawn fragments first, in fragment order, then its hidden ones.
  for (uint32_t f = 0; f < tree.fragments.size(); ++f) {
    EXPECT_EQ(polygons[f * 6 + 1], tree.fragments[f].vertexCount);
    EXPECT_EQ(polygons[f * 6 + 3], tree.fragments[f].node);
    EXPECT_EQ(polygons[f * 6 + 4], f);
    EXPECT_EQ(polygons[f * 6 + 5], 0u);  // model 0, drawn
  }
  for (uint32_t h = 0; h < tree.hiddenFragments.size(); ++h) {
    const uint32_t p = uint32_t(tree.fragments.size()) + h;
    EXPECT_EQ(polygons[p * 6 + 4], h);
    EXPECT_EQ(polygons[p * 6 + 5] & 1u, 1u);
  }
  EXPECT_EQ(words("nodes").size(), 6 * tree.nodes.size());
  EXPECT_EQ(section("planes").size(), 32 * tree.planes.size());
  EXPECT_EQ(section("leaf_contents").size(), tree.leaves.size());
  const std::vector<uint32_t> facedStart = words("faced_start");
  ASSERT_EQ(facedStart.size(), tree.fragments.size() + 1);
  EXPECT_EQ(facedStart.back(), words("faced_leaves").size());
  // The rows as bit sets over the leaves some row holds: 1, 2, 3 and 5.
  EXPECT_EQ(words("pvs_columns"), (std::vector<uint32_t>{1, 2, 3, 5}));
  const std::span<const uint8_t> rows = section("pvs_rows");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], 0b0111);
  EXPECT_EQ(rows[1], 0b1010);
  EXPECT_EQ(words("pvs_row_of_leaf")[5], 1u);
}

// A liquid's faces are drawn from both sides (kDrawnBothSides): the page marks their source
// polygons (source_flags, bit 0), the viewer draws their backs and culls every other back face.
TEST(viewerTables, markTheSourcePolygonsDrawnFromBothSides) {
  Diagnostics diagnostics;
  const Map map = readMapFile(std::string(GBSP_SOURCE_DIR) + "/tests/maps/liquid_csg.map", InputOptions{}, diagnostics);
  const Tree tree = compileMap(map, CompileOptions{}, diagnostics).world().tree;
  ViewerInput input;
  input.title = "liquid_csg.gbsp";
  input.world = &tree;
  const ViewerTables tables = viewerTables(input);
  const nlohmann::json meta = nlohmann::json::parse(tables.meta);
  const nlohmann::json& section = meta["sections"]["source_flags"];
  ASSERT_EQ(section["type"], "u8");
  ASSERT_EQ(section["count"].get<size_t>(), tree.sourcePolygons.size());
  const uint8_t* flags = tables.data.data() + section["offset"].get<size_t>();
  size_t both = 0, one = 0;
  for (size_t s = 0; s < tree.sourcePolygons.size(); ++s) {
    const bool liquid = contentsLiquid(Contents(tree.brushes[tree.sourcePolygons[s].brush].contents));
    const bool marked = (tree.sourcePolygons[s].attributes & kDrawnBothSides) != 0;
    EXPECT_EQ(marked, liquid) << "source " << s;
    EXPECT_EQ(flags[s] & 1u, marked ? 1u : 0u) << "source " << s;
    (marked ? both : one) += 1;
  }
  EXPECT_GT(both, 0u);
  EXPECT_GT(one, 0u);
}

TEST(viewerHtml, isOneSelfContainedDeterministicPage) {
  const Tree tree = compileSample("hall.map");
  ViewerInput input;
  input.title = "a <b>&\"level\".gbsp";
  input.world = &tree;
  // Names a page must carry as text: one that would end a script element, one that looks like
  // a marker of the template.
  input.entities.push_back({"info_player_start", "</script><script>alert(1)</script>", {0, 0, 24}, 90, kNoViewerModel});
  input.entities.push_back({"light", "@@GBSP_JS@@", {0, 0, 64}, 0, kNoViewerModel});
  input.leakPath = {{0, 0, 24}, {0, 0, 1000}};
  input.leakSource = "hall.pts";
  const std::string page = viewerHtml(input);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(countOf(page, "@@GBSP_"), 1u) << "only the entity's name, as it is";
  // The template's three scripts and nothing else end a script element.
  EXPECT_EQ(countOf(page, "</script>"), 3u);
  EXPECT_NE(page.find("a &lt;b&gt;&amp;&quot;level&quot;.gbsp"), std::string::npos);
  EXPECT_EQ(page.find("<b>&"), std::string::npos);
  // Nothing to fetch: no URL, and a policy that forbids any.
  EXPECT_EQ(page.find("http://"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  EXPECT_EQ(page.find("src="), std::string::npos);
  EXPECT_NE(page.find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(page, viewerHtml(input)) << "not deterministic";
  // The data element is base64 of a zlib stream holding the tables.
  const size_t open = page.find("id=\"gbsp-data\">"), close = page.find("</script>", open);
  ASSERT_NE(open, std::string::npos);
  const std::string data = page.substr(open + 15, close - open - 15);
  EXPECT_EQ(data.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/="),
            std::string::npos);
  EXPECT_EQ(data, base64Encode(zlibCompress(viewerTables(input).data)));
  const std::string meta = viewerTables(input).meta;
  EXPECT_NE(meta.find("</script><script>alert(1)</script>"), std::string::npos);
  EXPECT_NE(page.find("\\u003c/script>\\u003cscript>alert(1)\\u003c/script>"), std::string::npos);
}

TEST(viewerTables, anEmptyWorldStillMakesAPage) {
  ViewerInput input;
  input.title = "nothing";
  const std::string page = viewerHtml(input);
  EXPECT_NE(page.find("id=\"gbsp-meta\""), std::string::npos);
  const nlohmann::json meta = nlohmann::json::parse(viewerTables(input).meta);
  EXPECT_EQ(meta["models"][0]["drawn"], 0);
  EXPECT_EQ(meta["sections"]["leaf_contents"]["count"], 1);
}

}  // namespace
}  // namespace gbsp
