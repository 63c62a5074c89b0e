// gltf_mapgen: writes the glTF test maps and the bad-glTF corpus from OBJ brushes.
//
//   gltf_mapgen map IN.obj OUTDIR STEM [--external-bin | --round | --exporter [--entities E.json]]
//     STEM.tri.obj        the brushes' faces as triangles, one OBJ object per brush
//     STEM.gltf           the same triangles as glTF (buffer as a data: URI, or STEM.bin)
//     STEM.glb            the same as binary glTF
//     STEM.draco.glb      the same with KHR_draco_mesh_compression, positions not quantized
//                         (Draco's lossless mode: the decoded map is bit-identical)
//     STEM.draco-lossy.glb  Draco with Draco's usual 11-bit position quantization over the
//                         bounding box (lossy: shows what quantization does, docs/gltf.md)
//   gltf_mapgen bad OUTDIR
//     the bad-input cases of tests/bad/gltf/ (each breaks one rule, see tests/bad/cases.tsv)
//
// Triangulation: face p0..pn-1 becomes (p_i, p_i+1, p0) for i = 1..n-2, which is exactly
// what a glTF TRIANGLE_FAN over p0..pn-1 produces. The glTF side varies what the reader must
// handle while keeping the world-space triangles bit-identical to STEM.tri.obj: brush k is
// indexed or not (k even/odd), with 8-, 16- or 32-bit indices, written as TRIANGLES or as
// one TRIANGLE_FAN per face, placed by a translation, by a mirroring scale (the triangles
// stored with reversed winding) or by a matrix under a translated parent node. All
// coordinates must be exact in binary32; the program refuses maps where they are not, unless
// --round puts every position on a 1/64 grid and every texture coordinate on a 1/1024 one
// first (then STEM.tri.obj holds the rounded values, and the glTF files the same): the shared
// Quake levels, whose coordinates are not all exact in binary32, as an exporter would write them.
//
// --exporter writes what a modelling tool's exporter writes instead: every brush a node
// translated to its centre (the mean of its face corners, a binary32 value, as exporters store transforms),
// its positions and texture coordinates binary32 values relative to it (rounded, not checked);
// the world positions the reader computes (translation + local, in doubles) are then no
// binary32 values and carry the rounding of the local ones. Writes STEM.glb, STEM.draco.glb
// (lossless) and STEM.shuffled.glb (each primitive's triangles in a scrambled order and each
// triangle's corners rotated, as an encoder may reorder them; the same triangles), no OBJ.
// --entities E.json adds the point entities of a shared level's NAME.entities.json as
// mesh-less nodes at their origins, their key/values in the node extras.
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "gbsp/formats/obj/obj_reader.h"
#include "gbsp/io/file_io.h"

namespace {

using Json = nlohmann::ordered_json;
using gbsp::Vec3;
using gbsp::Vertex;

struct Triangle {
  std::array<Vertex, 3> v;
  uint32_t material;
};

std::vector<std::array<size_t, 3>> fanTriangles(size_t n) {
  std::vector<std::array<size_t, 3>> out;
  for (size_t i = 1; i + 1 < n; ++i) out.push_back({i, i + 1, 0});
  return out;
}

float exactFloat(double value, const char* what) {
  const float f = static_cast<float>(value);
  if (static_cast<double>(f) != value) throw std::runtime_error(std::string(what) + " is not exact in binary32");
  return f;
}

// Binary buffer under construction: each view 4-byte aligned.
struct BufferBuilder {
  std::vector<uint8_t> bytes;
  Json views = Json::array();
  size_t addView(const void* data, size_t size, int target) {
    while (bytes.size() % 4) bytes.push_back(0);
    Json view = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", size}};
    if (target) view["target"] = target;
    const auto* p = static_cast<const uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + size);
    views.push_back(view);
    return views.size() - 1;
  }
};

