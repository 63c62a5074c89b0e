// Quake .map input: tokenizer locations and messages, parser errors, brushes from planes,
// texture projections, contents, and the shared levels compared with their OBJ versions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/formats/quake/map_tokenizer.h"
#include "gbsp/formats/quake/quake_map_reader.h"
#include "gbsp/model/contents.h"

namespace gbsp {
namespace {

using quake::Tokenizer;
using quake::TokenKind;

Error parseError(const std::string& text) {
  Diagnostics diagnostics;
  try {
    parseQuakeMap(text, "t.map", diagnostics);
  } catch (const Error& error) {
    return error;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return Error(ErrorKind::Internal, Diagnostic{});
}

// A box brush from min to max with one texture, Quake standard format.
std::string boxBrush(double x0, double y0, double z0, double x1, double y1, double z1,
                     const std::string& texture = "wall") {
  std::ostringstream out;
  auto plane = [&](double ax, double ay, double az, double bx, double by, double bz, double cx, double cy, double cz) {
    out << "( " << ax << " " << ay << " " << az << " ) ( " << bx << " " << by << " " << bz << " ) ( " << cx << " " << cy
        << " " << cz << " ) " << texture << " 0 0 0 1 1\n";
  };
  out << "{\n";
  plane(x0, 0, 0, x0, 1, 0, x0, 0, 1);  // -x: (c-a)x(b-a) = (0,0,1)x(0,1,0) = (-1,0,0)
  plane(x1, 0, 0, x1, 0, 1, x1, 1, 0);  // +x
  plane(0, y0, 0, 0, y0, 1, 1, y0, 0);  // -y
  plane(0, y1, 0, 1, y1, 0, 0, y1, 1);  // +y
  plane(0, 0, z0, 1, 0, z0, 0, 1, z0);  // -z
  plane(0, 0, z1, 0, 1, z1, 1, 0, z1);  // +z
  out << "}\n";
  return out.str();
}

std::string world(const std::string& brushes, const std::string& keys = "") {
  return "{\n\"classname\" \"worldspawn\"\n" + keys + brushes + "}\n";
}

Vec3 newell(const std::vector<Vertex>& vertices) {
  Vec3 n;
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Vec3& a = vertices[i].position;
    const Vec3& b = vertices[(i + 1) % vertices.size()].position;
    n = n + Vec3{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
  }
  return n;
}

double area(const std::vector<Vertex>& vertices) { return 0.5 * length(newell(vertices)); }

// ---- tokenizer ----------------------------------------------------------------------

TEST(quakeTokenizer, splitsPunctuationAndKeepsLinesAndColumnsAcrossCrlfAndComments) {
  Tokenizer tokens("// comment\r\n{ \"a\\\"b\" (1 2)\r\n  *04water // tail\r\n}", "t.map");
  quake::Token t = tokens.next();
  EXPECT_EQ(t.kind, TokenKind::OpenBrace);
  EXPECT_EQ(t.line, 2u);
  EXPECT_EQ(t.column, 1u);
  t = tokens.next();
  EXPECT_EQ(t.kind, TokenKind::String);
  EXPECT_EQ(t.text, "a\"b");
  EXPECT_EQ(t.column, 3u);
  t = tokens.next();
  EXPECT_EQ(t.kind, TokenKind::OpenParen);
  EXPECT_EQ(t.column, 10u);
  t = tokens.next();
  EXPECT_EQ(t.kind, TokenKind::Word);
  EXPECT_EQ(t.text, "1");
  EXPECT_EQ(t.column, 11u);
  EXPECT_EQ(tokens.next().text, "2");
  EXPECT_EQ(tokens.next().kind, TokenKind::CloseParen);
  t = tokens.nextTextureName();
  EXPECT_EQ(t.text, "*04water");
  EXPECT_EQ(t.line, 3u);
  EXPECT_EQ(t.column, 3u);
  t = tokens.next();
  EXPECT_EQ(t.kind, TokenKind::CloseBrace);
  EXPECT_EQ(t.line, 4u);
  EXPECT_EQ(tokens.next().kind, TokenKind::End);
}

TEST(quakeTokenizer, textureNamesKeepBracesAndBackslashesResolveOnlyQuotesAndBackslashes) {
  Tokenizer tokens("{fence \"c:\\\\maps\\n\"", "t.map");
  EXPECT_EQ(tokens.nextTextureName().text, "{fence");
  EXPECT_EQ(tokens.next().text, "c:\\maps\\n");
}

TEST(quakeTokenizer, unterminatedStringPointsAtItsOpeningQuote) {
  const Error error = parseError("{\n  \"classname\" \"worldspawn\n}\n");
  EXPECT_EQ(error.kind(), ErrorKind::BadInput);
  EXPECT_EQ(error.diagnostic().line, 2u);
  EXPECT_EQ(error.diagnostic().column, 15u);
  EXPECT_NE(std::string(error.what()).find("t.map:2:15: the string that starts here is not closed"), std::string::npos)
      << error.what();
}

TEST(quakeTokenizer, binaryBytesAreRejectedWhereTheyAre) {
  const Error error = parseError(std::string("{\n\"a\" \"b\"\n  \x01\x02", 14));
  EXPECT_EQ(error.diagnostic().line, 3u);
  EXPECT_EQ(error.diagnostic().column, 3u);
  EXPECT_NE(std::string(error.what()).find("unexpected byte 0x01"), std::string::npos) << error.what();
}

TEST(quakeTokenizer, overlongWordsAreRejected) {
  const Error error = parseError("{ " + std::string(quake::kMaxTokenLength + 10, 'a') + " }");
  EXPECT_EQ(error.diagnostic().column, 3u);
  EXPECT_NE(std::string(error.what()).find("longer than 8192 bytes"), std::string::npos) << error.what();
}

// ---- parser errors --------------------------------------------------------------------

TEST(quakeParser, errorsNameFileLineAndColumn) {
  struct Case {
    std::string text;
    uint32_t line, column;
    std::string fragment;
  };
  const std::string box = boxBrush(0, 0, 0, 64, 64, 64);
  const std::vector<Case> cases = {
      {"{\n\"classname\" \"worldspawn\"\n" + box, 1, 1, "entity 0 is not closed"},
      {"{\n\"classname\" \"worldspawn\"\n{\n( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1\n}\n}\n", 3, 1,
       "entity 0, brush 0 has 1 plane; a brush needs at least 4"},
      {"{\n\"classname\" \"worldspawn\"\n{\nbrushDef\n{\n}\n}\n}\n", 4, 1, "Quake 3 brushDef is not supported"},
      {"{\n\"classname\" \"worldspawn\"\n{\n{\n", 4, 1, "'{' inside entity 0, brush 0: brushes do not nest"},
      {"{\n\"classname\" \"worldspawn\"\n{\n( 0 0 1e999 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1\n", 4, 7,
       "number \"1e999\" for a plane point coordinate is out of range"},
      {"{\n\"classname\" \"worldspawn\"\n{\n( 0 0 2000000 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1\n", 4, 7,
       "is out of range (at most 1048576"},
      {"{\n\"classname\" \"worldspawn\"\n{\n( 0 0 nan ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1\n", 4, 7,
       "a plane point coordinate \"nan\" is not a finite number"},
      {"{\n\"classname\" \"worldspawn\"\n{\n( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1 7 x 0\n", 4, 45,
       "expected an integer for the Quake 2 surface flags"},
      {"{\n\"classname\" worldspawn\n}\n", 2, 13, "expected the value of key \"classname\" as a quoted string"},
      {"}\n", 1, 1, "expected '{' to start entity 0, found '}'"},
      {"{\n\"origin\" \"1 2 3\"\n}\n", 1, 1, "entity 0 has no \"classname\""},
  };
  for (const Case& c : cases) {
    const Error error = parseError(c.text);
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    EXPECT_EQ(error.diagnostic().line, c.line) << error.what();
    EXPECT_EQ(error.diagnostic().column, c.column) << error.what();
    EXPECT_NE(std::string(error.what()).find(c.fragment), std::string::npos) << error.what();
    EXPECT_EQ(
        std::string(error.what()).rfind("t.map:" + std::to_string(c.line) + ":" + std::to_string(c.column) + ": ", 0),
        0u)
        << error.what();
  }
}

TEST(quakeParser, tooManyPlanesInOneBrushIsAnError) {
  std::string text = "{\n\"classname\" \"worldspawn\"\n{\n";
  for (size_t i = 0; i <= quake::kMaxPlanesPerBrush; ++i) text += "( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) a 0 0 0 1 1\n";
  const Error error = parseError(text);
  EXPECT_EQ(error.diagnostic().line, 4u + quake::kMaxPlanesPerBrush);
  EXPECT_NE(std::string(error.what()).find("more than 256 planes in one brush"), std::string::npos);
}

// ---- brushes from planes ----------------------------------------------------------------

TEST(quakeBrush, boxGivesSixOutwardCounterClockwiseQuads) {
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(world(boxBrush(-16, -32, 0, 16, 32, 8)), "t.map", diagnostics);
  EXPECT_EQ(diagnostics.list().size(), 0u);
  ASSERT_EQ(map.brushes.size(), 1u);
  const Brush& brush = map.brushes[0];
  EXPECT_EQ(brush.name, "brush_0_0");
  EXPECT_EQ(brush.group, "worldspawn");
  EXPECT_EQ(brush.contents, static_cast<uint32_t>(Contents::Solid));
  ASSERT_EQ(brush.faces.size(), 6u);
  double total = 0.0;
  const Vec3 centre{0, 0, 4};
  for (const Face& face : brush.faces) {
    ASSERT_EQ(face.vertices.size(), 4u);
    const Vec3 n = newell(face.vertices);
    // Outward: the normal points away from the box's centre.
    EXPECT_GT(dot(n, face.vertices[0].position - centre), 0.0);
    EXPECT_EQ(face.attributes, static_cast<uint32_t>(kHasUv));
    EXPECT_TRUE(face.texinfo.present);
    for (const Vertex& v : face.vertices) {
      EXPECT_TRUE(std::abs(v.position.x) == 16 && std::abs(v.position.y) == 32 &&
                  (v.position.z == 0 || v.position.z == 8));
    }
    total += area(face.vertices);
  }
  EXPECT_DOUBLE_EQ(total, 2 * (32 * 64 + 32 * 8 + 64 * 8));
}

TEST(quakeBrush, pyramidApexIsOnePointInEveryFace) {
  // A square pyramid: its apex is on four planes; all four side faces share it bit for bit.
  const std::string text = world(
      "{\n"
      "( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) base 0 0 0 1 1\n"  // z >= 0: (0,1,0)x(1,0,0) = (0,0,-1)
      "( -8 -8 0 ) ( 0 0 8 ) ( 8 -8 0 ) side 0 0 0 1 1\n"
      "( 8 -8 0 ) ( 0 0 8 ) ( 8 8 0 ) side 0 0 0 1 1\n"
      "( 8 8 0 ) ( 0 0 8 ) ( -8 8 0 ) side 0 0 0 1 1\n"
      "( -8 8 0 ) ( 0 0 8 ) ( -8 -8 0 ) side 0 0 0 1 1\n"
      "}\n");
  Diagnostics diagnostics;
  Map map = parseQuakeMap(text, "t.map", diagnostics);
  ASSERT_EQ(map.brushes.size(), 1u) << (diagnostics.list().empty() ? "" : diagnostics.list()[0].format());
  const Brush& brush = map.brushes[0];
  ASSERT_EQ(brush.faces.size(), 5u);
  int apexCount = 0;
  for (const Face& face : brush.faces) {
    for (const Vertex& v : face.vertices) apexCount += v.position == Vec3{0, 0, 8};
  }
  EXPECT_EQ(apexCount, 4);

  // The apex is on four planes: deciding its sides needs exact arithmetic, which is budgeted.
  uint64_t exact = 0;
  QuakeMapOptions options;
  options.exactDecisions = &exact;
  parseQuakeMap(text, "t.map", diagnostics, options);
  EXPECT_GT(exact, 0u);
  options.maxExactDecisions = exact - 1;
  try {
    parseQuakeMap(text, "t.map", diagnostics, options);
    ADD_FAILURE() << "no error over the budget";
  } catch (const Error& error) {
    EXPECT_EQ(error.diagnostic().line, 3u);
    EXPECT_NE(std::string(error.what()).find("entity 0, brush 0: the brushes so far needed more than"),
              std::string::npos)
        << error.what();
  }
}

TEST(quakeBrush, duplicateCollinearAndInsideOutAreWarnedWithEntityAndBrush) {
  std::string box = boxBrush(0, 0, 0, 64, 64, 64);
  // Brush 0: a repeated plane and a plane with collinear points.
  std::string brush0 = box;
  brush0.insert(brush0.size() - 2,
                "( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) wall 0 0 0 1 1\n( 0 0 0 ) ( 1 1 1 ) ( 2 2 2 ) wall 0 0 0 1 1\n");
  // Brush 1: every plane turned inside out (b and c swapped).
  std::string brush1 = "{\n";
  std::istringstream lines(box);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("( ", 0) != 0) continue;
    const size_t b = line.find(") (") + 2, c = line.find(") (", b) + 2, end = line.find(')', c) + 1;
    const std::string pb = line.substr(b, c - 2 - b + 1), pc = line.substr(c, end - c);
    brush1 += line.substr(0, b) + pc + " " + pb + line.substr(end) + "\n";
  }
  brush1 += "}\n";
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(world(brush0 + brush1), "t.map", diagnostics);
  ASSERT_EQ(map.brushes.size(), 1u);
  EXPECT_EQ(map.brushes[0].faces.size(), 6u);
  ASSERT_EQ(diagnostics.list().size(), 3u);
  const Diagnostic& collinear = diagnostics.list()[0];
  EXPECT_EQ(collinear.place, "entity 0, brush 0");
  EXPECT_EQ(collinear.line, 11u);
  EXPECT_EQ(collinear.column, 1u);
  EXPECT_NE(collinear.message.find("plane 7: its three points lie on one line"), std::string::npos);
  EXPECT_NE(diagnostics.list()[1].message.find("plane 6 repeats plane 0; plane ignored"), std::string::npos);
  EXPECT_EQ(diagnostics.list()[2].place, "entity 0, brush 1");
  EXPECT_NE(diagnostics.list()[2].message.find("brush dropped"), std::string::npos);
  EXPECT_EQ(diagnostics.list()[2].format().rfind("t.map:13:1: entity 0, brush 1: ", 0), 0u)
      << diagnostics.list()[2].format();
}

// ---- texture projection -----------------------------------------------------------------

const Face& faceWithNormal(const Brush& brush, const Vec3& normal) {
  for (const Face& face : brush.faces) {
    Vec3 n = newell(face.vertices);
    n = n * (1.0 / length(n));
    if (dot(n, normal) > 0.999) return face;
  }
  ADD_FAILURE() << "no face with that normal";
  return brush.faces[0];
}

TEST(quakeTexture, standardProjectionOffsetsRotationAndScale) {
  const std::string text = world(
      "{\n"
      "( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) w 0 0 0 1 1\n"
      "( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) w 8 4 0 2 0.5\n"  // east wall +x: S=(0,1,0), T=(0,0,-1)
      "( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) w 0 0 0 1 1\n"
      "( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) w 0 0 0 1 1\n"
      "( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) w 0 0 0 1 1\n"
      "( 0 0 32 ) ( 0 1 32 ) ( 1 0 32 ) w 16 0 90 1 1\n"  // floor axes rotated 90: S=(0,1,0), T=(1,0,0)
      "}\n");
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(text, "t.map", diagnostics);
  ASSERT_EQ(map.brushes.size(), 1u);
  const Brush& brush = map.brushes[0];
  for (const Vertex& v : faceWithNormal(brush, {1, 0, 0}).vertices) {
    EXPECT_DOUBLE_EQ(v.uv.u, v.position.y / 2 + 8);
    EXPECT_DOUBLE_EQ(v.uv.v, -v.position.z / 0.5 + 4);
  }
  const Face& top = faceWithNormal(brush, {0, 0, 1});
  EXPECT_EQ(top.texinfo.rotation, 90.0);
  EXPECT_FALSE(top.texinfo.valve);
  for (const Vertex& v : top.vertices) {
    EXPECT_DOUBLE_EQ(v.uv.u, v.position.y + 16);
    EXPECT_DOUBLE_EQ(v.uv.v, v.position.x);
  }
  // Floor axes unrotated on the bottom face (-z picks the ceiling row: S=(1,0,0), T=(0,-1,0)).
  for (const Vertex& v : faceWithNormal(brush, {0, 0, -1}).vertices) {
    EXPECT_DOUBLE_EQ(v.uv.u, v.position.x);
    EXPECT_DOUBLE_EQ(v.uv.v, -v.position.y);
  }
}

TEST(quakeTexture, valve220AxesScaleAndOffset) {
  const std::string text = world(
      "{\n"
      "( 0 0 0 ) ( 0 1 0 ) ( 0 0 1 ) w [ 0 1 0 0 ] [ 0 0 -1 0 ] 0 1 1\n"
      "( 64 0 0 ) ( 64 0 1 ) ( 64 1 0 ) w [ 0.6 0.8 0 3 ] [ 0 0 -1 5 ] 37 2 4\n"
      "( 0 0 0 ) ( 0 0 1 ) ( 1 0 0 ) w [ 1 0 0 0 ] [ 0 0 -1 0 ] 0 1 1\n"
      "( 0 64 0 ) ( 1 64 0 ) ( 0 64 1 ) w [ 1 0 0 0 ] [ 0 0 -1 0 ] 0 1 1\n"
      "( 0 0 0 ) ( 1 0 0 ) ( 0 1 0 ) w [ 1 0 0 0 ] [ 0 -1 0 0 ] 0 1 1\n"
      "( 0 0 32 ) ( 0 1 32 ) ( 1 0 32 ) w [ 1 0 0 0 ] [ 0 -1 0 0 ] 0 1 1\n"
      "}\n",
      "\"mapversion\" \"220\"\n");
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(text, "t.map", diagnostics);
  ASSERT_EQ(map.brushes.size(), 1u);
  const Face& east = faceWithNormal(map.brushes[0], {1, 0, 0});
  EXPECT_TRUE(east.texinfo.valve);
  EXPECT_EQ(east.texinfo.uAxis, (Vec3{0.6, 0.8, 0}));
  EXPECT_EQ(east.texinfo.vOffset, 5.0);
  EXPECT_EQ(east.texinfo.rotation, 37.0);
  for (const Vertex& v : east.vertices) {
    EXPECT_NEAR(v.uv.u, (0.6 * v.position.x + 0.8 * v.position.y) / 2 + 3, 1e-12);
    EXPECT_NEAR(v.uv.v, -v.position.z / 4 + 5, 1e-12);
  }
}

TEST(quakeTexture, quake2FlagsAreKeptAndDecideContents) {
  std::string box = boxBrush(0, 0, 0, 64, 64, 64, "e1u1/bluwter");
  std::string q2;
  std::istringstream lines(box);
  for (std::string line; std::getline(lines, line);) q2 += line + (line.rfind("( ", 0) == 0 ? " 32 25 100\n" : "\n");
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(world(q2), "t.map", diagnostics);
  ASSERT_EQ(map.brushes.size(), 1u);
  const TextureInfo& info = map.brushes[0].faces[0].texinfo;
  EXPECT_TRUE(info.hasQuake2Flags);
  EXPECT_EQ(info.contentFlags, 32u);
  EXPECT_EQ(info.surfaceFlags, 25u);
  EXPECT_EQ(info.value, 100);
  EXPECT_EQ(map.brushes[0].contents, static_cast<uint32_t>(Contents::Water));
}

// ---- contents ---------------------------------------------------------------------------

Contents byName(std::string_view texture, std::string_view classname = "worldspawn") {
  FaceContentsSource face;
  face.texture = texture;
  return decideContents({&face, 1}, classname);
}

TEST(contents, byTextureNameAndClass) {
  EXPECT_EQ(byName("brown_brick"), Contents::Solid);
  EXPECT_EQ(byName("*04water1"), Contents::Water);
  EXPECT_EQ(byName("*water0"), Contents::Water);
  EXPECT_EQ(byName("*teleport"), Contents::Water);
  EXPECT_EQ(byName("*slime_s1"), Contents::Slime);
  EXPECT_EQ(byName("*lava_s"), Contents::Lava);
  EXPECT_EQ(byName("*04lava1"), Contents::Lava);
  EXPECT_EQ(byName("sky3"), Contents::Sky);
  EXPECT_EQ(byName("SKY1"), Contents::Sky);
  EXPECT_EQ(byName("e1u1/sky1"), Contents::Sky);
  EXPECT_EQ(byName("clip"), Contents::Clip);
  EXPECT_EQ(byName("common/playerclip"), Contents::Clip);
  EXPECT_EQ(byName("trigger"), Contents::Trigger);
  EXPECT_EQ(byName("hint"), Contents::Hint);
  EXPECT_EQ(byName("skip"), Contents::Skip);
  EXPECT_EQ(byName("origin"), Contents::Origin);
  EXPECT_EQ(byName("{fence"), Contents::Solid);
  EXPECT_EQ(byName("brown_brick", "func_detail"), Contents::Detail);
  EXPECT_EQ(byName("brown_brick", "func_detail_wall"), Contents::DetailWall);
  EXPECT_EQ(byName("brown_brick", "FUNC_DETAIL_FENCE"), Contents::DetailFence);
  EXPECT_EQ(byName("brown_brick", "func_detail_illusionary"), Contents::DetailIllusionary);
  EXPECT_EQ(byName("*04water1", "func_detail_illusionary"), Contents::Water);
  EXPECT_EQ(byName("brown_brick", "func_illusionary_visblocker"), Contents::IllusionaryVisblocker);
  EXPECT_TRUE(mergesIntoWorld("func_illusionary_visblocker"));
  EXPECT_FALSE(mergesIntoWorld("func_illusionary"));
  EXPECT_EQ(byName("brown_brick", "func_areaportal"), Contents::AreaPortal);  // whatever its faces say
  EXPECT_EQ(byName("e1u1/areaportal"), Contents::AreaPortal);
  EXPECT_TRUE(mergesIntoWorld("FUNC_AREAPORTAL"));
  EXPECT_FALSE(contentsVisible(Contents::AreaPortal));
  EXPECT_TRUE(contentsNeverDrawn(Contents::AreaPortal));
  EXPECT_FALSE(contentsOpaque(Contents::AreaPortal));
  EXPECT_EQ(contentsSplitTier(Contents::AreaPortal), 0);
  EXPECT_EQ(contentsName(Contents::AreaPortal), "areaportal");
  EXPECT_EQ(byName("!waterblue"), Contents::Water);
  EXPECT_EQ(byName("!cur_90"), Contents::Water);
  EXPECT_EQ(byName("!lava1"), Contents::Lava);
  EXPECT_EQ(byName("!toxicslime"), Contents::Slime);
  EXPECT_EQ(byName("*water0", "func_detail"), Contents::Water);
  EXPECT_EQ(byName("brown_brick", "func_group"), Contents::Solid);
  EXPECT_EQ(byName("brown_brick", "func_door"), Contents::Solid);
  EXPECT_EQ(byName("brown_brick", "trigger_once"), Contents::Trigger);
  EXPECT_EQ(byName("origin", "rotate_object"), Contents::Origin);
}

TEST(contents, mixedFacesFollowTheRule) {
  std::vector<FaceContentsSource> faces(3);
  faces[0].texture = "hint";
  faces[1].texture = "skip";
  faces[2].texture = "skip";
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Hint);
  faces[0].texture = "skip";
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Skip);
  faces[1].texture = "*water";
  faces[2].texture = "*lava";
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Lava);
  faces[0].texture = "clip";
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Clip);
  // Quake 2 flags win over the name; flags 0 fall back to it.
  faces.assign(1, FaceContentsSource{"e1u1/bluwter", true, kQuake2ContentsWater, 0});
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Water);
  faces.assign(1, FaceContentsSource{"e1u1/sky1", true, 0, kQuake2SurfaceSky | 0x80});
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Sky);
  faces.assign(1, FaceContentsSource{"e1u1/clip", true, 0, 0});
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Clip);
  faces.assign(1, FaceContentsSource{"e1u1/wall", true, kQuake2ContentsPlayerClip, 0});
  EXPECT_EQ(decideContents(faces, "worldspawn"), Contents::Clip);
  EXPECT_GT(contentsStrength(Contents::Solid), contentsStrength(Contents::Sky));
  EXPECT_GT(contentsStrength(Contents::Sky), contentsStrength(Contents::Lava));
  EXPECT_GT(contentsStrength(Contents::Lava), contentsStrength(Contents::Slime));
  EXPECT_GT(contentsStrength(Contents::Slime), contentsStrength(Contents::Water));
  EXPECT_GT(contentsStrength(Contents::Water), contentsStrength(Contents::Empty));
  EXPECT_EQ(contentsName(Contents::Detail), "detail");
  EXPECT_EQ(contentsName(Contents::DetailIllusionary), "detail_illusionary");
  EXPECT_EQ(contentsName(Contents::DetailWall), "detail_wall");
  EXPECT_EQ(contentsName(Contents::DetailFence), "detail_fence");
  EXPECT_EQ(contentsName(Contents::Mist), "mist");
  EXPECT_EQ(contentsName(kContentsCount), "unknown");
  EXPECT_GT(contentsStrength(Contents::Detail), contentsStrength(Contents::DetailWall));
  EXPECT_GT(contentsStrength(Contents::DetailFence), contentsStrength(Contents::Lava));
  EXPECT_GT(contentsStrength(Contents::Water), contentsStrength(Contents::Mist));
  EXPECT_GT(contentsStrength(Contents::DetailIllusionary), contentsStrength(Contents::Clip));
  EXPECT_GT(contentsStrength(Contents::Origin), contentsStrength(Contents::Empty));
}

