// The glTF reader: transforms, primitive modes, index widths, quantized and sparse
// accessors, names, materials and entities; and every security rule with its message.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/gltf/gltf_reader.h"
#include "gbsp/formats/gltf/gltf_security.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/geom/polygon.h"
#include "gbsp/model/contents.h"
#include "gbsp/query/query.h"

namespace gbsp {
namespace {

using Json = nlohmann::ordered_json;

// A glTF document under construction with one binary buffer.
struct Doc {
  Json json = {{"asset", {{"version", "2.0"}}},
               {"scene", 0},
               {"scenes", Json::array({Json{{"nodes", Json::array()}}})},
               {"nodes", Json::array()},
               {"meshes", Json::array()},
               {"accessors", Json::array()},
               {"bufferViews", Json::array()}};
  std::vector<uint8_t> bin;

  template <typename T>
  size_t view(const std::vector<T>& values) {
    while (bin.size() % 4) bin.push_back(0);
    const size_t offset = bin.size();
    bin.resize(offset + values.size() * sizeof(T));
    std::memcpy(bin.data() + offset, values.data(), values.size() * sizeof(T));
    json["bufferViews"].push_back(
        Json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    return json["bufferViews"].size() - 1;
  }
  template <typename T>
  size_t accessor(const std::vector<T>& values, int componentType, const char* type, size_t count,
                  bool normalized = false) {
    Json a = {{"bufferView", view(values)}, {"componentType", componentType}, {"count", count}, {"type", type}};
    if (normalized) a["normalized"] = true;
    json["accessors"].push_back(a);
    return json["accessors"].size() - 1;
  }
  size_t mesh(Json primitives) {
    json["meshes"].push_back(Json{{"primitives", primitives}});
    return json["meshes"].size() - 1;
  }
  size_t node(Json node, bool root = true) {
    json["nodes"].push_back(node);
    const size_t index = json["nodes"].size() - 1;
    if (root) json["scenes"][0]["nodes"].push_back(index);
    return index;
  }
};

std::string base64(const std::vector<uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    const uint32_t a = data[i], b = i + 1 < data.size() ? data[i + 1] : 0, c = i + 2 < data.size() ? data[i + 2] : 0;
    const uint32_t t = (a << 16) | (b << 8) | c;
    out += table[(t >> 18) & 63];
    out += table[(t >> 12) & 63];
    out += i + 1 < data.size() ? table[(t >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[t & 63] : '=';
  }
  return out;
}

class GltfFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ =
        std::filesystem::temp_directory_path() / ("gbsp_gltf_test_" + std::to_string(::getpid()) + "_" +
                                                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (folder_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  Map load(Doc doc, Diagnostics& diagnostics, int scene = -1) {
    doc.json["buffers"] = {
        Json{{"byteLength", doc.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(doc.bin)}}};
    return readGltfFile(write("map.gltf", doc.json.dump()), GltfOptions{scene}, diagnostics);
  }
  Map load(Doc doc, int scene = -1) {
    Diagnostics diagnostics;
    return load(std::move(doc), diagnostics, scene);
  }
  // The error a file gives: its kind and its formatted message.
  std::pair<ErrorKind, std::string> errorOf(const std::string& path) {
    Diagnostics diagnostics;
    try {
      readGltfFile(path, GltfOptions{}, diagnostics);
    } catch (const Error& error) {
      return {error.kind(), error.what()};
    }
    return {ErrorKind::Internal, "no error"};
  }
  std::pair<ErrorKind, std::string> errorOf(Doc doc) {
    doc.json["buffers"] = {
        Json{{"byteLength", doc.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(doc.bin)}}};
    return errorOf(write("bad.gltf", doc.json.dump()));
  }

  std::filesystem::path folder_;
};

const std::vector<float> kSquare = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

Doc squareDoc(Json node, const std::vector<uint16_t>& indices = {0, 1, 2, 0, 2, 3}) {
  Doc doc;
  const size_t position = doc.accessor(kSquare, 5126, "VEC3", 4);
  const size_t index = doc.accessor(indices, 5123, "SCALAR", indices.size());
  node["mesh"] = doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}, {"indices", index}}}));
  doc.node(node);
  return doc;
}

