// bspinfo's command line: its options, their checks (what goes together, what needs what)
// and the files a run reads and writes.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bspinfo/query_cli.h"
#include "gbsp/geom/vec.h"

namespace gbsp::tools {

// Every JSON document bspinfo prints carries this (docs/schemas/). Version 2: a brush is
// always `brush` (its index) with `brush_name`.
constexpr int kJsonSchemaVersion = 2;

struct BspinfoOptions {
  std::string input;
  bool json = false;
  std::string eye;
  bool frontToBack = false;
  size_t top = 10;
  bool canonical = false;                                    // print the SHA-256 of the canonical bytes
  std::string canonicalDump;                                 // write the canonical bytes there ("-": stdout)
  std::string svg;                                           // write the top-down SVG there
  double svgCut = std::numeric_limits<double>::quiet_NaN();  // --svg-cut Z (NaN: mid-height)
  std::string svgLeaves;  // --svg-leaves contents|visible: draw the leaves' cross-sections under the plan
  bool dot = false;       // print the top levels of the tree in DOT
  uint32_t dotLevels = 4;
  std::string gltf;         // write the fragments as glTF (.gltf or .glb) there
  bool gltfLeaves = false;  // add the leaves of other contents than empty and solid to the glTF export
  std::string pointfile;    // draw this leak path (a .pts file) in the SVG, the glTF export and the page
  std::string html;         // write the viewer page there (bspinfo/html_output.h)
  bool quiet = false;
  bool verbose = false;
  bool depfile = false;
  std::string depfileOut;
  bool entities = false;  // print the entity lump as the canonical manifest
  std::string fsm;        // print state machine NAME as DOT
  bool verify = false;    // run the exact oracle on the file (docs/verify.md)
  QueryOptions query;     // --query, --point, --trace (bspinfo/query_cli.h)

  // The files this run writes, in order; the first is the depfile's target.
  std::vector<std::string> outputs() const {
    std::vector<std::string> out;
    for (const std::string* path : {&svg, &gltf, &html, &canonicalDump}) {
      if (!path->empty() && *path != "-") out.push_back(*path);
    }
    return out;
  }
};

// Declares every option on `app`, bound to `options`, with the help text's formatter.
void addBspinfoOptions(CLI::App& app, BspinfoOptions& options);

// After parsing: the values' own checks (an eye of three numbers, no empty path, -MF implying
// -MD) and the combinations (checkCombinations); throws CLI::ValidationError, a usage error.
void checkBspinfoOptions(const CLI::App& app, BspinfoOptions& options);

// --draw-order's X,Y,Z (CLI::ValidationError unless three finite numbers).
Vec3 parseEye(const std::string& text);

}  // namespace gbsp::tools