std::string base64(const std::vector<uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    const uint32_t a = data[i], b = i + 1 < data.size() ? data[i + 1] : 0, c = i + 2 < data.size() ? data[i + 2] : 0;
    const uint32_t triple = (a << 16) | (b << 8) | c;
    out += table[(triple >> 18) & 63];
    out += table[(triple >> 12) & 63];
    out += i + 1 < data.size() ? table[(triple >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[triple & 63] : '=';
  }
  return out;
}

void appendLe32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

std::vector<uint8_t> glb(const Json& document, const std::vector<uint8_t>& bin) {
  std::string json = document.dump();
  while (json.size() % 4) json += ' ';
  std::vector<uint8_t> padded = bin;
  while (padded.size() % 4) padded.push_back(0);
  std::vector<uint8_t> out;
  appendLe32(out, 0x46546C67u);
  appendLe32(out, 2);
  appendLe32(out, static_cast<uint32_t>(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + padded.size())));
  appendLe32(out, static_cast<uint32_t>(json.size()));
  appendLe32(out, 0x4E4F534Au);
  out.insert(out.end(), json.begin(), json.end());
  if (!bin.empty()) {
    appendLe32(out, static_cast<uint32_t>(padded.size()));
    appendLe32(out, 0x004E4942u);
    out.insert(out.end(), padded.begin(), padded.end());
  }
  return out;
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) { gbsp::writeFileAtomically(path, bytes); }
void writeText(const std::string& path, const std::string& text) { gbsp::writeFileAtomically(path, text); }

enum class Placement { Translate, Mirror, ParentAndMatrix };

// How brush k is written (see the file comment).
struct BrushStyle {
  bool indexed;
  int indexType;  // 5121, 5123, 5125
  bool fan;
  Placement placement;
};

BrushStyle styleFor(size_t k, size_t vertexCount) {
  BrushStyle style;
  style.indexed = k % 2 == 0;
  static const int kTypes[3] = {5121, 5123, 5125};
  style.indexType = kTypes[(k / 2) % 3];
  if (style.indexType == 5121 && vertexCount > 255) style.indexType = 5123;
  style.placement = static_cast<Placement>(k % 3);
  style.fan = k % 4 == 3 && style.placement != Placement::Mirror;
  return style;
}

// One primitive's vertex stream, in local coordinates.
struct LocalPrimitive {
  uint32_t material;
  int mode;                      // 4 or 6
  std::vector<Vertex> vertices;  // per corner (non-indexed) or unique (indexed)
  std::vector<uint32_t> indices;
  std::vector<std::array<uint32_t, 3>> triangles;  // over `vertices`, as the reader will expand them
};

struct GeneratedMap {
  Json document;
  BufferBuilder buffer;
  std::string triObj;
};

// What --exporter adds to a map's writing (see the file comment).
struct ExporterStyle {
  bool enabled = false;
  bool shuffled = false;  // scramble each primitive's triangles and rotate their corners
  Json entityNodes;       // mesh-less nodes of point entities (an array, or null)
};

// Through a volatile: GCC 12's SLP vectorizer at -O3 drops a double → float → double round
// trip of neighbouring values.
double toFloat(double value) {
  volatile float narrowed = static_cast<float>(value);
  return static_cast<double>(narrowed);
}

class MapWriter {
 public:
  MapWriter(const gbsp::Map& map, bool draco, int lossyBits, ExporterStyle exporter = {})
      : map_(map), draco_(draco), lossyBits_(lossyBits), exporter_(std::move(exporter)) {}

