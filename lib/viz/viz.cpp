#include "viz/viz.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "bsp/traverse.h"

namespace gbsp {

namespace {

// Fixed-point text with `decimals` digits, "-0.00" written as "0.00".
std::string fixed(double value, int decimals) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  std::string text = ec == std::errc() ? std::string(buffer, end) : std::string("0");
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

// Shortest round-trip text, -0 as 0.
std::string shortest(double value) {
  if (value == 0.0) value = 0.0;
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("nan");
}

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};

// Hue in degrees (0 red, 120 green, 240 blue), full saturation, value `v`.
Rgb hueColor(double hue, double v = 1.0) {
  hue = std::fmod(std::fmod(hue, 360.0) + 360.0, 360.0);
  const double c = v;
  const double x = c * (1.0 - std::fabs(std::fmod(hue / 60.0, 2.0) - 1.0));
  const int sector = std::min(5, int(hue / 60.0));
  Rgb out;
  switch (sector) {
    case 0: out = {c, x, 0}; break;
    case 1: out = {x, c, 0}; break;
    case 2: out = {0, c, x}; break;
    case 3: out = {0, x, c}; break;
    case 4: out = {x, 0, c}; break;
    default: out = {c, 0, x}; break;
  }
  return out;
}

// Root blue, deepest red.
double depthHue(uint32_t depth, uint32_t maxDepth) {
  return maxDepth == 0 ? 240.0 : 240.0 * (1.0 - double(depth) / double(maxDepth));
}

std::string svgColor(const Rgb& c) {
  auto channel = [](double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", channel(c.r), channel(c.g), channel(c.b));
  return buffer;
}

struct Point2 {
  double x = 0.0, y = 0.0;
};

// Keeps the part of convex polygon `in` where a·p <= d (Sutherland–Hodgman, one plane).
std::vector<Point2> clipHalfPlane(const std::vector<Point2>& in, double ax, double ay, double d) {
  std::vector<Point2> out;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Point2& p = in[i];
    const Point2& q = in[(i + 1) % n];
    const double sp = ax * p.x + ay * p.y - d;
    const double sq = ax * q.x + ay * q.y - d;
    if (sp <= 0.0) out.push_back(p);
    if ((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0)) {
      const double t = sp / (sp - sq);
      out.push_back({p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t});
    }
  }
  return out;
}

struct Bounds {
  Vec3 min{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
           std::numeric_limits<double>::max()};
  Vec3 max{std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
           std::numeric_limits<double>::lowest()};
  bool empty = true;
  void add(const Vec3& p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
    empty = false;
  }
};

Bounds fragmentBounds(const Tree& tree) {
  Bounds b;
  for (const Fragment& f : tree.fragments) {
    for (uint32_t v = 0; v < f.vertexCount; ++v) b.add(tree.vertices[f.firstVertex + v].position);
  }
  return b;
}

}  // namespace

std::vector<uint32_t> nodeDepths(const Tree& tree) {
  std::vector<uint32_t> depth(tree.nodes.size(), 0);
  // Pre-order: a child always comes after its parent, so one forward pass suffices.
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    const Node& node = tree.nodes[i];
    if (!isLeaf(node.back) && node.back < depth.size()) depth[node.back] = depth[i] + 1;
    if (!isLeaf(node.front) && node.front < depth.size()) depth[node.front] = depth[i] + 1;
  }
  return depth;
}

