// bspc: compiles a map (OBJ, glTF/GLB, Quake .map) into an autopartitioned BSP and writes a
// .gbsp file. Thin: parse options, read, compile (lib/gbsp/compile/compile.h), write, report.
#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <optional>
#include <system_error>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "bspc/bspc_options.h"
#include "bspc/bspc_report.h"
#include "common/outputs.h"
#include "common/plugin_probe.h"
#include "common/tool_context.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/vis/portal_file.h"

namespace {

using namespace gbsp;
using namespace gbsp::tools;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
int run(const BspcOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ToolContext context("bspc", !options.quiet);
  // Per-stage peaks reset the kernel's high-water mark: only when -v or --stats-json shows them.
  context.peaks().setResetting(options.verbose || !options.statsJson.empty());
  RunTimes times;
  // A missing or read-only output folder, or an output that is a folder or a device, is found
  // before the map is read, not after the compile (the point file only on a leak, below).
  std::vector<RolePath> destinations = bspcOutputs(options);
  std::erase_if(destinations, [&](const RolePath& o) { return o.path == pointfilePath(options); });
  checkOutputDestinations(destinations);
  context.toolStage("reading " + options.input);
  context.peaks().begin();
  CompileInput input = readBspcInput(options, context.diagnostics());
  times.readSeconds = secondsSince(start);
  times.readPeakMiB = context.peaks().end();
  const std::vector<std::string> readFiles = bspcFilesRead(options, input);

  const double cpuBefore = processCpuSeconds();
  // The compiled level lives until the process ends: freeing its millions of blocks one by one
  // would cost seconds of a large level's run after the last output is written.
  static const CompileOutput* kept = nullptr;
  CompileOptions compileOptions = options.compile;
  compileOptions.keepPortals = false;  // the portal graph is not written; its volumes only for the statistics
  compileOptions.leafVolumes = !options.statsJson.empty();
  kept = new CompileOutput(compile(context, std::move(input), compileOptions));
  const CompileOutput& output = *kept;
  times.compileCpuSeconds = processCpuSeconds() - cpuBefore;
  context.finish();
  if (output.merge.mergedPolygons < output.merge.inputTriangles && !options.quiet) {
    printStderr("bspc: merged {} input triangles into {} polygons ({} other faces kept)\n", output.merge.inputTriangles,
                output.merge.mergedPolygons, output.merge.otherFaces);
  }
  auto statistics = [&](uint64_t bytes) {
    const auto statisticsStart = std::chrono::steady_clock::now();
    context.toolStage("computing statistics");
    context.peaks().begin();
    const StatisticsFigures figures = computeStatistics(output);
    times.statisticsSeconds = secondsSince(statisticsStart);
    times.statisticsPeakMiB = context.peaks().end();
    times.totalSeconds = secondsSince(start);
    times.cpuSeconds = processCpuSeconds();
    times.peakMemoryMiB = context.peaks().runPeak();
    return statisticsJson(options, context, output, figures, times, bytes);
  };
  std::vector<RolePath> reads = bspcInputs(options);
  for (const std::string& path : readFiles) reads.push_back({"input", path});
  if (const auto collision = findPathCollision(reads, bspcOutputs(options))) {
    printStderr("bspc: error: {}\nRun with --help for more information.\n", *collision);
    return kExitUsage;
  }
  if (options.werror && context.diagnostics().warningCount() > 0) {
    printStderr("bspc: error: {} warning(s) treated as errors (--werror); {} not written\n",
                context.diagnostics().warningCount(), options.output);
    return kExitBadInput;
  }
  if (options.compile.verify) {
    uint64_t violations = 0;
    for (const Model& model :
         output.models) {  // the world's report, then one summary line per submodel unless it fails
      if (!model.verify) continue;
      const std::string prefix = model.index == 0
                                     ? std::string("bspc: verify: ")
                                     : fmt::format("bspc: verify: model {} ({}): ", model.index, model.classname);
      if (!model.verify->ok() || (!options.quiet && model.index == 0)) {
        printStderr("{}", formatVerifyReport(*model.verify, prefix));
      } else if (!options.quiet) {
        printStderr("{}0 violations\n", prefix);
      }
      violations += model.verify->totalViolations;
    }
    if (!output.verified()) {
      printStderr("bspc: error: the exact oracle found {} violation(s); {} not written\n", violations, options.output);
      if (!options.statsJson.empty()) {  // the statistics of the failing build, for the CI log
        OutputSet statsOnly;
        statsOnly.add(options.statsJson, statistics(0));
        statsOnly.commit();
      }
      return kExitVerifyFailed;
    }
  }

  // Every output of the run is committed together or not at all (common/outputs.h), the
  // point file of a leak included: a run that cannot write one of them replaces none.
  OutputSet outputs;
  const Model& world = output.world();
  const bool leaked = world.seal.leak.leaked;
  const std::string pointfile = leaked ? pointfilePath(options) : std::string();
  if (leaked) {  // reported first, whatever happens to the files next
    printStderr("bspc: {}: {}\n", options.allowLeak ? "warning" : "error", leakMessage(options, world.seal));
    if (!options.allowLeak) {
      if (!pointfile.empty()) outputs.add(pointfile, formatPointfile(world.seal.leak.path));
      outputs.commit();
      return kExitLeak;
    }
  }
  const auto writeStart = std::chrono::steady_clock::now();
  context.peaks().begin();
  // -o -: the file goes to standard output after every other output is committed. Otherwise
  // it is the first output added, renamed last.
  std::vector<uint8_t> streamed;
  if (options.output == "-") streamed = encodeGbsp(world.tree, output.lumps);
  const uint64_t bytes =
      options.output == "-" ? streamed.size() : writeGbsp(outputs.create(options.output), world.tree, output.lumps);
  times.writeSeconds = secondsSince(writeStart);
  times.writePeakMiB = context.peaks().end();
  if (!pointfile.empty()) outputs.add(pointfile, formatPointfile(world.seal.leak.path));
  if (!options.statsJson.empty()) outputs.add(options.statsJson, statistics(bytes));
  // The other outputs and the commit (each file flushed and renamed) are the write's too; the
  // statistics' seconds end before them (they are one of the files), -v's table after them.
  const auto commitStart = std::chrono::steady_clock::now();
  if (!options.prt.empty()) outputs.add(options.prt, formatPortalFile(world.visInput));
  if (options.depfile) {
    outputs.add(depfilePath(options.output, options.depfileOut),
                formatDepfile(options.depfileTarget.empty() ? options.output : options.depfileTarget, readFiles));
  }
  outputs.commit();
  if (!streamed.empty()) writeStandardOutput(streamed);
  times.writeSeconds += secondsSince(commitStart);
  if (options.verbose) {
    times.totalSeconds = secondsSince(start);
    times.peakMemoryMiB = context.peaks().runPeak();
    printStderr("{}", formatStageTable(context, times));
  }
  if (!options.quiet) {
    printStderr("bspc: {} -> {}: {} brushes, {} polygons, {} fragments ({} hidden), {} nodes, depth {}{}\n",
                options.input, options.output, world.tree.brushes.size(), world.tree.sourcePolygons.size(),
                world.tree.fragments.size(), world.tree.hiddenFragments.size(), world.tree.nodes.size(),
                world.build.maxDepth,
                output.models.size() == 1 ? std::string()
                                          : fmt::format(" (the world), {} submodel{}", output.models.size() - 1,
                                                        output.models.size() == 2 ? "" : "s"));
  }
  return kExitSuccess;
}

// Whether the run asks for the heap on huge pages: GBSP_HUGE_PAGES, else an input file of at
// least kHugePageHeapInputBytes (standard input is not measured).
bool wantsHugePageHeap(const BspcOptions& options) {
  switch (hugePagePolicy()) {
    case HugePagePolicy::Never:
      return false;
    case HugePagePolicy::Always:
      return true;
    case HugePagePolicy::BySize:
      break;
  }
  if (options.input == "-") return false;
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(options.input, error);
  return !error && size >= kHugePageHeapInputBytes;
}

}  // namespace

