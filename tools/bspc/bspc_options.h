// bspc's command line: the tool's own options, and the compiler's from the library's table
// (lib/gbsp/compile/options.h), so that help, -v, provenance and the driver cannot disagree.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "common/outputs.h"
#include "gbsp/compile/compile.h"
#include "gbsp/compile/options.h"

namespace gbsp::tools {

struct BspcOptions {
  std::string input;
  std::string output;     // -o (default: the input's name with .gbsp)
  std::string statsJson;  // --stats-json FILE
  bool werror = false;
  bool quiet = false;
  bool verbose = false;              // -v: print the effective options
  bool depfile = false;              // -MD: write a depfile (target: every input read)
  std::string depfileOut;            // -MF FILE (default: the output + ".d"); implies -MD
  std::string depfileTarget;         // -MT TARGET: the depfile's target (default: the output)
  std::string format;                // --format: obj, gltf, glb or map (default: by the input's extension)
  bool provenance = true;            // write the Provenance lump (tool version and options)
  std::string entities;              // --entities FILE (default: <map>.ents.json when it exists)
  std::vector<std::string> plugins;  // --plugin LIB, repeatable
  int scene = -1;                    // --scene N: the glTF scene to read (-1: the default scene)
  bool allowLeak = false;            // --allow-leak: write a leaking level anyway, with a warning
  std::string prt;                   // --prt FILE: the portals of the sealed level (PRT1)
  CompileOptions compile;            // every option of the driver
};

// Declares every option on `app`, bound to `options`.
void addBspcOptions(CLI::App& app, BspcOptions& options);

// After parsing: defaults that depend on other options (-o, -MF implying -MD); a usage
// error message when a path option is empty or an output collides with an input, else "".
std::string finishBspcOptions(BspcOptions& options, const CLI::App& app);

// The files the run reads (as far as known before reading) and writes, each with its role.
std::vector<RolePath> bspcInputs(const BspcOptions& options);
std::vector<RolePath> bspcOutputs(const BspcOptions& options);

// Where the leak path goes: the output's name with .pts for .gbsp (TrenchBroom looks there).
std::string pointfilePath(const BspcOptions& options);

// The provenance lump's entries: tool, version, the options that shape the tree, scene.
std::vector<std::pair<std::string, std::string>> bspcProvenance(const BspcOptions& options);

// The map, and what the driver needs besides it: the entity manifest (named, or found
// beside the map), the plugins' descriptors (each read in a child process), the provenance.
CompileInput readBspcInput(const BspcOptions& options, Diagnostics& diagnostics);

// Every file the run read: the depfile's prerequisites, and what no output may replace.
std::vector<std::string> bspcFilesRead(const BspcOptions& options, const CompileInput& input);

}  // namespace gbsp::tools
