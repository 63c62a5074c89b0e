// bspinfo: statistics, lump table, drawing orders, pictures, checks and the entity lump of a
// .gbsp file. Each output is one file of tools/bspinfo/ with its runX(options, file).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "bspinfo/bspinfo_options.h"
#include "bspinfo/draw_order.h"
#include "bspinfo/entities.h"
#include "bspinfo/html_output.h"
#include "bspinfo/pictures.h"
#include "bspinfo/query_cli.h"
#include "bspinfo/statistics.h"
#include "bspinfo/verify_report.h"
#include "common/command_line.h"
#include "common/depfile.h"
#include "common/outputs.h"
#include "common/process.h"
#include "common/tool_common.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/io/file_io.h"

namespace {

using namespace gbsp;
using namespace gbsp::tools;

int run(const BspinfoOptions& options) {
  GbspFile file;
  const DecodeStatus status = decodeGbsp(readFileBytes(options.input), file);
  if (!status.ok) throwInputError(options.input, 0, "", status.message);
  // Queries are answered alone (checkCombinations refuses another stdout output with them).
  if (options.query.requested()) return runQueries(options.query, options.input, file);
  if (options.svgLeaves == "visible") {
    if (file.visibility.empty()) {
      printStderr(
          "bspinfo: error: --svg-leaves visible needs the file's visibility lump, and {} has none (a sealed level "
          "compiled with --vis fast or full has one; --svg-leaves contents needs none)\nRun with --help for more "
          "information.\n",
          options.input);
      return kExitUsage;
    }
  }
  // --verify and --entities / --fsm run before any file is written: a violation or a bad
  // entity lump writes nothing.
  int code = kExitSuccess;
  std::string text;
  if (options.verify) text = runVerify(options, file, code);
  if (options.entities || !options.fsm.empty()) text = runEntities(options, file);
  // The files are written together: all committed, or none (tools/common/outputs.h).
  OutputSet outputs;
  const bool ownsStdout = runPictures(options, file, outputs);
  if (options.depfile) {
    // The point file read: --pointfile's, or the one --html found beside the input.
    const std::string pts = !options.pointfile.empty() ? options.pointfile
                            : options.html.empty()     ? std::string()
                                                       : pointfileBeside(options.input, file);
    outputs.add(depfilePath(options.outputs().front(), options.depfileOut),
                formatDepfile(options.outputs().front(), pts.empty() ? std::vector<std::string>{options.input}
                                                                     : std::vector<std::string>{options.input, pts}));
  }
  if (code == kExitSuccess) {
    outputs.commit();
    for (const std::string& path : options.outputs()) {
      if (!options.quiet) printStderr("bspinfo: wrote {}\n", path);
    }
  }
  if (!text.empty()) {
    fmt::print("{}", text);
    return code;
  }
  if (!options.eye.empty()) {
    runDrawOrder(options, file);
    return kExitSuccess;
  }
  if (ownsStdout || !options.outputs().empty()) return kExitSuccess;
  runStatistics(options, file);
  return kExitSuccess;
}

[[noreturn]] void stdoutError(int error) {
  throw Error(ErrorKind::Io, Diagnostic{Severity::Error, "standard output", 0, "",
                                        std::string("cannot write: ") + std::strerror(error)});
}

// run(), then stdout flushed and checked: a write to stdout that failed (`>/dev/full`, a
// closed stdout) is an I/O error (exit 5), never a silent success.
int runChecked(const BspinfoOptions& options) {
  int code = kExitSuccess;
  try {
    code = run(options);
  } catch (const std::filesystem::filesystem_error&) {
    throw;
  } catch (const std::system_error& error) {  // fmt::print on stdout
    if (!std::ferror(stdout)) throw;          // not a failed write to stdout
    stdoutError(error.code().value());
  }
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) stdoutError(errno != 0 ? errno : EIO);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  prepareProcess();
  BspinfoOptions options;
  CLI::App app{"bspinfo: statistics, drawing orders, pictures, checks and the entity lump of a .gbsp file", "bspinfo"};
  addBspinfoOptions(app, options);
  const std::vector<std::string> arguments = makeStyleArguments(argc, argv);
  std::vector<const char*> argumentPointers;
  for (const std::string& a : arguments) argumentPointers.push_back(a.c_str());
  try {
    app.parse(int(argumentPointers.size()), argumentPointers.data());
    checkBspinfoOptions(app, options);
  } catch (const CLI::ParseError& error) {
    return reportParseError("bspinfo", app, error) == 0 ? kExitSuccess : kExitUsage;
  }
  if (options.verbose) printEffectiveOptions("bspinfo", app, int(argumentPointers.size()), argumentPointers.data());
  // An output that is the input or another output: a usage error, before any work; one that
  // cannot be written (a missing folder): an I/O error, before any work too.
  std::vector<RolePath> outputs;
  {
    if (!options.svg.empty()) outputs.push_back({"picture (--svg)", options.svg});
    if (!options.gltf.empty()) outputs.push_back({"glTF export (--export-gltf)", options.gltf});
    if (!options.html.empty()) outputs.push_back({"viewer page (--html)", options.html});
    if (!options.canonicalDump.empty() && options.canonicalDump != "-") {
      outputs.push_back({"canonical dump (--canonical-dump)", options.canonicalDump});
    }
    if (options.depfile) {
      outputs.push_back({"depfile (-MD/-MF)", depfilePath(options.outputs().front(), options.depfileOut)});
    }
    std::vector<RolePath> inputs{{"input", options.input}};
    if (!options.pointfile.empty()) inputs.push_back({"point file (--pointfile)", options.pointfile});
    if (!options.html.empty() && options.pointfile.empty()) {
      inputs.push_back({"point file beside the input (--html)", besidePointfilePath(options.input)});
    }
    if (const auto collision = findPathCollision(inputs, outputs)) {
      printStderr("bspinfo: error: {}\nRun with --help for more information.\n", *collision);
      return kExitUsage;
    }
  }
  return runGuarded("bspinfo", [&] {
    checkOutputDestinations(outputs);
    return runChecked(options);
  });
}