  GeneratedMap build() {
    GeneratedMap out;
    Json nodes = Json::array(), meshes = Json::array(), accessors = Json::array(), rootNodes = Json::array();
    std::string obj = "# The triangles of the glTF versions of this map (tests/gltf/gltf_mapgen.cpp).\n";
    size_t objVertex = 1;
    for (size_t k = 0; k < map_.brushes.size(); ++k) {
      const gbsp::Brush& brush = map_.brushes[k];
      Vec3 minimum{1e300, 1e300, 1e300};
      size_t corners = 0;
      for (const gbsp::Face& face : brush.faces) {
        for (const Vertex& v : face.vertices) {
          minimum = Vec3{std::min(minimum.x, v.position.x), std::min(minimum.y, v.position.y),
                         std::min(minimum.z, v.position.z)};
          ++corners;
        }
      }
      Vec3 sum{0, 0, 0};
      for (const gbsp::Face& face : brush.faces) {
        for (const Vertex& v : face.vertices) sum = sum + v.position;
      }
      // An exporter places the node at the brush's centre (the mean of its corners, as
      // binary32); the generated maps at the integer corner below it, so that every local
      // position stays exact.
      const Vec3 centre = sum * (1.0 / double(std::max<size_t>(1, corners)));
      const Vec3 t = exporter_.enabled ? Vec3{toFloat(centre.x), toFloat(centre.y), toFloat(centre.z)}
                                       : Vec3{std::floor(minimum.x), std::floor(minimum.y), std::floor(minimum.z)};
      BrushStyle style = styleFor(k, corners);
      if (exporter_.enabled) style.placement = Placement::Translate, style.fan = false;
      const bool mirror = style.placement == Placement::Mirror;
      auto toLocal = [&](const Vertex& w) {
        Vertex l = w;
        l.position = w.position - t;
        if (mirror) {
          l.position.x = -l.position.x;
          l.normal.x = -l.normal.x;
        }
        if (exporter_.enabled) {
          l.position = Vec3{toFloat(l.position.x), toFloat(l.position.y), toFloat(l.position.z)};
          l.normal = Vec3{toFloat(l.normal.x), toFloat(l.normal.y), toFloat(l.normal.z)};
          l.uv.u = toFloat(l.uv.u), l.uv.v = toFloat(l.uv.v);
        }
        return l;
      };

      // World triangles for the OBJ, local primitives for glTF.
      obj += "o " + brush.name + "\n";
      std::vector<LocalPrimitive> primitives;
      uint32_t currentMaterial = 0xFFFFFFFEu;
      for (const gbsp::Face& face : brush.faces) {
        const auto fan = fanTriangles(face.vertices.size());
        if (face.material != currentMaterial) {
          currentMaterial = face.material;
          obj += "usemtl " +
                 (face.material < map_.materials.size() ? map_.materials[face.material] : std::string("none")) + "\n";
        }
        for (const auto& tri : fan) {
          std::string line = "f";
          for (size_t c : tri) {
            const Vertex& v = face.vertices[c];
            obj += "v " + number(v.position.x) + " " + number(v.position.y) + " " + number(v.position.z) + "\n";
            line += " " + std::to_string(objVertex++);
          }
          obj += line + "\n";
        }
        const bool fanPrimitive = style.fan && !draco_;
        if (primitives.empty() || primitives.back().material != face.material || fanPrimitive ||
            primitives.back().mode == 6) {
          primitives.push_back(LocalPrimitive{face.material, fanPrimitive ? 6 : 4, {}, {}, {}});
        }
        LocalPrimitive& primitive = primitives.back();
        if (fanPrimitive) {
          for (const Vertex& v : face.vertices) primitive.vertices.push_back(toLocal(v));
          for (const auto& tri : fan) {
            primitive.triangles.push_back(
                {static_cast<uint32_t>(tri[0]), static_cast<uint32_t>(tri[1]), static_cast<uint32_t>(tri[2])});
          }
        } else {
          for (const auto& tri : fan) {
            // A mirroring transform reverses the winding; the reader reverses it back.
            const std::array<size_t, 3> stored = mirror ? std::array<size_t, 3>{tri[0], tri[2], tri[1]} : tri;
            std::array<uint32_t, 3> t3{};
            for (int c = 0; c < 3; ++c) {
              primitive.vertices.push_back(toLocal(face.vertices[stored[c]]));
              t3[c] = static_cast<uint32_t>(primitive.vertices.size() - 1);
            }
            primitive.triangles.push_back(t3);
          }
        }
      }
      if (exporter_.shuffled) {
        for (LocalPrimitive& primitive : primitives) shuffle(primitive, k);
      }
      if (style.indexed || draco_) {
        for (LocalPrimitive& primitive : primitives) weld(primitive);
      }

      Json primitivesJson = Json::array();
      for (LocalPrimitive& primitive : primitives) {
        primitivesJson.push_back(draco_ ? dracoPrimitive(primitive, out.buffer, accessors)
                                        : plainPrimitive(primitive, style, out.buffer, accessors));
      }
      meshes.push_back(Json{{"name", brush.name}, {"primitives", primitivesJson}});
      Json node = {{"name", brush.name}, {"mesh", meshes.size() - 1}};
      if (style.placement == Placement::Translate) {
        node["translation"] = {t.x, t.y, t.z};
        rootNodes.push_back(nodes.size());
        nodes.push_back(node);
      } else if (style.placement == Placement::Mirror) {
        node["translation"] = {t.x, t.y, t.z};
        node["scale"] = {-1.0, 1.0, 1.0};
        rootNodes.push_back(nodes.size());
        nodes.push_back(node);
      } else {
        // Parent translated by 1 in x, the child's matrix by the rest.
        node["matrix"] = {1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, t.x - 1.0, t.y, t.z, 1.0};
        const size_t child = nodes.size() + 1;
        rootNodes.push_back(nodes.size());
        nodes.push_back(Json{{"name", "group_" + brush.name}, {"translation", {1.0, 0.0, 0.0}}, {"children", {child}}});
        nodes.push_back(node);
      }
    }
    if (exporter_.entityNodes.is_array()) {
      for (const Json& node : exporter_.entityNodes) {
        rootNodes.push_back(nodes.size());
        nodes.push_back(node);
      }
    }
    Json materials = Json::array();
    for (const std::string& name : map_.materials) materials.push_back(Json{{"name", name}});

    Json& document = out.document;
    document["asset"] = {{"version", "2.0"}, {"generator", "gbsp gltf_mapgen"}};
    if (draco_) {
      document["extensionsUsed"] = {"KHR_draco_mesh_compression"};
      document["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    }
    document["scene"] = 0;
    document["scenes"] = {Json{{"name", "map"}, {"nodes", rootNodes}}};
    document["nodes"] = nodes;
    document["meshes"] = meshes;
    if (!materials.empty()) document["materials"] = materials;
    document["accessors"] = accessors;
    document["bufferViews"] = out.buffer.views;
    out.triObj = obj;
    return out;
  }

 private:
  static std::string number(double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.9g", v);
    return buffer;
  }

  // The primitive's triangles in a scrambled order (a fixed permutation from the brush
  // number), each with its corners rotated by one or two places (the same winding).
  static void shuffle(LocalPrimitive& primitive, size_t brush) {
    if (primitive.mode != 4) return;
    std::vector<std::array<uint32_t, 3>> triangles = primitive.triangles;
    uint64_t state = 0x9E3779B97F4A7C15ull * (brush + 1);
    for (size_t i = triangles.size(); i > 1; --i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      std::swap(triangles[i - 1], triangles[(state >> 33) % i]);
    }
    std::vector<Vertex> vertices;
    for (size_t f = 0; f < triangles.size(); ++f) {
      const size_t turn = 1 + f % 2;
      std::array<uint32_t, 3> rotated{};
      for (size_t c = 0; c < 3; ++c) {
        vertices.push_back(primitive.vertices[triangles[f][(c + turn) % 3]]);
        rotated[c] = static_cast<uint32_t>(vertices.size() - 1);
      }
      triangles[f] = rotated;
    }
    primitive.vertices = std::move(vertices);
    primitive.triangles = std::move(triangles);
  }

  static void weld(LocalPrimitive& primitive) {
    std::vector<Vertex> unique;
    std::map<std::array<double, 8>, uint32_t> index;
    std::vector<uint32_t> remap;
    for (const Vertex& v : primitive.vertices) {
      const std::array<double, 8> key{v.position.x, v.position.y, v.position.z, v.normal.x,
                                      v.normal.y,   v.normal.z,   v.uv.u,       v.uv.v};
      auto [it, inserted] = index.try_emplace(key, static_cast<uint32_t>(unique.size()));
      if (inserted) unique.push_back(v);
      remap.push_back(it->second);
    }
    for (auto& t : primitive.triangles) {
      for (uint32_t& i : t) i = remap[i];
    }
    if (primitive.mode == 4) {
      primitive.indices.clear();
      for (const auto& t : primitive.triangles) primitive.indices.insert(primitive.indices.end(), t.begin(), t.end());
    } else {
      // A fan is indexed in fan order: its vertices as listed.
      primitive.indices = remap;
    }
    primitive.vertices = std::move(unique);
  }

  bool hasNormals() const {
    for (const auto& b : map_.brushes)
      for (const auto& f : b.faces)
        if (f.attributes & gbsp::kHasNormal) return true;
    return false;
  }
  bool hasUvs() const {
    for (const auto& b : map_.brushes)
      for (const auto& f : b.faces)
        if (f.attributes & gbsp::kHasUv) return true;
    return false;
  }

  Json positionAccessor(const std::vector<Vertex>& vertices, Json view) {
    std::array<float, 3> lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
    for (const Vertex& v : vertices) {
      const float p[3] = {exactFloat(v.position.x, "x"), exactFloat(v.position.y, "y"), exactFloat(v.position.z, "z")};
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
    }
    Json accessor = {{"componentType", 5126},
                     {"count", vertices.size()},
                     {"type", "VEC3"},
                     {"min", {lo[0], lo[1], lo[2]}},
                     {"max", {hi[0], hi[1], hi[2]}}};
    if (view.is_null()) return accessor;
    Json withView = {{"bufferView", view}};
    for (auto it = accessor.begin(); it != accessor.end(); ++it) withView[it.key()] = it.value();
    return withView;
  }

  Json plainPrimitive(const LocalPrimitive& primitive, const BrushStyle& style, BufferBuilder& buffer,
                      Json& accessors) {
    Json attributes;
    std::vector<float> data;
    for (const Vertex& v : primitive.vertices) {
      data.push_back(exactFloat(v.position.x, "x"));
      data.push_back(exactFloat(v.position.y, "y"));
      data.push_back(exactFloat(v.position.z, "z"));
    }
    accessors.push_back(positionAccessor(primitive.vertices, buffer.addView(data.data(), data.size() * 4, 34962)));
    attributes["POSITION"] = accessors.size() - 1;
    if (hasNormals()) {
      data.clear();
      for (const Vertex& v : primitive.vertices) {
        data.insert(data.end(),
                    {exactFloat(v.normal.x, "nx"), exactFloat(v.normal.y, "ny"), exactFloat(v.normal.z, "nz")});
      }
      accessors.push_back(Json{{"bufferView", buffer.addView(data.data(), data.size() * 4, 34962)},
                               {"componentType", 5126},
                               {"count", primitive.vertices.size()},
                               {"type", "VEC3"}});
      attributes["NORMAL"] = accessors.size() - 1;
    }
    if (hasUvs()) {
      data.clear();
      for (const Vertex& v : primitive.vertices)
        data.insert(data.end(), {exactFloat(v.uv.u, "u"), exactFloat(v.uv.v, "v")});
      accessors.push_back(Json{{"bufferView", buffer.addView(data.data(), data.size() * 4, 34962)},
                               {"componentType", 5126},
                               {"count", primitive.vertices.size()},
                               {"type", "VEC2"}});
      attributes["TEXCOORD_0"] = accessors.size() - 1;
    }
    Json out = {{"attributes", attributes}};
    if (style.indexed) {
      std::vector<uint8_t> bytes;
      const int size = style.indexType == 5121 ? 1 : style.indexType == 5123 ? 2 : 4;
      for (uint32_t i : primitive.indices) {
        for (int b = 0; b < size; ++b) bytes.push_back(static_cast<uint8_t>(i >> (8 * b)));
      }
      accessors.push_back(Json{{"bufferView", buffer.addView(bytes.data(), bytes.size(), 34963)},
                               {"componentType", style.indexType},
                               {"count", primitive.indices.size()},
                               {"type", "SCALAR"}});
      out["indices"] = accessors.size() - 1;
    }
    if (primitive.material != gbsp::kNoMaterial) out["material"] = primitive.material;
    out["mode"] = primitive.mode;
    return out;
  }

  Json dracoPrimitive(const LocalPrimitive& primitive, BufferBuilder& buffer, Json& accessors) {
    draco::TriangleSoupMeshBuilder builder;
    builder.Start(static_cast<int>(primitive.triangles.size()));
    const int position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int normal = hasNormals() ? builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32) : -1;
    const int uv = hasUvs() ? builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32) : -1;
    for (size_t f = 0; f < primitive.triangles.size(); ++f) {
      std::array<std::array<float, 3>, 3> p{}, n{};
      std::array<std::array<float, 2>, 3> t{};
      for (int c = 0; c < 3; ++c) {
        const Vertex& v = primitive.vertices[primitive.triangles[f][c]];
        p[c] = {exactFloat(v.position.x, "x"), exactFloat(v.position.y, "y"), exactFloat(v.position.z, "z")};
        n[c] = {static_cast<float>(v.normal.x), static_cast<float>(v.normal.y), static_cast<float>(v.normal.z)};
        t[c] = {static_cast<float>(v.uv.u), static_cast<float>(v.uv.v)};
      }
      const draco::FaceIndex face(static_cast<uint32_t>(f));
      builder.SetAttributeValuesForFace(position, face, p[0].data(), p[1].data(), p[2].data());
      if (normal >= 0) builder.SetAttributeValuesForFace(normal, face, n[0].data(), n[1].data(), n[2].data());
      if (uv >= 0) builder.SetAttributeValuesForFace(uv, face, t[0].data(), t[1].data(), t[2].data());
    }
    std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
    if (!mesh) throw std::runtime_error("Draco mesh building failed");
    draco::Encoder encoder;
    // Sequential connectivity keeps the triangles and their corners in order (Edgebreaker
    // would reorder them, and with them the tree's polygon order).
    encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
    // Without a quantization setting Draco stores positions losslessly; with one it snaps
    // them to a grid over the primitive's bounding box (docs/gltf.md).
    if (lossyBits_ > 0) encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, lossyBits_);
    draco::EncoderBuffer encoded;
    const draco::Status status = encoder.EncodeMeshToBuffer(*mesh, &encoded);
    if (!status.ok()) throw std::runtime_error("Draco encoding failed: " + status.error_msg_string());
    const size_t view = buffer.addView(encoded.data(), encoded.size(), 0);

