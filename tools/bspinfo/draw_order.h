// bspinfo --draw-order X,Y,Z [--front-to-back] [--json]: the fragments in drawing order seen
// from an eye, one line each or as JSON with their vertices.
#pragma once

#include "bspinfo/bspinfo_options.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// Prints the order on stdout.
void runDrawOrder(const BspinfoOptions& options, const GbspFile& file);

}  // namespace gbsp::tools
