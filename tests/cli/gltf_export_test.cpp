// bspinfo --export-gltf as a viewer reads it: the export, loaded with tinygltf, has one named
// node per brush with its own mesh, the map's materials by name, and each triangle's fragment
// in its primitive's extras, so a viewer can pick a brush or a fragment.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "gbsp/formats/gltf/tinygltf_config.h"

namespace {

struct Run {
  int exitCode = 0;
  std::string output;
};

Run run(const std::string& command) {
  Run result;
  FILE* pipe = popen((command + " 2>/dev/null").c_str(), "r");
  if (!pipe) return {-1, ""};
  char buffer[65536];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

bool noImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

tinygltf::Model load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&noImage, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  bool ok = false;
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0) {
    ok = loader.LoadBinaryFromMemory(&model, &error, &warning, reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned int>(bytes.size()), "");
  } else {
    ok =
        loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(), static_cast<unsigned int>(bytes.size()), "");
  }
  EXPECT_TRUE(ok) << path << ": " << error;
  EXPECT_TRUE(warning.empty()) << path << ": " << warning;
  return model;
}

// What the file says about its brushes and fragments, from bspinfo's own JSON.
struct Expected {
  std::map<uint32_t, std::string> brushNames;  // brushes that have fragments
  std::map<uint32_t, uint32_t> fragmentBrush;  // fragment -> brush
  uint32_t brushes = 0;                        // all brushes in the file
};

Expected expectedOf(const std::string& gbsp) {
  Expected expected;
  const Run order = run(std::string(BSPINFO_PATH) + " " + quote(gbsp) + " --draw-order 0,0,0 --json");
  EXPECT_EQ(order.exitCode, 0);
  const nlohmann::json document = nlohmann::json::parse(order.output);
  for (const auto& polygon : document["polygons"]) {
    expected.brushNames[polygon["brush"]] = polygon["brush_name"];
    expected.fragmentBrush[polygon["fragment"]] = polygon["brush"];
  }
  const Run stats = run(std::string(BSPINFO_PATH) + " " + quote(gbsp) + " --json");
  expected.brushes = nlohmann::json::parse(stats.output)["brushes"];
  return expected;
}

// `materialNames`: the map's materials; with `exact`, every one of them must be used. `uvs`:
// whether the map gives texture coordinates, which the export must then keep.
void checkExport(const std::string& map, const std::set<std::string>& materialNames, bool exact, bool uvs = false) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gbsp_gltf_export_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string gbsp = (dir / "map.gbsp").string();
  ASSERT_EQ(run(std::string(BSPC_PATH) + " " + quote(map) + " -q -o " + quote(gbsp)).exitCode, 0) << map;
  const Expected expected = expectedOf(gbsp);
  ASSERT_FALSE(expected.brushNames.empty());
  for (const char* name : {"export.glb", "export.gltf"}) {
    const std::string path = (dir / name).string();
    ASSERT_EQ(run(std::string(BSPINFO_PATH) + " " + quote(gbsp) + " -q --export-gltf " + quote(path)).exitCode, 0);
    const tinygltf::Model model = load(path);
    SCOPED_TRACE(map + " -> " + name);
    // One node per brush, node i for brush i; a brush without fragments has no mesh.
    EXPECT_EQ(model.nodes.size(), expected.brushes);
    size_t withMesh = 0;
    for (const tinygltf::Node& node : model.nodes) withMesh += node.mesh >= 0 ? 1 : 0;
    EXPECT_EQ(withMesh, expected.brushNames.size());
    ASSERT_EQ(model.scenes.size(), 1u);
    EXPECT_EQ(model.scenes[0].nodes.size(), model.nodes.size());
    std::set<uint32_t> fragmentsSeen;
    std::set<std::string> materialsUsed;
    for (size_t n = 0; n < model.nodes.size(); ++n) {
      const tinygltf::Node& node = model.nodes[n];
      ASSERT_TRUE(node.extras.Has("brush"));
      const uint32_t brush = uint32_t(node.extras.Get("brush").GetNumberAsInt());
      EXPECT_EQ(brush, n);
      if (node.mesh < 0) {
        EXPECT_FALSE(expected.brushNames.count(brush)) << node.name << " has fragments but no mesh";
        continue;
      }
      ASSERT_TRUE(expected.brushNames.count(brush)) << node.name;
      EXPECT_EQ(node.name, expected.brushNames.at(brush));
      const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
      for (const tinygltf::Primitive& primitive : mesh.primitives) {
        ASSERT_GE(primitive.material, 0);
        const auto texcoord = primitive.attributes.find("TEXCOORD_0");
        EXPECT_EQ(texcoord != primitive.attributes.end(), uvs) << node.name;
        if (texcoord != primitive.attributes.end()) {
          EXPECT_EQ(model.accessors[size_t(texcoord->second)].count,
                    model.accessors[size_t(primitive.attributes.at("POSITION"))].count);
        }
        materialsUsed.insert(model.materials[size_t(primitive.material)].name);
        const tinygltf::Accessor& indices = model.accessors[size_t(primitive.indices)];
        ASSERT_TRUE(primitive.extras.Has("fragments"));
        const tinygltf::Value& fragments = primitive.extras.Get("fragments");
        ASSERT_EQ(fragments.ArrayLen() * 3, indices.count) << "one fragment index per triangle";
        for (size_t t = 0; t < fragments.ArrayLen(); ++t) {
          const uint32_t fragment = uint32_t(fragments.Get(int(t)).GetNumberAsInt());
          ASSERT_TRUE(expected.fragmentBrush.count(fragment));
          EXPECT_EQ(expected.fragmentBrush.at(fragment), brush) << "fragment " << fragment << " under the wrong brush";
          fragmentsSeen.insert(fragment);
        }
      }
    }
    EXPECT_EQ(fragmentsSeen.size(), expected.fragmentBrush.size()) << "every fragment is in the export";
    if (exact) {
      EXPECT_EQ(materialsUsed, materialNames);
    } else if (!materialNames.empty()) {
      for (const std::string& m : materialsUsed) EXPECT_TRUE(materialNames.count(m)) << "material " << m;
      EXPECT_FALSE(materialsUsed.empty());
    } else {
      EXPECT_FALSE(materialsUsed.empty());
    }
  }
  std::filesystem::remove_all(dir);
}

