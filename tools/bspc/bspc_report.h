// What bspc reports about a run: the --stats-json document (docs/cli.md) and the summary line.
#pragma once

#include <cstdint>
#include <string>

#include "bspc/bspc_options.h"
#include "gbsp/compile/compile.h"

namespace gbsp::tools {

struct RunTimes {
  double readSeconds = 0.0;
  double writeSeconds = 0.0;
  double totalSeconds = 0.0;
  double compileCpuSeconds = 0.0;  // user + system, all threads, in the driver
  double cpuSeconds = 0.0;         // the same for the whole run so far
  double peakMemoryMiB = 0.0;      // the process's peak resident set so far
};

// User + system CPU seconds and the peak resident memory (MiB) of this process so far.
double processCpuSeconds();
double processPeakMemoryMiB();

// The --stats-json document: stage times, counts, the oracle's figures when it ran, CPU time
// and peak memory. `outputBytes` is 0 when nothing was written (a failed verification).
std::string statisticsJson(const BspcOptions& options, const Context& context, const CompileOutput& output,
                           const RunTimes& times, uint64_t outputBytes);

// "maps/x.obj: the level leaks: the void beyond its bounds reaches ENTITY through N portals;
// the path, L units long, is in x.pts (...)", and what happens to the output. L is the whole
// path's length (the point file holds at most kMaxPointfilePoints points of it).
std::string leakMessage(const BspcOptions& options, const SealCheck& seal);

}  // namespace gbsp::tools
