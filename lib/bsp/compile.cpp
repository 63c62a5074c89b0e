#include "bsp/compile.h"

#include <chrono>

#include "space/leaves.h"

namespace gbsp {

namespace {
double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// `release`, when given, is `map` itself, whose faces are freed once prepared.
CompileResult compile(const Map& map, Map* release, const CompileOptions& options, Diagnostics& diagnostics) {
  CompileResult result;
  auto start = std::chrono::steady_clock::now();
  PreparedInput input = prepareInput(map, diagnostics);  // validate, repair, plane table
  if (release) {
    for (Brush& brush : release->brushes) std::vector<Face>().swap(brush.faces);  // peak memory
  }
  result.inputFaces = input.inputFaces;
  result.droppedFaces = input.droppedFaces;
  result.repairedFaces = input.repairedFaces;
  result.prepareSeconds = secondsSince(start);

  start = std::chrono::steady_clock::now();
  result.tree = buildTree(std::move(input), options.build, &result.build);  // autopartition
  assignLeafContents(result.tree);  // leaf contents from the brushes (lib/space/leaves.h)
  result.buildSeconds = secondsSince(start);
  return result;
}

}  // namespace

CompileResult compileMap(const Map& map, const CompileOptions& options, Diagnostics& diagnostics) {
  return compile(map, nullptr, options, diagnostics);
}

CompileResult compileMap(Map&& map, const CompileOptions& options, Diagnostics& diagnostics) {
  return compile(map, &map, options, diagnostics);
}

}  // namespace gbsp
