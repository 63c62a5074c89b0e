#include "bspc/bspc_report.h"

#include <sys/resource.h>

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <tbb/info.h>

#include "gbsp/bsp/stats.h"
#include "gbsp/geom/polyline.h"
#include "gbsp/model/contents.h"
#include "gbsp/portals/cells.h"

namespace gbsp::tools {

double processCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

namespace {

// The stages of a run in order, each with its seconds and peak MiB (0 when it did not run):
// the tool's reading, the driver's stages, writing and the statistics.
struct StageFigure {
  std::string_view key;
  double seconds;
  double peakMiB;
};

std::vector<StageFigure> stageFigures(const ToolContext& context, const RunTimes& times) {
  std::vector<StageFigure> figures{{"read", times.readSeconds, times.readPeakMiB}};
  for (const StageInfo& stage : kStages) {
    figures.push_back({stage.key, context.seconds(stage.stage), context.peakMiB(stage.stage)});
  }
  figures.push_back({"write", times.writeSeconds, times.writePeakMiB});
  figures.push_back({"release", context.releaseSeconds(), 0.0});
  figures.push_back({"statistics", times.statisticsSeconds, times.statisticsPeakMiB});
  return figures;
}

// The run's seconds in no stage above (the driver's locals freed, the checks between stages).
double otherSeconds(const std::vector<StageFigure>& stages, double total) {
  double sum = 0.0;
  for (const StageFigure& s : stages) sum += s.seconds;
  return std::max(0.0, total - sum);
}

}  // namespace

StatisticsFigures computeStatistics(const CompileOutput& output) {
  StatisticsFigures figures;
  auto add = [&](const Tree& tree, const PortalGraph* graph, const std::vector<double>* volumes) {
    StatisticsFigures::ModelFigures model;
    model.stats = statsWithVolumes(tree, graph, volumes, 0, model.volumeBox);
    figures.models.push_back(std::move(model));
  };
  for (const Model& model : output.models) {
    const bool world = model.index == 0;  // the world's graph (or its volumes) gives its leaves' volumes
    add(model.tree, world ? &model.portals : nullptr, world ? &model.leafVolumes : nullptr);
  }
  return figures;
}

std::string formatStageTable(const ToolContext& context, const RunTimes& times) {
  const std::vector<StageFigure> stages = stageFigures(context, times);
  std::string text;
  for (const StageFigure& s : stages) {
    if (s.seconds == 0.0 && s.peakMiB == 0.0) continue;
    text += fmt::format("bspc: stage {:<11} {:8.3f} s  peak {:7.1f} MiB\n", s.key, s.seconds, s.peakMiB);
  }
  text += fmt::format("bspc: stage {:<11} {:8.3f} s\n", "other", otherSeconds(stages, times.totalSeconds));
  text += fmt::format("bspc: total       {:8.3f} s  peak {:7.1f} MiB\n", times.totalSeconds, times.peakMemoryMiB);
  return text;
}

std::string statisticsJson(const BspcOptions& options, const ToolContext& context, const CompileOutput& output,
                           const StatisticsFigures& figures, const RunTimes& times, uint64_t outputBytes) {
  const Model& world = output.world();
  const Tree& tree = world.tree;
  nlohmann::ordered_json stats;
  stats["schema_version"] = 1;
  stats["input"] = options.input;
  stats["chooser"] = options.compile.chooser;
  stats["threads"] = options.compile.threads ? options.compile.threads : unsigned(tbb::info::default_concurrency());
  stats["threads_requested"] = options.compile.threads;
  const std::vector<StageFigure> stages = stageFigures(context, times);
  nlohmann::ordered_json seconds, peaks;
  for (const StageFigure& stage : stages) {
    seconds[std::string(stage.key)] = stage.seconds;
    peaks[std::string(stage.key)] = stage.peakMiB;
  }
  seconds["other"] = otherSeconds(stages, times.totalSeconds);
  seconds["total"] = times.totalSeconds;
  stats["seconds"] = seconds;
  stats["counts"] = {{"input_triangles", output.merge.inputTriangles},
                     {"merged_polygons", output.merge.mergedPolygons},
                     {"input_faces", world.inputFaces},
                     {"dropped_faces", world.droppedFaces},
                     {"repaired_faces", world.repairedFaces},
                     {"brushes", tree.brushes.size()},
                     {"input_polygons", tree.sourcePolygons.size()},
                     {"planes", tree.planes.size()},
                     {"nodes", tree.nodes.size()},
                     {"fragments", tree.fragments.size()},
                     {"vertices", tree.vertices.size()},
                     {"polygons_split", figures.models.front().stats.polygonsSplit},
                     {"split_operations", world.build.splits},
                     {"dropped_slivers", world.build.droppedSlivers},
                     {"reclassified_splits", world.build.reclassifiedSplits},
                     {"max_depth", world.build.maxDepth},
                     {"leaves", tree.leaves.size()},
                     {"portals", world.portalCount},
                     {"outside_leaves", world.seal.outsideLeaves},
                     {"inside_leaves", world.seal.insideLeaves},
                     {"unreached_leaves", world.seal.unreachedLeaves},
                     {"filled_leaves", world.fill.outsideLeaves},
                     {"hidden_fragments", tree.hiddenFragments.size()},
                     {"hidden_facing_outside", world.fill.hiddenFacingOutside},
                     {"hidden_facing_opaque", world.fill.hiddenFacingOpaque},
                     {"fragments_cut", world.fill.fragmentsCut},
                     {"pieces_added", world.fill.piecesAdded},
                     {"hidden_covered", world.fill.hiddenCovered},
                     {"pieces_merged", world.fill.piecesMerged},
                     {"tjunction_vertices_added", world.tjunctions.verticesAdded},
                     {"tjunction_fragments_touched", world.tjunctions.fragmentsTouched},
                     {"tjunction_candidates_rejected", world.tjunctions.candidatesRejected},
                     {"tjunction_vertices_welded", world.tjunctions.verticesWelded},
                     {"tjunction_welds_refused", world.tjunctions.weldsRefused},
                     {"models", output.models.size()},
                     {"warnings", context.diagnostics().warningCount()},
                     {"output_bytes", outputBytes}};
  // Model 0 is the world (the counts above); then each brush entity's submodel.
  nlohmann::ordered_json models = nlohmann::ordered_json::array();
  // Each model's drawn and hidden fragments and its leaves by contents with their volumes: the
  // cells clipped to the model's own bounds with a margin (lib/gbsp/portals/cells.h), as
  // bspinfo reports them.
  auto modelJson = [](uint32_t index, const std::string& classname, const Tree& modelTree, uint32_t maxDepth,
                      const TJunctionReport& tjunctions, const StatisticsFigures::ModelFigures& model) {
    const TreeStats& figures = model.stats;
    const Box& box = model.volumeBox;
    nlohmann::ordered_json leaves = nlohmann::ordered_json::array();
    for (const TreeStats::LeafContentsCount& c : figures.leavesByContents) {
      leaves.push_back({{"contents", std::string(contentsName(c.contents))},
                        {"leaves", c.leaves},
                        {"volume", std::round(c.volume * 1e3) / 1e3 + 0.0}});
    }
    return nlohmann::ordered_json{
        {"index", index},
        {"classname", classname},
        {"brushes", modelTree.brushes.size()},
        {"input_polygons", modelTree.sourcePolygons.size()},
        {"fragments", modelTree.fragments.size()},
        {"hidden_fragments", modelTree.hiddenFragments.size()},
        {"polygons_hidden", figures.polygonsHidden},
        {"nodes", modelTree.nodes.size()},
        {"leaves", modelTree.leaves.size()},
        {"max_depth", maxDepth},
        {"tjunction_vertices_added", tjunctions.verticesAdded},
        {"tjunction_fragments_touched", tjunctions.fragmentsTouched},
        {"leaves_by_contents", leaves},
        {"outside_volume", std::round(figures.outsideVolume * 1e3) / 1e3 + 0.0},
        {"volume_box", {{"min", {box.min.x, box.min.y, box.min.z}}, {"max", {box.max.x, box.max.y, box.max.z}}}}};
  };
  for (size_t m = 0; m < output.models.size(); ++m) {
    const Model& model = output.models[m];
    models.push_back(
        modelJson(model.index, model.classname, model.tree, model.build.maxDepth, model.tjunctions, figures.models[m]));
  }
  stats["models"] = models;
  stats["leak"] = {{"checked", world.seal.checked}, {"leaked", world.seal.leak.leaked}};
  if (world.seal.leak.leaked) {
    stats["leak"]["entity"] = world.seal.sources[world.seal.leak.source].name;
    stats["leak"]["portals_crossed"] = world.seal.leak.portalsCrossed;
  }
  const VisStats vis = visibilityStats(world.visibility);
  stats["vis"] = {{"mode", std::string(visModeName(world.visibility.mode))},
                  {"leaves_with_vis", vis.leavesWithVis},
                  {"clusters", world.visInput.clusters.count},
                  {"portals", world.visInput.portals.portals.size()},
                  {"average_visible_leaves", vis.averageVisible},
                  {"max_visible_leaves", vis.maxVisible},
                  {"average_visible_clusters", vis.averageVisibleClusters},
                  {"max_visible_clusters", vis.maxVisibleClusters},
                  {"flow_steps", world.vis.flowSteps},
                  {"flow_abandoned", world.vis.flowAbandoned},
                  {"flood_tests", world.vis.floodTests},
                  {"flood_abandoned", world.vis.floodAbandoned},
                  {"seconds", context.seconds(Stage::Vis)}};
  if (world.verify) {
    const VerifyReport& report = *world.verify;
    stats["verify"] = {{"total_violations", report.totalViolations},
                       {"classifications", report.classifications},
                       {"float_exact_disagreements", report.classificationDisagreements},
                       {"sign_disagreements", report.signDisagreements},
                       {"expansion_evaluations", report.expansionEvaluations},
                       {"rational_evaluations", report.exactEvaluations}};
    uint64_t modelViolations = 0;
    for (size_t k = 1; k < output.models.size(); ++k) {
      const Model& model = output.models[k];
      modelViolations += model.verify ? model.verify->totalViolations : 0;
    }
    stats["verify"]["model_violations"] = modelViolations;
  }
  stats["cpu_seconds"] = {{"compile", times.compileCpuSeconds}, {"total", times.cpuSeconds}};
  stats["peak_memory_mib"] = times.peakMemoryMiB;
  stats["peak_memory_mib_by_stage"] = peaks;
  return stats.dump(2) + "\n";
}

std::string leakMessage(const BspcOptions& options, const SealCheck& seal) {
  const LeakReport& leak = seal.leak;
  std::string text =
      options.input + ": the level leaks: the void beyond its bounds reaches " + seal.sources[leak.source].name;
  text += leak.portalsCrossed > 0 ? " through " + std::to_string(leak.portalsCrossed) + " portal(s)"
                                  : " (the entity lies outside the level's bounds)";
  // The path's full length: the point file holds at most kMaxPointfilePoints points of it.
  const std::string length = fmt::format("{:.1f}", polylineLength(leak.path));
  text +=
      pointfilePath(options).empty()
          ? "; the path is " + length + " units long; no point file (the input and the output are standard streams); "
          : "; the path, " + length + " units long, is in " + pointfilePath(options) +
                " (load it in the editor as a point file); ";
  const std::string output = options.output == "-" ? std::string("standard output") : options.output;
  text += options.allowLeak ? output + " is written unfilled (--allow-leak)"
                            : output + " not written (--allow-leak writes it anyway)";
  if (options.allowLeak && !options.prt.empty()) text += "; the portal file holds no leaf of a leaking level";
  return text;
}

}  // namespace gbsp::tools
