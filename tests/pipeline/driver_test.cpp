// The compile driver (lib/gbsp/compile/compile.h) and the tool context: the tests compile through
// the same driver bspc runs, and get the same bytes; the context hears each stage, the
// build's progress and each warning while its stage runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/pipeline.h"
#include "gbsp/compile/compile.h"
#include "gbsp/formats/map_input.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/io/file_io.h"

namespace gbsp {
namespace {

const std::string kSource = GBSP_SOURCE_DIR;

// A context that records what it hears.
class RecordingContext final : public Context {
 public:
  std::vector<Stage> begun;
  std::vector<std::pair<uint64_t, uint64_t>> buildProgress;
  std::vector<std::pair<uint64_t, uint64_t>> modelsProgress;
  std::vector<std::pair<Stage, std::string>> diagnosticsDuring;  // the stage running when each arrived
  bool inStage = false;
  Stage current = Stage::Merge;

 protected:
  void onStageBegin(Stage stage) override {
    begun.push_back(stage);
    inStage = true;
    current = stage;
  }
  void onStageEnd(Stage, double) override { inStage = false; }
  void onProgress(Stage stage, uint64_t done, uint64_t total) override {
    if (stage == Stage::Build) buildProgress.emplace_back(done, total);  // threads 1: no lock needed
    if (stage == Stage::Models) modelsProgress.emplace_back(done, total);
  }
  void onDiagnostic(const Diagnostic& diagnostic) override {
    diagnosticsDuring.emplace_back(inStage ? current : Stage::Lumps, diagnostic.message);
  }
};

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<uint8_t> withoutProvenance(const Tree& tree, const std::vector<ExtraLump>& lumps) {
  std::vector<ExtraLump> kept;
  for (const ExtraLump& lump : lumps) {
    if (lump.type != uint32_t(LumpType::Provenance)) kept.push_back(lump);
  }
  return encodeGbsp(tree, kept);
}

// What bspc writes for `map` with its default options, compiled here through the driver.
void expectDriverMatchesBspc(const std::string& map, const std::string& manifest) {
  const std::string out = ::testing::TempDir() + "/driver_" + std::filesystem::path(map).stem().string() + ".gbsp";
  const std::string command = std::string(GBSP_BSPC) + " -q " + map + " -o " + out;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  GbspFile written;
  ASSERT_TRUE(decodeGbsp(readBytes(out), written).ok);

  RecordingContext context;
  CompileInput input;
  input.map = readMapFile(map, InputOptions{}, context.diagnostics());
  if (!manifest.empty()) input.manifestFile = manifest, input.manifestText = readFileText(manifest);
  const CompileOutput output = compile(context, std::move(input), CompileOptions{});
  EXPECT_EQ(withoutProvenance(output.world().tree, output.lumps), canonicalBytes(written)) << map;
  // The PVS stage runs for a sealed level only.
  std::vector<Stage> stages{Stage::Merge,  Stage::Entities, Stage::Prepare, Stage::Build,
                            Stage::Leaves, Stage::Portals,  Stage::Seal,    Stage::Fill};
  if (output.world().seal.checked && !output.world().seal.leak.leaked) stages.push_back(Stage::Vis);
  stages.push_back(Stage::TJunctions);
  stages.push_back(Stage::Lumps);
  EXPECT_EQ(context.begun, stages) << map;
}

TEST(compileDriver, givesTheBytesBspcWritesForTheBundledMaps) {
  expectDriverMatchesBspc(kSource + "/maps/hall.obj", "");
  expectDriverMatchesBspc(kSource + "/maps/knights/knights.obj", kSource + "/maps/knights/knights.ents.json");
  expectDriverMatchesBspc(kSource + "/maps/gltf/hall.glb", "");  // merging triangles on the way
}

TEST(compileDriver, reportsBuildProgressThatEndsComplete) {
  RecordingContext context;
  CompileInput input;
  input.map = readMapFile(kSource + "/maps/hall.obj", InputOptions{}, context.diagnostics());
  CompileOptions options;
  options.threads = 1;
  const CompileOutput output = compile(context, std::move(input), options);
  ASSERT_FALSE(context.buildProgress.empty());
  for (const auto& [done, total] : context.buildProgress) EXPECT_LE(done, total);
  // The last report says every fragment is placed: as many as the build made, which the
  // fill then hides or cuts into pieces (the pieces it adds, and those it joins again, are
  // counted apart).
  const size_t pieces = output.world().tree.fragments.size() + output.world().tree.hiddenFragments.size() +
                        output.world().fill.piecesMerged - output.world().fill.piecesAdded;
  EXPECT_EQ(pieces, output.world().fill.fragmentsBefore);
  EXPECT_EQ(context.buildProgress.back().first, pieces);
  EXPECT_EQ(context.buildProgress.back().second, pieces);
}

TEST(compileDriver, passesEachWarningOnWhileItsStageRuns) {
  Map map;
  map.sourceFile = "sliver.obj";
  Brush brush;
  brush.name = "b";
  Face good;
  good.vertices = {Vertex{{0, 0, 0}, {}, {}}, Vertex{{1, 0, 0}, {}, {}}, Vertex{{0, 1, 0}, {}, {}}};
  Face degenerate;  // three points on a line: dropped with a warning by the preparation
  degenerate.vertices = {Vertex{{0, 0, 0}, {}, {}}, Vertex{{1, 0, 0}, {}, {}}, Vertex{{2, 0, 0}, {}, {}}};
  brush.faces = {good, degenerate};
  map.brushes.push_back(brush);
  RecordingContext context;
  CompileInput input;
  input.map = std::move(map);
  CompileOptions options;
  options.merge = false;
  (void)compile(context, std::move(input), options);
  bool heardDuringPrepare = false;
  for (const auto& [stage, message] : context.diagnosticsDuring) heardDuringPrepare |= stage == Stage::Prepare;
  EXPECT_TRUE(heardDuringPrepare) << "no warning arrived while the preparation ran";
  EXPECT_EQ(context.diagnosticsDuring.size(), context.diagnostics().list().size());
}

TEST(compileDriver, runsTheOracleWhenAskedAndReportsItsFindings) {
  RecordingContext context;
  CompileInput input;
  input.map = readMapFile(kSource + "/maps/seed_example.obj", InputOptions{}, context.diagnostics());
  CompileOptions options;
  options.verify = true;
  const CompileOutput output = compile(context, std::move(input), options);
  ASSERT_TRUE(output.world().verify.has_value());
  EXPECT_TRUE(output.world().verify->ok());
  EXPECT_TRUE(context.ran(Stage::Verify));
}

// A map with brush entities: the world's stages, then one Models stage in which every submodel
// runs through compileModel (its stages not begun again), its progress one step per model.
TEST(compileDriver, runsEverySubmodelInsideTheModelsStageAfterTheWorld) {
  RecordingContext context;
  CompileInput input;
  input.map = readMapFile(kSource + "/maps/door.map", InputOptions{}, context.diagnostics());
  CompileOptions options;
  options.verify = true;
  const CompileOutput output = compile(context, std::move(input), options);
  ASSERT_EQ(output.models.size(), 3u);
  const std::vector<Stage> stages{Stage::Merge,   Stage::Entities, Stage::Prepare, Stage::Build, Stage::Leaves,
                                  Stage::Portals, Stage::Seal,     Stage::Fill,    Stage::Vis,   Stage::TJunctions,
                                  Stage::Verify,  Stage::Models,   Stage::Lumps};
  EXPECT_EQ(context.begun, stages);
  EXPECT_EQ(context.modelsProgress, (std::vector<std::pair<uint64_t, uint64_t>>{{1, 2}, {2, 2}}));
  for (size_t k = 0; k < output.models.size(); ++k) {
    EXPECT_EQ(output.models[k].index, k);
    EXPECT_TRUE(output.models[k].verify.has_value()) << k;
  }
}

// The map with each brush's faces in another order and each face's corners starting
// elsewhere (what a Draco encoder does to a glTF mesh); the same polygons.
Map shuffledFaces(Map map) {
  uint64_t state = 0x5EED5EEDull;
  auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 33;
  };
  for (Brush& brush : map.brushes) {
    for (size_t i = brush.faces.size(); i > 1; --i) std::swap(brush.faces[i - 1], brush.faces[next() % i]);
    for (Face& face : brush.faces) {
      const size_t turn = face.vertices.empty() ? 0 : next() % face.vertices.size();
      std::rotate(face.vertices.begin(), face.vertices.begin() + long(turn), face.vertices.end());
    }
  }
  return map;
}

TEST(compileDriver, theOrderOfABrushsFacesAndCornersDoesNotChangeTheBytes) {
  std::vector<std::string> maps{kSource + "/maps/hall.obj", kSource + "/maps/door.map"};
  for (const char* level : {"qbspfeatures.map", "retrojam1_ericw.obj"}) {
    const std::string path = std::string(GBSP_QUAKE_MAPS) + "/" + level;
    if (std::filesystem::exists(path)) maps.push_back(path);
  }
  for (const std::string& path : maps) {
    Diagnostics diagnostics;
    const Map map = readMapFile(path, InputOptions{}, diagnostics);
    const Map shuffled = shuffledFaces(map);
    size_t moved = 0;
    for (size_t b = 0; b < map.brushes.size(); ++b) {
      for (size_t f = 0; f < map.brushes[b].faces.size(); ++f)
        moved += !(map.brushes[b].faces[f].vertices == shuffled.brushes[b].faces[f].vertices);
    }
    ASSERT_GT(moved, map.brushes.size()) << path << ": the faces were not reordered";
    for (const bool merge : {true, false}) {
      CompileOptions options;
      options.merge = merge;
      const CompileOutput a = compileMap(map, options, diagnostics), b = compileMap(shuffled, options, diagnostics);
      EXPECT_EQ(withoutProvenance(a.world().tree, a.lumps), withoutProvenance(b.world().tree, b.lumps))
          << path << (merge ? "" : " --no-merge");
    }
  }
}

TEST(compileOptionTable, namesEveryOptionOnceAndRecordsTheTreeShapingOnes) {
  std::set<std::string_view> names;
  for (const CompileOptionSpec& spec : compileOptionSpecs()) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    EXPECT_FALSE(spec.help.empty()) << spec.name;
  }
  CompileOptions options;
  options.splitWeight = 2.5;
  options.merge = false;
  options.threads = 7;  // never changes the output: not recorded
  const auto entries = provenanceEntries(options);
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : entries) {
      if (k == key) return v;
    }
    return std::string("(absent)");
  };
  EXPECT_EQ(value("split-weight"), "2.5");
  EXPECT_EQ(value("merge"), "off");
  EXPECT_EQ(value("threads"), "(absent)");
  EXPECT_EQ(value("chooser"), "sampled");
}

TEST(makeChooser, knowsEveryNameItListsAndNoOther) {
  for (std::string_view name : chooserNames()) {
    const auto chooser = makeChooser(name);
    ASSERT_NE(chooser, nullptr) << name;
    EXPECT_EQ(chooser->name(), name);
  }
  EXPECT_EQ(makeChooser("best"), nullptr);
}

TEST(progressLine, showsPercentBarAndTimeLeft) {
  const std::string line = tools::Progress::formatLine("bspc", "building tree", 45, 100, 12.34, 15.2, 0);
  EXPECT_EQ(line, "bspc: building tree [#########-----------]  45%  12.3 s, about 16 s left");
  // Unknown fraction: a spinner and the time only.
  EXPECT_EQ(tools::Progress::formatLine("bspc", "reading m.obj", 0, 0, 0.5, -1.0, 1), "bspc: / reading m.obj 0.5 s");
}

}  // namespace
}  // namespace gbsp
