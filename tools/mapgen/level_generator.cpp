// Level generation: rooms on a grid (row by row), each with a floor, a ceiling, four walls
// (with door openings toward connected neighbours), pillars and sometimes a staircase;
// corridors between neighbouring rooms, with a ramp when the floors differ in height.
// Room r draws its random numbers from its own stream (seed, r); the grid's width follows
// the target (a square-ish level), so levels of different targets differ throughout.
#include "mapgen/level_generator.h"

#include <cmath>
#include <string>

namespace gbsp::mapgen {

namespace {

// SplitMix64: a tiny, well-mixed integer generator with a fixed definition.
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [low, high] in steps of `step` (integers, so coordinates stay exact).
  int64_t range(int64_t low, int64_t high, int64_t step = 1) {
    const uint64_t count = static_cast<uint64_t>((high - low) / step + 1);
    return low + static_cast<int64_t>(next() % count) * step;
  }
  bool chance(uint32_t percent) { return next() % 100 < percent; }

 private:
  uint64_t state_;
};

uint64_t mix(uint64_t a, uint64_t b) { return Random(a * 0x100000001B3ull ^ b).next(); }

constexpr int64_t kCell = 768;     // grid pitch of rooms
constexpr int64_t kWall = 16;      // wall, floor and ceiling thickness
constexpr int64_t kDoorHalf = 48;  // half width of doors and corridors
constexpr int64_t kDoorHeight = 128;

// A room's plan: decided before any brush is emitted, so neighbours agree on doors.
struct RoomPlan {
  int64_t x0, x1, y0, y1;  // interior footprint
  int64_t floor, height;
  int pillars;
  int steps;  // 0: no staircase
  bool doorWest, doorSouth, doorEast, doorNorth;
};

class LevelBuilder {
 public:
  explicit LevelBuilder(Map& map) : map_(map) {}

  size_t faces() const { return faces_; }

  // A box whose top may slope linearly along x (zTopX0 at x0, zTopX1 at x1) or along y.
  void slopedBox(const std::string& name, int64_t x0, int64_t x1, int64_t y0, int64_t y1, int64_t zBottom,
                 int64_t top00, int64_t top10, int64_t top11, int64_t top01) {
    const double X[2] = {double(x0), double(x1)}, Y[2] = {double(y0), double(y1)};
    const double top[2][2] = {{double(top00), double(top01)}, {double(top10), double(top11)}};  // [i][j]
    auto p = [&](int i, int j, int k) { return Vec3{X[i], Y[j], k ? top[i][j] : double(zBottom)}; };
    Brush brush;
    brush.name = name;
    addFace(brush, {p(0, 0, 0), p(0, 0, 1), p(0, 1, 1), p(0, 1, 0)});  // -x
    addFace(brush, {p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1)});  // +x
    addFace(brush, {p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1)});  // -y
    addFace(brush, {p(0, 1, 0), p(0, 1, 1), p(1, 1, 1), p(1, 1, 0)});  // +y
    addFace(brush, {p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0)});  // -z
    addFace(brush, {p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)});  // +z (maybe sloped)
    map_.brushes.push_back(std::move(brush));
  }

  void box(const std::string& name, int64_t x0, int64_t x1, int64_t y0, int64_t y1, int64_t z0, int64_t z1) {
    if (x0 >= x1 || y0 >= y1 || z0 >= z1) return;
    slopedBox(name, x0, x1, y0, y1, z0, z1, z1, z1, z1);
  }

  // An octagonal prism with integer corners (sides at 45 degrees on the diagonals).
  void pillar(const std::string& name, int64_t cx, int64_t cy, int64_t radius, int64_t z0, int64_t z1) {
    const int64_t a = radius, b = (radius * 41 + 50) / 100;  // b ≈ a·tan(22.5°)
    const int64_t ring[8][2] = {{a, -b}, {a, b}, {b, a}, {-b, a}, {-a, b}, {-a, -b}, {-b, -a}, {b, -a}};
    auto p = [&](int k, int64_t z) { return Vec3{double(cx + ring[k][0]), double(cy + ring[k][1]), double(z)}; };
    Brush brush;
    brush.name = name;
    std::vector<Vec3> top, bottom;
    for (int k = 0; k < 8; ++k) top.push_back(p(k, z1));
    for (int k = 7; k >= 0; --k) bottom.push_back(p(k, z0));
    addFace(brush, top);
    addFace(brush, bottom);
    for (int k = 0; k < 8; ++k) {
      const int n = (k + 1) % 8;
      addFace(brush, {p(k, z0), p(n, z0), p(n, z1), p(k, z1)});
    }
    map_.brushes.push_back(std::move(brush));
  }

 private:
  void addFace(Brush& brush, const std::vector<Vec3>& corners) {
    Face face;
    for (const Vec3& corner : corners) face.vertices.push_back(Vertex{corner, {}, {}});
    brush.faces.push_back(std::move(face));
    ++faces_;
  }
  Map& map_;
  size_t faces_ = 0;
};

