// bspinfo's files and stdout pictures: --svg, --export-gltf, --html, --canonical-dump,
// --canonical and the tree's --dot.
#pragma once

#include "bspinfo/bspinfo_options.h"
#include "common/outputs.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// Adds the requested files to `outputs` (committed by the caller) and prints the stdout
// outputs; returns true when one of them owns stdout.
bool runPictures(const BspinfoOptions& options, const GbspFile& file, OutputSet& outputs);

}  // namespace gbsp::tools
