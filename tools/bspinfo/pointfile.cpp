#include "bspinfo/pointfile.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/tool_common.h"
#include "gbsp/io/file_io.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp::tools {

std::vector<Vec3> readPointfile(const std::string& path) {
  std::vector<Vec3> points;
  std::istringstream in(readFileText(path));
  std::string line;
  for (uint32_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    Vec3 p;
    std::string rest;
    if (!(fields >> p.x >> p.y >> p.z) || (fields >> rest) || !isFinite(p)) {
      throwInputError(path, number, "",
                      "expected a point \"x y z\" (three finite numbers), found \"" + printableExcerpt(line) + "\"");
    }
    if (std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > kMaxCoordinateMagnitude) {
      throwInputError(path, number, "",
                      "the point \"" + printableExcerpt(line) + "\" lies beyond ±" +
                          formatNumber(kMaxCoordinateMagnitude) + " (the coordinate limit)");
    }
    points.push_back(p);
  }
  if (points.empty()) throwInputError(path, 0, "", "the point file holds no point");
  return points;
}

}  // namespace gbsp::tools
