#include "gbsp/compile/compile.h"

#include "gbsp/bsp/prepare.h"
#include "gbsp/gbspfile/areas_lump.h"
#include "gbsp/model/contents.h"
#include "gbsp/portals/cells.h"
#include "gbsp/space/fill.h"
#include "gbsp/space/leaves.h"
#include "gbsp/vis/area_flood.h"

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
                                     Diagnostics& diagnostics, entity::EntityNumbers& numbers) {
  entity::EntitySources sources;
  sources.manifestFile = input.manifestFile;
  sources.manifestText = input.manifestText;
  sources.plugins = input.plugins;
  if (options.mapEntities) sources.map = &map;
  entity::ManifestOptions manifestOptions;
  manifestOptions.allowUnknownClasses = options.allowUnknownClasses;
  return entity::compileEntities(sources, manifestOptions, diagnostics, &numbers);
}

// The file's optional lumps, each encoded by the .gbsp codec: a GbspFile of what the stages
// gave (its tree aside: the tools stream it, encodeGbsp(tree, lumps, sink)).
std::vector<ExtraLump> optionalLumps(const CompileOutput& out, const CompileInput& input) {
  GbspFile file;
  if (!out.entities.empty()) file.entities = out.entities;
  file.visibility = out.world().visibility;
  file.areas = out.world().areas;
  file.brushQuake2Contents = brushQuake2Contents(out.world().tree);
  for (size_t k = 1; k < out.models.size(); ++k) {  // the world's tree is the file's own
    const Model& model = out.models[k];
    file.models.push_back(Submodel{model.entity, model.origin, model.tree});
  }
  if (!input.provenance.empty()) file.provenance = provenanceText(input.provenance);
  return encodeOptionalLumps(file);
}

// Frees the faces of every brush: after preparation the prepared polygons are the only copy
// the build needs (a lower peak on large maps).
void releaseFaces(Map& map) {
  for (Brush& brush : map.brushes) std::vector<Face>().swap(brush.faces);
}