    Json attributes, dracoAttributes;
    accessors.push_back(positionAccessor(primitive.vertices, Json()));
    accessors.back()["count"] = mesh->num_points();
    attributes["POSITION"] = accessors.size() - 1;
    dracoAttributes["POSITION"] = mesh->attribute(position)->unique_id();
    if (normal >= 0) {
      accessors.push_back(Json{{"componentType", 5126}, {"count", mesh->num_points()}, {"type", "VEC3"}});
      attributes["NORMAL"] = accessors.size() - 1;
      dracoAttributes["NORMAL"] = mesh->attribute(normal)->unique_id();
    }
    if (uv >= 0) {
      accessors.push_back(Json{{"componentType", 5126}, {"count", mesh->num_points()}, {"type", "VEC2"}});
      attributes["TEXCOORD_0"] = accessors.size() - 1;
      dracoAttributes["TEXCOORD_0"] = mesh->attribute(uv)->unique_id();
    }
    accessors.push_back(Json{{"componentType", 5125}, {"count", mesh->num_faces() * 3}, {"type", "SCALAR"}});
    Json out = {{"attributes", attributes}, {"indices", accessors.size() - 1}};
    if (primitive.material != gbsp::kNoMaterial) out["material"] = primitive.material;
    out["mode"] = 4;
    out["extensions"] = {{"KHR_draco_mesh_compression", {{"bufferView", view}, {"attributes", dracoAttributes}}}};
    return out;
  }

  const gbsp::Map& map_;
  bool draco_;
  int lossyBits_;
  ExporterStyle exporter_;
};