RoomPlan planRoom(uint64_t seed, uint64_t index, uint64_t columns) {
  Random random(mix(seed, index));
  const int64_t column = static_cast<int64_t>(index % columns), row = static_cast<int64_t>(index / columns);
  const int64_t width = random.range(384, 576, 16), depth = random.range(384, 576, 16);
  RoomPlan plan{};
  plan.x0 = column * kCell + (kCell - width) / 2;
  plan.x1 = plan.x0 + width;
  plan.y0 = row * kCell + (kCell - depth) / 2;
  plan.y1 = plan.y0 + depth;
  plan.floor = random.range(0, 96, 32);
  plan.height = random.range(192, 288, 32);
  plan.pillars = static_cast<int>(random.range(0, 4));
  plan.steps = random.chance(40) ? static_cast<int>(random.range(3, 7)) : 0;
  // Every room but the first in its row opens west; the first row always opens east.
  plan.doorWest = column > 0;
  plan.doorSouth = row > 0 && (column == 0 || (mix(seed ^ 0x5A5A, index) & 1));
  return plan;
}

// A wall along x (at y in [y0, y1]) from x0 to x1, with a door centered at doorX when asked.
void wallAlongX(LevelBuilder& out, const std::string& name, int64_t x0, int64_t x1, int64_t y0, int64_t y1, int64_t z0,
                int64_t z1, bool door, int64_t doorX, int64_t doorFloor) {
  if (!door) {
    out.box(name, x0, x1, y0, y1, z0, z1);
    return;
  }
  out.box(name + "_a", x0, doorX - kDoorHalf, y0, y1, z0, z1);
  out.box(name + "_b", doorX + kDoorHalf, x1, y0, y1, z0, z1);
  out.box(name + "_lintel", doorX - kDoorHalf, doorX + kDoorHalf, y0, y1, doorFloor + kDoorHeight, z1);
  out.box(name + "_sill", doorX - kDoorHalf, doorX + kDoorHalf, y0, y1, z0, doorFloor);
}

void wallAlongY(LevelBuilder& out, const std::string& name, int64_t x0, int64_t x1, int64_t y0, int64_t y1, int64_t z0,
                int64_t z1, bool door, int64_t doorY, int64_t doorFloor) {
  if (!door) {
    out.box(name, x0, x1, y0, y1, z0, z1);
    return;
  }
  out.box(name + "_a", x0, x1, y0, doorY - kDoorHalf, z0, z1);
  out.box(name + "_b", x0, x1, doorY + kDoorHalf, y1, z0, z1);
  out.box(name + "_lintel", x0, x1, doorY - kDoorHalf, doorY + kDoorHalf, doorFloor + kDoorHeight, z1);
  out.box(name + "_sill", x0, x1, doorY - kDoorHalf, doorY + kDoorHalf, z0, doorFloor);
}

