// mapgen: writes a procedural level (rooms, corridors, stairs, ramps, pillars) as OBJ brushes.
// Thin: parse options, call the generator, write the file atomically.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "common/pipeline.h"
#include "common/tool_common.h"
#include "gbsp/io/file_io.h"
#include "mapgen/level_generator.h"

int main(int argc, char** argv) {
  using namespace gbsp::tools;
  gbsp::mapgen::LevelOptions options;
  std::string output;
  bool quiet = false;
  CLI::App app{"mapgen: write a procedural level of closed convex brushes as OBJ", "mapgen"};
  // mapgen reads no input and verifies nothing: its exit codes are these four (docs/cli.md).
  app.footer(
      "Exit codes:\n"
      "  0  success\n"
      "  1  internal error (a bug; please report it)\n"
      "  2  usage error (unknown option, bad value)\n"
      "  5  I/O error (the file could not be written)\n");
  app.set_version_flag("--version", std::string("mapgen (gbsp) ") + GBSP_VERSION);
  // option_text: the value's placeholder as users read it, not the parser's type and range.
  app.add_option("-o,--output", output, "the .obj file to write (required)")->required()->option_text("FILE");
  app.add_option("--polygons", options.targetPolygons,
                 "how many faces the level has at least, 1 to 100000000 (default 10000)")
      ->check(CLI::Range(uint64_t(1), uint64_t(100000000)))
      ->option_text("N");
  app.add_option("--seed", options.seed, "the random seed (default 1); the same seed gives the same level")
      ->option_text("N");
  app.add_flag("-q,--quiet", quiet, "no summary line on standard error");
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
