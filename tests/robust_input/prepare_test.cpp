// The input preparation stage on degenerate input: what is repaired (with a located
// warning), what is rejected (with a located error), and the brush closedness check.
#include <gtest/gtest.h>

#include "gbsp/bsp/prepare.h"
#include "gbsp/formats/obj/obj_reader.h"

namespace gbsp {
namespace {

const char* kCube = R"(o box
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
)";

struct Prepared {
  PreparedInput input;
  Diagnostics diagnostics;
};

Prepared prepareText(const std::string& text) {
  Prepared p;
  const Map map = parseObj(text, "test.obj", p.diagnostics);
  p.input = prepareInput(map, p.diagnostics);
  return p;
}

Diagnostic prepareError(const Map& map) {
  Diagnostics diagnostics;
  try {
    prepareInput(map, diagnostics);
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    return error.diagnostic();
  }
  ADD_FAILURE() << "no error";
  return {};
}

bool hasWarning(const Diagnostics& diagnostics, uint32_t line, const std::string& place, const std::string& text) {
  for (const Diagnostic& d : diagnostics.list()) {
    if (d.severity == Severity::Warning && d.file == "test.obj" && d.line == line && d.place == place &&
        d.message.find(text) != std::string::npos) {
      return true;
    }
  }
  return false;
}

std::string dump(const Diagnostics& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics.list()) out += d.format() + "\n";
  return out;
}

// More brushes than one batch of the parallel preparation, with warnings here and there: the
// prepared polygons, planes and sources and the warnings in their order are those of one thread.
TEST(prepareInput, givesTheSameResultAndWarningsForAnyThreadCount) {
  std::string text;
  uint32_t next = 1;
  for (uint32_t b = 0; b < 9000; ++b) {
    const double x = (b % 100) * 3.0, y = (b / 100) * 3.0, size = 1.0 + (b % 7) * 0.125;
    text += "o box" + std::to_string(b) + "\n";
    for (int corner = 0; corner < 8; ++corner) {
      text += "v " + std::to_string(x + (corner & 1) * size) + " " + std::to_string(y + ((corner >> 1) & 1) * size) +
              " " + std::to_string(((corner >> 2) & 1) * size) + "\n";
    }
    const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {1, 3, 7, 5}, {3, 2, 6, 7}, {2, 0, 4, 6}};
    for (int f = 0; f < 6; ++f) {
      if (b % 13 == 5 && f == 4) continue;  // open: a warning naming an open edge
      text += "f";
      for (uint32_t i : faces[f]) text += " " + std::to_string(next + i);
      if (b % 17 == 3 && f == 1) text += " " + std::to_string(next + faces[f][3]);  // a repeated vertex
      text += "\n";
    }
    next += 8;
  }
  Diagnostics readDiagnostics;
  const Map map = parseObj(text, "test.obj", readDiagnostics);
  Diagnostics one, many;
  const PreparedInput serial = prepareInput(map, one, 1);
  const PreparedInput parallel = prepareInput(map, many, 4);
  EXPECT_GT(one.warningCount(), 1000u);
  EXPECT_EQ(dump(one), dump(many));
  ASSERT_EQ(serial.polygons.size(), parallel.polygons.size());
  for (size_t i = 0; i < serial.polygons.size(); ++i) {
    ASSERT_EQ(serial.polygons[i].vertices, parallel.polygons[i].vertices) << "polygon " << i;
    ASSERT_EQ(serial.polygons[i].plane, parallel.polygons[i].plane) << "polygon " << i;
    ASSERT_EQ(serial.sources[i].brush, parallel.sources[i].brush) << "polygon " << i;
  }
  ASSERT_EQ(serial.brushes.size(), parallel.brushes.size());
  for (size_t b = 0; b < serial.brushes.size(); ++b) {
    ASSERT_EQ(serial.brushes[b].firstSourcePolygon, parallel.brushes[b].firstSourcePolygon);
    ASSERT_EQ(serial.brushes[b].sourcePolygonCount, parallel.brushes[b].sourcePolygonCount);
  }
  EXPECT_EQ(serial.planes.size(), parallel.planes.size());
  EXPECT_EQ(serial.inputFaces, parallel.inputFaces);
  EXPECT_EQ(serial.droppedFaces, parallel.droppedFaces);
}