TEST_F(GltfFiles, appliesTheNodeHierarchyInWorldSpace) {
  Doc doc;
  const size_t position = doc.accessor(kSquare, 5126, "VEC3", 4);
  const size_t mesh = doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}, {"mode", 6}}}));
  // Parent: translate by (10, 0, 0); child: rotate 90 degrees about z, scale 2.
  const size_t child = doc.node(Json{{"name", "child"},
                                     {"mesh", mesh},
                                     {"rotation", {0, 0, std::sqrt(0.5), std::sqrt(0.5)}},
                                     {"scale", {2, 2, 2}}},
                                false);
  doc.node(Json{{"name", "parent"}, {"translation", {10, 0, 0}}, {"children", {child}}});
  const Map map = load(doc);
  ASSERT_EQ(map.brushes.size(), 1u);
  EXPECT_EQ(map.brushes[0].name, "child");
  ASSERT_EQ(map.brushes[0].faces.size(), 2u);
  // Local (1, 0, 0) -> rotated (0, 1, 0) -> scaled (0, 2, 0) -> translated (10, 2, 0).
  const Vec3 p = map.brushes[0].faces[0].vertices[0].position;  // fan: (v1, v2, v0)
  EXPECT_NEAR(p.x, 10.0, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  EXPECT_NEAR(p.z, 0.0, 1e-12);
  EXPECT_NEAR(polygonArea(map.brushes[0].faces[0].vertices), 2.0, 1e-12);
}

// Binary32 positions that show rounding (0.1 is no binary32 value) keep it through a node's
// translation, after which the world coordinates are no binary32 values: the map says so
// (Map::float32Rounded), so that it gets the float32 tolerance. Integer and 1/8-grid positions
// do not, so a level on a grid keeps the fine tolerance however it is placed.
TEST_F(GltfFiles, marksPositionsRoundedToBinary32BeforeTheirTransform) {
  auto squareAt = [](const std::vector<float>& corners, double x) {
    Doc doc;
    const size_t position = doc.accessor(corners, 5126, "VEC3", 4);
    const size_t index = doc.accessor(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, 5123, "SCALAR", 6);
    doc.node(
        Json{{"name", "square"},
             {"translation", {x, 0.0, 0.0}},
             {"mesh", doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}, {"indices", index}}}))}});
    return doc;
  };
  const std::vector<float> rounded = {0, 0, 0, 0.1f, 0, 0, 0.1f, 0.3f, 0, 0, 0.3f, 0};
  const std::vector<float> grid = {0, 0, 0, 0.125f, 0, 0, 0.125f, 70000.5f, 0, 0, 70000.5f, 0};
  const Map placed = load(squareAt(rounded, 1234.0625));
  EXPECT_TRUE(placed.float32Rounded);
  const double x = placed.brushes[0].faces[0].vertices[1].position.x;  // 1234.0625 + 0.1f
  EXPECT_NE(static_cast<double>(static_cast<float>(x)), x) << "the world coordinate is no binary32 value";
  EXPECT_TRUE(hasFloat32RoundedCoordinates(placed));
  EXPECT_FALSE(load(squareAt(grid, 1234.0625)).float32Rounded);
  EXPECT_FALSE(load(squareAt(kSquare, 0.1)).float32Rounded);
  EXPECT_FALSE(hasFloat32RoundedCoordinates(load(squareAt(kSquare, 0.1))));
}

TEST_F(GltfFiles, mirroringTransformReversesTheWindingSoFacesStillPointOut) {
  // A unit cube, outward-facing, mirrored in z by the node's matrix.
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
  std::vector<uint16_t> indices;
  for (auto q : std::vector<std::array<uint16_t, 4>>{
           {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}) {
    indices.insert(indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  }
  for (bool mirrored : {false, true}) {
    Doc doc;
    const size_t position = doc.accessor(p, 5126, "VEC3", 8);
    const size_t index = doc.accessor(indices, 5123, "SCALAR", indices.size());
    const size_t mesh = doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}, {"indices", index}}}));
    Json node = {{"mesh", mesh}};
    if (mirrored) node["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1};
    doc.node(node);
    const Map map = load(doc);
    ASSERT_EQ(map.brushes[0].faces.size(), 12u);
    const Vec3 center{0.5, 0.5, mirrored ? -0.5 : 0.5};
    for (const Face& face : map.brushes[0].faces) {
      const Vec3 n = newellVector(face.vertices);
      EXPECT_GT(dot(n, face.vertices[0].position - center), 0.0) << "face points inward (mirrored " << mirrored << ")";
    }
  }
}

TEST_F(GltfFiles, transformsNormalsByTheInverseTranspose) {
  Doc doc;
  const size_t position = doc.accessor(std::vector<float>{0, 0, 0, 1, -1, 0, 0, 0, 1}, 5126, "VEC3", 3);
  const float s = std::sqrt(0.5f);
  const size_t normal = doc.accessor(std::vector<float>{s, s, 0, s, s, 0, s, s, 0}, 5126, "VEC3", 3);
  const size_t mesh = doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}, {"NORMAL", normal}}}}}));
  doc.node(Json{{"mesh", mesh}, {"scale", {2, 1, 1}}});
  const Map map = load(doc);
  const Face& face = map.brushes[0].faces[0];
  EXPECT_EQ(face.attributes & kHasNormal, kHasNormal);
  // The plane x + y = 0 scaled by 2 in x is x/2 + y = 0: normal (1/2, 1, 0), normalized.
  const Vec3 n = face.vertices[0].normal;
  EXPECT_NEAR(n.x, 1.0 / std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(n.y, 2.0 / std::sqrt(5.0), 1e-6);
  // And it is perpendicular to the transformed face.
  EXPECT_NEAR(dot(n, face.vertices[1].position - face.vertices[0].position), 0.0, 1e-6);
}

