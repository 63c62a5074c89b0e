// bspinfo --html: the level viewer page (lib/gbsp/viz/html_viewer.h, docs/viewer.md) of a
// decoded file: its world and submodels, its entities, its PVS, and a leak path.
#pragma once

#include <string>
#include <vector>

#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/geom/vec.h"

namespace gbsp::tools {

// The page for `file` (read from `input`). `leakPath` (a point file's points, from
// `leakSource`) is drawn and the camera starts at it; empty: none.
std::string viewerPage(const std::string& input, const GbspFile& file, const std::vector<Vec3>& leakPath,
                       const std::string& leakSource);

// The point file bspc writes beside a level that leaks (the input's name with .pts), when it
// exists and the file is not sealed (no leaf flagged outside, no visibility lump: what a level
// written with --allow-leak is); "" otherwise. A sealed level's stale point file is not used.
std::string pointfileBeside(const std::string& input, const GbspFile& file);

// Where bspc writes the point file of `input`: its name with .pts (an input of --html, which no
// output may replace).
std::string besidePointfilePath(const std::string& input);

}  // namespace gbsp::tools