std::string partitionSvg(const Tree& tree, const SvgOptions& options) {
  const Bounds bounds = fragmentBounds(tree);
  const std::vector<uint32_t> depth = nodeDepths(tree);
  const uint32_t maxDepth = depth.empty() ? 0 : *std::max_element(depth.begin(), depth.end());

  // Map x → right, y → up; one margin of 5% around the map, at least one unit.
  const double spanX = bounds.empty ? 1.0 : std::max(bounds.max.x - bounds.min.x, 1e-9);
  const double spanY = bounds.empty ? 1.0 : std::max(bounds.max.y - bounds.min.y, 1e-9);
  const double margin = std::max(0.05 * std::max(spanX, spanY), 1.0);
  const double minX = (bounds.empty ? 0.0 : bounds.min.x) - margin;
  const double minY = (bounds.empty ? 0.0 : bounds.min.y) - margin;
  const double maxX = minX + spanX + 2 * margin;
  const double maxY = minY + spanY + 2 * margin;
  const double scale = options.width / (maxX - minX);
  const double legendHeight = 24.0;
  const double height = (maxY - minY) * scale;
  auto sx = [&](double x) { return fixed((x - minX) * scale, 2); };
  auto sy = [&](double y) { return fixed((maxY - y) * scale, 2); };

  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(options.width, 0) + "\" height=\"" +
         fixed(height + legendHeight, 0) + "\" viewBox=\"0 0 " + fixed(options.width, 2) + " " +
         fixed(height + legendHeight, 2) + "\">\n";
  svg += "<title>BSP partition, top-down (x right, y up), fragments below the cut height: " + std::to_string(tree.nodes.size()) + " nodes, " +
         std::to_string(tree.fragments.size()) + " fragments, depth " + std::to_string(maxDepth) + "</title>\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";

  // Fragments painted back to front as seen from above the map, so what is on top shows.
  svg += "<g id=\"fragments\" stroke=\"#202020\" stroke-width=\"0.5\" fill-opacity=\"0.85\">\n";
  if (!tree.empty() && !bounds.empty) {
    const Vec3 eye{(bounds.min.x + bounds.max.x) / 2, (bounds.min.y + bounds.max.y) / 2,
                   bounds.max.z + 1.0 + (bounds.max.z - bounds.min.z)};
    const double cut = std::isfinite(options.cutHeight) ? options.cutHeight : (bounds.min.z + bounds.max.z) / 2;
    for (uint32_t f : drawOrder(tree, eye, DrawOrder::BackToFront)) {
      const Fragment& fragment = tree.fragments[f];
      double lowest = std::numeric_limits<double>::max();
      for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
        lowest = std::min(lowest, tree.vertices[fragment.firstVertex + v].position.z);
      }
      if (lowest > cut) continue;
      std::string points;
      for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
        const Vec3& p = tree.vertices[fragment.firstVertex + v].position;
        points += (v ? " " : "") + sx(p.x) + "," + sy(p.y);
      }
      const uint32_t d = fragment.node < depth.size() ? depth[fragment.node] : 0;
      svg += "<polygon points=\"" + points + "\" fill=\"" + svgColor(hueColor(depthHue(d, maxDepth))) +
             "\"><title>fragment " + std::to_string(f) + ", node " + std::to_string(fragment.node) + ", depth " +
             std::to_string(d) + "</title></polygon>\n";
    }
  }
  svg += "</g>\n";

  // Splitting planes: a vertical plane is a line in this view; it is drawn across its node's
  // cell, the part of the picture its ancestors' vertical planes leave to it. (Ancestors
  // with non-vertical planes cut in height only, which this view cannot show.)
  if (options.planes && !tree.empty()) {
    svg += "<g id=\"planes\" fill=\"none\" stroke-linecap=\"round\">\n";
    struct Item {
      uint32_t node;
      std::vector<Point2> cell;
    };
    std::vector<Item> stack;
    stack.push_back({0, {{minX, minY}, {maxX, minY}, {maxX, maxY}, {minX, maxY}}});
    std::vector<std::string> lines(tree.nodes.size());
    while (!stack.empty()) {
      Item item = std::move(stack.back());
      stack.pop_back();
      const Node& node = tree.nodes[item.node];
      const Plane& plane = tree.planes[node.plane];
      const double horizontal = std::hypot(plane.normal.x, plane.normal.y);
      const bool vertical = std::fabs(plane.normal.z) < 1e-6 && horizontal > 0.0;
      std::vector<Point2> backCell = item.cell, frontCell = item.cell;
      if (vertical) {
        const double ax = plane.normal.x / horizontal, ay = plane.normal.y / horizontal;
        const double d = plane.distance / horizontal;
        backCell = clipHalfPlane(item.cell, ax, ay, d);
        frontCell = clipHalfPlane(item.cell, -ax, -ay, -d);
        // The segment: the cell's points on the line, extreme along its direction.
        double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
        const size_t n = item.cell.size();
        for (size_t i = 0; i < n; ++i) {
          const Point2& p = item.cell[i];
          const Point2& q = item.cell[(i + 1) % n];
          const double sp = ax * p.x + ay * p.y - d, sq = ax * q.x + ay * q.y - d;
          auto along = [&](double x, double y) {
            const double t = -ay * x + ax * y;
            lo = std::min(lo, t);
            hi = std::max(hi, t);
          };
          if (sp == 0.0) along(p.x, p.y);
          if ((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0)) {
            const double t = sp / (sp - sq);
            along(p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t);
          }
        }
        if (lo < hi) {
          const double x0 = ax * d - ay * lo, y0 = ay * d + ax * lo;
          const double x1 = ax * d - ay * hi, y1 = ay * d + ax * hi;
          const uint32_t nodeDepth = depth[item.node];
          const double strokeWidth = std::max(0.5, 3.0 - 0.25 * nodeDepth);
          lines[item.node] = "<line x1=\"" + sx(x0) + "\" y1=\"" + sy(y0) + "\" x2=\"" + sx(x1) + "\" y2=\"" + sy(y1) +
                             "\" stroke=\"" + svgColor(hueColor(depthHue(nodeDepth, maxDepth), 0.6)) +
                             "\" stroke-width=\"" + fixed(strokeWidth, 2) + "\"><title>node " +
                             std::to_string(item.node) + ", plane " + std::to_string(node.plane) + ", depth " +
                             std::to_string(nodeDepth) + "</title></line>\n";
        }
      }
      if (!isLeaf(node.front) && frontCell.size() >= 3) stack.push_back({node.front, std::move(frontCell)});
      if (!isLeaf(node.back) && backCell.size() >= 3) stack.push_back({node.back, std::move(backCell)});
    }
    // Deepest first, so the root's plane is drawn on top.
    std::vector<uint32_t> byDepth(tree.nodes.size());
    for (uint32_t i = 0; i < byDepth.size(); ++i) byDepth[i] = i;
    std::stable_sort(byDepth.begin(), byDepth.end(), [&](uint32_t a, uint32_t b) { return depth[a] > depth[b]; });
    for (uint32_t i : byDepth) svg += lines[i];
    svg += "</g>\n";
  }

  // Legend: the depth colour ramp.
  svg += "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"12\">\n";
  const int steps = int(std::min<uint32_t>(maxDepth, 10)) + 1;
  const double cellWidth = 40.0;
  svg += "<text x=\"4\" y=\"" + fixed(height + 16, 2) + "\">depth</text>\n";
  for (int i = 0; i < steps; ++i) {
    const uint32_t d = steps == 1 ? 0 : uint32_t(std::lround(double(i) * maxDepth / (steps - 1)));
    const double x = 48.0 + i * cellWidth;
    svg += "<rect x=\"" + fixed(x, 2) + "\" y=\"" + fixed(height + 4, 2) + "\" width=\"" + fixed(cellWidth - 2, 2) +
           "\" height=\"16\" fill=\"" + svgColor(hueColor(depthHue(d, maxDepth))) + "\"/>\n";
    svg += "<text x=\"" + fixed(x + 3, 2) + "\" y=\"" + fixed(height + 16, 2) + "\">" + std::to_string(d) + "</text>\n";
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

std::string treeDot(const Tree& tree, uint32_t levels) {
  const std::vector<uint32_t> depth = nodeDepths(tree);
  // Subtree sizes from the pre-order layout: walk backwards, children before parents.
  std::vector<uint32_t> size(tree.nodes.size(), 1);
  for (size_t i = tree.nodes.size(); i-- > 0;) {
    const Node& node = tree.nodes[i];
    if (!isLeaf(node.back)) size[i] += size[node.back];
    if (!isLeaf(node.front)) size[i] += size[node.front];
  }
  uint32_t maxDepth = 0;
  for (uint32_t d : depth) maxDepth = std::max(maxDepth, d);

  std::string dot = "digraph bsp {\n";
  dot += "  graph [ordering=out, label=\"BSP tree: " + std::to_string(tree.nodes.size()) + " nodes, depth " +
         std::to_string(maxDepth) + "; back child left, front child right\"];\n";
  dot += "  node [shape=box, style=filled, fontname=\"monospace\", fontsize=10];\n";
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    if (depth[i] > levels) continue;
    const Node& node = tree.nodes[i];
    const Plane& plane = tree.planes[node.plane];
    const std::string color = svgColor(hueColor(depthHue(depth[i], maxDepth), 1.0));
    dot += "  n" + std::to_string(i) + " [fillcolor=\"" + color + "40\", label=\"node " + std::to_string(i) +
           "\\nplane " + std::to_string(node.plane) + ": (" + shortest(plane.normal.x) + ", " +
           shortest(plane.normal.y) + ", " + shortest(plane.normal.z) + ")·p = " + shortest(plane.distance) + "\\n" +
           std::to_string(node.fragmentCount()) + " fragment" + (node.fragmentCount() == 1 ? "" : "s") + "\"];\n";
    const uint32_t children[2] = {node.back, node.front};
    const char* side[2] = {"back", "front"};
    for (int c = 0; c < 2; ++c) {
      const uint32_t child = children[c];
      const std::string from = "n" + std::to_string(i);
      if (isLeaf(child)) {
        const std::string leaf = from + (c == 0 ? "b" : "f");
        dot += "  " + leaf + " [shape=point, width=0.08, label=\"\"];\n";
        dot += "  " + from + " -> " + leaf + " [label=\"" + side[c] + "\", style=dotted];\n";
      } else if (depth[child] > levels) {
        const std::string cut = "n" + std::to_string(child);
        dot += "  " + cut + " [shape=ellipse, style=dashed, label=\"" + std::to_string(size[child]) + " node" +
               (size[child] == 1 ? "" : "s") + "\"];\n";
        dot += "  " + from + " -> " + cut + " [label=\"" + side[c] + "\"];\n";
      } else {
        dot += "  " + from + " -> n" + std::to_string(child) + " [label=\"" + side[c] + "\"];\n";
      }
    }
  }
  dot += "}\n";
  return dot;
}

