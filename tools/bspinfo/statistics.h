// bspinfo's default output: the tree's statistics, split counts, leaves, models, visibility
// and lump table, as text or (--json) as the document of docs/schemas/bspinfo-stats.
#pragma once

#include "bspinfo/bspinfo_options.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// Prints the statistics on stdout (--top N most split brushes).
void runStatistics(const BspinfoOptions& options, const GbspFile& file);

}  // namespace gbsp::tools