void emitRoom(LevelBuilder& out, const RoomPlan& room, uint64_t index, uint64_t seed) {
  const std::string name = "room" + std::to_string(index);
  const int64_t z0 = room.floor - kWall, z1 = room.floor + room.height + kWall;
  const int64_t cx = (room.x0 + room.x1) / 2, cy = (room.y0 + room.y1) / 2;
  out.box(name + "_floor", room.x0 - kWall, room.x1 + kWall, room.y0 - kWall, room.y1 + kWall, z0, room.floor);
  out.box(name + "_ceiling", room.x0 - kWall, room.x1 + kWall, room.y0 - kWall, room.y1 + kWall,
          room.floor + room.height, z1);
  const int64_t wallBottom = room.floor, wallTop = room.floor + room.height;
  // Doors sit on the room's own floor; the corridor's ramp makes up the difference.
  wallAlongY(out, name + "_west", room.x0 - kWall, room.x0, room.y0, room.y1, wallBottom, wallTop, room.doorWest, cy,
             room.floor);
  wallAlongY(out, name + "_east", room.x1, room.x1 + kWall, room.y0, room.y1, wallBottom, wallTop, room.doorEast, cy,
             room.floor);
  wallAlongX(out, name + "_south", room.x0 - kWall, room.x1 + kWall, room.y0 - kWall, room.y0, wallBottom, wallTop,
             room.doorSouth, cx, room.floor);
  wallAlongX(out, name + "_north", room.x0 - kWall, room.x1 + kWall, room.y1, room.y1 + kWall, wallBottom, wallTop,
             room.doorNorth, cx, room.floor);

  // Pillars on a line two thirds of the way north; radius varies per room.
  Random random(mix(seed ^ 0xC0FFEE, index));
  const int64_t radius = random.range(12, 28, 4);
  for (int p = 0; p < room.pillars; ++p) {
    const int64_t px = room.x0 + (room.x1 - room.x0) * (p + 1) / (room.pillars + 1);
    const int64_t py = room.y0 + (room.y1 - room.y0) * 2 / 3;
    out.pillar(name + "_pillar" + std::to_string(p), px, py, radius, room.floor, room.floor + room.height);
  }
  // A staircase against the south wall, east of the door, rising eastwards to a landing.
  for (int s = 0; s < room.steps; ++s) {
    const int64_t x0 = cx + kDoorHalf + 16 + 32 * s, x1 = x0 + 32;
    if (x1 > room.x1) break;
    out.box(name + "_step" + std::to_string(s), x0, x1, room.y0, room.y0 + 96, room.floor, room.floor + 16 * (s + 1));
  }
}

// A corridor from room a (west or south) to room b, along x or y.
void emitCorridor(LevelBuilder& out, const RoomPlan& a, const RoomPlan& b, bool alongX, const std::string& name) {
  const int64_t ceiling = std::max(a.floor, b.floor) + kDoorHeight;
  if (alongX) {
    const int64_t x0 = a.x1 + kWall, x1 = b.x0 - kWall;
    const int64_t cy = (a.y0 + a.y1) / 2;  // a's door; b's west door is at b's center
    const int64_t cyB = (b.y0 + b.y1) / 2;
    const int64_t y0 = std::min(cy, cyB) - kDoorHalf, y1 = std::max(cy, cyB) + kDoorHalf;
    // Floor: a ramp from a's floor level to b's (a wedge whose top slopes along x).
    out.slopedBox(name + "_ramp", x0, x1, y0, y1, std::min(a.floor, b.floor) - kWall, a.floor, b.floor, b.floor,
                  a.floor);
    out.box(name + "_roof", x0, x1, y0 - kWall, y1 + kWall, ceiling, ceiling + kWall);
    out.box(name + "_side0", x0, x1, y0 - kWall, y0, std::min(a.floor, b.floor) - kWall, ceiling);
    out.box(name + "_side1", x0, x1, y1, y1 + kWall, std::min(a.floor, b.floor) - kWall, ceiling);
  } else {
    const int64_t y0 = a.y1 + kWall, y1 = b.y0 - kWall;
    const int64_t cx = (a.x0 + a.x1) / 2, cxB = (b.x0 + b.x1) / 2;
    const int64_t x0 = std::min(cx, cxB) - kDoorHalf, x1 = std::max(cx, cxB) + kDoorHalf;
    out.slopedBox(name + "_ramp", x0, x1, y0, y1, std::min(a.floor, b.floor) - kWall, a.floor, a.floor, b.floor,
                  b.floor);
    out.box(name + "_roof", x0 - kWall, x1 + kWall, y0, y1, ceiling, ceiling + kWall);
    out.box(name + "_side0", x0 - kWall, x0, y0, y1, std::min(a.floor, b.floor) - kWall, ceiling);
    out.box(name + "_side1", x1, x1 + kWall, y0, y1, std::min(a.floor, b.floor) - kWall, ceiling);
  }
}

}  // namespace

