#include "bspinfo/draw_order.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <vector>

#include "gbsp/bsp/traverse.h"

namespace gbsp::tools {

namespace {

using nlohmann::ordered_json;

void printDrawOrder(const GbspFile& file, const Vec3& eye, bool frontToBack, bool json) {
  const Tree& tree = file.tree;
  const std::vector<uint32_t> order =
      drawOrder(tree, eye, frontToBack ? DrawOrder::FrontToBack : DrawOrder::BackToFront);
  if (!json) {
    for (uint32_t f : order) {
      const Fragment& fragment = tree.fragments[f];
      const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
      fmt::print("{} {} {}\n", f, tree.brushes[source.brush].name, fragment.sourcePolygon);
    }
    return;
  }
  ordered_json j;
  j["schema_version"] = kJsonSchemaVersion;
  j["eye"] = {eye.x, eye.y, eye.z};
  j["order"] = frontToBack ? "front_to_back" : "back_to_front";
  ordered_json list = ordered_json::array();
  for (uint32_t f : order) {
    const Fragment& fragment = tree.fragments[f];
    const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    ordered_json vertices = ordered_json::array();
    for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
      const Vec3& p = tree.vertices[fragment.firstVertex + v];
      vertices.push_back({p.x, p.y, p.z});
    }
    list.push_back({{"fragment", f},
                    {"brush", source.brush},
                    {"brush_name", tree.brushes[source.brush].name},
                    {"source_polygon", fragment.sourcePolygon},
                    {"vertices", vertices}});
  }
  j["polygons"] = list;
  fmt::print("{}\n", j.dump(1));
}

}  // namespace

void runDrawOrder(const BspinfoOptions& options, const GbspFile& file) {
  printDrawOrder(file, parseEye(options.eye), options.frontToBack, options.json);
}

}  // namespace gbsp::tools