TEST(quakeEntities, pointEntitiesBrushEntitiesAndInvisibleBrushes) {
  const std::string text = world(boxBrush(0, 0, 0, 64, 64, 8)) +
                           "{\n\"classname\" \"light\"\n\"origin\" \"1 -2 3.5\"\n\"_color\" \"1 0 0\"\n}\n" +
                           "{\n\"classname\" \"trigger_once\"\n\"target\" \"t1\"\n" +
                           boxBrush(0, 0, 8, 16, 16, 24, "trigger") + "}\n" + "{\n\"classname\" \"func_group\"\n" +
                           boxBrush(0, 0, -8, 16, 16, 0, "*04water") + "}\n" + "{\n\"classname\" \"func_detail\"\n" +
                           boxBrush(32, 32, 8, 48, 48, 24) + "}\n";
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(text, "t.map", diagnostics);
  // The point entity first (the lump's order), then worldspawn and the brush entities.
  ASSERT_EQ(map.entities.size(), 5u);
  const MapEntity& light = map.entities[0];
  EXPECT_EQ(light.number, 1u);
  EXPECT_EQ(light.place, "entity 1");
  EXPECT_EQ(light.location.file, "t.map");
  EXPECT_GT(light.location.line, 1u);
  ASSERT_TRUE(light.origin.has_value());
  EXPECT_EQ(*light.origin, (Vec3{1, -2, 3.5}));
  EXPECT_TRUE(light.brushes.empty());
  ASSERT_EQ(light.keyValues.size(), 3u);
  EXPECT_EQ(light.keyValues[2], (std::pair<std::string, std::string>{"_color", "1 0 0"}));
  EXPECT_EQ(map.entities[1].number, 0u);
  EXPECT_EQ(map.entities[1].location.line, 1u);
  EXPECT_EQ(map.entities[1].brushes, (std::vector<uint32_t>{0}));
  const MapEntity& trigger = map.entities[2];
  EXPECT_EQ(trigger.number, 2u);
  EXPECT_EQ(trigger.keyValues,
            (std::vector<std::pair<std::string, std::string>>{{"classname", "trigger_once"}, {"target", "t1"}}));
  EXPECT_FALSE(trigger.origin.has_value());
  EXPECT_LT(light.location.line, trigger.location.line);
  ASSERT_EQ(trigger.brushes.size(), 1u);
  EXPECT_EQ(map.brushes[trigger.brushes[0]].entity, 2u);
  ASSERT_EQ(map.brushes.size(), 4u);
  EXPECT_EQ(map.brushes[1].name, "brush_2_0_trigger_once");
  EXPECT_EQ(map.brushes[1].contents, static_cast<uint32_t>(Contents::Trigger));
  EXPECT_EQ(map.brushes[1].faces.size(), 6u);  // never drawn, but its faces give its leaves their contents
  EXPECT_EQ(map.brushes[2].name, "brush_3_0_func_group");
  EXPECT_EQ(map.brushes[2].contents, static_cast<uint32_t>(Contents::Water));
  EXPECT_EQ(map.brushes[2].faces.size(), 6u);
  EXPECT_EQ(map.brushes[3].contents, static_cast<uint32_t>(Contents::Detail));
  EXPECT_TRUE(diagnostics.list().empty());
  // Skip brushes keep their faces (never drawn, a solid: docs/quake-map.md); hint and origin
  // brushes are recorded without faces unless asked to keep them.
  const std::string skip = world(boxBrush(0, 0, 0, 64, 64, 8) + boxBrush(0, 0, 8, 16, 16, 24, "skip"));
  const Map skipped = parseQuakeMap(skip, "s.map", diagnostics);
  ASSERT_EQ(skipped.brushes.size(), 2u);
  EXPECT_EQ(skipped.brushes[1].contents, static_cast<uint32_t>(Contents::Skip));
  EXPECT_EQ(skipped.brushes[1].faces.size(), 6u);
  const std::string origin = world(boxBrush(0, 0, 0, 64, 64, 8) + boxBrush(0, 0, 8, 16, 16, 24, "origin"));
  const Map dropped = parseQuakeMap(origin, "o.map", diagnostics);
  ASSERT_EQ(dropped.brushes.size(), 2u);
  EXPECT_EQ(dropped.brushes[1].contents, static_cast<uint32_t>(Contents::Origin));
  EXPECT_TRUE(dropped.brushes[1].faces.empty());
  QuakeMapOptions keep;
  keep.keepInvisibleFaces = true;
  EXPECT_EQ(parseQuakeMap(origin, "o.map", diagnostics, keep).brushes[1].faces.size(), 6u);
}