// The clusters and PVS of a sealed level's inside leaves (an unsealed level has no inside to see).
Visibility visibilityOf(Model& out, const CompileOptions& options, Context& context, const std::string& sourceFile,
                        VisReport& report) {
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

VerifyOptions verifyOptions(const Model& model) {
  VerifyOptions verify;
  if (!model.visibility.empty()) verify.visibility = &model.visibility;
  return verify;
}

// Runs `body` as stage `stage` of the context for the world; a submodel's stages run inside
// the caller's Stage::Models.
template <class Body>
decltype(auto) modelStage(Context& context, const Model& model, Stage stage, Body&& body) {
  if (model.index == 0) return runStage(context, stage, std::forward<Body>(body));
  return body();
}

// The world's leak check (SealCheck), its warnings reported.
SealCheck sealOf(const Model& world, const std::vector<LeakSource>& sources, const std::string& sourceFile,
                 Diagnostics& diagnostics) {
  SealCheck seal = checkSeal(world.tree, world.portals, sources);
  for (uint32_t s : seal.strays) {
    diagnostics.warn(sourceFile, 0, "",
                     seal.sources[s].name + " lies beyond the level's bounds; not checked for leaks");
  }
  if (!seal.checked && seal.sourcesInWalls > 0) {
    diagnostics.warn(sourceFile, 0, "",
                     "every entity within the level's bounds lies inside a solid (" +
                         std::to_string(seal.sourcesInWalls) +
                         " of them); the level is not checked for leaks and not filled");
  }
  return seal;
}

const SplitterChooser& chooserOf(const CompileOptions& options, std::unique_ptr<SplitterChooser>& named) {
  if (options.chooserObject) return *options.chooserObject;
  named = makeChooser(options);
  if (!named) throw std::invalid_argument("unknown splitter chooser '" + options.chooser + "'");
  return *named;
}

// A Quake 1 brush entity's brushes are solid whatever their textures say (qbsp's rule; its
// -bmodelcontents is CompileOptions::bmodelContents): a func_wall of *water is a solid wall
// drawn with the water texture. Only brushes whose liquid or sky comes from a texture name
// (no Quake 2 flags, no Half-Life '!' name) change; triggers stay triggers.
void solidifyQuake1Submodels(std::vector<ModelInput>& submodels) {
  for (ModelInput& model : submodels) {
    for (Brush& brush : model.map.brushes) {
      const Contents contents = static_cast<Contents>(brush.contents);
      if (contents != Contents::Water && contents != Contents::Slime && contents != Contents::Lava &&
          contents != Contents::Sky)
        continue;
      bool quake1 = brush.quake2Contents == 0;
      for (const Face& face : brush.faces) {
        const std::string_view name =
            face.material < model.map.materials.size() ? std::string_view(model.map.materials[face.material]) : "";
        quake1 = quake1 && !face.texinfo.hasQuake2Flags && (name.empty() || name.front() != '!');
      }
      if (quake1) brush.contents = uint32_t(Contents::Solid);
    }
  }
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

Model compileModel(Context& context, ModelInput input, const CompileOptions& options) {
  Diagnostics& diagnostics = context.diagnostics();
  std::unique_ptr<SplitterChooser> named;
  const SplitterChooser& chooser = chooserOf(options, named);
  Model model;
  model.index = input.index;
  model.sourceEntity = input.sourceEntity;
  model.classname = std::move(input.classname);
  model.origin = input.origin;
  const bool world = model.index == 0;
  Map& map = input.map;
  if (model.origin.x != 0.0 || model.origin.y != 0.0 || model.origin.z != 0.0) {
    const Vec3 shift = Vec3{} - model.origin;
    for (Brush& brush : map.brushes) {
      for (Face& face : brush.faces) {
        for (Vertex& v : face.vertices) v.position = v.position + shift;
      }
    }
  }

  if (!world && map.faceCount() == 0) {
    model.tree = faceLessTree(map);
  } else {
    PreparedInput prepared = modelStage(context, model, Stage::Prepare, [&] {
      PreparedInput input = prepareInput(map, diagnostics, options.threads);
      releaseFaces(map);  // freeing a large map's faces takes a while: timed with the stage
      return input;
    });
    model.inputFaces = prepared.inputFaces;
    model.droppedFaces = prepared.droppedFaces;
    model.repairedFaces = prepared.repairedFaces;
    BuildOptions build = buildOptions(options, chooser, context);
    if (!world) build.progress = nullptr;  // a submodel's progress is its place in Stage::Models
    model.tree =
        modelStage(context, model, Stage::Build, [&] { return buildTree(std::move(prepared), build, &model.build); });
  }
  model.leaves =
      modelStage(context, model, Stage::Leaves, [&] { return assignLeafContents(model.tree, options.threads); });
  std::vector<uint8_t> outside;  // a submodel has no outside: only its buried faces are hidden
  if (world) {
    model.portals = runStage(context, Stage::Portals, [&] {
      // The windings only where a reader can run: a program reading CompileOutput::portals,
      // or a level with leak sources (the leak path, and on a sealed level the areas, the vis
      // and the portal file). A level with none can never be checked, so has neither.
      PortalOptions portalOptions;
      portalOptions.windings = options.keepPortals || !input.leakSources.empty();
      portalOptions.leafVolumes = options.leafVolumes;
      PortalGraph graph = buildPortals(model.tree, portalOptions);
      model.portalCount = graph.portals.size();
      model.leafVolumes = std::move(graph.volumes);
      graph.volumes = {};
      return graph;
    });
    model.seal = runStage(context, Stage::Seal, [&] {
      SealCheck seal = sealOf(model, input.leakSources, map.sourceFile, diagnostics);
      // A sealed level's Quake 2 areas (lib/gbsp/vis/area_flood.h), over the portals the seal used.
      if (seal.checked && !seal.leak.leaked)
        model.areas = floodAreas(model.tree, model.portals, seal.inside, map, diagnostics);
      if (options.fill) outside = sealedOutside(model.tree, seal, options.fillUnreached);  // the fill's input
      return seal;
    });
  }
  const bool sealed = world && model.seal.checked && !model.seal.leak.leaked;
  auto releasePortals = [&] {  // their last reader has run (the seal, or the vis of a sealed level)
    if (world && !options.keepPortals)
      runStage(context, Stage::Portals, [&] {
        const Box box = model.portals.box;
        model.portals = PortalGraph{};
        model.portals.box = box;
      });
  };
  if (!sealed) releasePortals();
  if (options.fill) {
    model.fill = modelStage(context, model, Stage::Fill, [&] { return fillAndHide(model.tree, outside, options.cut); });
  }
  if (sealed) {
    model.visibility =
        runStage(context, Stage::Vis, [&] { return visibilityOf(model, options, context, map.sourceFile, model.vis); });
    releasePortals();
  }
  if (options.tjunctions) {
    model.tjunctions =
        modelStage(context, model, Stage::TJunctions, [&] { return repairTJunctions(model.tree, options.threads); });
  }
  if (options.verify) {
    model.verify =
        modelStage(context, model, Stage::Verify, [&] { return verifyTree(model.tree, verifyOptions(model)); });
  }
  return model;
}

CompileOutput compile(Context& context, CompileInput input, const CompileOptions& options) {
  Diagnostics& diagnostics = context.diagnostics();
  std::unique_ptr<SplitterChooser> named;
  CompileOptions shared = options;  // every model builds with the one chooser
  shared.chooserObject = &chooserOf(options, named);
  CompileOutput out;
  out.inputFiles = input.map.inputFiles;

  Map map = runStage(context, Stage::Merge, [&] {
    return options.merge ? mergeCoplanarTriangles(std::move(input.map), &out.merge, options.threads)
                         : std::move(input.map);
  });
  std::vector<ModelInput> submodels = takeSubmodels(map);  // brush entities leave the world (models.h)
  if (!options.bmodelContents) solidifyQuake1Submodels(submodels);
  entity::EntityNumbers entityNumbers;  // each map entity's index in the lump
  out.entities = runStage(context, Stage::Entities,
                          [&] { return compileEntityLump(input, map, options, diagnostics, entityNumbers); });

  ModelInput world;
  world.classname = "worldspawn";
  world.leakSources = leakSources(out.entities);
  world.map = std::move(map);
  out.models.push_back(compileModel(context, std::move(world), shared));
  if (!submodels.empty()) {
    runStage(context, Stage::Models, [&] {
      for (size_t k = 0; k < submodels.size(); ++k) {
        out.models.push_back(compileModel(context, std::move(submodels[k]), shared));
        context.progress(Stage::Models, k + 1, submodels.size());
      }
      nameModelsInEntityLump(out.models, entityNumbers, out.entities);
    });
  }
  out.lumps = runStage(context, Stage::Lumps, [&] { return optionalLumps(out, input); });
  return out;
}

bool CompileOutput::verified() const {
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
