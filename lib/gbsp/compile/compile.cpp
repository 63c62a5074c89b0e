#include "gbsp/compile/compile.h"

#include "gbsp/bsp/prepare.h"
#include "gbsp/portals/cells.h"
#include "gbsp/space/fill.h"
#include "gbsp/space/leaves.h"

namespace gbsp {

namespace {

// The build's options from the compile options, its progress going to the context.
BuildOptions buildOptions(const CompileOptions& options, const SplitterChooser& chooser, Context& context) {
  BuildOptions build;
  build.weights = options.weights();
  build.chooser = &chooser;
  build.threads = options.threads;
  build.progress = [&context](uint64_t placed, uint64_t total) { context.progress(Stage::Build, placed, total); };
  return build;
}

entity::EntityLump compileEntityLump(const CompileInput& input, const Map& map, const CompileOptions& options,
                                     Diagnostics& diagnostics) {
  entity::EntitySources sources;
  sources.manifestFile = input.manifestFile;
  sources.manifestText = input.manifestText;
  sources.plugins = input.plugins;
  if (options.mapEntities) sources.map = &map;
  entity::ManifestOptions manifestOptions;
  manifestOptions.allowUnknownClasses = options.allowUnknownClasses;
  return entity::compileEntities(sources, manifestOptions, diagnostics);
}

// The file's optional lumps, each encoded by the .gbsp codec: a GbspFile of what the stages
// gave (its tree aside: the tools stream it, encodeGbsp(tree, lumps, sink)).
std::vector<ExtraLump> optionalLumps(const CompileOutput& out, const CompileInput& input) {
  GbspFile file;
  if (!out.entities.empty()) file.entities = out.entities;
  file.visibility = out.visibility;
  for (const Model& model : out.models) file.models.push_back(Submodel{model.entity, model.origin, model.tree});
  if (!input.provenance.empty()) file.provenance = provenanceText(input.provenance);
  return encodeOptionalLumps(file);
}

// Frees the faces of every brush: after preparation the prepared polygons are the only copy
// the build needs (a lower peak on large maps).
void releaseFaces(Map& map) {
  for (Brush& brush : map.brushes) std::vector<Face>().swap(brush.faces);
}

// The clusters and PVS of a sealed level's inside leaves (an unsealed level has no inside to see).
Visibility visibilityOf(CompileOutput& out, const CompileOptions& options, Context& context,
                        const std::string& sourceFile, VisReport& report) {
  Diagnostics& diagnostics = context.diagnostics();
  VisOptions vis;
  if (!parseVisMode(options.vis, vis.mode)) throw std::invalid_argument("unknown vis mode '" + options.vis + "'");
  vis.epsilon = out.tree.epsilon;
  vis.threads = options.threads;
  vis.maxFlowSteps = options.visLimit;
  vis.progress = [&context](uint64_t done, uint64_t total) { context.progress(Stage::Vis, done, total); };
  out.visInput = visInput(out.tree, out.portals, out.seal.inside);
  Visibility visibility = computeVisibility(out.visInput, vis, &report);
  if (report.floodAbandoned) {
    diagnostics.warn(sourceFile, 0, "",
                     "the might-see flood passed " + std::to_string(vis.maxFloodTests) +
                         " portal pairs tested (the limit); every vis cluster sees every other (conservative)");
  }
  if (report.flowAbandoned) {
    diagnostics.warn(sourceFile, 0, "",
                     "the portal flow passed --vis-limit (" + std::to_string(options.visLimit) +
                         " clusters entered); the PVS is the fast mode's (conservative, looser)");
  }
  return visibility;
}

// T-junctions repaired in the world and in each submodel (lib/gbsp/space/tjunctions.h).
void repairAllTJunctions(CompileOutput& out, uint32_t threads) {
  out.tjunctions = repairTJunctions(out.tree, threads);
  for (Model& model : out.models) model.tjunctions = repairTJunctions(model.tree, threads);
}

VerifyOptions verifyOptions(const CompileOutput& out) {
  VerifyOptions verify;
  if (!out.visibility.empty()) verify.visibility = &out.visibility;
  return verify;
}

}  // namespace

std::vector<LeakSource> leakSources(const entity::EntityLump& entities) {
  std::vector<LeakSource> sources;
  for (const entity::Entity& e : entities.entities) {
    const Vec3 origin{e.origin[0], e.origin[1], e.origin[2]};
    if (e.classname == "worldspawn" || (origin.x == 0.0 && origin.y == 0.0 && origin.z == 0.0)) continue;
    std::string name = e.classname.empty() ? std::string("entity") : e.classname;
    if (!e.name.empty()) name += " \"" + e.name + "\"";
    name += " at (" + formatNumber(origin.x) + " " + formatNumber(origin.y) + " " + formatNumber(origin.z) + ")";
    sources.push_back({std::move(name), origin});
  }
  return sources;
}

ExtraLump provenanceLump(const std::vector<std::pair<std::string, std::string>>& entries) {
  const std::string text = provenanceText(entries);
  return ExtraLump{uint32_t(LumpType::Provenance), 1, std::vector<uint8_t>(text.begin(), text.end())};
}

std::unique_ptr<SplitterChooser> makeChooser(const CompileOptions& options) {
  return makeChooser(options.chooser, options.sampledConfig());
}

CompileOutput compile(Context& context, CompileInput input, const CompileOptions& options) {
  Diagnostics& diagnostics = context.diagnostics();
  const std::unique_ptr<SplitterChooser> named = options.chooserObject ? nullptr : makeChooser(options);
  const SplitterChooser* chooser = options.chooserObject ? options.chooserObject : named.get();
  if (!chooser) throw std::invalid_argument("unknown splitter chooser '" + options.chooser + "'");
  CompileOutput out;
  out.inputFiles = input.map.inputFiles;

  Map map = runStage(context, Stage::Merge, [&] {
    return options.merge ? mergeCoplanarTriangles(std::move(input.map), &out.merge) : std::move(input.map);
  });
  std::vector<ModelSource> submodels = takeSubmodels(map);  // brush entities leave the world (models.h)
  out.entities =
      runStage(context, Stage::Entities, [&] { return compileEntityLump(input, map, options, diagnostics); });
  PreparedInput prepared = runStage(context, Stage::Prepare, [&] { return prepareInput(map, diagnostics); });
  releaseFaces(map);
  out.inputFaces = prepared.inputFaces;
  out.droppedFaces = prepared.droppedFaces;
  out.repairedFaces = prepared.repairedFaces;
  out.tree = runStage(context, Stage::Build, [&] {
    return buildTree(std::move(prepared), buildOptions(options, *chooser, context), &out.build);
  });
  out.leaves = runStage(context, Stage::Leaves, [&] { return assignLeafContents(out.tree); });
  out.portals = runStage(context, Stage::Portals, [&] {
    PortalGraph graph = buildPortals(out.tree);
    out.portalCount = graph.portals.size();
    if (options.leafVolumes) out.leafVolumes = leafVolumes(graph);
    return graph;
  });
  out.seal = runStage(context, Stage::Seal, [&] {
    SealCheck seal = checkSeal(out.tree, out.portals, leakSources(out.entities));
    for (uint32_t s : seal.strays) {
      diagnostics.warn(map.sourceFile, 0, "",
                       seal.sources[s].name + " lies beyond the level's bounds; not checked for leaks");
    }
    if (!seal.checked && seal.sourcesInWalls > 0) {
      diagnostics.warn(map.sourceFile, 0, "",
                       "every entity within the level's bounds lies inside a solid (" +
                           std::to_string(seal.sourcesInWalls) +
                           " of them); the level is not checked for leaks and not filled");
    }
    return seal;
  });
  const bool sealed = out.seal.checked && !out.seal.leak.leaked;
  auto releasePortals = [&] {  // their last reader has run (the seal, or the vis of a sealed level)
    if (!options.keepPortals)
      runStage(context, Stage::Portals, [&] { out.portals = PortalGraph{out.portals.box, {}, {}}; });
  };
  if (!sealed) releasePortals();
  if (options.fill) {
    out.fill = runStage(context, Stage::Fill, [&] {
      return fillAndHide(out.tree, sealedOutside(out.tree, out.seal, options.fillUnreached), options.cut);
    });
  }
  if (sealed) {
    out.visibility =
        runStage(context, Stage::Vis, [&] { return visibilityOf(out, options, context, map.sourceFile, out.vis); });
    releasePortals();
  }
  if (!submodels.empty()) {
    out.models = runStage(context, Stage::Models, [&] {
      std::vector<Model> models = buildModels(context, std::move(submodels), buildOptions(options, *chooser, context));
      if (options.mapEntities) nameModelsInEntityLump(models, mapEntityNumbers(map), out.entities);
      return models;
    });
  }
  if (options.tjunctions) runStage(context, Stage::TJunctions, [&] { repairAllTJunctions(out, options.threads); });
  if (options.verify) {
    out.verify = runStage(context, Stage::Verify, [&] {
      for (Model& model : out.models) model.verify = verifyTree(model.tree);
      return verifyTree(out.tree, verifyOptions(out));
    });
  }
  out.lumps = runStage(context, Stage::Lumps, [&] { return optionalLumps(out, input); });
  return out;
}

bool CompileOutput::verified() const {
  if (verify && !verify->ok()) return false;
  for (const Model& model : models) {
    if (model.verify && !model.verify->ok()) return false;
  }
  return true;
}

CompileOutput compileMap(Map map, const CompileOptions& options, Diagnostics& diagnostics) {
  Context context(&diagnostics);
  CompileInput input;
  input.map = std::move(map);
  return compile(context, std::move(input), options);
}

CompileOptions unmergedOptions(const BuildOptions& build) {
  CompileOptions options;
  options.merge = false;
  options.fill = false;
  options.tjunctions = false;
  options.splitWeight = build.weights.split;
  options.balanceWeight = build.weights.balance;
  options.coplanarWeight = build.weights.coplanar;
  options.axialBonus = build.weights.axial;
  options.threads = build.threads;
  options.chooserObject = build.chooser;
  return options;
}

}  // namespace gbsp
