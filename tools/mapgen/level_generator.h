// A procedural level generator for benchmarks and tests: a grid of rooms joined by
// corridors, with stairs, ramps and pillars, every piece a closed convex brush (boxes, wedges
// with a sloped top, octagonal prisms). Deterministic: the same seed and target give the same
// level, on every platform (an integer generator of our own, no std distributions).
#pragma once

#include <cstdint>
#include <string>

#include "gbsp/model/map.h"

namespace gbsp::mapgen {

struct LevelOptions {
  uint64_t seed = 1;
  // Rooms are added until the level has at least this many faces (the last room may pass it
  // by up to one room and its corridors, about 100 faces).
  uint64_t targetPolygons = 10000;
};

// The level as brushes; faces are convex and counter-clockwise seen from outside.
Map generateLevel(const LevelOptions& options);

// The level as OBJ text: one `o` per brush, each corner written once per brush, integer
// coordinates.
std::string levelToObj(const Map& level, const LevelOptions& options);

}  // namespace gbsp::mapgen
