// The OBJ reader parses its text in chunks of whole lines on several threads: the map, the
// warnings and the first error must be those of one chunk read line by line, for any thread
// count and chunk size, the chunk boundaries falling anywhere in the statements.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gbsp/formats/obj/obj_reader.h"

namespace gbsp {
namespace {

// The whole text as one chunk on one thread: the reading line by line.
constexpr ObjOptions kSerial{1, size_t(1) << 40};

// A level of boxes with every statement the reader knows and some it ignores: texture
// coordinates and normals, negative (relative) indices, materials, groups, entity comments,
// an empty object and unknown statements (warnings), `bytes` long at least.
std::string generatedObj(size_t bytes) {
  std::string text = "# entity 1 {\"classname\": \"func_door\", \"speed\": \"50\"}\nmtllib boxes.mtl\n";
  for (int box = 0; text.size() < bytes; ++box) {
    const double x = 64.0 * (box % 100), y = 64.0 * (box / 100);
    text += (box % 7 == 3 ? "o brush_1_" : "o box") + std::to_string(box) + "\n";
    if (box % 5 == 0) text += "g group" + std::to_string(box % 3) + "\n";
    if (box % 11 == 0) text += "usemtl metal" + std::to_string(box % 4) + "\n";
    for (int corner = 0; corner < 8; ++corner) {
      text += "v " + std::to_string(x + 32.0 * (corner & 1)) + " " + std::to_string(y + 32.0 * ((corner >> 1) & 1)) +
              " " + std::to_string(16.0 * (corner >> 2)) + "\n";
    }
    text += "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n";
    if (box % 13 == 0) text += "s 1\nfrobnicate " + std::to_string(box % 2) + "\n";
    // The six sides, as absolute and as relative indices on alternate boxes.
    const int b = 8 * box;
    const int sides[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
    for (const auto& side : sides) {
      text += "f";
      for (int k = 0; k < 4; ++k) {
        const int index = box % 2 ? b + side[k] : side[k] - 9;
        text += " " + std::to_string(index) +
                (k % 2 ? "/" + std::to_string(box % 2 ? -3 + k / 2 : 3 * box + 1) + "/-1" : std::string());
      }
      text += "\n";
    }
    if (box % 17 == 0) text += "o empty" + std::to_string(box) + "\n";
  }
  return text;
}

struct Parsed {
  Map map;
  std::vector<std::string> diagnostics;  // formatted, in order
  std::string error;                     // formatted; empty when the text parsed
};

Parsed parse(const std::string& text, const ObjOptions& options) {
  Parsed parsed;
  Diagnostics diagnostics;
  try {
    parsed.map = parseObj(text, "boxes.obj", diagnostics, options);
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    parsed.error = error.diagnostic().format();
  }
  for (const Diagnostic& d : diagnostics.list()) parsed.diagnostics.push_back(d.format());
  return parsed;
}

void expectSameMap(const Map& a, const Map& b) {
  ASSERT_EQ(a.brushes.size(), b.brushes.size());
  for (size_t i = 0; i < a.brushes.size(); ++i) {
    const Brush& x = a.brushes[i];
    const Brush& y = b.brushes[i];
    ASSERT_EQ(x.name, y.name) << "brush " << i;
    EXPECT_EQ(x.group, y.group) << x.name;
    EXPECT_EQ(x.line, y.line) << x.name;
    EXPECT_EQ(x.contents, y.contents) << x.name;
    EXPECT_EQ(x.entity, y.entity) << x.name;
    ASSERT_EQ(x.faces.size(), y.faces.size()) << x.name;
    for (size_t f = 0; f < x.faces.size(); ++f) {
      EXPECT_EQ(x.faces[f].vertices, y.faces[f].vertices) << x.name << " face " << f;
      EXPECT_EQ(x.faces[f].material, y.faces[f].material) << x.name << " face " << f;
      EXPECT_EQ(x.faces[f].attributes, y.faces[f].attributes) << x.name << " face " << f;
      EXPECT_EQ(x.faces[f].line, y.faces[f].line) << x.name << " face " << f;
    }
  }
  EXPECT_EQ(a.materials, b.materials);
  ASSERT_EQ(a.entities.size(), b.entities.size());
  for (size_t e = 0; e < a.entities.size(); ++e) {
    EXPECT_EQ(a.entities[e].keyValues, b.entities[e].keyValues);
    EXPECT_EQ(a.entities[e].brushes, b.entities[e].brushes);
  }
}

// The number of the line that starts at or after byte `offset` of `text`, and that line.
std::pair<uint32_t, size_t> lineAtOrAfter(const std::string& text, size_t offset) {
  const size_t start = text.find('\n', offset) + 1;
  uint32_t line = 1;
  for (size_t i = 0; i < start; ++i) line += text[i] == '\n';
  return {line, start};
}

// Replaces line `start` of `text` (a byte offset) with `replacement`.
std::string withLine(std::string text, size_t start, const std::string& replacement) {
  const size_t end = text.find('\n', start);
  return text.replace(start, end - start, replacement);
}

TEST(objParallel, theMapAndWarningsAreTheSameForAnyThreadCountAndChunkSize) {
  const std::string text = generatedObj(2 * kObjChunkBytes + 12345);  // three chunks
  const Parsed serial = parse(text, kSerial);
  ASSERT_EQ(serial.error, "");
  ASSERT_GT(serial.map.brushes.size(), 3000u);
  ASSERT_FALSE(serial.map.entities.empty());
  ASSERT_FALSE(serial.map.entities[0].brushes.empty());
  // The unknown statement once, and every empty object.
  ASSERT_GT(serial.diagnostics.size(), 100u);
  EXPECT_NE(serial.diagnostics[0].find("unknown statement 'frobnicate'"), std::string::npos) << serial.diagnostics[0];
  for (const ObjOptions options :
       {ObjOptions{1}, ObjOptions{2}, ObjOptions{3}, ObjOptions{2, 4096}, ObjOptions{3, 1000}, ObjOptions{2, 1}}) {
    SCOPED_TRACE(std::to_string(options.threads) + " threads, chunks of " + std::to_string(options.chunkBytes));
    const Parsed parallel = parse(text, options);
    EXPECT_EQ(parallel.error, "");
    EXPECT_EQ(parallel.diagnostics, serial.diagnostics);
    expectSameMap(parallel.map, serial.map);
  }
}

TEST(objParallel, anErrorInTheSecondChunkNamesItsLineAsTheSerialReadDoes) {
  const std::string text = generatedObj(2 * kObjChunkBytes + 12345);
  const auto [line, start] = lineAtOrAfter(text, kObjChunkBytes + 5000);  // in the second chunk
  struct Case {
    std::string statement;
    std::string message;
  };
  const std::vector<Case> cases{
      {"v 1 x 0", "expected a number for vertex position, found \"x\""},
      {"f 1 2 99999999", "vertex index 99999999 is out of range ("},
      {"f -1 2/99999999", "texture coordinate index 99999999 is out of range ("},
      {"usemtl", "'usemtl' needs a material name"},
      {"o", "'o' needs an object name"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.statement);
    const std::string bad = withLine(text, start, c.statement);
    const Parsed serial = parse(bad, kSerial);
    const std::string where = "boxes.obj:" + std::to_string(line) + ": ";
    ASSERT_EQ(serial.error.substr(0, where.size()), where) << serial.error;
    EXPECT_NE(serial.error.find(c.message), std::string::npos) << serial.error;
    for (unsigned threads : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::to_string(threads) + " threads");
      const Parsed parallel = parse(bad, ObjOptions{threads});
      EXPECT_EQ(parallel.error, serial.error);
      EXPECT_EQ(parallel.diagnostics, serial.diagnostics);
    }
  }
}

TEST(objParallel, theFirstFailingLineWinsOverAnErrorInALaterChunk) {
  std::string text = generatedObj(3 * kObjChunkBytes);
  // An index error late in the first chunk (the vertices it counts are those before it), and a
  // number error early in the third, which a task finds first.
  const auto [late, lateStart] = lineAtOrAfter(text, kObjChunkBytes - 300);
  const auto [early, earlyStart] = lineAtOrAfter(text, 2 * kObjChunkBytes + 10);
  text = withLine(text, earlyStart, "vn 0 0 nan");
  text = withLine(text, lateStart, "f 1 2 -999999");
  for (unsigned threads : {1u, 2u, 3u}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    const Parsed parallel = parse(text, ObjOptions{threads});
    EXPECT_EQ(parallel.error.substr(0, parallel.error.find(' ')), "boxes.obj:" + std::to_string(late) + ":")
        << parallel.error;
    EXPECT_NE(parallel.error.find("vertex index -999999 is out of range"), std::string::npos) << parallel.error;
    EXPECT_EQ(parallel.error, parse(text, kSerial).error);
  }
  EXPECT_GT(early, late);
}

// A file is read in pieces of whole lines (readFileTextInPieces), each a chunk freed once taken
// in: the same map, warnings and errors as the text parsed at once.
TEST(objParallel, aFileReadInPiecesGivesWhatItsTextGives) {
  const std::string text = generatedObj(2 * kObjChunkBytes + 777);
  const auto [line, start] = lineAtOrAfter(text, kObjChunkBytes + 99);
  const std::string bad = withLine(text, start, "vt 0 0 0 0");
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("gbsp_obj_pieces_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const std::string good = (folder / "good.obj").string(), broken = (folder / "bad.obj").string();
  std::ofstream(good, std::ios::binary) << text;
  std::ofstream(broken, std::ios::binary) << bad;
  const Parsed serial = parse(text, kSerial);
  for (const ObjOptions options : {ObjOptions{}, ObjOptions{3, 5000}, ObjOptions{1, 1}}) {
    SCOPED_TRACE(std::to_string(options.threads) + " threads, pieces of " + std::to_string(options.chunkBytes));
    Diagnostics diagnostics;
    const Map map = readObjFile(good, diagnostics, options);
    std::vector<std::string> formatted;
    for (const Diagnostic& d : diagnostics.list()) formatted.push_back(d.format());
    std::vector<std::string> expected = serial.diagnostics;
    for (std::string& d : expected) d.replace(0, std::string("boxes.obj").size(), good);
    EXPECT_EQ(formatted, expected);
    expectSameMap(map, serial.map);
    try {
      Diagnostics more;
      readObjFile(broken, more, options);
      ADD_FAILURE() << "no error";
    } catch (const Error& error) {
      EXPECT_EQ(error.diagnostic().file, broken);
      EXPECT_EQ(error.diagnostic().line, line);
      EXPECT_EQ(error.diagnostic().message, "too many numbers in texture coordinate (at most 3)");
    }
  }
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace gbsp
