// bspc: compiles brushes (OBJ) into an autopartitioned BSP and writes a .gbsp file.
// Thin: parse options, call the library, map errors to exit codes.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <memory>

#include "bsp/compile.h"
#include "common/tool_common.h"
#include "gbsp/gbsp_format.h"
#include "io/file_io.h"
#include "map_input.h"

namespace {

using namespace gbsp;
using namespace gbsp::tools;

struct Options {
  std::string input;
  std::string output;
  std::string chooser = "exhaustive";
  double splitWeight = 3.0;
  double balanceWeight = 1.0;
  bool werror = false;
  bool quiet = false;
};

std::string defaultOutput(const std::string& input) {
  const size_t slash = input.find_last_of('/');
  const size_t dot = input.find_last_of('.');
  const std::string stem = (dot == std::string::npos || (slash != std::string::npos && dot < slash)) ? input : input.substr(0, dot);
  return stem + ".gbsp";
}

int compile(const Options& options) {
  Diagnostics diagnostics;
  const Map map = readMapFile(options.input, InputOptions{}, diagnostics);

  CompileOptions compileOptions;
  compileOptions.build.weights = SplitWeights{options.balanceWeight, options.splitWeight};
  std::unique_ptr<SplitterChooser> chooser;
  if (options.chooser == "first") chooser = std::make_unique<FirstPolygonChooser>();
  else chooser = std::make_unique<ExhaustiveChooser>();
  compileOptions.build.chooser = chooser.get();

  CompileResult result = compileMap(map, compileOptions, diagnostics);
  printDiagnostics("bspc", diagnostics);
  if (options.werror && diagnostics.warningCount() > 0) {
    fmt::print(stderr, "bspc: error: {} warning(s) treated as errors (--werror); {} not written\n",
               diagnostics.warningCount(), options.output);
    return kExitBadInput;
  }
  if (map.brushes.empty() || result.tree.empty()) {
    throwInputError(options.input, 0, "", "the map has no usable faces (nothing to compile)");
  }

  const std::vector<uint8_t> bytes = encodeGbsp(result.tree);
  writeFileAtomically(options.output, bytes);
  if (!options.quiet) {
    fmt::print(stderr, "bspc: {} -> {}: {} brushes, {} polygons, {} fragments, {} nodes, depth {}\n", options.input,
               options.output, result.tree.brushes.size(), result.tree.sourcePolygons.size(),
               result.tree.fragments.size(), result.tree.nodes.size(), result.build.maxDepth);
  }
  return kExitSuccess;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"bspc: compile brushes into an autopartitioned BSP (.gbsp)", "bspc"};
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("bspc (gbsp) ") + GBSP_VERSION);
  app.add_option("input", options.input, "map to compile (.obj)")->required();
  app.add_option("-o,--output", options.output, "output .gbsp file (default: the input's name with .gbsp)");
  app.add_option("--chooser", options.chooser, "splitter chooser: exhaustive (the seed's) or first")
      ->check(CLI::IsMember({"exhaustive", "first"}));
  app.add_option("--split-weight", options.splitWeight, "weight W of each split polygon in the score (default 3)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--balance-weight", options.balanceWeight, "weight of |back - front| in the score (default 1)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--werror", options.werror, "treat warnings as errors (exit 3, nothing written)");
  app.add_flag("-q,--quiet", options.quiet, "print nothing but diagnostics");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? kExitSuccess : kExitUsage;
  }
  if (options.output.empty()) options.output = defaultOutput(options.input);
  return runGuarded("bspc", [&] { return compile(options); });
}