// The point entities of a shared level's NAME.entities.json ([{"index", "classname",
// "origin": [x, y, z], "keys": {...}}, ...]) as mesh-less nodes: translated to the origin,
// the key/values in the extras (classname first), as an exporter writes empties.
Json entityNodes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  const Json entities = Json::parse(in);
  Json nodes = Json::array();
  for (const Json& e : entities) {
    const std::string classname = e.at("classname").get<std::string>();
    Json extras = {{"classname", classname}};
    if (e.contains("keys")) {
      for (auto it = e["keys"].begin(); it != e["keys"].end(); ++it) {
        if (it.key() != "classname") extras[it.key()] = it.value();
      }
    }
    const Json& origin = e.at("origin");
    nodes.push_back(
        Json{{"name", classname + "_" + std::to_string(e.value("index", 0))},
             {"translation",
              {toFloat(origin[0].get<double>()), toFloat(origin[1].get<double>()), toFloat(origin[2].get<double>())}},
             {"extras", extras}});
  }
  return nodes;
}

// --exporter: STEM.glb, STEM.draco.glb and STEM.shuffled.glb (see the file comment).
void writeExported(const gbsp::Map& map, const std::string& base, const std::string& entities) {
  ExporterStyle style;
  style.enabled = true;
  if (!entities.empty()) style.entityNodes = entityNodes(entities);
  auto write = [&](bool draco, bool shuffled, const std::string& suffix) {
    ExporterStyle s = style;
    s.shuffled = shuffled;
    GeneratedMap out = MapWriter(map, draco, 0, s).build();
    out.document["buffers"] = {Json{{"byteLength", out.buffer.bytes.size()}}};
    writeBytes(base + suffix, glb(out.document, out.buffer.bytes));
  };
  write(false, false, ".glb");
  write(true, false, ".draco.glb");
  write(false, true, ".shuffled.glb");
}

