// bspc: compiles brushes (OBJ) into an autopartitioned BSP and writes a .gbsp file.
// Thin: parse options, call the library, map errors to exit codes.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <sys/resource.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "bsp/compile.h"
#include "common/outputs.h"
#include "common/pipeline.h"
#include "common/plugin_probe.h"
#include "common/process.h"
#include "entity/entity_lump.h"
#include "entity/manifest.h"
#include "entity/plugin.h"
#include "common/tool_common.h"
#include "gbsp/gbsp_format.h"
#include "io/file_io.h"
#include "map_input.h"
#include "mesh/merge_coplanar.h"
#include "verify/verify.h"

namespace {

using namespace gbsp;
using namespace gbsp::tools;

struct Options {
  std::string input;
  std::string output;
  std::string chooser = "sampled";
  double splitWeight = 3.0;
  double balanceWeight = 1.0;
  double coplanarWeight = 0.0;  // reward per polygon on the candidate plane
  double axialBonus = 0.0;      // bonus for planes perpendicular to an axis
  uint32_t candidates = SampledChooserConfig{}.candidates;
  uint32_t exhaustiveBelow = SampledChooserConfig{}.exhaustiveBelow;
  uint64_t exhaustiveWork = SampledChooserConfig{}.exhaustiveWork;
  uint32_t scoreSample = SampledChooserConfig{}.scoreSample;
  unsigned threads = 0;         // 0: all cores (never changes the output)
  std::string statsJson;        // --stats-json FILE
  bool werror = false;
  bool quiet = false;
  bool verify = false;          // --verify: run the exact oracle before writing
  bool verbose = false;         // -v: print the effective options
  bool depfile = false;         // -MD: write a depfile (target: every input read)
  std::string depfileOut;       // -MF FILE: where (default: the output + ".d"); implies -MD
  bool provenance = true;       // write the Provenance lump (tool version and options)
  std::string entities;         // --entities FILE (default: <map>.ents.json when it exists)
  std::vector<std::string> plugins;  // --plugin LIB: plugin libraries to load (only these)
  bool allowUnknownClasses = false;
  bool mapEntities = true;      // entities from the geometry source join the manifest's
  int scene = -1;               // --scene N: the glTF scene to read (-1: the default scene)
  bool merge = true;            // merge coplanar adjacent triangles before partitioning
};

// Entities, state machines and plugin descriptors (docs/entities.md): the manifest named by
// --entities or found beside the map, the map's own entities, the plugins named by --plugin.
struct EntityResult {
  entity::EntityLump lump;
  std::string manifestPath;  // empty when there is none
};

EntityResult compileMapEntities(const Options& options, const Map& map, Diagnostics& diagnostics) {
  EntityResult result;
  entity::EntitySources sources;
  result.manifestPath = options.entities;
  if (result.manifestPath.empty()) {
    const std::string beside = entity::defaultManifestPath(options.input);
    std::error_code error;
    if (std::filesystem::is_regular_file(beside, error)) result.manifestPath = beside;
  }
  if (!result.manifestPath.empty()) {
    sources.manifestFile = result.manifestPath;
    sources.manifestText = readFileText(result.manifestPath);
  }
  if (options.mapEntities) sources.map = &map;
  for (const std::string& plugin : options.plugins) {
    sources.plugins.push_back({plugin, probePluginLibrary(plugin)});  // in a child process
  }
  entity::ManifestOptions manifestOptions;
  manifestOptions.allowUnknownClasses = options.allowUnknownClasses;
  result.lump = entity::compileEntities(sources, manifestOptions, diagnostics);
  return result;
}

// What goes into the Provenance lump: the tool, its version and the options that shape the
// tree. Nothing that varies between runs of the same command (time, paths, thread count).
std::vector<std::pair<std::string, std::string>> provenanceEntries(const Options& options) {
  return {{"tool", "bspc"},
          {"version", GBSP_VERSION},
          {"chooser", options.chooser},
          {"split-weight", formatNumber(options.splitWeight)},
          {"balance-weight", formatNumber(options.balanceWeight)},
          {"coplanar-weight", formatNumber(options.coplanarWeight)},
          {"axial-bonus", formatNumber(options.axialBonus)},
          {"candidates", std::to_string(options.candidates)},
          {"exhaustive-below", std::to_string(options.exhaustiveBelow)},
          {"exhaustive-work", std::to_string(options.exhaustiveWork)},
          {"score-sample", std::to_string(options.scoreSample)},
          {"merge", options.merge ? "on" : "off"},
          {"scene", std::to_string(options.scene)}};
}

// The .gbsp encoder's byte sink over one of the run's temporary files.
class WriterSink final : public ByteSink {
 public:
  explicit WriterSink(AtomicFileWriter& file) : file_(file) {}
  void append(std::span<const uint8_t> data) override { file_.append(data); }
  void overwrite(uint64_t offset, std::span<const uint8_t> data) override { file_.overwrite(offset, data); }

