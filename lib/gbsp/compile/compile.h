// The compiler, every stage in order, one line each (compile.cpp):
//
//   merge      lib/gbsp/mesh      coplanar adjacent triangles of a brush into convex polygons
//   entities   lib/gbsp/entity    manifest, map entities, plugin descriptors → the entity lump
//   then compileModel on the world, model 0:
//   prepare    lib/gbsp/bsp       validate and repair faces, tolerance, plane table
//   build      lib/gbsp/bsp       the autopartition (every splitter an input polygon's plane)
//   leaves     lib/gbsp/space     each leaf's contents: the strongest brush that holds its cell
//   portals    lib/gbsp/portals   the windings through which neighbouring leaves meet (the world's)
//   seal       lib/gbsp/portals   the flood from outside the bounds: does it reach an entity? (the world's)
//   fill       lib/gbsp/space     outside leaves flagged; fragments nothing visible faces removed
//   vis        lib/gbsp/vis       a sealed level's vis clusters, their portals and potentially visible set
//   tjunctions lib/gbsp/space     the corners on a drawn neighbour's edge added to it
//   verify     lib/gbsp/verify    the exact oracle on the tree, when asked for
//   models     lib/gbsp/compile   compileModel on each brush entity (models.h): prepare, build,
//                                 leaves, fill, tjunctions, verify of its own tree
//   lumps      lib/gbsp/compile   the file's optional lumps: entities, visibility, models, provenance
//
// bspc is this driver between reading the input and writing the file; the tests compile
// through it too. Every stage reports to the Context (diagnostics, timers, progress).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gbsp/bsp/build.h"
#include "gbsp/bsp/tree.h"
#include "gbsp/compile/context.h"
#include "gbsp/compile/models.h"
#include "gbsp/compile/options.h"
#include "gbsp/entity/entity_model.h"
#include "gbsp/entity/manifest.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/mesh/merge_coplanar.h"
#include "gbsp/model/map.h"
#include "gbsp/portals/portals.h"
#include "gbsp/space/fill.h"
#include "gbsp/space/leaves.h"
#include "gbsp/space/tjunctions.h"
#include "gbsp/verify/verify.h"
#include "gbsp/vis/vis.h"

namespace gbsp {

struct CompileInput {
  Map map;  // as read; the driver consumes it
  // The entity manifest's name and text (none when the name is empty) and the plugin
  // descriptors the program has read (tools read them in a child process). The map's own
  // entities join when CompileOptions::mapEntities is set.
  std::string manifestFile;
  std::string manifestText;
  std::vector<entity::LoadedPlugin> plugins;
  // The provenance lump's entries (docs/gbsp-format.md); empty: no provenance lump.
  std::vector<std::pair<std::string, std::string>> provenance;
};

struct CompileOutput {
  // Every model, the world first (models[0], its classname "worldspawn"), then the brush
  // entities' submodels 1, 2, ... (compile/models.h). Each holds the report of its stages.
  std::vector<Model> models;
  std::vector<ExtraLump> lumps;  // the optional lumps, in file order
  entity::EntityLump entities;
  std::vector<std::string> inputFiles;  // every file the reader read (Map::inputFiles)
  MergeReport merge;
  Model& world() { return models.front(); }
  const Model& world() const { return models.front(); }
  // Whether every verified tree (the world's and each model's) has no violation.
  bool verified() const;
};

// Compiles one model through the stages (the world, index 0, adds portals, the leak check
// from input.leakSources, the outside fill and vis; every stage of the world runs as a stage
// of `context`, a submodel's run quietly inside the caller's Stage::Models). Its brushes are
// moved by -input.origin first. Taken by value: the faces are released once prepared (a
// lower peak on large maps). Throws gbsp::Error for a world without usable faces; a submodel
// without faces gets faceLessTree.
Model compileModel(Context& context, ModelInput input, const CompileOptions& options);

// Compiles `input` with `options`, reporting to `context`. Throws gbsp::Error for input that
// cannot be compiled (no usable faces, a broken entity rule); a failed verification and a
// leak are not errors here: their reports are in CompileOutput::verify and ::seal, and the
// caller decides.
CompileOutput compile(Context& context, CompileInput input, const CompileOptions& options);

// The options' chooser (null: an unknown name). The driver uses it; bspc names it in its
// statistics.
std::unique_ptr<SplitterChooser> makeChooser(const CompileOptions& options);

// The leak check's sources: the entities of the lump that have an origin (every class but
// worldspawn, whose origin is not (0, 0, 0): an entity without an origin key has that one).
std::vector<LeakSource> leakSources(const entity::EntityLump& entities);

// The Provenance lump: UTF-8 text, one "key=value" line per entry, in the order given. It
// must hold nothing that varies between runs of the same command (no time, no absolute
// path, no thread count).
ExtraLump provenanceLump(const std::vector<std::pair<std::string, std::string>>& entries);

// The driver on a map alone, with a silent context: what most tests need. The defaults keep
// the input's polygons as they are (no merging), unlike bspc's.
CompileOutput compileMap(Map map, const CompileOptions& options, Diagnostics& diagnostics);
// The options that compile exactly what `build` describes: the input's polygons as they are
// (no merging) and every fragment drawn (no fill), the tree the build made.
CompileOptions unmergedOptions(const BuildOptions& build = {});

}  // namespace gbsp