// Whether an OBJ file gives texture coordinates.
bool objHasUvs(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("vt ", 0) == 0) return true;
  }
  return false;
}

// The usemtl names of an OBJ file.
std::set<std::string> objMaterials(const std::string& path) {
  std::set<std::string> names;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string keyword, name;
    if (words >> keyword >> name && keyword == "usemtl") names.insert(name);
  }
  return names;
}

TEST(exportGltf, oneNamedNodePerBrushWithMaterialsAndFragmentsOfTheBundledMaps) {
  for (const char* name : {"hall.obj", "knights/knights.obj"}) {
    const std::string map = std::string(GBSP_SOURCE_DIR) + "/maps/" + name;
    checkExport(map, objMaterials(map), true, objHasUvs(map));
  }
}

// A Quake .map gives texel coordinates and texture names: the export keeps both.
TEST(exportGltf, keepsTheTextureCoordinatesAndTextureNamesOfAQuakeMap) {
  checkExport(std::string(GBSP_SOURCE_DIR) + "/maps/hall.map", {}, false, true);
}

TEST(exportGltf, oneNamedNodePerBrushOfARealLevel) {
  const std::string map = std::string(GBSP_QUAKE_MAPS) + "/qbspfeatures.obj";
  if (!std::filesystem::exists(map)) GTEST_SKIP() << map << " is absent";
  checkExport(map, objMaterials(map), false, objHasUvs(map));
}

// The positions of a primitive's indexed triangles, in glTF's frame.
std::vector<std::array<double, 3>> trianglePoints(const tinygltf::Model& model, const tinygltf::Primitive& primitive) {
  const tinygltf::Accessor& positions = model.accessors[primitive.attributes.at("POSITION")];
  const tinygltf::BufferView& positionView = model.bufferViews[positions.bufferView];
  const tinygltf::Accessor& indices = model.accessors[primitive.indices];
  const tinygltf::BufferView& indexView = model.bufferViews[indices.bufferView];
  const unsigned char* base = model.buffers[0].data.data();
  const size_t stride = positionView.byteStride ? positionView.byteStride : 12;
  std::vector<std::array<double, 3>> points;
  for (size_t k = 0; k < indices.count; ++k) {
    uint32_t index;
    std::memcpy(&index, base + indexView.byteOffset + indices.byteOffset + 4 * k, 4);
    float p[3];
    std::memcpy(p, base + positionView.byteOffset + positions.byteOffset + stride * index, 12);
    points.push_back({p[0], p[1], p[2]});
  }
  return points;
}