TEST(prepareInput, closedCubeIsAcceptedWithoutWarnings) {
  const Prepared p = prepareText(kCube);
  EXPECT_TRUE(p.diagnostics.list().empty()) << dump(p.diagnostics);
  EXPECT_EQ(p.input.polygons.size(), 6u);
  EXPECT_EQ(p.input.repairedFaces + p.input.droppedFaces, 0u);
}

TEST(prepareInput, openBrushIsAWarningNamingTheBrushAndAnOpenEdge) {
  std::string text = kCube;
  text = text.substr(0, text.rfind("f 4 1 5 8"));
  const Prepared p = prepareText(text);
  ASSERT_EQ(p.diagnostics.list().size(), 1u) << dump(p.diagnostics);
  const Diagnostic& d = p.diagnostics.list()[0];
  EXPECT_EQ(d.severity, Severity::Warning);
  EXPECT_EQ(d.place, "brush \"box\"");
  EXPECT_EQ(d.line, 10u);  // face 1, which has the first open edge
  EXPECT_NE(d.message.find("4 open edges"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("from (0, 0, 0) to (0, 1, 0)"), std::string::npos) << d.message;
  EXPECT_EQ(p.input.polygons.size(), 5u);  // still compiled
}

TEST(prepareInput, flippedFaceIsInconsistentWinding) {
  std::string text = kCube;
  text.replace(text.rfind("f 4 1 5 8"), 9, "f 8 5 1 4");
  const Prepared p = prepareText(text);
  EXPECT_TRUE(hasWarning(p.diagnostics, 15, "brush \"box\"", "inconsistent winding")) << dump(p.diagnostics);
}

TEST(prepareInput, nonConvexFaceIsSplitIntoConvexPiecesCoveringIt) {
  const Prepared p = prepareText("o l\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n");
  EXPECT_TRUE(hasWarning(p.diagnostics, 8, "brush \"l\" face 1", "not convex; split into 2 convex pieces"))
      << dump(p.diagnostics);
  ASSERT_EQ(p.input.polygons.size(), 2u);
  EXPECT_EQ(p.input.repairedFaces, 1u);
  double area = 0;
  for (const BuildPolygon& polygon : p.input.polygons) {
    area += polygonArea(polygon.vertices);
    EXPECT_EQ(polygon.plane, p.input.polygons[0].plane);  // the pieces keep the face's plane
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
  EXPECT_EQ(p.input.sources.size(), 2u);
}

TEST(prepareInput, nonPlanarFaceIsSplitIntoPlanarPieces) {
  const Prepared p = prepareText("o w\nv 0 0 0\nv 1 0 0\nv 1 1 0.25\nv 0 1 0\nf 1 2 3 4\n");
  EXPECT_TRUE(hasWarning(p.diagnostics, 6, "brush \"w\" face 1", "not planar")) << dump(p.diagnostics);
  ASSERT_EQ(p.input.polygons.size(), 2u);
  for (const BuildPolygon& polygon : p.input.polygons) {
    EXPECT_EQ(polygon.vertices.size(), 3u);
    EXPECT_LE(maxPlaneDeviation(polygon.vertices, p.input.planes[polygon.plane]), p.input.tolerance.distance);
  }
}

TEST(prepareInput, duplicateAndStraightVerticesAreRemovedWithWarnings) {
  const Prepared p = prepareText("o q\nv 0 0 0\nv 1 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 3 4 5\n");
  EXPECT_TRUE(hasWarning(p.diagnostics, 7, "brush \"q\" face 1", "repeats 1 vertex")) << dump(p.diagnostics);
  EXPECT_TRUE(hasWarning(p.diagnostics, 7, "brush \"q\" face 1", "1 vertex on the straight line"));
  ASSERT_EQ(p.input.polygons.size(), 1u);
  EXPECT_EQ(p.input.polygons[0].vertices.size(), 4u);
}

TEST(prepareInput, zeroAreaFacesAreDroppedAndTheRestCompiles) {
  const Prepared p = prepareText(std::string(kCube) + "o flat\nv 0 0 5\nv 1 0 5\nv 2 0 5\nf 9 10 11\nf 9 9 10\n");
  EXPECT_TRUE(hasWarning(p.diagnostics, 20, "brush \"flat\" face 1", "no area")) << dump(p.diagnostics);
  EXPECT_TRUE(hasWarning(p.diagnostics, 21, "brush \"flat\" face 2", "2 distinct vertices (needs 3)"));
  EXPECT_EQ(p.input.droppedFaces, 2u);
  EXPECT_EQ(p.input.polygons.size(), 6u);
}

TEST(prepareInput, nonFiniteCoordinateIsAnErrorAtTheFace) {
  Map map;
  map.sourceFile = "scene.gltf";
  Brush brush;
  brush.name = "mesh";
  Face face;
  face.line = 0;
  face.vertices = {Vertex{{0, 0, 0}, {}, {}}, Vertex{{1, std::nan(""), 0}, {}, {}}, Vertex{{0, 1, 0}, {}, {}}};
  brush.faces.push_back(face);
  map.brushes.push_back(brush);
  const Diagnostic d = prepareError(map);
  EXPECT_EQ(d.file, "scene.gltf");
  EXPECT_EQ(d.place, "brush \"mesh\" face 1");
  EXPECT_NE(d.message.find("vertex 2 has a coordinate that is not a finite number"), std::string::npos) << d.message;
}

TEST(prepareInput, mapWithoutFacesIsAnError) {
  Map map;
  map.sourceFile = "nothing.obj";
  EXPECT_NE(prepareError(map).message.find("the map has no faces"), std::string::npos);
  map.brushes.push_back(Brush{"empty", "", {}, 1});
  EXPECT_NE(prepareError(map).message.find("the map has no faces"), std::string::npos);
}

TEST(prepareInput, mapWhoseFacesAreAllDegenerateIsAnError) {
  Diagnostics diagnostics;
  const Map map = parseObj("o a\nv 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "test.obj", diagnostics);
  const Diagnostic d = prepareError(map);
  EXPECT_EQ(d.file, "test.obj");
  EXPECT_NE(d.message.find("no usable faces"), std::string::npos) << d.message;
}

TEST(prepareInput, seedExampleCompilesWithOneOpenBrushWarningPerWall) {
  Diagnostics diagnostics;
  const Map map = readObjFile(std::string(GBSP_SOURCE_DIR) + "/maps/seed_example.obj", diagnostics);
  const PreparedInput input = prepareInput(map, diagnostics);
  EXPECT_EQ(input.polygons.size(), 4u);
  ASSERT_EQ(diagnostics.warningCount(), 4u) << dump(diagnostics);
  const char* names[] = {"A", "B", "C", "D"};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(diagnostics.list()[i].place, std::string("brush \"") + names[i] + "\"");
    EXPECT_NE(diagnostics.list()[i].message.find("not closed"), std::string::npos);
  }
}

TEST(prepareInput, hallIsClosedAndClean) {
  Diagnostics diagnostics;
  const Map map = readObjFile(std::string(GBSP_SOURCE_DIR) + "/maps/hall.obj", diagnostics);
  prepareInput(map, diagnostics);
  EXPECT_TRUE(diagnostics.list().empty()) << dump(diagnostics);
}

}  // namespace
}  // namespace gbsp
