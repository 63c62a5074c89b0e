// What bspc reports about a run: the --stats-json document (docs/cli.md) and the summary line.
#pragma once

#include <cstdint>
#include <string>

#include "bspc/bspc_options.h"
#include "common/tool_context.h"
#include "gbsp/bsp/stats.h"
#include "gbsp/compile/compile.h"

namespace gbsp::tools {

struct RunTimes {
  double readSeconds = 0.0;
  double writeSeconds = 0.0;
  double statisticsSeconds = 0.0;  // computeStatistics (only with --stats-json)
  double totalSeconds = 0.0;
  double readPeakMiB = 0.0;  // the peak resident memory of the tool's own stages
  double writePeakMiB = 0.0;
  double statisticsPeakMiB = 0.0;
  double compileCpuSeconds = 0.0;  // user + system, all threads, in the driver
  double cpuSeconds = 0.0;         // the same for the whole run so far
  double peakMemoryMiB = 0.0;      // the process's peak resident set so far
};

// User + system CPU seconds of this process so far.
double processCpuSeconds();

// What --stats-json reports beyond the compile's own figures: each model's statistics with its
// leaves' volumes (lib/gbsp/portals/cells.h), from the compile's portal graph where it is the
// tree's own, and the world's box they tile.
struct StatisticsFigures {
  struct ModelFigures {
    TreeStats stats;
    Box volumeBox;
  };
  std::vector<ModelFigures> models;  // the world, then each submodel
};
StatisticsFigures computeStatistics(const CompileOutput& output);

// The --stats-json document: stage times and peak memory, counts, the oracle's figures when it
// ran, CPU time. `outputBytes` is 0 when nothing was written (a failed verification).
std::string statisticsJson(const BspcOptions& options, const ToolContext& context, const CompileOutput& output,
                           const StatisticsFigures& figures, const RunTimes& times, uint64_t outputBytes);

// -v: one line per stage that ran, its seconds and peak resident memory, then the whole run.
std::string formatStageTable(const ToolContext& context, const RunTimes& times);

// "maps/x.obj: the level leaks: the void beyond its bounds reaches ENTITY through N portals;
// the path, L units long, is in x.pts (...)", and what happens to the output. L is the whole
// path's length (the point file holds at most kMaxPointfilePoints points of it).
std::string leakMessage(const BspcOptions& options, const SealCheck& seal);

}  // namespace gbsp::tools