TEST(quakeSample, hallMapReads) {
  Diagnostics diagnostics;
  std::ifstream in(std::string(GBSP_SOURCE_DIR) + "/maps/hall.map", std::ios::binary);
  ASSERT_TRUE(in) << "maps/hall.map";
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Map map = parseQuakeMap(text, "hall.map", diagnostics);
  EXPECT_TRUE(diagnostics.list().empty());
  std::map<uint32_t, int> kinds;
  for (const Brush& brush : map.brushes) ++kinds[brush.contents];
  EXPECT_GE(kinds[static_cast<uint32_t>(Contents::Solid)], 6);
  EXPECT_EQ(kinds[static_cast<uint32_t>(Contents::Water)], 1);
  EXPECT_EQ(kinds[static_cast<uint32_t>(Contents::Trigger)], 1);
  EXPECT_EQ(std::count_if(map.entities.begin(), map.entities.end(),
                          [](const MapEntity& e) { return e.brushes.empty() && e.number != 0; }),
            2);
}

// ---- the shared levels --------------------------------------------------------------------

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool sharedLevel(const std::string& name) { return std::filesystem::exists(std::string(GBSP_QUAKE_MAPS) + "/" + name); }

struct Comparison {
  size_t brushes = 0, faces = 0;
  double mapArea = 0.0, objArea = 0.0, worstVertex = 0.0, worstUv = 0.0;
};