 private:
  AtomicFileWriter& file_;
};

// The files this run writes, with the option that names each (for messages).
std::vector<RolePath> outputPaths(const Options& options) {
  std::vector<RolePath> outputs{{"output (-o)", options.output}};
  if (!options.statsJson.empty()) outputs.push_back({"statistics file (--stats-json)", options.statsJson});
  if (options.depfile) outputs.push_back({"depfile (-MD/-MF)", depfilePath(options.output, options.depfileOut)});
  return outputs;
}

// The files this run reads, as far as they are known before reading the map (glTF external
// buffers are added once the map is read).
std::vector<RolePath> inputPaths(const Options& options) {
  std::vector<RolePath> inputs{{"input", options.input}};
  if (!options.entities.empty()) {
    inputs.push_back({"entity manifest (--entities)", options.entities});
  } else {
    inputs.push_back({"entity manifest", entity::defaultManifestPath(options.input)});
  }
  for (const std::string& plugin : options.plugins) inputs.push_back({"plugin (--plugin)", plugin});
  return inputs;
}

// An output that is an input or another output: a usage error (exit 2), before any work.
bool reportPathCollision(const std::vector<RolePath>& inputs, const Options& options) {
  const std::optional<std::string> collision = findPathCollision(inputs, outputPaths(options));
  if (!collision) return false;
  printStderr("bspc: error: {}\nRun with --help for more information.\n", *collision);
  return true;
}

std::string defaultOutput(const std::string& input) {
  const size_t slash = input.find_last_of('/');
  const size_t dot = input.find_last_of('.');
  const std::string stem = (dot == std::string::npos || (slash != std::string::npos && dot < slash)) ? input : input.substr(0, dot);
  return stem + ".gbsp";
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Peak resident memory of this process so far, in MiB (getrusage: ru_maxrss is in KiB on Linux).
// User + system CPU seconds of this process so far (all threads).
double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double peakMemoryMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

int compile(const Options& options) {
  const auto startTotal = std::chrono::steady_clock::now();
  Progress progress("bspc", !options.quiet);
  progress.stage("reading " + options.input);
  Diagnostics diagnostics;
  auto start = std::chrono::steady_clock::now();
  Map inputMap = readMapFile(options.input, InputOptions{options.scene}, diagnostics);
  const double readSeconds = secondsSince(start);
  // Triangles (glTF, triangulated OBJ) back into convex polygons: fewer input polygons,
  // fewer splits (lib/mesh/merge_coplanar.h).
  start = std::chrono::steady_clock::now();
  MergeReport mergeReport;
  Map map = options.merge ? mergeCoplanarTriangles(std::move(inputMap), &mergeReport) : std::move(inputMap);
  const bool hasBrushes = !map.brushes.empty();
  const double mergeSeconds = secondsSince(start);
  if (options.merge && mergeReport.inputTriangles > 0 && !options.quiet) {
    printStderr("bspc: merged {} input triangles into {} polygons ({} other faces kept)\n",
               mergeReport.inputTriangles, mergeReport.mergedPolygons, mergeReport.otherFaces);
  }
  const EntityResult entities = compileMapEntities(options, map, diagnostics);

  CompileOptions compileOptions;
  compileOptions.build.weights =
      SplitWeights{options.balanceWeight, options.splitWeight, options.coplanarWeight, options.axialBonus};
  compileOptions.build.threads = options.threads;
  std::unique_ptr<SplitterChooser> chooser;
  if (options.chooser == "first") chooser = std::make_unique<FirstPolygonChooser>();
  else if (options.chooser == "exhaustive") chooser = std::make_unique<ExhaustiveChooser>();
  else {
    chooser = std::make_unique<SampledChooser>(
        SampledChooserConfig{options.candidates, options.exhaustiveBelow, options.exhaustiveWork, options.scoreSample});
  }
  compileOptions.build.chooser = chooser.get();

  progress.stage("building tree");
  CompileResult result;
  double compileCpuSeconds = 0.0;  // prepare + build, all threads
  try {
    const double cpuBefore = cpuSeconds();
    // Without --verify nothing needs the faces after preparation: let the build free them.
    result = options.verify ? compileMap(map, compileOptions, diagnostics)
                            : compileMap(std::move(map), compileOptions, diagnostics);
    compileCpuSeconds = cpuSeconds() - cpuBefore;
  } catch (const Error&) {
    printDiagnostics("bspc", diagnostics);  // the warnings that led up to the error first
    throw;
  }
  progress.finish();
  printDiagnostics("bspc", diagnostics);
  if (options.werror && diagnostics.warningCount() > 0) {
    printStderr("bspc: error: {} warning(s) treated as errors (--werror); {} not written\n",
               diagnostics.warningCount(), options.output);
    return kExitBadInput;
  }
  if (!hasBrushes || result.tree.empty()) {
    throwInputError(options.input, 0, "", "the map has no usable faces (nothing to compile)");
  }

  double verifySeconds = 0.0;
  VerifyReport verifyReport;
  // Timings, counts and peak memory of this run (docs/cli.md); not part of the output. Also
  // written when verification fails, so that a CI log has the statistics of the failing build.
  auto statistics = [&](uint64_t outputBytes, double writeSeconds) {
    nlohmann::ordered_json stats;
    stats["input"] = options.input;
    stats["chooser"] = chooser->name();
    stats["threads"] = options.threads;
    stats["seconds"] = {{"read", readSeconds},
                        {"merge", mergeSeconds},
                        {"prepare", result.prepareSeconds},
                        {"build", result.buildSeconds},
                        {"write", writeSeconds},
                        {"verify", verifySeconds},
                        {"total", secondsSince(startTotal)}};
    stats["counts"] = {{"inputTriangles", mergeReport.inputTriangles},
                       {"mergedPolygons", mergeReport.mergedPolygons},
                       {"inputFaces", result.inputFaces},
                       {"polygons", result.tree.sourcePolygons.size()},
                       {"planes", result.tree.planes.size()},
                       {"nodes", result.tree.nodes.size()},
                       {"fragments", result.tree.fragments.size()},
                       {"vertices", result.tree.vertices.size()},
                       {"splits", result.build.splits},
                       {"droppedSlivers", result.build.droppedSlivers},
                       {"reclassifiedSplits", result.build.reclassifiedSplits},
                       {"maxDepth", result.build.maxDepth},
                       {"outputBytes", outputBytes}};
    if (options.verify) {
      stats["verify"] = {{"violations", verifyReport.totalViolations},
                         {"classifications", verifyReport.classifications},
                         {"floatExactDisagreements", verifyReport.classificationDisagreements},
                         {"signDisagreements", verifyReport.signDisagreements},
                         {"expansionEvaluations", verifyReport.expansionEvaluations},
                         {"rationalEvaluations", verifyReport.exactEvaluations}};
    }
    stats["cpuSeconds"] = {{"prepareAndBuild", compileCpuSeconds}, {"total", cpuSeconds()}};
    stats["peakMemoryMiB"] = peakMemoryMiB();
    return stats.dump(2) + "\n";
  };

  // The exact oracle on the tree just built (docs/verify.md): any violation stops the run
  // before anything is written.
  if (options.verify) {
    start = std::chrono::steady_clock::now();
    verifyReport = verifyCompiled(map, result.tree);
    verifySeconds = secondsSince(start);
    if (!verifyReport.ok()) {
      printStderr("{}", formatVerifyReport(verifyReport, "bspc: verify: "));
      printStderr("bspc: error: the exact oracle found {} violation(s); {} not written\n",
                 verifyReport.totalViolations, options.output);
      if (!options.statsJson.empty()) {
        OutputSet statsOnly;
        statsOnly.add(options.statsJson, statistics(0, 0.0));
        statsOnly.commit();
      }
      return kExitVerifyFailed;
    }
    if (!options.quiet) printStderr("{}", formatVerifyReport(verifyReport, "bspc: verify: "));
  }

  std::vector<ExtraLump> extraLumps;
  if (!entities.lump.empty()) {
    extraLumps.push_back({static_cast<uint32_t>(LumpType::Entities), 1, entity::encodeEntityLump(entities.lump)});
  }
  if (options.provenance) extraLumps.push_back(provenanceLump(provenanceEntries(options)));
  std::vector<RolePath> readPaths = inputPaths(options);
  for (const std::string& path : map.inputFiles) readPaths.push_back({"input", path});
  if (reportPathCollision(readPaths, options)) return kExitUsage;
  // Every output of the run is committed together or not at all (tools/common/outputs.h):
  // the .gbsp, the statistics and the depfile each go to a temporary file first.
  OutputSet outputs;
  start = std::chrono::steady_clock::now();
  AtomicFileWriter& gbspFile = outputs.create(options.output);
  WriterSink gbspSink(gbspFile);
  const uint64_t outputBytes = encodeGbsp(result.tree, extraLumps, gbspSink);  // encoded as written
  gbspFile.finish();
  const double writeSeconds = secondsSince(start);
  if (!options.statsJson.empty()) {
    outputs.add(options.statsJson, statistics(outputBytes, writeSeconds));
  }
  if (options.depfile) {
    std::vector<std::string> inputs = map.inputFiles;
    if (inputs.empty()) inputs.push_back(options.input);
    if (!entities.manifestPath.empty()) inputs.push_back(entities.manifestPath);
    for (const std::string& plugin : options.plugins) inputs.push_back(plugin);
    outputs.add(depfilePath(options.output, options.depfileOut), formatDepfile(options.output, inputs));
  }
  outputs.commit();
  if (!options.quiet) {
    printStderr("bspc: {} -> {}: {} brushes, {} polygons, {} fragments, {} nodes, depth {}\n", options.input,
               options.output, result.tree.brushes.size(), result.tree.sourcePolygons.size(),
               result.tree.fragments.size(), result.tree.nodes.size(), result.build.maxDepth);
  }
  return kExitSuccess;
}

}  // namespace

// A finite number >= 0 (CLI::NonNegativeNumber lets "nan" through: every comparison with NaN
// is false).
const CLI::Validator kFiniteNonNegative(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      errno = 0;
      const double value = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || errno == ERANGE) {
        return "'" + text + "' is not a finite number";
      }
      if (value < 0.0) return "'" + text + "' is negative (expected a number >= 0)";
      return "";
    },
    "NONNEGATIVE");

