// The whole compiler on one screen, one stage per line:
//   prepareInput  validate and repair faces, find the tolerance, build the plane table
//   buildTree     autopartition (the seed's BSPTSimplu, iterative)
//   computeStats  what bspinfo and --stats-json report
#pragma once

#include <string>

#include "bsp/build.h"
#include "bsp/stats.h"
#include "bsp/tree.h"
#include "map/diagnostics.h"
#include "map/map.h"

namespace gbsp {

struct CompileOptions {
  BuildOptions build;
};

struct CompileResult {
  Tree tree;
  BuildReport build;
  uint32_t inputFaces = 0;
  uint32_t droppedFaces = 0;
  uint32_t repairedFaces = 0;
  double prepareSeconds = 0.0;
  double buildSeconds = 0.0;
};

CompileResult compileMap(const Map& map, const CompileOptions& options, Diagnostics& diagnostics);

// The same, freeing the map's faces as soon as they are prepared (the build then holds the
// only copy of the geometry: a lower peak). The map's other fields stay as they were.
CompileResult compileMap(Map&& map, const CompileOptions& options, Diagnostics& diagnostics);

}  // namespace gbsp