TEST_F(GltfFiles, readsStripsFansAndEveryIndexWidthAlike) {
  // The square as TRIANGLES with 8-, 16- and 32-bit indices, non-indexed, as a strip and as
  // a fan: the same two triangles (up to the documented corner order).
  auto triangles = [&](Doc doc) {
    std::vector<std::vector<Vec3>> out;
    const Map map = load(std::move(doc));
    for (const Face& f : map.brushes.at(0).faces) {
      std::vector<Vec3> t;
      for (const Vertex& v : f.vertices) t.push_back(v.position);
      out.push_back(t);
    }
    return out;
  };
  const auto reference = triangles(squareDoc(Json::object()));
  ASSERT_EQ(reference.size(), 2u);
  for (int type : {5121, 5125}) {
    Doc doc;
    const size_t position = doc.accessor(kSquare, 5126, "VEC3", 4);
    size_t index;
    if (type == 5121)
      index = doc.accessor(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, type, "SCALAR", 6);
    else
      index = doc.accessor(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}, type, "SCALAR", 6);
    doc.node(
        Json{{"mesh", doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}, {"indices", index}}}))}});
    EXPECT_EQ(triangles(doc), reference) << "index type " << type;
  }
  {
    Doc doc;
    const size_t position =
        doc.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0}, 5126, "VEC3", 6);
    doc.node(Json{{"mesh", doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}}}))}});
    EXPECT_EQ(triangles(doc), reference) << "non-indexed";
  }
  {
    // Strip 1, 2, 0, 3: triangles (1, 2, 0) and, reversed for the odd one, (0, 2, 3).
    Doc doc = squareDoc(Json::object(), {1, 2, 0, 3});
    doc.json["meshes"][0]["primitives"][0]["mode"] = 5;
    const auto strip = triangles(doc);
    ASSERT_EQ(strip.size(), 2u);
    EXPECT_EQ(strip[0], (std::vector<Vec3>{{1, 0, 0}, {1, 1, 0}, {0, 0, 0}}));
    EXPECT_EQ(strip[1], (std::vector<Vec3>{{0, 0, 0}, {1, 1, 0}, {0, 1, 0}}));
  }
  {
    // Fan 0, 1, 2, 3: triangles (1, 2, 0) and (2, 3, 0).
    Doc doc = squareDoc(Json::object(), {0, 1, 2, 3});
    doc.json["meshes"][0]["primitives"][0]["mode"] = 6;
    const auto fan = triangles(doc);
    ASSERT_EQ(fan.size(), 2u);
    EXPECT_EQ(fan[0], (std::vector<Vec3>{{1, 0, 0}, {1, 1, 0}, {0, 0, 0}}));
    EXPECT_EQ(fan[1], (std::vector<Vec3>{{1, 1, 0}, {0, 1, 0}, {0, 0, 0}}));
  }
}

TEST_F(GltfFiles, skipsPointsAndLinesWithAWarning) {
  Doc doc = squareDoc(Json{{"name", "square"}});
  Json lines = doc.json["meshes"][0]["primitives"][0];
  lines["mode"] = 1;
  doc.json["meshes"][0]["primitives"].push_back(lines);
  Diagnostics diagnostics;
  const Map map = load(doc, diagnostics);
  EXPECT_EQ(map.brushes[0].faces.size(), 2u);
  ASSERT_EQ(diagnostics.warningCount(), 1u);
  EXPECT_EQ(diagnostics.list()[0].place, "/meshes/0/primitives/1/mode");
  EXPECT_NE(diagnostics.list()[0].message.find("LINES"), std::string::npos);
}

TEST_F(GltfFiles, decodesQuantizedNormalizedAttributes) {
  // KHR_mesh_quantization: positions as normalized shorts, UVs as normalized bytes.
  Doc doc;
  doc.json["extensionsUsed"] = {"KHR_mesh_quantization"};
  doc.json["extensionsRequired"] = {"KHR_mesh_quantization"};
  const size_t position =
      doc.accessor(std::vector<int16_t>{0, 0, 0, 0, 32767, 0, 0, 0, -32767, 0, 32767, 0}, 5122, "VEC3", 3, true);
  // Strided: each VEC3 of shorts padded to 8 bytes.
  doc.json["bufferViews"][0]["byteStride"] = 8;
  doc.json["bufferViews"][0]["byteLength"] = 24;
  const size_t uv = doc.accessor(std::vector<uint8_t>{0, 0, 255, 0, 0, 255}, 5121, "VEC2", 3, true);
  const size_t mesh = doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}, {"TEXCOORD_0", uv}}}}}));
  doc.node(Json{{"mesh", mesh}});
  const Map map = load(doc);
  const Face& face = map.brushes[0].faces[0];
  EXPECT_EQ(face.vertices[1].position, (Vec3{1, 0, 0}));  // 32767 at offset 8 -> x = 1
  EXPECT_EQ(face.vertices[2].position, (Vec3{-1, 0, 1}));
  EXPECT_EQ(face.vertices[1].uv, (Vec2{1, 0}));
  EXPECT_EQ(face.attributes & kHasUv, kHasUv);
}

