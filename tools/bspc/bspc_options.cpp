#include "bspc/bspc_options.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <type_traits>

#include "common/pipeline.h"
#include "common/plugin_probe.h"
#include "common/tool_common.h"
#include "gbsp/entity/manifest.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/io/file_io.h"

namespace gbsp::tools {

namespace {

constexpr const char* kStandardInputName = "<stdin>";
// A map read from standard input is held whole: at most this many bytes.
constexpr size_t kMaxStandardInputBytes = size_t(1) << 30;

bool standardOutputIsTerminal() { return isatty(STDOUT_FILENO) == 1; }

std::vector<uint8_t> readStandardInput() {
  std::vector<uint8_t> bytes;
  uint8_t buffer[1 << 16];
  for (;;) {
    const size_t n = std::fread(buffer, 1, sizeof buffer, stdin);
    if (bytes.size() + n > kMaxStandardInputBytes) {
      throw Error(ErrorKind::BadInput,
                  Diagnostic{Severity::Error, kStandardInputName, 0, "",
                             "standard input holds more than " + std::to_string(kMaxStandardInputBytes >> 20) +
                                 " MiB (the limit for a map read from standard input; name the file instead)"});
    }
    bytes.insert(bytes.end(), buffer, buffer + n);
    if (n < sizeof buffer) break;
  }
  if (std::ferror(stdin)) {
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, kStandardInputName, 0, "", "cannot read standard input"});
  }
  return bytes;
}

// A finite number in [minimum, maximum] (CLI11's own range check lets "nan" through).
CLI::Validator finiteNumberIn(double minimum, double maximum) {
  return CLI::Validator(
      [minimum, maximum](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || errno == ERANGE) {
          return "'" + text + "' is not a finite number";
        }
        if (value < minimum || value > maximum) {
          return "'" + text + "' is out of range (expected a number from " + formatNumber(minimum) +
                 (maximum < 1e300 ? " to " + formatNumber(maximum) : std::string(" up")) + ")";
        }
        return "";
      },
      "");
}

// One row of the library's table as a command-line option.
void addCompileOption(CLI::App& app, CompileOptions& options, const CompileOptionSpec& spec) {
  const std::string name = "--" + std::string(spec.name);
  std::string help(spec.help);
  std::visit(
      [&](auto field) {
        auto& value = options.*field;
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, bool>) {
          if (spec.negated) {
            app.add_flag_callback(
                name, [&value] { value = false; }, help);
          } else {
            app.add_flag(name, value, help);
          }
        } else {
          help += " (default: " + formatOptionValue(CompileOptions{}, spec) +
                  (spec.environment.empty() ? "" : "; environment: " + std::string(spec.environment)) + ")";
          CLI::Option* option = app.add_option(name, value, help);
          if constexpr (std::is_same_v<T, std::string>) {
            std::vector<std::string> choices(spec.choices.begin(), spec.choices.end());
            option->option_text("NAME")->check(CLI::IsMember(choices));
          } else {
            option->option_text(std::is_same_v<T, double> ? "NUMBER" : "N")
                ->check(finiteNumberIn(spec.minimum, spec.maximum));
          }
          if (!spec.environment.empty()) option->envname(std::string(spec.environment));
        }
      },
      spec.field);
}

std::string defaultOutput(const std::string& input) {
  const size_t slash = input.find_last_of('/');
  const size_t dot = input.find_last_of('.');
  const bool hasExtension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (hasExtension ? input.substr(0, dot) : input) + ".gbsp";
}

}  // namespace

void addBspcOptions(CLI::App& app, BspcOptions& options) {
  app.add_option("input", options.input, "map to compile (.obj, .gltf, .glb or .map; -: standard input, with --format)")
      ->required()
      ->option_text("MAP");
  app.add_option("-o,--output", options.output,
                 "the .gbsp file to write (default: the input's name with .gbsp; -: standard output)")
      ->option_text("FILE");
  app.add_option("--format", options.format,
                 "read the input as this format whatever its name says: obj, gltf, glb or map (needed for - and for "
                 "names without an extension)")
      ->option_text("FORMAT")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kInputFormats), std::end(kInputFormats))));
  app.add_option("--scene", options.scene, "glTF: the scene to read (default: the file's default scene)")
      ->option_text("N")
      ->check(finiteNumberIn(0, 1e9));
  for (const CompileOptionSpec& spec : compileOptionSpecs()) addCompileOption(app, options.compile, spec);
  app.add_option("--stats-json", options.statsJson,
                 "write the time of each stage, counts and peak memory to FILE (JSON, docs/cli.md)")
      ->option_text("FILE");
  app.add_flag("--werror", options.werror, "treat warnings as errors (exit 3, nothing written)");
  app.add_flag("-q,--quiet", options.quiet, "print nothing but diagnostics");
  app.add_flag("-v,--verbose", options.verbose,
               "print the effective options and where each came from, and each stage's seconds and peak memory");
  app.add_flag("--MD", options.depfile, "-MD: write a Make/Ninja depfile listing every input read");
  app.add_option("--MF", options.depfileOut, "-MF FILE: the depfile's path (default: OUTPUT.d); implies -MD")
      ->option_text("FILE");
  app.add_option("--MT", options.depfileTarget, "-MT TARGET: the depfile's target (default: OUTPUT); implies -MD")
      ->option_text("TARGET");
  app.add_flag_callback(
      "--no-provenance", [&options] { options.provenance = false; },
      "leave out the provenance lump (tool version, options)");
  app.add_option("--entities", options.entities,
                 "entity manifest (JSON, docs/entities.md; default: <map>.ents.json beside the map, when present)")
      ->option_text("FILE");
  app.add_flag("--allow-leak", options.allowLeak,
               "write a level that leaks anyway (unfilled), with a warning; without it a leak is exit 6 and only "
               "the point file is written");
  app.add_option("--prt", options.prt, "write the portals between the sealed level's leaves to FILE (PRT1 text)")
      ->option_text("FILE");
  app.add_option("--plugin", options.plugins,
                 "record the class descriptors of plugin library LIB (.so, read in a child process); repeatable")
      ->option_text("LIB");
}

