// The compiler, every stage in order, one line each (compile.cpp):
//
//   merge      lib/gbsp/mesh      coplanar adjacent triangles of a brush into convex polygons
//   entities   lib/gbsp/entity    manifest, map entities, plugin descriptors → the entity lump
//   prepare    lib/gbsp/bsp       validate and repair faces, tolerance, plane table
//   build      lib/gbsp/bsp       the autopartition (every splitter an input polygon's plane)
//   leaves     lib/gbsp/space     each leaf's contents: the strongest brush that holds its cell
//   portals    lib/gbsp/portals   the windings through which neighbouring leaves meet
//   seal       lib/gbsp/portals   the flood from outside the bounds: does it reach an entity?
//   fill       lib/gbsp/space     outside leaves flagged; fragments nothing visible faces removed
//   vis        lib/gbsp/vis       a sealed level's vis clusters, their portals and potentially visible set
//   models     lib/gbsp/compile   each brush entity's own tree (models.h), when the map has any
//   tjunctions lib/gbsp/space     the corners on a drawn neighbour's edge added to it (world and models)
//   verify     lib/gbsp/verify    the exact oracle on the tree, when asked for
//   lumps      lib/gbsp/gbspfile    the file's optional lumps: entities, visibility, models, provenance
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
  Tree tree;                     // the world, model 0
  std::vector<Model> models;     // the brush entities' submodels, models 1, 2, ... (compile/models.h)
  std::vector<ExtraLump> lumps;  // the optional lumps, in file order
  entity::EntityLump entities;
  std::vector<std::string> inputFiles;  // every file the reader read (Map::inputFiles)
  MergeReport merge;
  uint32_t inputFaces = 0;     // faces after merging, before preparation
  uint32_t droppedFaces = 0;   // degenerate faces removed
  uint32_t repairedFaces = 0;  // faces split into several polygons
  BuildReport build;
  LeafContentsReport leaves;
  PortalGraph portals;              // only its box without CompileOptions::keepPortals
  uint64_t portalCount = 0;         // portals.portals.size() when it was cut
  std::vector<double> leafVolumes;  // leafVolumes(portals) with CompileOptions::leafVolumes, else empty
  SealCheck seal;                   // seal.leak.leaked: the level is open to the void (the caller decides)
  FillReport fill;                  // outside leaves and hidden fragments (CompileOptions::fill)
  VisInput visInput;                // clusters and their portals: computed for a sealed level (even with vis none)
  Visibility visibility;            // empty unless the level is sealed and CompileOptions::vis is not none
  VisReport vis;
  TJunctionReport tjunctions;  // the world's T-junction repair (CompileOptions::tjunctions; each model has its own)
  std::optional<VerifyReport> verify;  // when CompileOptions::verify (the world; each model has its own)
  // Whether every verified tree (the world's and each model's) has no violation.
  bool verified() const;
};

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