TEST_F(GltfFiles, appliesSparseAccessors) {
  // Positions all zero (no bufferView) except the three sparse ones.
  Doc doc;
  const size_t indices = doc.view(std::vector<uint16_t>{0, 1, 2, 0});
  const size_t values = doc.view(std::vector<float>{0, 0, 5, 1, 0, 5, 0, 1, 5});
  doc.json["accessors"].push_back(Json{{"componentType", 5126},
                                       {"count", 3},
                                       {"type", "VEC3"},
                                       {"sparse",
                                        {{"count", 3},
                                         {"indices", {{"bufferView", indices}, {"componentType", 5123}}},
                                         {"values", {{"bufferView", values}}}}}});
  doc.node(Json{{"mesh", doc.mesh(Json::array({Json{{"attributes", {{"POSITION", 0}}}}}))}});
  const Map map = load(doc);
  ASSERT_EQ(map.brushes[0].faces.size(), 1u);
  EXPECT_EQ(map.brushes[0].faces[0].vertices[2].position, (Vec3{0, 1, 5}));

  // Sparse indices must increase.
  Doc bad = doc;
  bad.bin[4] = 0;  // the third sparse index, 2, becomes 0 (its low byte is byte 4)
  auto [kind, message] = errorOf(bad);
  EXPECT_EQ(kind, ErrorKind::BadInput);
  EXPECT_NE(message.find("/accessors/0/sparse/indices"), std::string::npos) << message;
}

TEST_F(GltfFiles, namesBrushesByNodeOrByPathAndKeepsMaterialsAndEntities) {
  Doc doc = squareDoc(Json{{"name", "wall"}});
  doc.json["materials"] = {Json{{"name", "stone"}}, Json::object()};
  doc.json["meshes"][0]["primitives"][0]["material"] = 0;
  doc.json["scenes"][0]["name"] = "level";
  // Two more mesh nodes named "pillar" (repeated) under a parent, one unnamed.
  const size_t a = doc.node(Json{{"name", "pillar"}, {"mesh", 0}}, false);
  const size_t b = doc.node(Json{{"name", "pillar"}, {"mesh", 0}, {"translation", {3, 0, 0}}}, false);
  const size_t c = doc.node(Json{{"mesh", 0},
                                 {"translation", {6, 0, 0}},
                                 {"extras", {{"classname", "func_door"}, {"speed", 100}, {"target", "t1"}}}},
                            false);
  doc.node(Json{{"name", "columns"}, {"children", {a, b, c}}});
  doc.node(Json{{"name", "start"},
                {"translation", {1, 2, 3}},
                {"extras", {{"angle", 90}, {"classname", "info_player_start"}, {"origin_hint", {1, 2.5, 3}}}}});
  const Map map = load(doc);
  ASSERT_EQ(map.brushes.size(), 4u);
  EXPECT_EQ(map.brushes[0].name, "wall");
  EXPECT_EQ(map.brushes[1].name, "level/columns/pillar");
  EXPECT_EQ(map.brushes[2].name, "level/columns/pillar#" + std::to_string(b));
  EXPECT_EQ(map.brushes[3].name, "level/columns/node" + std::to_string(c));
  EXPECT_EQ(map.materials.at(map.brushes[0].faces[0].material), "stone");
  EXPECT_EQ(map.brushes[3].group, "func_door");
  EXPECT_EQ(map.brushes[3].entity, c);
  // The door node is a brush entity numbered by its node, the start a point entity; in node order.
  ASSERT_EQ(map.entities.size(), 2u);
  EXPECT_EQ(map.entities[0].number, c);
  EXPECT_EQ(map.entities[0].name, map.brushes[3].name);
  EXPECT_EQ(map.entities[0].brushes, std::vector<uint32_t>{3});
  EXPECT_FALSE(map.entities[0].origin.has_value());  // no "origin" key: the world's coordinates
  EXPECT_EQ(map.entities[0].keyValues, (std::vector<std::pair<std::string, std::string>>{
                                           {"classname", "func_door"}, {"speed", "100"}, {"target", "t1"}}));
  EXPECT_EQ(map.entities[1].name, "start");
  EXPECT_EQ(map.entities[1].number, 5u);
  EXPECT_TRUE(map.entities[1].brushes.empty());
  EXPECT_EQ(map.entities[1].origin, (Vec3{1, 2, 3}));
  EXPECT_EQ(map.entities[1].keyValues,
            (std::vector<std::pair<std::string, std::string>>{
                {"classname", "info_player_start"}, {"angle", "90"}, {"origin_hint", "1 2.5 3"}}));
}

