// The compile context of a tool (lib/gbsp/compile/context.h): warnings printed as they arrive
// (at most kMaxWarningsOfAKind of a kind), the stage and its progress on the status line, and
// the peak resident memory of each stage (common/process.h, StagePeaks).
#pragma once

#include <malloc.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <string>

#include "common/pipeline.h"
#include "common/process.h"
#include "common/tool_common.h"
#include "gbsp/compile/context.h"

namespace gbsp::tools {

class ToolContext final : public Context {
 public:
  ToolContext(const char* tool, bool showProgress) : printer_(tool), progress_(tool, showProgress) {}
  ~ToolContext() override { finish(); }

  // A stage of the tool's own, outside the driver ("reading maps/hall.obj").
  void toolStage(const std::string& name) { progress_.stage(name); }
  // Ends the status line and prints the notes of warnings not shown.
  void finish() {
    progress_.finish();
    printer_.finish();
  }
  // The peak resident memory (MiB) of a driver stage (0 when it did not run), and the peaks of
  // the tool's own stages and of the whole run.
  double peakMiB(Stage stage) const { return peak_[size_t(stage)]; }
  StagePeaks& peaks() { return peaks_; }
  const StagePeaks& peaks() const { return peaks_; }
  // Seconds spent returning freed memory to the system between stages (releaseFreeMemory).
  double releaseSeconds() const { return releaseSeconds_; }

 protected:
  void onStageBegin(Stage stage) override {
    progress_.stage(std::string(stageName(stage)));
    peaks_.begin();
  }
  void onStageEnd(Stage stage, double) override {
    peak_[size_t(stage)] = std::max(peak_[size_t(stage)], peaks_.end());
    // What the stage freed goes back to the system before the next one grows (timed apart),
    // after the stages whose freed working set a later stage would otherwise grow on.
    if (!releasesAfter(stage)) return;
    const auto start = std::chrono::steady_clock::now();
    if (releaseFreeMemory())
      releaseSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  // Trimming costs a walk of every free block, a system call per run of free pages and the
  // page faults of touching them again (the later stages run slower on fresh pages), so it runs
  // only where it keeps a later peak under the run's budget (measured on the generated
  // 1M-polygon level, docs/benchmarks.md "Fewer trims"): after the prepare (the map's faces and
  // the prepared polygons' records, freed, would hold the build's high-water mark up by 300 MiB)
  // and after the build (its per-node lists and split arenas: the leaves and the portals would
  // start 250 MiB higher). Later stages free less than the next one takes, so the heap's free
  // room is reused without a trim; trimming after the leaves, the portal graph's release, the
  // fill or the lumps took 0.45 s of a 14 s run to lower later peaks by 20 to 80 MiB.
  static bool releasesAfter(Stage stage) { return stage == Stage::Prepare || stage == Stage::Build; }
  void onProgress(Stage, uint64_t done, uint64_t total) override { progress_.update(done, total); }
  void onDiagnostic(const Diagnostic& diagnostic) override { printer_.print(diagnostic); }

 private:
  DiagnosticPrinter printer_;
  Progress progress_;
  StagePeaks peaks_;
  std::array<double, kStageCount> peak_{};
  double releaseSeconds_ = 0.0;
};

}  // namespace gbsp::tools