// Each .map brush against the OBJ object of the same name: the same faces (matched by
// plane), each polygon's vertices within `tolerance` of the OBJ's, the same texture.
Comparison compareWithObj(const std::string& level, double tolerance) {
  Comparison result;
  const std::string base = std::string(GBSP_QUAKE_MAPS) + "/" + level;
  Diagnostics diagnostics;
  QuakeMapOptions keep;
  keep.keepInvisibleFaces = true;
  const Map fromMap = parseQuakeMap(readText(base + ".map"), level + ".map", diagnostics, keep);
  const Map fromObj = parseObj(readText(base + ".obj"), level + ".obj", diagnostics);
  EXPECT_EQ(fromMap.brushes.size(), fromObj.brushes.size()) << level;
  std::map<std::string, const Brush*> objBrushes;
  for (const Brush& brush : fromObj.brushes) objBrushes[brush.name] = &brush;
  for (const Brush& brush : fromMap.brushes) {
    auto it = objBrushes.find(brush.name);
    if (it == objBrushes.end()) {
      ADD_FAILURE() << level << ": no OBJ object " << brush.name;
      continue;
    }
    const Brush& other = *it->second;
    ++result.brushes;
    EXPECT_EQ(brush.faces.size(), other.faces.size()) << level << " " << brush.name;
    EXPECT_EQ(brush.contents, other.contents)
        << level << " " << brush.name << ": " << contentsName(brush.contents) << " vs " << contentsName(other.contents);
    EXPECT_EQ(brush.entity, other.entity) << level << " " << brush.name;  // the OBJ object names its entity
    for (const Face& face : brush.faces) {
      ++result.faces;
      const Vec3 n = newell(face.vertices) * (1.0 / length(newell(face.vertices)));
      result.mapArea += area(face.vertices);
      const Face* match = nullptr;
      for (const Face& candidate : other.faces) {
        const Vec3 m = newell(candidate.vertices) * (1.0 / length(newell(candidate.vertices)));
        if (dot(n, m) > 1 - 1e-6 &&
            std::abs(dot(n, candidate.vertices[0].position - face.vertices[0].position)) < tolerance) {
          match = &candidate;
        }
      }
      if (!match) {
        ADD_FAILURE() << level << " " << brush.name << ": a face has no OBJ face on its plane";
        continue;
      }
      EXPECT_EQ(face.vertices.size(), match->vertices.size()) << level << " " << brush.name;
      EXPECT_EQ(fromMap.materials[face.material], fromObj.materials[match->material]) << brush.name;
      for (const Vertex& v : face.vertices) {
        double best = 1e300, bestUv = 1e300;
        for (const Vertex& w : match->vertices) {
          const double d = length(v.position - w.position);
          if (d < best) {
            best = d;
            bestUv = std::max(std::abs(v.uv.u - w.uv.u), std::abs(v.uv.v - w.uv.v));
          }
        }
        result.worstVertex = std::max(result.worstVertex, best);
        result.worstUv = std::max(result.worstUv, bestUv);
      }
    }
    for (const Face& face : other.faces) result.objArea += area(face.vertices);
  }
  EXPECT_LE(result.worstVertex, tolerance) << level;
  EXPECT_NEAR(result.mapArea, result.objArea, 1e-6 * result.objArea) << level;
  std::printf(
      "%s: %zu brushes, %zu faces; area .map %.6f vs .obj %.6f (relative difference %.3g); worst vertex %.3g, "
      "worst texel %.3g\n",
      level.c_str(), result.brushes, result.faces, result.mapArea, result.objArea,
      std::abs(result.mapArea - result.objArea) / result.objArea, result.worstVertex, result.worstUv);
  return result;
}