Map generateLevel(const LevelOptions& options) {
  // Square-ish grid: about 64 faces per room with its corridors.
  const uint64_t estimatedRooms = std::max<uint64_t>(1, options.targetPolygons / 64);
  const uint64_t columns = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(std::sqrt(double(estimatedRooms)))));

  // Room r's doors follow from its own plan and its east and north neighbours' plans, which
  // are pure functions of (seed, index): rooms are emitted one by one until the target is
  // reached. Doors of the last rooms may open towards rooms never emitted (to the outside).
  auto plan = [&](uint64_t index) {
    RoomPlan room = planRoom(options.seed, index, columns);
    room.doorEast = planRoom(options.seed, index + 1, columns).doorWest;
    room.doorNorth = planRoom(options.seed, index + columns, columns).doorSouth;
    return room;
  };
  Map map;
  map.sourceFile = "mapgen(seed " + std::to_string(options.seed) + ")";
  LevelBuilder builder(map);
  std::vector<RoomPlan> rooms;
  while (builder.faces() < options.targetPolygons || rooms.empty()) {
    const uint64_t r = rooms.size();
    rooms.push_back(plan(r));
    emitRoom(builder, rooms[r], r, options.seed);
    if (rooms[r].doorWest) emitCorridor(builder, rooms[r - 1], rooms[r], true, "corridor" + std::to_string(r) + "w");
    if (rooms[r].doorSouth) {
      emitCorridor(builder, rooms[r - columns], rooms[r], false, "corridor" + std::to_string(r) + "s");
    }
  }
  return map;
}

std::string levelToObj(const Map& level, const LevelOptions& options) {
  std::string out;
  out.reserve(level.brushes.size() * 400);
  out += "# Generated by mapgen: seed " + std::to_string(options.seed) + ", target " +
         std::to_string(options.targetPolygons) + " polygons.\n";
  out += "# Rooms, corridors, stairs, ramps and pillars; one closed convex brush per object.\n";
  uint64_t nextVertex = 1;
  auto number = [&out](double value) {
    // Coordinates are integers by construction.
    out += std::to_string(static_cast<int64_t>(value));
  };
  for (const Brush& brush : level.brushes) {
    out += "o ";
    out += brush.name;
    out += '\n';
    // Corners shared by the brush's faces are written once (a box has 8, not 24).
    std::vector<Vec3> corners;
    std::vector<std::vector<uint64_t>> faceIndices;
    for (const Face& face : brush.faces) {
      std::vector<uint64_t>& indices = faceIndices.emplace_back();
      for (const Vertex& v : face.vertices) {
        size_t k = 0;
        while (k < corners.size() && !(corners[k] == v.position)) ++k;
        if (k == corners.size()) corners.push_back(v.position);
        indices.push_back(nextVertex + k);
      }
    }
    for (const Vec3& corner : corners) {
      out += "v ";
      number(corner.x);
      out += ' ';
      number(corner.y);
      out += ' ';
      number(corner.z);
      out += '\n';
    }
    for (const std::vector<uint64_t>& indices : faceIndices) {
      out += 'f';
      for (uint64_t index : indices) {
        out += ' ';
        out += std::to_string(index);
      }
      out += '\n';
    }
    nextVertex += corners.size();
  }
  return out;
}

}  // namespace gbsp::mapgen
