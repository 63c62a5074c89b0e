// mapgen: writes a procedural level (rooms, corridors, stairs, ramps, pillars) as OBJ brushes.
// Thin: parse options, call the generator, write the file atomically.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/pipeline.h"
#include "common/tool_common.h"
#include "io/file_io.h"
#include "mapgen/level_generator.h"

int main(int argc, char** argv) {
  using namespace gbsp::tools;
  gbsp::mapgen::LevelOptions options;
  std::string output;
  bool quiet = false;
  CLI::App app{"mapgen: write a procedural level of closed convex brushes as OBJ", "mapgen"};
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("mapgen (gbsp) ") + GBSP_VERSION);
  app.add_option("-o,--output", output, "output .obj file")->required();
  app.add_option("--polygons", options.targetPolygons, "target number of faces (default 10000)")
      ->check(CLI::Range(uint64_t(1), uint64_t(100000000)));
  app.add_option("--seed", options.seed, "random seed (default 1); the same seed gives the same level");
  app.add_flag("-q,--quiet", quiet, "print nothing");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return reportParseError("mapgen", app, error) == 0 ? kExitSuccess : kExitUsage;
  }
  return runGuarded("mapgen", [&] {
    const gbsp::Map level = gbsp::mapgen::generateLevel(options);
    gbsp::writeFileAtomically(output, gbsp::mapgen::levelToObj(level, options));
    if (!quiet) {
      fmt::print(stderr, "mapgen: {}: {} brushes, {} faces (seed {})\n", output, level.brushes.size(),
                 level.faceCount(), options.seed);
    }
    return kExitSuccess;
  });
}