double triangleArea(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

// --gltf-leaves: after the default export's nodes (unchanged), one translucent node per
// contents other than empty and solid, named after it, whose mesh is the boundary of those
// leaves' cells and whose volume is the statistics' volume of those leaves.
void checkLeafNodes(const std::string& map, const std::string& tag) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gbsp_gltf_leaves_" + tag + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string gbsp = (dir / "map.gbsp").string();
  const std::string plainPath = (dir / "plain.gltf").string(), leavesPath = (dir / "leaves.gltf").string();
  ASSERT_EQ(run(std::string(BSPC_PATH) + " " + quote(map) + " -q -o " + quote(gbsp)).exitCode, 0) << map;
  ASSERT_EQ(run(std::string(BSPINFO_PATH) + " " + quote(gbsp) + " -q --export-gltf " + quote(plainPath)).exitCode, 0);
  ASSERT_EQ(run(std::string(BSPINFO_PATH) + " " + quote(gbsp) + " -q --gltf-leaves --export-gltf " + quote(leavesPath))
                .exitCode,
            0);
  const tinygltf::Model plain = load(plainPath), leaves = load(leavesPath);
  const Run stats = run(std::string(BSPINFO_PATH) + " " + quote(gbsp) + " --json");
  ASSERT_EQ(stats.exitCode, 0);
  std::map<std::string, std::pair<uint32_t, double>> expected;  // contents -> leaves, volume
  const nlohmann::json document = nlohmann::json::parse(stats.output);
  for (const auto& c : document["leaves_by_contents"]) {
    if (c["contents"] != "empty" && c["contents"] != "solid") {
      expected[c["contents"]] = {c["leaves"].get<uint32_t>(), c["volume"].get<double>()};
    }
  }
  ASSERT_GE(leaves.nodes.size(), plain.nodes.size());
  for (size_t n = 0; n < plain.nodes.size(); ++n) EXPECT_EQ(leaves.nodes[n].name, plain.nodes[n].name) << n;
  for (const tinygltf::Material& material : plain.materials) {
    EXPECT_EQ(material.name.rfind("leaves: ", 0), std::string::npos) << "the default export has leaves";
  }
  std::map<std::string, size_t> added;
  for (size_t n = plain.nodes.size(); n < leaves.nodes.size(); ++n) added[leaves.nodes[n].name] = n;
  ASSERT_EQ(added.size(), expected.size()) << map;
  for (const auto& [contents, figures] : expected) {
    SCOPED_TRACE(contents);
    ASSERT_EQ(added.count(contents), 1u) << "no node named " << contents;
    const tinygltf::Node& node = leaves.nodes[added[contents]];
    EXPECT_EQ(node.extras.Get("contents").Get<std::string>(), contents);
    EXPECT_EQ(uint32_t(node.extras.Get("leaves").GetNumberAsInt()), figures.first);
    EXPECT_NEAR(node.extras.Get("volume").GetNumberAsDouble(), figures.second, 1e-3 + 1e-9 * figures.second);
    ASSERT_GE(node.mesh, 0);
    const tinygltf::Primitive& primitive = leaves.meshes[node.mesh].primitives.at(0);
    const tinygltf::Material& material = leaves.materials[primitive.material];
    EXPECT_EQ(material.name, "leaves: " + contents);
    EXPECT_EQ(material.alphaMode, "BLEND");
    EXPECT_LT(material.pbrMetallicRoughness.baseColorFactor[3], 1.0);
    EXPECT_FALSE(trianglePoints(leaves, primitive).empty());
  }
}

TEST(exportGltf, theHallsWaterIsANodeBoundingThePool) {
  const std::string map = std::string(GBSP_SOURCE_DIR) + "/maps/hall.map";
  checkLeafNodes(map, "hall");
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gbsp_gltf_leaves_hall_" + std::to_string(getpid()));
  const tinygltf::Model model = load((dir / "leaves.gltf").string());
  const auto water =
      std::find_if(model.nodes.begin(), model.nodes.end(), [](const auto& n) { return n.name == "water"; });
  ASSERT_NE(water, model.nodes.end());
  // maps/hall.map's pool: x 128..240, y 64..176, z 0..32; glTF is (x, z, −y).
  const tinygltf::Primitive& primitive = model.meshes[water->mesh].primitives.at(0);
  const tinygltf::Accessor& positions = model.accessors[primitive.attributes.at("POSITION")];
  const std::vector<double> min{128, 0, -176}, max{240, 32, -64};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(positions.minValues[k], min[k], 1e-3);
    EXPECT_NEAR(positions.maxValues[k], max[k], 1e-3);
  }
  // Only the boundary of the water: the pool's six faces, no face inside it.
  const std::vector<std::array<double, 3>> points = trianglePoints(model, primitive);
  double area = 0.0;
  for (size_t k = 0; k + 2 < points.size(); k += 3) area += triangleArea(points[k], points[k + 1], points[k + 2]);
  EXPECT_NEAR(area, 2 * 112.0 * 112 + 4 * 112.0 * 32, 1e-2);
}

TEST(exportGltf, theLiquidsOfASharedLevelAreNodesOfTheirContents) {
  const std::string map = std::string(GBSP_QUAKE_MAPS) + "/q2_liquids.map";
  if (!std::filesystem::exists(map)) GTEST_SKIP() << map << " is absent";
  checkLeafNodes(map, "liquids");
}

}  // namespace
