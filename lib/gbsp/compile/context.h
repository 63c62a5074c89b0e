// The compile context, in the manner of Recast's rcContext: what every stage of the driver
// (compile/compile.h) reports to, and the only way the library talks to the program that
// runs it. It holds the diagnostics, times each stage and passes progress on; the program
// decides what to show (a tool draws a progress bar and prints warnings as they arrive; a
// test or a game's editor plugin may show nothing). The library itself never prints.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string_view>

#include "gbsp/model/diagnostics.h"

namespace gbsp {

// The driver's stages, in the order it runs them (Prepare to Verify are the world's).
enum class Stage : uint8_t {
  Merge,     // coplanar triangles into polygons (lib/gbsp/mesh)
  Entities,  // manifest, map entities and plugin descriptors into the entity lump (lib/gbsp/entity)
  Prepare,   // validate and repair faces, tolerance, plane table (lib/gbsp/bsp/prepare)
  Build,     // the autopartition (lib/gbsp/bsp/build)
  Leaves,    // each leaf's contents from the brushes (lib/gbsp/space/leaves)
  Portals,   // the windings between neighbouring leaves (lib/gbsp/portals)
  Seal,      // the outside flood and the leak check (lib/gbsp/portals)
  Fill,      // outside leaves flagged, hidden fragments removed (lib/gbsp/space/fill)
  Vis,       // the potentially visible set of a sealed level (lib/gbsp/vis)
  // Corners of drawn fragments on their neighbours' edges added to them (lib/gbsp/space/tjunctions).
  TJunctions,
  Verify,  // the exact oracle (lib/gbsp/verify), when asked for
  // Each brush entity through compileModel, its stages inside this one (compile/models.h),
  // when the map has any; its progress counts the models compiled.
  Models,
  Lumps,  // the optional lumps of the file: entities, visibility, models, provenance
};
inline constexpr size_t kStageCount = static_cast<size_t>(Stage::Lumps) + 1;  // Lumps is the last

// One row of the stage table: the stage, its key in `bspc --stats-json` ("seconds",
// "peak_memory_mib_by_stage") and in `-v`, and how the progress line names it.
struct StageInfo {
  Stage stage;
  std::string_view key;   // "merge", "build", ...
  std::string_view name;  // "merging triangles", "building tree", ...
};

// THE stage table: every stage of the driver once, in the order a compile runs them (the
// submodels' stages inside Models; docs/architecture.md, "How to add a stage"). Tools list the
// stages from it, never by hand.
inline constexpr std::array<StageInfo, kStageCount> kStages{{
    {Stage::Merge, "merge", "merging triangles"},
    {Stage::Entities, "entities", "compiling entities"},
    {Stage::Prepare, "prepare", "preparing faces"},
    {Stage::Build, "build", "building tree"},
    {Stage::Leaves, "leaves", "assigning leaf contents"},
    {Stage::Portals, "portals", "cutting portals"},
    {Stage::Seal, "seal", "checking for leaks"},
    {Stage::Fill, "fill", "removing hidden faces"},
    {Stage::Vis, "vis", "computing visibility"},
    {Stage::Models, "models", "building submodels"},
    {Stage::TJunctions, "tjunctions", "repairing T-junctions"},
    {Stage::Verify, "verify", "verifying"},
    {Stage::Lumps, "lumps", "encoding lumps"},
}};

// The stage's row of kStages.
const StageInfo& stageInfo(Stage stage);
// "merging triangles", "building tree", ...: how a stage is named to a user.
inline std::string_view stageName(Stage stage) { return stageInfo(stage).name; }

class Context {
 public:
  // The diagnostics go to `diagnostics` when given (it must outlive the context, and its
  // listener becomes the context's), else to the context's own list.
  explicit Context(Diagnostics* diagnostics = nullptr);
  virtual ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  Diagnostics& diagnostics() { return *diagnostics_; }
  const Diagnostics& diagnostics() const { return *diagnostics_; }

  // Called by the driver around each stage it runs.
  void beginStage(Stage stage);
  void endStage(Stage stage);
  // Wall-clock seconds the stage took (0 when it did not run).
  double seconds(Stage stage) const { return seconds_[size_t(stage)]; }
  bool ran(Stage stage) const { return ran_[size_t(stage)]; }

  // Work done of work total in the running stage. Stages may call this from worker threads
  // and often: implementations of onProgress must be thread-safe and cheap. `total` may
  // grow while the stage runs (the build learns of new fragments as it splits).
  void progress(Stage stage, uint64_t done, uint64_t total) { onProgress(stage, done, total); }

 protected:
  virtual void onStageBegin(Stage) {}
  virtual void onStageEnd(Stage, double /*seconds*/) {}
  virtual void onProgress(Stage, uint64_t /*done*/, uint64_t /*total*/) {}
  // Each diagnostic as it is reported (the list in diagnostics() keeps them all).
  virtual void onDiagnostic(const Diagnostic&) {}

 private:
  Diagnostics own_;
  Diagnostics* diagnostics_;
  std::array<double, kStageCount> seconds_{};
  std::array<bool, kStageCount> ran_{};
  std::array<std::chrono::steady_clock::time_point, kStageCount> started_{};
};

// Runs `body` as stage `stage` of `context`: begin, body, end (also when body throws).
template <class Body>
decltype(auto) runStage(Context& context, Stage stage, Body&& body) {
  struct End {
    Context& context;
    Stage stage;
    ~End() { context.endStage(stage); }
  };
  context.beginStage(stage);
  End end{context, stage};
  return body();
}

}  // namespace gbsp
