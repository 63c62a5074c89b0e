// Shared helpers for tests that compile maps in-process.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/geom/polygon.h"

namespace gbsp::testing {

inline std::string sourcePath(const std::string& relative) { return std::string(GBSP_SOURCE_DIR) + "/" + relative; }

// A closed axis-aligned box brush from `lo` to `hi`, its faces wound outward, of `contents`
// (a gbsp::Contents value; 0, empty, gives no solid).
inline Brush boxBrush(const std::string& name, Vec3 lo, Vec3 hi, uint32_t contents = 0) {
  const Vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                     {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  Brush brush;
  brush.name = name;
  brush.contents = contents;
  for (const auto& f : faces) {
    Face face;
    for (int i : f) face.vertices.push_back(Vertex{c[i], {}, {}});
    brush.faces.push_back(face);
  }
  return brush;
}

// The real Quake levels, when the shared folder is present (empty otherwise).
inline std::vector<std::string> quakeMaps() {
  std::vector<std::string> maps;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(GBSP_QUAKE_MAPS, error)) {
    if (entry.path().extension() == ".obj") maps.push_back(entry.path().string());
  }
  std::sort(maps.begin(), maps.end());
  return maps;
}

inline std::vector<std::string> bundledObjMaps() {
  std::vector<std::string> maps;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(sourcePath("maps"))) {
    if (entry.path().extension() == ".obj") maps.push_back(entry.path().string());
  }
  std::sort(maps.begin(), maps.end());
  return maps;
}

// The drawn fragments' total area.
inline double drawnArea(const Tree& tree) {
  double area = 0.0;
  for (const Fragment& f : tree.fragments) {
    area += polygonArea(tree.fragmentVertices(f));
  }
  return area;
}

inline Tree compileFile(const std::string& path, const BuildOptions& build = {}) {
  Diagnostics diagnostics;
  const Map map = readMapFile(path, InputOptions{}, diagnostics);
  CompileOptions options = unmergedOptions(build);
  options.vis = "none";  // the tree alone is returned
  return compileMap(map, options, diagnostics).world().tree;
}

}  // namespace gbsp::testing

namespace gbsp::testing {
// "x,y,z" with round-trip precision, for --draw-order.
inline std::string formatEye(const Vec3& eye) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%.17g,%.17g,%.17g", eye.x, eye.y, eye.z);
  return buffer;
}
}  // namespace gbsp::testing