// A closed box from `low` to `high` as one indexed triangle mesh, every face counter-clockwise
// seen from outside.
size_t boxMesh(Doc& doc, const Vec3& low, const Vec3& high) {
  std::vector<float> positions;
  for (int corner = 0; corner < 8; ++corner) {
    positions.push_back(static_cast<float>(corner & 1 ? high.x : low.x));
    positions.push_back(static_cast<float>(corner & 2 ? high.y : low.y));
    positions.push_back(static_cast<float>(corner & 4 ? high.z : low.z));
  }
  const std::vector<uint16_t> indices = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                                         2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  const size_t position = doc.accessor(positions, 5126, "VEC3", 8);
  const size_t index = doc.accessor(indices, 5123, "SCALAR", indices.size());
  return doc.mesh(Json::array({Json{{"attributes", {{"POSITION", position}}}, {"indices", index}}}));
}

const entity::Entity* lumpEntity(const entity::EntityLump& lump, const std::string& classname) {
  for (const entity::Entity& e : lump.entities) {
    if (e.classname == classname) return &e;
  }
  return nullptr;
}

const std::string* keyOf(const entity::Entity& e, const std::string& key) {
  for (const auto& [k, v] : e.keys) {
    if (k == key) return &v;
  }
  return nullptr;
}

// A floor (world), a door node with two mesh children (its two leaves), a func_detail crate and
// a light: the door is model 1 of two brushes with "model" "*1" in the entity lump, solid where
// its leaves are; the crate stays in the world.
TEST_F(GltfFiles, brushEntityNodesBecomeSubmodelsAndDetailStaysInTheWorld) {
  Doc doc;
  doc.node(Json{{"name", "floor"}, {"mesh", boxMesh(doc, {-64, -64, -16}, {64, 64, 0})}});
  const size_t left = doc.node(Json{{"name", "left"}, {"mesh", boxMesh(doc, {-32, -4, 0}, {0, 4, 64})}}, false);
  const size_t right = doc.node(Json{{"name", "right"}, {"mesh", boxMesh(doc, {0, -4, 0}, {32, 4, 64})}}, false);
  const size_t door = doc.node(
      Json{{"name", "door"}, {"children", {left, right}}, {"extras", {{"classname", "func_door"}, {"angle", 90}}}});
  doc.node(Json{{"name", "crate"},
                {"mesh", boxMesh(doc, {40, 40, 0}, {56, 56, 16})},
                {"extras", {{"classname", "func_detail"}}}});
  doc.node(Json{{"name", "lamp"}, {"translation", {0, 32, 48}}, {"extras", {{"classname", "light"}}}});
  Diagnostics diagnostics;
  const Map map = load(doc, diagnostics);
  ASSERT_EQ(map.brushes.size(), 4u);
  EXPECT_EQ(map.brushes[1].entity, door);
  EXPECT_EQ(map.brushes[2].entity, door);
  EXPECT_EQ(map.brushes[2].group, "func_door");  // a child takes its entity's classname
  ASSERT_EQ(map.entities.size(), 3u);            // the door, the crate, the light, in node order
  EXPECT_EQ(map.entities[0].brushes, (std::vector<uint32_t>{1, 2}));

  CompileOptions options = unmergedOptions();
  options.verify = true;
  const CompileOutput out = compileMap(map, options, diagnostics);
  ASSERT_EQ(out.models.size(), 2u);  // the world (floor and crate) and the door
  EXPECT_EQ(out.world().tree.brushes.size(), 2u);
  EXPECT_EQ(out.world().tree.brushes[1].name, "crate");
  EXPECT_EQ(out.world().tree.brushes[1].contents, uint32_t(Contents::Detail));
  const Model& model = out.models[1];
  EXPECT_EQ(model.classname, "func_door");
  ASSERT_EQ(model.tree.brushes.size(), 2u);
  EXPECT_EQ(model.tree.brushes[0].name, "left");
  EXPECT_EQ(model.tree.brushes[1].name, "right");
  EXPECT_TRUE(out.verified());

  // Through the file, as bspinfo reads it.
  GbspFile file;
  const DecodeStatus status = decodeGbsp(encodeGbsp(out.world().tree, out.lumps), file);
  ASSERT_TRUE(status.ok) << status.message;
  ASSERT_EQ(file.models.size(), 1u);
  ASSERT_TRUE(file.entities.has_value());
  const Submodel& submodel = file.models[0];
  EXPECT_EQ(submodel.tree.brushes.size(), 2u);
  EXPECT_EQ(submodel.origin, (Vec3{0, 0, 0}));  // no "origin" key: the model is in world coordinates
  ASSERT_LT(submodel.entity, file.entities->entities.size());
  const entity::Entity& doorEntity = file.entities->entities[submodel.entity];
  EXPECT_EQ(doorEntity.classname, "func_door");
  ASSERT_NE(keyOf(doorEntity, "model"), nullptr);
  EXPECT_EQ(*keyOf(doorEntity, "model"), "*1");
  ASSERT_NE(keyOf(doorEntity, "angle"), nullptr);
  EXPECT_EQ(*keyOf(doorEntity, "angle"), "90");
  const entity::Entity* crate = lumpEntity(*file.entities, "func_detail");
  ASSERT_NE(crate, nullptr);
  EXPECT_EQ(keyOf(*crate, "model"), nullptr);
  ASSERT_NE(lumpEntity(*file.entities, "light"), nullptr);
  EXPECT_EQ(lumpEntity(*file.entities, "light")->origin, (std::array<double, 3>{0, 32, 48}));

  // Inside each leaf of the door: solid in model 1, not in the world; the crate is the world's.
  for (const Vec3& inside : {Vec3{-16, 0, 32}, Vec3{16, 0, 32}}) {
    EXPECT_EQ(pointContents(submodel.tree, inside).contents, uint32_t(Contents::Solid));
    EXPECT_NE(pointContents(file.tree, inside).contents, uint32_t(Contents::Solid));
  }
  EXPECT_NE(pointContents(submodel.tree, Vec3{0, 32, 32}).contents, uint32_t(Contents::Solid));
  EXPECT_EQ(pointContents(file.tree, Vec3{48, 48, 8}).contents, uint32_t(Contents::Detail));  // its class says detail
}