void writeMap(const std::string& input, const std::string& folder, const std::string& stem, bool externalBin,
              bool round, bool exporter = false, const std::string& entities = "") {
  gbsp::Diagnostics diagnostics;
  gbsp::Map map = gbsp::readObjFile(input, diagnostics);
  if (exporter) {
    writeExported(map, folder + "/" + stem, entities);
    return;
  }
  if (round) {
    // Positions to 1/64 unit, texture coordinates to 1/1024: exact in binary32 for a level
    // within ±2^17 units, through the placements' translations and mirrorings too.
    auto grid = [](double& v, double step) { v = std::nearbyint(v / step) * step; };
    for (gbsp::Brush& brush : map.brushes) {
      for (gbsp::Face& face : brush.faces) {
        for (gbsp::Vertex& vertex : face.vertices) {
          grid(vertex.position.x, 1.0 / 64), grid(vertex.position.y, 1.0 / 64), grid(vertex.position.z, 1.0 / 64);
          grid(vertex.uv.u, 1.0 / 1024), grid(vertex.uv.v, 1.0 / 1024);
        }
      }
    }
  }
  const std::string base = folder + "/" + stem;

  GeneratedMap plain = MapWriter(map, false, 0).build();
  writeText(base + ".tri.obj", plain.triObj);
  Json gltf = plain.document;
  if (externalBin) {
    gltf["buffers"] = {Json{{"byteLength", plain.buffer.bytes.size()}, {"uri", stem + ".bin"}}};
    writeBytes(base + ".bin", plain.buffer.bytes);
  } else {
    gltf["buffers"] = {Json{{"byteLength", plain.buffer.bytes.size()},
                            {"uri", "data:application/octet-stream;base64," + base64(plain.buffer.bytes)}}};
  }
  writeText(base + ".gltf", gltf.dump(1) + "\n");
  Json binary = plain.document;
  binary["buffers"] = {Json{{"byteLength", plain.buffer.bytes.size()}}};
  writeBytes(base + ".glb", glb(binary, plain.buffer.bytes));

  for (int lossy : {0, 11}) {
    GeneratedMap draco = MapWriter(map, true, lossy).build();
    draco.document["buffers"] = {Json{{"byteLength", draco.buffer.bytes.size()}}};
    writeBytes(base + (lossy ? ".draco-lossy.glb" : ".draco.glb"), glb(draco.document, draco.buffer.bytes));
  }
}

