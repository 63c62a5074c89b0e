// bspinfo --verify [--json]: the exact oracle on the file's trees and its report (docs/verify.md).
#pragma once

#include <string>

#include "bspinfo/bspinfo_options.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// --verify: the exact oracle on the file's tree; exit 4 on any violation. The area check
// needs the original polygons, which a .gbsp file does not hold (docs/verify.md). Returns the
// report's text (or JSON) for stdout and sets `code`.
std::string runVerify(const BspinfoOptions& options, const GbspFile& file, int& code);

}  // namespace gbsp::tools