namespace {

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

}  // namespace

std::vector<uint8_t> fragmentsGltf(const Tree& tree, GltfContainer container, const std::string& generator) {
  using nlohmann::ordered_json;
  // One primitive: every fragment fan-triangulated (fragments are convex), its own vertices
  // so each fragment carries its node's colour and its flat normal.
  std::vector<uint8_t> positions, normals, colors, indices;
  float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
  float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                   std::numeric_limits<float>::lowest()};
  uint32_t vertexCount = 0, indexCount = 0;
  for (const Fragment& fragment : tree.fragments) {
    if (fragment.vertexCount < 3) continue;
    const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    const Vec3 n = tree.planes[source.plane].normal;
    const float normal[3] = {float(n.x), float(n.z), float(-n.y)};
    const double nl = std::sqrt(double(normal[0]) * normal[0] + double(normal[1]) * normal[1] +
                                double(normal[2]) * normal[2]);
    // The golden angle walks the hue circle without repeating, so neighbouring node indices
    // get clearly different colours.
    const Rgb color = hueColor(double(fragment.node) * 137.50776405, 0.9);
    for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
      const Vec3& p = tree.vertices[fragment.firstVertex + v].position;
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
    }
    for (uint32_t v = 1; v + 1 < fragment.vertexCount; ++v) {
      appendU32(indices, vertexCount);
      appendU32(indices, vertexCount + v);
      appendU32(indices, vertexCount + v + 1);
      indexCount += 3;
    }
    vertexCount += fragment.vertexCount;
  }

  ordered_json gltf;
  gltf["asset"] = {{"version", "2.0"}, {"generator", generator}};
  gltf["scene"] = 0;
  std::vector<uint8_t> buffer;
  if (vertexCount == 0) {
    gltf["scenes"] = ordered_json::array({ordered_json::object({{"name", "empty BSP"}})});
  } else {
    gltf["scenes"] = ordered_json::array({{{"name", "BSP fragments"}, {"nodes", {0}}}});
    gltf["nodes"] = ordered_json::array({{{"name", "fragments"}, {"mesh", 0}}});
    gltf["materials"] = ordered_json::array(
        {{{"name", "node colour"},
          {"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
          {"doubleSided", true}}});
    gltf["meshes"] = ordered_json::array(
        {{{"name", "fragments coloured by node"},
          {"primitives",
           {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"COLOR_0", 2}}}, {"indices", 3}, {"material", 0}, {"mode", 4}}}}}});
    const size_t views[4] = {positions.size(), normals.size(), colors.size(), indices.size()};
    buffer.reserve(views[0] + views[1] + views[2] + views[3]);
    ordered_json bufferViews = ordered_json::array();
    size_t offset = 0;
    const std::vector<uint8_t>* parts[4] = {&positions, &normals, &colors, &indices};
    for (int i = 0; i < 4; ++i) {
      buffer.insert(buffer.end(), parts[i]->begin(), parts[i]->end());
      ordered_json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", views[i]},
                           {"target", i < 3 ? 34962 : 34963}};
      bufferViews.push_back(view);
      offset += views[i];
    }
    gltf["bufferViews"] = bufferViews;
    ordered_json accessors = ordered_json::array();
    accessors.push_back({{"bufferView", 0}, {"componentType", 5126}, {"count", vertexCount}, {"type", "VEC3"},
                         {"min", {minP[0], minP[1], minP[2]}}, {"max", {maxP[0], maxP[1], maxP[2]}}});
    accessors.push_back({{"bufferView", 1}, {"componentType", 5126}, {"count", vertexCount}, {"type", "VEC3"}});
    accessors.push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", vertexCount}, {"type", "VEC3"}});
    accessors.push_back({{"bufferView", 3}, {"componentType", 5125}, {"count", indexCount}, {"type", "SCALAR"}});
    gltf["accessors"] = accessors;
    ordered_json bufferJson = {{"byteLength", buffer.size()}};
    if (container == GltfContainer::Text) bufferJson["uri"] = "data:application/octet-stream;base64," + base64(buffer);
    gltf["buffers"] = ordered_json::array({bufferJson});
  }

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

}  // namespace gbsp