int main(int argc, char** argv) {
  prepareProcess();
  // The plugin probe (common/plugin_probe.h): this program run again by itself.
  if (argc == 3 && std::string_view(argv[1]) == kProbePluginArgument) return runPluginProbe(argv[2]);
  BspcOptions options;
  CLI::App app{"bspc: compile a map into an autopartitioned BSP tree (.gbsp)", "bspc"};
  app.option_defaults()->always_capture_default();  // for -v; help shows option_text instead
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("bspc (gbsp) ") + GBSP_VERSION);
  addBspcOptions(app, options);
  const std::vector<std::string> arguments = makeStyleArguments(argc, argv);
  std::vector<const char*> pointers;
  for (const std::string& a : arguments) pointers.push_back(a.c_str());
  try {
    app.parse(int(pointers.size()), pointers.data());
  } catch (const CLI::ParseError& error) {
    return reportParseError("bspc", app, error) == 0 ? kExitSuccess : kExitUsage;
  }
  if (const std::string error = finishBspcOptions(options, app); !error.empty()) {
    printStderr("bspc: error: {}\nRun with --help for more information.\n", error);
    return kExitUsage;
  }
  // A large level's heap on huge pages (common/process.h): this program run again before it
  // reads or writes anything.
  if (wantsHugePageHeap(options)) runAgainWithHugePageHeap(argv);
  if (options.verbose) {
    printEffectiveOptions("bspc", app, int(pointers.size()), pointers.data());
    printStderr("bspc: heap on {}\n",
                hugePageHeap() ? "transparent huge pages (glibc.malloc.hugetlb=1)" : "4 KiB pages");
  }
  // More threads than cores: raise TBB's process-wide limit for this run (the library never
  // changes it; without this the build would use at most one thread per core).
  std::optional<tbb::global_control> allowMoreThreads;
  if (options.compile.threads > unsigned(tbb::info::default_concurrency())) {
    allowMoreThreads.emplace(tbb::global_control::max_allowed_parallelism, options.compile.threads);
  }
  return runGuarded("bspc", [&] { return run(options); });
}