// An "origin" key places a brush entity: its model is built around it, as around a .map
// entity's origin brush.
TEST_F(GltfFiles, brushEntityOriginKeyIsTheModelsOrigin) {
  Doc doc;
  doc.node(Json{{"name", "floor"}, {"mesh", boxMesh(doc, {-64, -64, -16}, {64, 64, 0})}});
  doc.node(Json{{"name", "gate"},
                {"mesh", boxMesh(doc, {-8, -8, 0}, {8, 8, 32})},
                {"extras", {{"classname", "func_door"}, {"origin", {0, 0, 16}}}}});
  Diagnostics diagnostics;
  const CompileOutput out = compileMap(load(doc, diagnostics), unmergedOptions(), diagnostics);
  ASSERT_EQ(out.models.size(), 2u);
  EXPECT_EQ(out.models[1].origin, (Vec3{0, 0, 16}));
  EXPECT_EQ(pointContents(out.models[1].tree, Vec3{0, 0, 12}).contents, uint32_t(Contents::Solid));  // (0, 0, 28)
  EXPECT_NE(pointContents(out.models[1].tree, Vec3{0, 0, 20}).contents, uint32_t(Contents::Solid));  // (0, 0, 36)
}

TEST_F(GltfFiles, choosesTheScene) {
  Doc doc = squareDoc(Json{{"name", "first"}});
  doc.json["scenes"].push_back(Json{{"nodes", Json::array()}});
  doc.node(Json{{"name", "second"}, {"mesh", 0}}, false);
  doc.json["scenes"][1]["nodes"].push_back(1);
  EXPECT_EQ(load(doc).brushes.at(0).name, "first");
  EXPECT_EQ(load(doc, 1).brushes.at(0).name, "second");
  Diagnostics diagnostics;
  try {
    load(doc, diagnostics, 5);
    FAIL() << "scene 5 accepted";
  } catch (const Error& error) {
    EXPECT_EQ(error.diagnostic().place, "/scenes");
    EXPECT_NE(std::string(error.what()).find("the file has 2"), std::string::npos);
  }
}

