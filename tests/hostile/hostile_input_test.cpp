// Hostile and careless input in the library (docs/exit-codes.md, "Limits"): a leak's point file
// of any length, entity values with Quake's high-bit bytes and repeated keys, an entity of
// 100,000 keys, texture scales and coordinates beyond the limits, traces out to ±1e308.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/gbspfile/entity_lump.h"
#include "gbsp/geom/polyline.h"
#include "gbsp/portals/portals.h"
#include "gbsp/query/query.h"
#include "hostile_maps.h"

namespace gbsp {
namespace {

std::span<const uint8_t> bytesOf(const std::string& text) {
  return std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

CompileOutput compileMapText(const std::string& text, const std::string& name, CompileOptions options = {}) {
  Diagnostics diagnostics;
  CompileInput input;
  input.map = readMapBytes(bytesOf(text), name, ".", InputOptions{-1, "map"}, diagnostics);
  Context context(&diagnostics);
  return compile(context, std::move(input), options);
}

std::vector<Vec3> readPoints(const std::string& text) {
  std::vector<Vec3> points;
  std::istringstream in(text);
  for (Vec3 p; in >> p.x >> p.y >> p.z;) points.push_back(p);
  return points;
}

TEST(simplifyPolyline, keepsItsEndsJoinsStraightRunsAndStaysWithinTheCount) {
  // A straight line of 1,000 points is its two ends.
  std::vector<Vec3> line;
  for (int k = 0; k < 1000; ++k) line.push_back({double(k), 0, 0});
  const std::vector<Vec3> straight = simplifyPolyline(line, 4096, 1e-9);
  ASSERT_EQ(straight.size(), 2u);
  EXPECT_EQ(straight.front(), line.front());
  EXPECT_EQ(straight.back(), line.back());
  // A path that turns back keeps its turn.
  const std::vector<Vec3> back = simplifyPolyline(std::vector<Vec3>{{0, 0, 0}, {10, 0, 0}, {5, 0, 0}}, 4096, 1e-9);
  EXPECT_EQ(back.size(), 3u);
  // A zig-zag of 20,000 corners: at most the count, ends kept, never longer than the path.
  std::vector<Vec3> zigzag;
  for (int k = 0; k < 20000; ++k) zigzag.push_back({double(k), double(k % 2) * (1 + k % 7), 0});
  const std::vector<Vec3> few = simplifyPolyline(zigzag, 4096, 1e-9);
  EXPECT_LE(few.size(), 4096u);
  EXPECT_GE(few.size(), 4000u);
  EXPECT_EQ(few.front(), zigzag.front());
  EXPECT_EQ(few.back(), zigzag.back());
  EXPECT_LE(polylineLength(few), polylineLength(zigzag));
}

// A zig-zag corridor of 40 legs of a million units leaks along its whole length (39 million
// units): the point file once held a point every 8 units (208 MB); it holds at most 4,096.
TEST(pointfile, aCorridorOfFortyMillionUnitsWritesAtMostFourThousandPoints) {
  const CompileOutput output = compileMapText(hostile::corridorMap(40, 1e6), "corridor.map");
  ASSERT_TRUE(output.world().seal.leak.leaked);
  const std::vector<Vec3>& path = output.world().seal.leak.path;
  const double total = polylineLength(path);
  EXPECT_GT(total, 3.8e7);
  const std::vector<Vec3> points = readPoints(formatPointfile(path));
  EXPECT_LE(points.size(), kMaxPointfilePoints);
  EXPECT_GT(points.size(), 1000u);          // the room the cap leaves is used: points along the legs
  EXPECT_EQ(points.front(), path.front());  // the entity
  EXPECT_EQ(points.back(), path.back());    // beyond the box
  // The legs are straight: the simplified line is as long as the path.
  EXPECT_NEAR(polylineLength(points), total, 1e-6 * total);
  // A short path keeps a point at most 8 units apart, as before.
  const std::vector<Vec3> shortPath{{0, 0, 0}, {100, 0, 0}, {100, 50, 0}};
  const std::vector<Vec3> dense = readPoints(formatPointfile(shortPath));
  for (size_t k = 1; k < dense.size(); ++k) EXPECT_LE(length(dense[k] - dense[k - 1]), 8.0 + 1e-9);
  EXPECT_EQ(dense.back(), shortPath.back());
}

// Quake's high-bit characters (coloured text) and repeated keys, in worldspawn, a brush entity
// and a point entity: every value reaches the entity lump byte for byte, a repeated key once,
// at its first place, with its last value. (They once failed as "not valid JSON" but in the
// point entity.)
TEST(mapEntities, highBitBytesAndRepeatedKeysReachTheLumpByteForByte) {
  const std::string coloured = "\xc8\xe5\xec\xec\xef \x80\x81\xff";  // high-bit Quake text, not UTF-8
  const std::string box =
      "{\n( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) w 0 0 0 1 1\n( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) w 0 0 0 1 1\n"
      "( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) w 0 0 0 1 1\n( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) w 0 0 0 1 1\n"
      "( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) w 0 0 0 1 1\n( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) w 0 0 0 1 1\n}\n";
  const std::string keys = "\"message\" \"first\"\n\"_c\" \"" + coloured + "\"\n\"message\" \"" + coloured +
                           " last\"\n\"quoted\" \"a \\\"b\\\" \\\\ c\"\n";
  const std::string text = "{\n\"classname\" \"worldspawn\"\n" + keys + box + "}\n{\n\"classname\" \"func_wall\"\n" +
                           keys + box + "}\n{\n\"classname\" \"info_null\"\n\"origin\" \"8 8 8\"\n" + keys + "}\n";
  const CompileOutput output = compileMapText(text, "coloured.map");
  std::vector<uint8_t> lumpBytes;
  for (const ExtraLump& lump : output.lumps) {
    if (lump.type == uint32_t(LumpType::Entities)) lumpBytes = lump.bytes;
  }
  entity::EntityLump lump;
  ASSERT_TRUE(entity::decodeEntityLump(lumpBytes, lump).ok);
  ASSERT_EQ(lump.entities.size(), 3u);
  for (const entity::Entity& e : lump.entities) {
    std::vector<std::pair<std::string, std::string>> free;
    for (const auto& kv : e.keys) {
      if (kv.first != "origin" && kv.first != "model") free.push_back(kv);
    }
    const std::vector<std::pair<std::string, std::string>> expected{
        {"message", coloured + " last"}, {"_c", coloured}, {"quoted", "a \"b\" \\ c"}};
    EXPECT_EQ(free, expected) << e.classname;
  }
}

// An entity of 100,000 keys: each insertion once looked through the keys before it (N²,
// seconds); every key reaches the lump.
TEST(mapEntities, aHundredThousandKeysReachTheLump) {
  const CompileOutput output = compileMapText(hostile::keysMap(100000), "keys.map");
  ASSERT_EQ(output.entities.entities.size(), 2u);
  for (const entity::Entity& e : output.entities.entities) {
    size_t numbered = 0;
    for (const auto& [key, value] : e.keys) {
      if (key == "k" + std::to_string(numbered) && value == std::to_string(numbered)) ++numbered;
    }
    EXPECT_EQ(numbered, 100000u) << e.classname;  // every key, in order
  }
}

TEST(quakeMap, aTextureScaleOfOneEMinus300IsRefusedAtItsToken) {
  const std::string text =
      "{\n\"classname\" \"worldspawn\"\n{\n( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) w 0 0 0 1e-300 1\n"
      "( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) w 0 0 0 1 1\n( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) w 0 0 0 1 1\n"
      "( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) w 0 0 0 1 1\n( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) w 0 0 0 1 1\n"
      "( 0 0 64 ) ( 0 1 64 ) ( 1 0 64 ) w 0 0 0 1 1\n}\n}\n";
  Diagnostics diagnostics;
  try {
    parseQuakeMap(text, "scale.map", diagnostics);
    FAIL() << "accepted";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    const std::string message = error.diagnostic().format();
    EXPECT_NE(message.find("scale.map:4:39"), std::string::npos) << message;
    EXPECT_NE(message.find("texture scale \"1e-300\" is too small"), std::string::npos) << message;
  }
}

TEST(coordinates, aDecodedVertexBeyondTheLimitIsRefused) {
  const CompileOutput output = compileMapText(hostile::keysMap(1), "box.map");
  Tree tree = output.world().tree;
  ASSERT_FALSE(tree.vertices.empty());
  for (const double bad : {1.7e308, -2e30}) {
    tree.vertices[0].x = bad;
    GbspFile file;
    const DecodeStatus status = decodeGbsp(encodeGbsp(tree, {}), file);
    EXPECT_FALSE(status.ok);
    EXPECT_NE(status.message.find("vertices record 0: position is beyond"), std::string::npos) << status.message;
  }
  tree.vertices[0] = output.world().tree.vertices[0];
  if (tree.vertexAttributes.empty()) tree.vertexAttributes.assign(tree.vertices.size(), VertexAttributes{});
  tree.vertexAttributes[0].uv.u = std::nan("");
  GbspFile file;
  const DecodeStatus status = decodeGbsp(encodeGbsp(tree, {}), file);
  EXPECT_FALSE(status.ok);
  EXPECT_NE(status.message.find("texture coordinate is not finite"), std::string::npos) << status.message;
}

// Traces and boxes from -1e308 to 1e308 across the sealed box: a fraction that is a number, a
// clear start, and the hit on the near wall, as a short trace along the same line finds it.
TEST(queries, tracesOutToTheLargestDoublesHitTheWallsAShortTraceHits) {
  const CompileOutput output = compileMapText(hostile::keysMap(1), "box.map");
  const Tree& tree = output.world().tree;
  const BoxHulls hulls = buildBoxHulls(tree);
  for (const double z : {32.0, 128.0, 200.0}) {
    const TraceResult huge = traceLine(tree, {-1e308, 128, z}, {1e308, 128, z});
    const TraceResult near = traceLine(tree, {-1000, 128, z}, {1000, 128, z});
    EXPECT_TRUE(std::isfinite(huge.fraction));
    EXPECT_FALSE(huge.startSolid);
    ASSERT_TRUE(huge.hit);
    EXPECT_EQ(huge.normal, near.normal);
    EXPECT_EQ(huge.distance, near.distance);
    EXPECT_EQ(huge.contents, near.contents);
    const TraceResult box = traceBox(tree, hulls, {-8, -8, -8}, {8, 8, 8}, {128, -1e308, z}, {128, 1e308, z});
    EXPECT_TRUE(std::isfinite(box.fraction));
    EXPECT_FALSE(box.startSolid);
    EXPECT_TRUE(box.hit);
    EXPECT_EQ(box.normal, (Vec3{0, -1, 0}));
    EXPECT_TRUE(std::isfinite(box.end.x) && std::isfinite(box.end.y) && std::isfinite(box.end.z));
  }
  // A box the size of everything overlaps solid at once, wherever it starts.
  const TraceResult all =
      traceBox(tree, hulls, {-1e308, -1e308, -1e308}, {1e308, 1e308, 1e308}, {128, 128, 128}, {129, 128, 128});
  EXPECT_TRUE(all.startSolid);
  EXPECT_TRUE(std::isfinite(all.fraction));
}

}  // namespace
}  // namespace gbsp
