// bspinfo --pointfile and the viewer page's leak path: the point file bspc writes for a leak.
#pragma once

#include <string>
#include <vector>

#include "gbsp/geom/vec.h"

namespace gbsp::tools {

// A pointfile (bspc's NAME.pts): one "x y z" point a line; blank lines are skipped. A line
// that is not three finite numbers within the coordinate limit, or a file without a point, is
// bad input (Error naming the file and the line).
std::vector<Vec3> readPointfile(const std::string& path);

}  // namespace gbsp::tools