TEST(quakeSharedLevels, qbspfeaturesMatchesItsObj) {
  if (!sharedLevel("qbspfeatures.map")) GTEST_SKIP() << "no shared maps";
  const Comparison c = compareWithObj("qbspfeatures", 1e-3);
  EXPECT_EQ(c.brushes, 71u);
  EXPECT_EQ(c.faces, 426u);
  EXPECT_LE(c.worstUv, 1e-2);
}

TEST(quakeSharedLevels, q1MountainMatchesItsObj) {
  if (!sharedLevel("q1_mountain.map")) GTEST_SKIP() << "no shared maps";
  const Comparison c = compareWithObj("q1_mountain", 1e-3);
  EXPECT_EQ(c.brushes, 393u);
  EXPECT_EQ(c.faces, 1586u);
  EXPECT_LE(c.worstUv, 1e-2);
}

TEST(quakeSharedLevels, retrojam1MatchesItsObjAndHoldsEveryEntity) {
  if (!sharedLevel("retrojam1_ericw.map")) GTEST_SKIP() << "no shared maps";
  const Comparison c = compareWithObj("retrojam1_ericw", 1e-3);
  EXPECT_EQ(c.brushes, 891u);
  EXPECT_EQ(c.faces, 5075u);
  EXPECT_LE(c.worstUv, 1e-2);
  Diagnostics diagnostics;
  const Map map = parseQuakeMap(readText(std::string(GBSP_QUAKE_MAPS) + "/retrojam1_ericw.map"), "r.map", diagnostics);
  EXPECT_EQ(map.entities.size(), 351u);
  EXPECT_TRUE(diagnostics.list().empty());
}