int main(int argc, char** argv) {
  prepareProcess();
  // The plugin probe (tools/common/plugin_probe.h): this program run again by itself.
  if (argc == 3 && std::string_view(argv[1]) == kProbePluginArgument) return runPluginProbe(argv[2]);
  Options options;
  CLI::App app{"bspc: compile brushes into an autopartitioned BSP (.gbsp)", "bspc"};
  app.option_defaults()->always_capture_default();
  app.footer(kExitCodeHelp);
  app.set_version_flag("--version", std::string("bspc (gbsp) ") + GBSP_VERSION);
  app.add_option("input", options.input, "map to compile (.obj, .gltf, .glb or .map)")->required();
  app.add_option("--scene", options.scene, "glTF: the scene to read (default: the file's default scene)")
      ->check(kFiniteNonNegative);
  app.add_flag("!--no-merge", options.merge,
               "keep input triangles as they are (default: merge coplanar adjacent triangles of a brush)");
  app.add_option("-o,--output", options.output, "output .gbsp file (default: the input's name with .gbsp)");
  app.add_option("--chooser", options.chooser,
                 "splitter chooser: sampled (default: the seed's exhaustive scoring on small nodes, K candidates on "
                 "large ones), exhaustive (the seed's, every node) or first")
      ->check(CLI::IsMember({"sampled", "exhaustive", "first"}))
      ->envname("GBSP_CHOOSER");
  app.add_option("--split-weight", options.splitWeight, "weight W of each split polygon in the score (default 3)")
      ->check(kFiniteNonNegative)
      ->envname("GBSP_SPLIT_WEIGHT");
  app.add_option("--balance-weight", options.balanceWeight, "weight of |back - front| in the score (default 1)")
      ->check(kFiniteNonNegative)
      ->envname("GBSP_BALANCE_WEIGHT");
  app.add_option("--coplanar-weight", options.coplanarWeight,
                 "reward per polygon lying on the candidate plane, subtracted from the score (default 0)")
      ->check(kFiniteNonNegative);
  app.add_option("--axial-bonus", options.axialBonus,
                 "bonus subtracted from the score of axis-aligned planes (default 0)")
      ->check(kFiniteNonNegative);
  app.add_option("--candidates", options.candidates, "sampled chooser: planes scored at a large node (K, default 64)")
      ->check(CLI::Range(1u, 1000000u));
  app.add_option("--exhaustive-below", options.exhaustiveBelow,
                 "sampled chooser: nodes with at most this many distinct planes score them all (default 256)");
  app.add_option("--exhaustive-work", options.exhaustiveWork,
                 "sampled chooser: nodes where distinct planes x polygons is at most this also score every plane "
                 "(default " + std::to_string(SampledChooserConfig{}.exhaustiveWork) + "; 0: off)");
  app.add_option("--score-sample", options.scoreSample,
                 "sampled chooser: nodes with more polygons score against this many of them (default 8192; 0: all)");
  app.add_option("--threads", options.threads, "worker threads (default 0: all cores); the output never depends on it")
      ->check(CLI::Range(0u, 1024u));
  app.add_option("--stats-json", options.statsJson,
                 "write the time of each stage, counts and peak memory to FILE (JSON)");
  app.add_flag("--werror", options.werror, "treat warnings as errors (exit 3, nothing written)");
  app.add_flag("-q,--quiet", options.quiet, "print nothing but diagnostics");
  app.add_flag("--verify", options.verify,
               "check the tree with the exact oracle before writing (docs/verify.md); violations: exit 4, nothing written");
  app.add_flag("-v,--verbose", options.verbose, "print the effective options and where each came from");
  app.add_flag("--MD", options.depfile, "-MD: write a Make/Ninja depfile listing every input read");
  app.add_option("--MF", options.depfileOut, "-MF FILE: the depfile's path (default: OUTPUT.d); implies -MD");
  app.add_flag("!--no-provenance", options.provenance, "leave out the provenance lump (tool version, options)");
  app.add_option("--entities", options.entities,
                 "entity manifest (JSON, docs/entities.md; default: <map>.ents.json beside the map, when present)");
  app.add_option("--plugin", options.plugins,
                 "load plugin library LIB (.so) and record its descriptors; repeatable; only these are loaded");
  app.add_flag("--allow-unknown-classes", options.allowUnknownClasses,
               "accept entity classnames that no declared plugin class provides");
  app.add_flag("!--no-map-entities", options.mapEntities,
               "leave out the entities of the geometry source (glTF node extras, OBJ entity comments)");
  const std::vector<std::string> arguments = makeStyleArguments(argc, argv);
  std::vector<const char*> argumentPointers;
  for (const std::string& a : arguments) argumentPointers.push_back(a.c_str());
  try {
    app.parse(int(argumentPointers.size()), argumentPointers.data());
  } catch (const CLI::ParseError& error) {
    return reportParseError("bspc", app, error) == 0 ? kExitSuccess : kExitUsage;
  }
  for (const char* name : {"--output", "--MF", "--stats-json", "--entities", "--plugin"}) {
    const CLI::Option* option = app.get_option(name);
    for (const std::string& value : option->results()) {
      if (value.empty()) {
        printStderr("bspc: error: {}: the path is empty\nRun with --help for more information.\n", name);
        return kExitUsage;
      }
    }
  }
  if (!options.depfileOut.empty()) options.depfile = true;
  if (options.verbose) printEffectiveOptions("bspc", app, int(argumentPointers.size()), argumentPointers.data());
  if (options.output.empty()) options.output = defaultOutput(options.input);
  if (reportPathCollision(inputPaths(options), options)) return kExitUsage;
  // More threads than cores: raise TBB's process-wide limit for this run (the library never
  // changes it; without this the build would use at most one thread per core).
  std::optional<tbb::global_control> allowMoreThreads;
  if (options.threads > unsigned(tbb::info::default_concurrency())) {
    allowMoreThreads.emplace(tbb::global_control::max_allowed_parallelism, options.threads);
  }
  return runGuarded("bspc", [&] { return compile(options); });
}
