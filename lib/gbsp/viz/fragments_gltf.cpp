// The glTF export of a tree (gbsp/viz/viz.h), built in steps: the fragments grouped by brush
// and material, the materials, each brush's mesh (one primitive per material), the leak path,
// the leaves of each contents, then the document and its container (text glTF or GLB).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "gbsp/model/contents.h"
#include "gbsp/model/map.h"
#include "gbsp/portals/cells.h"
#include "gbsp/viz/viz.h"
#include "gbsp/viz/viz_common.h"

namespace gbsp {

using namespace viz_detail;

namespace {

using nlohmann::ordered_json;

std::string base64(const std::vector<uint8_t>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t a = bytes[i];
    const uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const uint32_t triple = a << 16 | b << 8 | c;
    out += kAlphabet[triple >> 18 & 63];
    out += kAlphabet[triple >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[triple >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

void appendFloat(std::vector<uint8_t>& out, float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(bits >> (8 * i)));
}

void appendU32(std::vector<uint8_t>& out, uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(value >> (8 * i)));
}

// The document as it grows: the five attribute streams (positions, normals, colours, texture
// coordinates, indices: one buffer view each) and the JSON arrays.
struct GltfDocument {
  std::vector<uint8_t> positions, normals, colors, uvs, indices;
  ordered_json accessors = ordered_json::array(), meshes = ordered_json::array(), nodes = ordered_json::array();
  ordered_json sceneNodes = ordered_json::array(), materials = ordered_json::array();
};

// One node per brush, in brush order and named after it, with its own mesh (none when the
// brush has no fragments); the mesh has one primitive per material its fragments use (a glTF
// primitive has one material). Every fragment is fan-triangulated (fragments are convex) with
// its own vertices, so each carries its node's colour and its flat normal; a primitive's
// extras.fragments gives each triangle's fragment. The attributes of all primitives share five
// buffer views, one per attribute.
struct Primitive {
  uint32_t material = kNoMaterial;
  bool uvs = true;  // every source polygon of the primitive has texture coordinates
  std::vector<uint32_t> fragments;
};

struct BrushPrimitives {
  std::vector<std::vector<Primitive>> byBrush;
  std::vector<bool> materialUsed;  // per material, and one more: no material
};

BrushPrimitives groupByBrush(const Tree& tree) {
  BrushPrimitives grouped;
  std::vector<std::vector<Primitive>>& byBrush = grouped.byBrush;
  std::vector<bool>& materialUsed = grouped.materialUsed;
  byBrush.resize(tree.brushes.size());
  materialUsed.assign(tree.materials.size() + 1, false);
  for (uint32_t f = 0; f < tree.fragments.size(); ++f) {
    const Fragment& fragment = tree.fragments[f];
    if (fragment.vertexCount < 3) continue;
    const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    if (source.brush >= byBrush.size()) continue;
    const uint32_t material = source.material < tree.materials.size() ? source.material : kNoMaterial;
    std::vector<Primitive>& primitives = byBrush[source.brush];
    auto it =
        std::find_if(primitives.begin(), primitives.end(), [&](const Primitive& p) { return p.material == material; });
    if (it == primitives.end()) it = primitives.insert(primitives.end(), Primitive{material, true, {}});
    it->fragments.push_back(f);
    it->uvs = it->uvs && (source.attributes & kHasUv) != 0;
    materialUsed[material == kNoMaterial ? tree.materials.size() : material] = true;
  }
  return grouped;
}

// glTF material indices: the map's materials in their order, then "no material", each only
// when some fragment uses it.
std::vector<uint32_t> addMaterials(const Tree& tree, const std::vector<bool>& materialUsed, GltfDocument& doc) {
  ordered_json& materials = doc.materials;
  std::vector<uint32_t> gltfMaterial(materialUsed.size(), 0);
  for (size_t m = 0; m < materialUsed.size(); ++m) {
    if (!materialUsed[m]) continue;
    gltfMaterial[m] = uint32_t(materials.size());
    materials.push_back(
        {{"name", m < tree.materials.size() ? tree.materials[m] : std::string("no material")},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
         {"doubleSided", true}});
  }

  return gltfMaterial;
}

// One primitive of a brush's mesh: its fragments' vertices appended to the streams.
ordered_json brushPrimitive(const Tree& tree, const Primitive& primitive, const std::vector<uint32_t>& gltfMaterial,
                            GltfDocument& doc) {
  std::vector<uint8_t>& positions = doc.positions;
  std::vector<uint8_t>& normals = doc.normals;
  std::vector<uint8_t>& colors = doc.colors;
  std::vector<uint8_t>& uvs = doc.uvs;
  std::vector<uint8_t>& indices = doc.indices;
  ordered_json& accessors = doc.accessors;
  float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
  float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                   std::numeric_limits<float>::lowest()};
  const size_t positionOffset = positions.size(), normalOffset = normals.size(), colorOffset = colors.size();
  const size_t uvOffset = uvs.size(), indexOffset = indices.size();
  uint32_t vertexCount = 0, indexCount = 0;
  ordered_json triangleFragments = ordered_json::array();
  for (uint32_t f : primitive.fragments) {
    const Fragment& fragment = tree.fragments[f];
    const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    const Vec3 n = tree.planes[source.plane].normal;
    const float normal[3] = {float(n.x), float(n.z), float(-n.y)};
    const double nl =
        std::sqrt(double(normal[0]) * normal[0] + double(normal[1]) * normal[1] + double(normal[2]) * normal[2]);
    // The golden angle walks the hue circle without repeating, so neighbouring node
    // indices get clearly different colours.
    const Rgb color = hueColor(double(fragment.node) * 137.50776405, 0.9);
    for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
      const Vertex vertex = tree.vertex(fragment.firstVertex + v);
      const Vec3& p = vertex.position;
      const float q[3] = {float(p.x), float(p.z), float(-p.y)};
      for (int k = 0; k < 3; ++k) {
        appendFloat(positions, q[k]);
        minP[k] = std::min(minP[k], q[k]);
        maxP[k] = std::max(maxP[k], q[k]);
        appendFloat(normals, nl > 0 ? float(normal[k] / nl) : (k == 1 ? 1.0f : 0.0f));
      }
      appendFloat(colors, float(color.r));
      appendFloat(colors, float(color.g));
      appendFloat(colors, float(color.b));
      if (primitive.uvs) {
        appendFloat(uvs, float(vertex.uv.u));
        appendFloat(uvs, float(vertex.uv.v));
      }
    }
    for (uint32_t v = 1; v + 1 < fragment.vertexCount; ++v) {
      appendU32(indices, vertexCount);
      appendU32(indices, vertexCount + v);
      appendU32(indices, vertexCount + v + 1);
      indexCount += 3;
      triangleFragments.push_back(f);
    }
    vertexCount += fragment.vertexCount;
  }
  const auto accessor = [&](uint32_t view, size_t offset, uint32_t componentType, uint32_t count, const char* type) {
    accessors.push_back({{"bufferView", view},
                         {"byteOffset", offset},
                         {"componentType", componentType},
                         {"count", count},
                         {"type", type}});
    return accessors.size() - 1;
  };
  ordered_json attributes;
  attributes["POSITION"] = accessor(0, positionOffset, 5126, vertexCount, "VEC3");
  accessors.back()["min"] = {minP[0], minP[1], minP[2]};
  accessors.back()["max"] = {maxP[0], maxP[1], maxP[2]};
  attributes["NORMAL"] = accessor(1, normalOffset, 5126, vertexCount, "VEC3");
  attributes["COLOR_0"] = accessor(2, colorOffset, 5126, vertexCount, "VEC3");
  if (primitive.uvs) attributes["TEXCOORD_0"] = accessor(3, uvOffset, 5126, vertexCount, "VEC2");
  const size_t indexAccessor = accessor(4, indexOffset, 5125, indexCount, "SCALAR");
  const size_t materialSlot = primitive.material == kNoMaterial ? tree.materials.size() : primitive.material;
  return {{"attributes", attributes},
          {"indices", indexAccessor},
          {"material", gltfMaterial[materialSlot]},
          {"mode", 4},
          {"extras", {{"fragments", triangleFragments}}}};
}

void addBrushes(const Tree& tree, const BrushPrimitives& grouped, const std::vector<uint32_t>& gltfMaterial,
                GltfDocument& doc) {
  const std::vector<std::vector<Primitive>>& byBrush = grouped.byBrush;
  for (uint32_t b = 0; b < byBrush.size(); ++b) {
    // Node b is brush b; a brush without fragments (clip, trigger, ...) has a node without a mesh.
    doc.sceneNodes.push_back(doc.nodes.size());
    if (byBrush[b].empty()) {
      doc.nodes.push_back({{"name", tree.brushes[b].name}, {"extras", {{"brush", b}}}});
      continue;
    }
    ordered_json primitives = ordered_json::array();
    for (const Primitive& primitive : byBrush[b])
      primitives.push_back(brushPrimitive(tree, primitive, gltfMaterial, doc));
    doc.meshes.push_back({{"name", tree.brushes[b].name}, {"primitives", primitives}});
    doc.nodes.push_back({{"name", tree.brushes[b].name}, {"mesh", doc.meshes.size() - 1}, {"extras", {{"brush", b}}}});
  }
}

// The leak: a line strip through the pointfile's points, in a material of its own.
void addLeakPath(std::span<const Vec3> leakPath, GltfDocument& doc) {
  std::vector<uint8_t>& positions = doc.positions;
  ordered_json& accessors = doc.accessors;
  ordered_json& meshes = doc.meshes;
  ordered_json& nodes = doc.nodes;
  ordered_json& sceneNodes = doc.sceneNodes;
  ordered_json& materials = doc.materials;
  // The leak: a line strip through the pointfile's points, in a material of its own.
  float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
  float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                   std::numeric_limits<float>::lowest()};
  const size_t offset = positions.size();
  for (const Vec3& p : leakPath) {
    const float q[3] = {float(p.x), float(p.z), float(-p.y)};
    for (int k = 0; k < 3; ++k) {
      appendFloat(positions, q[k]);
      minP[k] = std::min(minP[k], q[k]);
      maxP[k] = std::max(maxP[k], q[k]);
    }
  }
  accessors.push_back({{"bufferView", 0},
                       {"byteOffset", offset},
                       {"componentType", 5126},
                       {"count", leakPath.size()},
                       {"type", "VEC3"},
                       {"min", {minP[0], minP[1], minP[2]}},
                       {"max", {maxP[0], maxP[1], maxP[2]}}});
  materials.push_back({{"name", "leak path"},
                       {"pbrMetallicRoughness",
                        {{"baseColorFactor", {1.0, 0.0, 0.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
                       {"emissiveFactor", {1.0, 0.0, 0.0}}});
  ordered_json primitive = {
      {"attributes", {{"POSITION", accessors.size() - 1}}}, {"material", materials.size() - 1}, {"mode", 3}};
  meshes.push_back({{"name", "leak_path"}, {"primitives", ordered_json::array({primitive})}});
  sceneNodes.push_back(nodes.size());
  nodes.push_back(
      {{"name", "leak_path"},
       {"mesh", meshes.size() - 1},
       {"extras",
        {{"points", leakPath.size()}, {"from", {leakPath.front().x, leakPath.front().y, leakPath.front().z}}}}});
}

// The leaves of one contents: where their cells meet other contents, a translucent mesh.
void addContentsLeaves(const Tree& tree, const LeafCells& cells, uint32_t contents, GltfDocument& doc) {
  std::vector<uint8_t>& positions = doc.positions;
  std::vector<uint8_t>& normals = doc.normals;
  std::vector<uint8_t>& indices = doc.indices;
  ordered_json& accessors = doc.accessors;
  ordered_json& meshes = doc.meshes;
  ordered_json& nodes = doc.nodes;
  ordered_json& sceneNodes = doc.sceneNodes;
  ordered_json& materials = doc.materials;
  uint32_t leaves = 0, vertexCount = 0, indexCount = 0;
  double volume = 0.0;
  float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
  float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                   std::numeric_limits<float>::lowest()};
  const size_t positionOffset = positions.size(), normalOffset = normals.size(), indexOffset = indices.size();
  for (uint32_t leaf = 0; leaf < tree.leaves.size() && leaf < cells.cells.size(); ++leaf) {
    if (tree.leaves[leaf].contents != contents) continue;
    ++leaves;
    volume += cellVolume(cells.cells[leaf]);
    for (const CellFace& face : cells.cells[leaf].faces) {
      const bool inner = face.neighbour < tree.leaves.size() && tree.leaves[face.neighbour].contents == contents;
      if (inner) continue;
      const float normal[3] = {float(face.outward.x), float(face.outward.z), float(-face.outward.y)};
      for (const Vec3& p : face.polygon) {
        const float q[3] = {float(p.x), float(p.z), float(-p.y)};
        for (int k = 0; k < 3; ++k) {
          appendFloat(positions, q[k]);
          appendFloat(normals, normal[k]);
          minP[k] = std::min(minP[k], q[k]);
          maxP[k] = std::max(maxP[k], q[k]);
        }
      }
      const uint32_t corners = uint32_t(face.polygon.size());
      for (uint32_t v = 1; v + 1 < corners; ++v) {
        appendU32(indices, vertexCount);
        appendU32(indices, vertexCount + v);
        appendU32(indices, vertexCount + v + 1);
        indexCount += 3;
      }
      vertexCount += corners;
    }
  }
  if (leaves == 0) return;
  const std::string name(contentsName(contents));
  ordered_json extras = {{"contents", name}, {"leaves", leaves}, {"volume", volume}};
  sceneNodes.push_back(nodes.size());
  if (indexCount == 0) {
    nodes.push_back({{"name", name}, {"extras", extras}});
    return;
  }
  accessors.push_back({{"bufferView", 0},
                       {"byteOffset", positionOffset},
                       {"componentType", 5126},
                       {"count", vertexCount},
                       {"type", "VEC3"},
                       {"min", {minP[0], minP[1], minP[2]}},
                       {"max", {maxP[0], maxP[1], maxP[2]}}});
  const size_t positionAccessor = accessors.size() - 1;
  accessors.push_back({{"bufferView", 1},
                       {"byteOffset", normalOffset},
                       {"componentType", 5126},
                       {"count", vertexCount},
                       {"type", "VEC3"}});
  const size_t normalAccessor = accessors.size() - 1;
  accessors.push_back({{"bufferView", 4},
                       {"byteOffset", indexOffset},
                       {"componentType", 5125},
                       {"count", indexCount},
                       {"type", "SCALAR"}});
  const size_t indexAccessor = accessors.size() - 1;
  const Rgb colour = contentsColor(contents);
  materials.push_back(
      {{"name", "leaves: " + name},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {colour.r, colour.g, colour.b, 0.35}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
       {"alphaMode", "BLEND"},
       {"doubleSided", true}});
  ordered_json primitive = {{"attributes", {{"POSITION", positionAccessor}, {"NORMAL", normalAccessor}}},
                            {"indices", indexAccessor},
                            {"material", materials.size() - 1},
                            {"mode", 4}};
  meshes.push_back({{"name", name}, {"primitives", ordered_json::array({primitive})}});
  nodes.push_back({{"name", name}, {"mesh", meshes.size() - 1}, {"extras", extras}});
}

// The document's JSON; `buffer` receives the bytes of its buffer.
ordered_json gltfJson(GltfDocument& doc, GltfContainer container, const std::string& generator,
                      std::vector<uint8_t>& buffer) {
  std::vector<uint8_t>& positions = doc.positions;
  std::vector<uint8_t>& normals = doc.normals;
  std::vector<uint8_t>& colors = doc.colors;
  std::vector<uint8_t>& uvs = doc.uvs;
  std::vector<uint8_t>& indices = doc.indices;
  ordered_json& accessors = doc.accessors;
  ordered_json& meshes = doc.meshes;
  ordered_json& nodes = doc.nodes;
  ordered_json& sceneNodes = doc.sceneNodes;
  ordered_json& materials = doc.materials;
  ordered_json gltf;
  gltf["asset"] = {{"version", "2.0"}, {"generator", generator}};
  gltf["scene"] = 0;
  if (meshes.empty()) {
    gltf["scenes"] = ordered_json::array({ordered_json::object({{"name", "empty BSP"}})});
  } else {
    gltf["scenes"] = ordered_json::array({{{"name", "BSP fragments by brush"}, {"nodes", sceneNodes}}});
    gltf["nodes"] = nodes;
    gltf["materials"] = materials;
    gltf["meshes"] = meshes;
    const std::vector<uint8_t>* parts[5] = {&positions, &normals, &colors, &uvs, &indices};
    ordered_json bufferViews = ordered_json::array();
    // Views without bytes (no texture coordinates anywhere) are left out; the accessors name
    // views by their index in `parts`, renumbered here.
    std::vector<int> viewIndex(5, -1);
    for (int i = 0; i < 5; ++i) {
      if (parts[i]->empty()) continue;
      viewIndex[i] = int(bufferViews.size());
      ordered_json view = {{"buffer", 0}, {"byteOffset", buffer.size()}, {"byteLength", parts[i]->size()}};
      // Vertex attributes: the stride of one element (several accessors share the view).
      if (i < 4) view["byteStride"] = i == 3 ? 8 : 12;
      view["target"] = i < 4 ? 34962 : 34963;
      bufferViews.push_back(std::move(view));
      buffer.insert(buffer.end(), parts[i]->begin(), parts[i]->end());
    }
    for (ordered_json& a : accessors) a["bufferView"] = viewIndex[a["bufferView"].get<int>()];
    gltf["bufferViews"] = bufferViews;
    gltf["accessors"] = accessors;
    ordered_json bufferJson = {{"byteLength", buffer.size()}};
    if (container == GltfContainer::Text) bufferJson["uri"] = "data:application/octet-stream;base64," + base64(buffer);
    gltf["buffers"] = ordered_json::array({bufferJson});
  }
  return gltf;
}

// The JSON as text glTF, or as GLB with the buffer as its BIN chunk.
std::vector<uint8_t> containerBytes(const ordered_json& gltf, GltfContainer container, std::vector<uint8_t> buffer) {
  std::string json = gltf.dump(container == GltfContainer::Text ? 1 : -1);
  if (container == GltfContainer::Text) {
    json += "\n";
    return std::vector<uint8_t>(json.begin(), json.end());
  }
  // GLB: 12-byte header, a JSON chunk padded with spaces, a BIN chunk padded with zeros.
  while (json.size() % 4) json += ' ';
  while (buffer.size() % 4) buffer.push_back(0);
  const bool hasBin = !buffer.empty();
  const uint32_t total = uint32_t(12 + 8 + json.size() + (hasBin ? 8 + buffer.size() : 0));
  std::vector<uint8_t> glb;
  glb.reserve(total);
  appendU32(glb, 0x46546C67u);  // "glTF"
  appendU32(glb, 2);
  appendU32(glb, total);
  appendU32(glb, uint32_t(json.size()));
  appendU32(glb, 0x4E4F534Au);  // "JSON"
  glb.insert(glb.end(), json.begin(), json.end());
  if (hasBin) {
    appendU32(glb, uint32_t(buffer.size()));
    appendU32(glb, 0x004E4942u);  // "BIN\0"
    glb.insert(glb.end(), buffer.begin(), buffer.end());
  }
  return glb;
}

}  // namespace

std::vector<uint8_t> fragmentsGltf(const Tree& tree, GltfContainer container, const std::string& generator,
                                   std::span<const Vec3> leakPath, bool leavesByContents) {
  GltfDocument doc;
  const BrushPrimitives grouped = groupByBrush(tree);
  const std::vector<uint32_t> gltfMaterial = addMaterials(tree, grouped.materialUsed, doc);
  addBrushes(tree, grouped, gltfMaterial, doc);
  if (leakPath.size() >= 2) addLeakPath(leakPath, doc);
  if (leavesByContents && !tree.empty()) {
    // The leaves of each contents but empty and solid: where their cells meet other contents.
    const LeafCells cells = leafCells(tree);
    for (uint32_t contents = 0; contents < kContentsCount; ++contents) {
      if (contents == uint32_t(Contents::Empty) || contents == uint32_t(Contents::Solid)) continue;
      addContentsLeaves(tree, cells, contents, doc);
    }
  }
  std::vector<uint8_t> buffer;
  const ordered_json gltf = gltfJson(doc, container, generator, buffer);
  return containerBytes(gltf, container, std::move(buffer));
}

}  // namespace gbsp