TEST(quakeSharedLevels, otherDialectsRead) {
  if (!sharedLevel("hl_basic.map")) GTEST_SKIP() << "no shared maps";
  Diagnostics diagnostics;
  const Map hl = parseQuakeMap(readText(std::string(GBSP_QUAKE_MAPS) + "/hl_basic.map"), "hl.map", diagnostics);
  EXPECT_EQ(hl.brushes.size(), 6u);
  EXPECT_EQ(std::count_if(hl.entities.begin(), hl.entities.end(), [](const MapEntity& e) { return e.brushes.empty(); }),
            2);
  EXPECT_TRUE(hl.brushes[0].faces[0].texinfo.valve);
  const Map q2 = parseQuakeMap(readText(std::string(GBSP_QUAKE_MAPS) + "/q2_liquids.map"), "q2.map", diagnostics);
  EXPECT_EQ(q2.brushes.size(), 28u);
  std::map<uint32_t, int> kinds;
  for (const Brush& brush : q2.brushes) ++kinds[brush.contents];
  EXPECT_GT(kinds[static_cast<uint32_t>(Contents::Water)], 0);
  EXPECT_GT(kinds[static_cast<uint32_t>(Contents::Slime)], 0);
  EXPECT_GT(kinds[static_cast<uint32_t>(Contents::Lava)], 0);
  EXPECT_GT(kinds[static_cast<uint32_t>(Contents::Sky)], 0);
  EXPECT_TRUE(diagnostics.list().empty());
}

}  // namespace
}  // namespace gbsp