std::string finishBspcOptions(BspcOptions& options, const CLI::App& app) {
  for (const char* name : {"--output", "--MF", "--MT", "--stats-json", "--entities", "--plugin", "--prt"}) {
    for (const std::string& value : app.get_option(name)->results()) {
      if (value.empty()) return std::string(name) + ": the path is empty";
    }
  }
  if (!options.depfileOut.empty() || !options.depfileTarget.empty()) options.depfile = true;
  if (options.input == "-" && options.format.empty()) {
    return "reading standard input (-) needs --format obj|gltf|glb|map";
  }
  if (options.output.empty()) {
    if (options.input == "-") return "reading standard input needs -o FILE (or -o - for standard output)";
    options.output = defaultOutput(options.input);
  }
  if (options.output == "-") {
    if (options.depfile && options.depfileOut.empty()) return "-MD with -o - needs -MF FILE (the depfile's path)";
    if (options.depfile && options.depfileTarget.empty())
      return "-MD with -o - needs -MT TARGET (the depfile's target)";
    if (standardOutputIsTerminal()) return "-o -: standard output is a terminal; redirect it to a file or a pipe";
  }
  return findPathCollision(bspcInputs(options), bspcOutputs(options)).value_or("");
}

std::vector<RolePath> bspcInputs(const BspcOptions& options) {
  std::vector<RolePath> inputs;
  if (options.input != "-") inputs.push_back({"input", options.input});
  if (!options.entities.empty()) {
    inputs.push_back({"entity manifest (--entities)", options.entities});
  } else if (options.input != "-") {
    inputs.push_back({"entity manifest", entity::defaultManifestPath(options.input)});
  }
  for (const std::string& plugin : options.plugins) inputs.push_back({"plugin (--plugin)", plugin});
  return inputs;
}

std::vector<RolePath> bspcOutputs(const BspcOptions& options) {
  std::vector<RolePath> outputs;
  if (options.output != "-") outputs.push_back({"output (-o)", options.output});
  if (!options.statsJson.empty()) outputs.push_back({"statistics file (--stats-json)", options.statsJson});
  if (options.depfile) outputs.push_back({"depfile (-MD/-MF)", depfilePath(options.output, options.depfileOut)});
  if (!options.prt.empty()) outputs.push_back({"portal file (--prt)", options.prt});
  if (!pointfilePath(options).empty()) outputs.push_back({"point file (written on a leak)", pointfilePath(options)});
  return outputs;
}

std::string pointfilePath(const BspcOptions& options) {
  // Beside the output, named after it; beside the input, named after it without its extension,
  // when the output is standard output; none when both are standard streams.
  if (options.output == "-" && options.input == "-") return "";
  if (options.output == "-") {
    const std::string named = defaultOutput(options.input);  // INPUT without its extension, .gbsp
    return named.substr(0, named.size() - 5) + ".pts";
  }
  const std::string& output = options.output;
  const bool gbsp = output.size() > 5 && output.compare(output.size() - 5, 5, ".gbsp") == 0;
  return (gbsp ? output.substr(0, output.size() - 5) : output) + ".pts";
}

std::vector<std::pair<std::string, std::string>> bspcProvenance(const BspcOptions& options) {
  if (!options.provenance) return {};
  std::vector<std::pair<std::string, std::string>> entries{{"tool", "bspc"}, {"version", GBSP_VERSION}};
  for (auto& entry : provenanceEntries(options.compile)) entries.push_back(std::move(entry));
  entries.emplace_back("scene", std::to_string(options.scene));
  return entries;
}

// The map, and what the driver needs besides it: the entity manifest (named, or found
// beside the map), the plugins' descriptors (each read in a child process), the provenance.
CompileInput readBspcInput(const BspcOptions& options, Diagnostics& diagnostics) {
  CompileInput input;
  const InputOptions inputOptions{options.scene, options.format, options.compile.threads};
  if (options.input == "-") {
    input.map = readMapBytes(readStandardInput(), kStandardInputName, ".", inputOptions, diagnostics);
    std::erase(input.map.inputFiles, std::string(kStandardInputName));  // no file a depfile could name
  } else {
    input.map = readMapFile(options.input, inputOptions, diagnostics);
  }
  input.manifestFile = options.entities;
  if (input.manifestFile.empty() && options.input != "-") {
    const std::string beside = entity::defaultManifestPath(options.input);
    std::error_code error;
    if (std::filesystem::is_regular_file(beside, error)) input.manifestFile = beside;
  }
  if (!input.manifestFile.empty()) input.manifestText = readFileText(input.manifestFile);
  for (const std::string& plugin : options.plugins) input.plugins.push_back({plugin, probePluginLibrary(plugin)});
  input.provenance = bspcProvenance(options);
  return input;
}

// Every file the run read: the depfile's prerequisites, and what no output may replace.
std::vector<std::string> bspcFilesRead(const BspcOptions& options, const CompileInput& input) {
  std::vector<std::string> files = input.map.inputFiles;
  if (files.empty() && options.input != "-") files.push_back(options.input);
  if (!input.manifestFile.empty()) files.push_back(input.manifestFile);
  for (const std::string& plugin : options.plugins) files.push_back(plugin);
  return files;
}

}  // namespace gbsp::tools