TEST_F(GltfFiles, readsExternalBuffersInsideTheModelFolderOnly) {
  Doc doc = squareDoc(Json::object());
  std::filesystem::create_directories(folder_ / "sub");
  std::ofstream(folder_ / "sub" / "square.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(doc.bin.data()), static_cast<std::streamsize>(doc.bin.size()));
  doc.json["buffers"] = {Json{{"byteLength", doc.bin.size()}, {"uri", "sub/square.bin"}}};
  Diagnostics diagnostics;
  const std::string path = write("external.gltf", doc.json.dump());
  const Map map = readGltfFile(path, GltfOptions{}, diagnostics);
  EXPECT_EQ(map.brushes.size(), 1u);
  ASSERT_EQ(map.inputFiles.size(), 2u);  // for depfiles
  EXPECT_EQ(map.inputFiles[1], (folder_ / "sub" / "square.bin").string());

  struct Case {
    std::string uri, fragment;
  };
  for (const Case& c :
       {Case{"sub", "names a folder"}, Case{".", "names a folder"}, Case{"sub/", "names a folder"},
        Case{"../square.bin", "'..' would leave the model's folder"},
        Case{"sub/../../x.bin", "'..' would leave the model's folder"},
        Case{"%2E%2E/x.bin", "'..' would leave the model's folder"}, Case{"/etc/passwd", "absolute paths are not read"},
        Case{"file:///etc/passwd", "only data: URIs and relative paths"}}) {
    doc.json["buffers"][0]["uri"] = c.uri;
    auto [kind, message] = errorOf(write("uri.gltf", doc.json.dump()));
    EXPECT_EQ(kind, ErrorKind::BadInput) << c.uri;
    EXPECT_NE(message.find("uri.gltf: /buffers/0/uri: "), std::string::npos) << message;
    EXPECT_NE(message.find(c.fragment), std::string::npos) << message;
  }
  doc.json["buffers"][0]["uri"] = "missing.bin";
  EXPECT_EQ(errorOf(write("uri.gltf", doc.json.dump())).first, ErrorKind::Io);
}

TEST_F(GltfFiles, rejectsOutOfRangeNumbersWithTheirJsonPath) {
  struct Case {
    std::function<void(Json&)> edit;
    std::string place, fragment;
  };
  const std::vector<Case> cases = {
      {[](Json& j) { j["accessors"][0]["byteOffset"] = 18446744073709551600ull; }, "/accessors/0/byteOffset",
       "do not fit"},
      {[](Json& j) { j["accessors"][0]["count"] = 5; }, "/accessors/0/byteOffset", "do not fit in buffer view 0"},
      {[](Json& j) { j["accessors"][0]["count"] = 0; }, "/accessors/0/count", "at least 1"},
      {[](Json& j) { j["accessors"][0]["byteOffset"] = -4; }, "/accessors/0/byteOffset", "must not be negative"},
      {[](Json& j) { j["accessors"][0]["byteOffset"] = 1e300; }, "/accessors/0/byteOffset", "non-negative integer"},
      {[](Json& j) { j["accessors"][0]["componentType"] = 5124; }, "/accessors/0/componentType",
       "not a glTF component type"},
      {[](Json& j) { j["bufferViews"][0]["byteOffset"] = 18446744073709551615ull; }, "/bufferViews/0/byteOffset",
       "beyond buffer 0"},
      {[](Json& j) { j["bufferViews"][0]["byteStride"] = 6; }, "/bufferViews/0/byteStride", "multiple of 4"},
      {[](Json& j) { j["bufferViews"][1]["buffer"] = 3; }, "/bufferViews/1/buffer", "out of range (1 buffers)"},
      {[](Json& j) { j["meshes"][0]["primitives"][0]["indices"] = 9; }, "/meshes/0/primitives/0/indices",
       "out of range"},
      {[](Json& j) { j["meshes"][0]["primitives"][0]["material"] = 2; }, "/meshes/0/primitives/0/material",
       "out of range"},
      {[](Json& j) { j["nodes"][0]["children"] = {0}; }, "/nodes/0", "reached twice"},
      {[](Json& j) { j["nodes"][0]["mesh"] = 4; }, "/nodes/0/mesh", "out of range"},
      {[](Json& j) { j["extensionsRequired"] = {"KHR_materials_variants"}; }, "/extensionsRequired/0", "not supported"},
  };
  for (const Case& c : cases) {
    Doc doc = squareDoc(Json::object());
    c.edit(doc.json);
    Diagnostics diagnostics;
    try {
      load(doc, diagnostics);
      ADD_FAILURE() << c.place << " accepted";
    } catch (const Error& error) {
      EXPECT_EQ(error.kind(), ErrorKind::BadInput);
      EXPECT_EQ(error.diagnostic().place, c.place) << error.what();
      EXPECT_NE(error.diagnostic().message.find(c.fragment), std::string::npos) << error.what();
      EXPECT_NE(error.diagnostic().file.find("map.gltf"), std::string::npos);
    }
  }
  // An index past the vertices.
  auto [kind, message] = errorOf(squareDoc(Json::object(), {0, 1, 2, 0, 2, 4}));
  EXPECT_EQ(kind, ErrorKind::BadInput);
  EXPECT_NE(message.find("/meshes/0/primitives/0/indices: index 4 at element 5 is out of range (4 vertices)"),
            std::string::npos)
      << message;
}

TEST_F(GltfFiles, boundsJsonNestingBeforeParsing) {
  EXPECT_EQ(gltf::jsonNestingDepth("{\"a\": [1, {\"b\": \"[[[[\"}]}"), 3u);
  const std::string deep =
      "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(20000, '[') + std::string(20000, ']') + "}";
  auto [kind, message] = errorOf(write("deep.gltf", deep));
  EXPECT_EQ(kind, ErrorKind::BadInput);
  EXPECT_NE(message.find("JSON nesting is 20001 levels deep, more than the limit of 64"), std::string::npos) << message;
}