// ---- the bad-input corpus ---------------------------------------------------------------

// A unit cube as 12 indexed triangles, as a document and its buffer.
struct Cube {
  Json document;
  std::vector<uint8_t> bin;
};

Cube cube() {
  const float p[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const uint16_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  Cube c;
  c.bin.resize(sizeof p);
  std::memcpy(c.bin.data(), p, sizeof p);
  for (const auto& q : quads) {
    for (uint16_t i : {q[1], q[2], q[0], q[2], q[3], q[0]}) {
      c.bin.push_back(static_cast<uint8_t>(i));
      c.bin.push_back(static_cast<uint8_t>(i >> 8));
    }
  }
  c.document = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"name", "cube"}, {"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 8},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 1}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 36}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", sizeof p}},
        {{"buffer", 0}, {"byteOffset", sizeof p}, {"byteLength", 72}}}},
      {"buffers", {{{"byteLength", c.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(c.bin)}}}}};
  return c;
}

void writeBad(const std::string& folder) {
  const Cube good = cube();
  auto write = [&](const std::string& name, const Json& document) {
    writeText(folder + "/" + name, document.dump(1) + "\n");
  };
  write("good_cube.gltf", good.document);

  Json d = good.document;
  d["buffers"][0]["uri"] = ".";  // the model's own folder
  write("buffer_uri_folder.gltf", d);
  d = good.document;
  d["buffers"][0]["uri"] = "../../../../../../../../etc/passwd";
  write("buffer_uri_parent.gltf", d);
  d = good.document;
  d["buffers"][0]["uri"] = "/etc/passwd";
  write("buffer_uri_absolute.gltf", d);
  d = good.document;
  d["buffers"][0]["uri"] = "file:///etc/passwd";
  write("buffer_uri_scheme.gltf", d);
  d = good.document;
  d["buffers"][0]["uri"] = "%2e%2e/%2e%2e/etc/passwd";
  write("buffer_uri_encoded_parent.gltf", d);
  d = good.document;
  d["accessors"][0]["byteOffset"] = 18446744073709551600ull;
  write("accessor_offset_2p64.gltf", d);
  d = good.document;
  d["accessors"][0]["count"] = 9;
  write("accessor_out_of_range.gltf", d);
  d = good.document;
  d["bufferViews"][1]["byteOffset"] = 18446744073709551615ull;
  write("view_offset_2p64.gltf", d);
  d = good.document;
  d["bufferViews"][1]["byteLength"] = 1000;
  write("view_out_of_range.gltf", d);
  d = good.document;
  d["meshes"][0]["primitives"][0]["indices"] = 7;
  write("indices_accessor_missing.gltf", d);
  d = good.document;
  d["nodes"][0]["children"] = {0};
  write("node_cycle.gltf", d);
  {
    // 20,000 nested arrays inside node extras: tinygltf's parser recursion would overflow.
    std::string text = good.document.dump();
    const std::string deep = std::string(20000, '[') + std::string(20000, ']');
    const std::string key = "\"name\":\"cube\"";
    text.replace(text.find(key), key.size(), key + ",\"extras\":" + deep);
    writeText(folder + "/json_nesting_20000.gltf", text + "\n");
  }
  {
    // Index 8 in a cube of 8 vertices.
    Cube c = cube();
    c.bin[96 + 2 * 5] = 8;
    d = c.document;
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(c.bin);
    write("index_out_of_range.gltf", d);
  }

  Json binary = good.document;
  binary["buffers"] = {Json{{"byteLength", good.bin.size()}}};
  const std::vector<uint8_t> glbBytes = glb(binary, good.bin);
  writeBytes(folder + "/good_cube.glb", glbBytes);
  writeBytes(folder + "/truncated.glb", std::vector<uint8_t>(glbBytes.begin(), glbBytes.begin() + glbBytes.size() / 2));
  std::vector<uint8_t> magic = glbBytes;
  magic[3] = 'X';
  writeBytes(folder + "/wrong_magic.glb", magic);
  std::vector<uint8_t> chunk = glbBytes;
  chunk[12] = 0xF0, chunk[13] = 0xFF, chunk[14] = 0xFF, chunk[15] = 0x7F;  // JSON chunk length 2^31
  writeBytes(folder + "/chunk_length.glb", chunk);

  // A Draco cube with its stream damaged after the header.
  gbsp::Map map;
  gbsp::Brush brush;
  brush.name = "cube";
  const float* p = reinterpret_cast<const float*>(good.bin.data());
  const uint16_t* idx = reinterpret_cast<const uint16_t*>(good.bin.data() + 96);
  for (int t = 0; t < 12; ++t) {
    gbsp::Face face;
    for (int c = 0; c < 3; ++c) {
      // Rotated so that the generator's triangulation, (p1, p2, p0), gives back (a, b, c).
      const int v = idx[3 * t + (c + 2) % 3];
      face.vertices.push_back(Vertex{Vec3{p[3 * v], p[3 * v + 1], p[3 * v + 2]}, {}, {}});
    }
    brush.faces.push_back(face);
  }
  map.brushes.push_back(brush);
  GeneratedMap draco = MapWriter(map, true, 0).build();
  draco.document["buffers"] = {Json{{"byteLength", draco.buffer.bytes.size()}}};
  writeBytes(folder + "/good_cube.draco.glb", glb(draco.document, draco.buffer.bytes));
  std::vector<uint8_t> broken = draco.buffer.bytes;
  const size_t start = draco.document["bufferViews"][0]["byteOffset"].get<size_t>();
  const size_t length = draco.document["bufferViews"][0]["byteLength"].get<size_t>();
  for (size_t i = start + 12; i < start + length; ++i) broken[i] = static_cast<uint8_t>(0xA5 ^ (i * 37));
  writeBytes(folder + "/draco_corrupt.glb", glb(draco.document, broken));
  Json truncated = draco.document;
  truncated["bufferViews"][0]["byteLength"] = 10;
  writeBytes(folder + "/draco_truncated.glb", glb(truncated, draco.buffer.bytes));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() >= 4 && args[0] == "map") {
      const bool exporter = args.size() > 4 && args[4] == "--exporter";
      std::string entities;
      if (exporter && args.size() == 7 && args[5] == "--entities") entities = args[6];
      if (args.size() > (exporter ? (entities.empty() ? 5u : 7u) : 5u))
        throw std::runtime_error("unexpected arguments");
      writeMap(args[1], args[2], args[3], args.size() > 4 && args[4] == "--external-bin",
               args.size() > 4 && args[4] == "--round", exporter, entities);
      return 0;
    }
    if (args.size() == 2 && args[0] == "bad") {
      writeBad(args[1]);
      return 0;
    }
    std::fprintf(
        stderr,
        "usage: gltf_mapgen map IN.obj OUTDIR STEM [--external-bin | --round | --exporter [--entities E.json]] | "
        "gltf_mapgen bad OUTDIR\n");
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "gltf_mapgen: error: %s\n", error.what());
    return 1;
  }
}