TEST_F(GltfFiles, checksTheGlbContainer) {
  const std::string json = "{\"asset\":{\"version\":\"2.0\"}}";
  const std::vector<uint8_t> good = gltf::makeGlb(json, nullptr);
  gltf::GlbChunks chunks;
  EXPECT_FALSE(gltf::splitGlb(good, chunks));
  EXPECT_EQ(chunks.json.substr(0, json.size()), json);
  // Every truncated prefix is rejected with a reason, never read past its end.
  for (size_t n = 0; n < good.size(); ++n) {
    EXPECT_TRUE(gltf::splitGlb(std::span<const uint8_t>(good.data(), n), chunks)) << n;
  }
  std::vector<uint8_t> magic = good;
  magic[0] = 'x';
  EXPECT_NE(gltf::splitGlb(magic, chunks)->find("wrong magic 'xlTF'"), std::string::npos);
  std::vector<uint8_t> version = good;
  version[4] = 1;
  EXPECT_NE(gltf::splitGlb(version, chunks)->find("GLB version 1"), std::string::npos);
}

TEST(gltfSecurity, relativeUriRules) {
  EXPECT_FALSE(gltf::relativeUriProblem("a/b.bin"));
  EXPECT_FALSE(gltf::relativeUriProblem("./a.bin"));
  EXPECT_TRUE(gltf::relativeUriProblem(""));
  EXPECT_TRUE(gltf::relativeUriProblem("a\\b"));
  EXPECT_TRUE(gltf::relativeUriProblem("C:/x"));
  EXPECT_TRUE(gltf::relativeUriProblem("a//b"));
  EXPECT_TRUE(gltf::relativeUriProblem(std::string("a\0b", 3)));
  EXPECT_EQ(gltf::percentDecode("a%20b%2"), "a b%2");
  uint64_t out = 0;
  EXPECT_FALSE(gltf::checkedAdd(~0ull, 1, out));
  EXPECT_FALSE(gltf::checkedMul(1ull << 32, 1ull << 32, out));
  EXPECT_TRUE(gltf::checkedMul(1ull << 31, 1ull << 32, out));
}

// The committed bad-input files (tests/bad/gltf/) give their errors in-process too.
TEST(gltfCorpus, badFilesGiveLocatedErrors) {
  const std::string folder = std::string(GBSP_SOURCE_DIR) + "/tests/bad/gltf/";
  struct Case {
    const char* file;
    const char* fragment;
  };
  for (const Case& c : {Case{"truncated.glb", "(truncated)"}, Case{"wrong_magic.glb", "wrong magic 'glTX'"},
                        Case{"chunk_length.glb", "claims 2147483632 bytes"},
                        Case{"draco_corrupt.glb", "/meshes/0/primitives/0/extensions/KHR_draco_mesh_compression: "},
                        Case{"draco_truncated.glb", "KHR_draco_mesh_compression: "},
                        Case{"json_nesting_20000.gltf", "levels deep, more than the limit of 64"},
                        Case{"accessor_offset_2p64.gltf", "/accessors/0/byteOffset: "},
                        Case{"buffer_uri_folder.gltf", "/buffers/0/uri: '.' names a folder"}}) {
    Diagnostics diagnostics;
    try {
      readGltfFile(folder + c.file, GltfOptions{}, diagnostics);
      ADD_FAILURE() << c.file << " accepted";
    } catch (const Error& error) {
      EXPECT_EQ(error.kind(), ErrorKind::BadInput) << c.file;
      EXPECT_NE(std::string(error.what()).find(c.fragment), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find(c.file), std::string::npos) << error.what();
    }
  }
  // The good versions load, Draco and plain alike.
  Diagnostics diagnostics;
  const Map plain = readGltfFile(folder + "good_cube.glb", GltfOptions{}, diagnostics);
  const Map draco = readGltfFile(folder + "good_cube.draco.glb", GltfOptions{}, diagnostics);
  ASSERT_EQ(plain.brushes.size(), 1u);
  ASSERT_EQ(draco.brushes.size(), 1u);
  ASSERT_EQ(plain.brushes[0].faces.size(), 12u);
  ASSERT_EQ(draco.brushes[0].faces.size(), 12u);
  for (size_t f = 0; f < 12; ++f) {
    for (size_t v = 0; v < 3; ++v) {
      EXPECT_EQ(plain.brushes[0].faces[f].vertices[v].position, draco.brushes[0].faces[f].vertices[v].position);
    }
  }
}

}  // namespace
}  // namespace gbsp
