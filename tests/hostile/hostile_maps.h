// The adversarial inputs of docs/exit-codes.md ("Growth"), as text: tests build them at the
// size they need and make_hostile writes them for benchmarks, so no big file is kept.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace gbsp::hostile {

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

inline std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v == 0.0 ? 0.0 : v);
  return buffer;
}

// The convex brush: the planes tangent to a sphere at N Fibonacci points. Every plane is a face
// (its tangent point lies behind every other plane). Each face is a square on its plane clipped
// by the planes of its neighbours on the sphere (the points within a window of indices, which
// holds every neighbour of a Fibonacci lattice); each corner is recorded as the three planes
// meeting there and computed once from them, so faces sharing a corner share its coordinates
// exactly and the surface is closed.
inline std::string convexBrushObj(size_t n) {
  const double radius = 1000.0;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<V3> normal(n);
  for (size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * double(i) + 1.0) / double(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    normal[i] = {r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z};
  }
  // The corner where planes a < b < c meet.
  auto corner = [&](std::array<uint32_t, 3> key) {
    std::sort(key.begin(), key.end());
    const V3 &n0 = normal[key[0]], &n1 = normal[key[1]], &n2 = normal[key[2]];
    const V3 c12 = cross(n1, n2), c20 = cross(n2, n0), c01 = cross(n0, n1);
    const double det = dot(n0, c12);
    return (c12 + c20 + c01) * (radius / det);
  };
  const size_t window = size_t(6.0 * std::sqrt(double(n))) + 32;
  std::map<std::array<uint32_t, 3>, uint32_t> cornerIndex;
  std::vector<V3> corners;
  std::vector<std::vector<uint32_t>> faces(n);
  // A face polygon as its corners, each with the plane of the edge leaving it (kNone: an edge
  // of the starting square).
  struct Point {
    V3 p;
    uint32_t edge;
  };
  constexpr uint32_t kNone = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    const V3 nn = normal[i];
    const V3 helper = std::fabs(nn.x) < 0.6 ? V3{1, 0, 0} : V3{0, 1, 0};
    V3 u = cross(nn, helper);
    u = u * (1.0 / std::sqrt(dot(u, u)));
    const V3 v = cross(nn, u);
    const V3 centre = nn * radius;
    const double half = 4.0 * radius;
    std::vector<Point> polygon = {{centre + (u + v) * half, kNone},
                                  {centre + (v - u) * half, kNone},
                                  {centre - (u + v) * half, kNone},
                                  {centre + (u - v) * half, kNone}};
    const size_t from = i > window ? i - window : 0, to = std::min(n, i + window + 1);
    for (size_t j = from; j < to && !polygon.empty(); ++j) {
      if (j == i) continue;
      std::vector<Point> kept;
      for (size_t k = 0; k < polygon.size(); ++k) {
        const Point& p = polygon[k];
        const Point& q = polygon[(k + 1) % polygon.size()];
        const double dp = dot(normal[j], p.p) - radius, dq = dot(normal[j], q.p) - radius;
        const V3 x = p.p + (q.p - p.p) * (dp / (dp - dq));
        if (dp <= 0.0 && dq > 0.0) {
          kept.push_back(p);
          if (dp < 0.0)
            kept.push_back({x, uint32_t(j)});  // leaving: the new edge runs along plane j
          else
            kept.back().edge = uint32_t(j);
        } else if (dp <= 0.0) {
          kept.push_back(p);
        } else if (dq < 0.0) {
          kept.push_back({x, p.edge});  // entering: the rest of the old edge
        }
      }
      polygon = std::move(kept);
    }
    std::vector<uint32_t>& face = faces[i];
    for (size_t k = 0; k < polygon.size(); ++k) {
      const uint32_t in = polygon[(k + polygon.size() - 1) % polygon.size()].edge, out = polygon[k].edge;
      if (in == kNone || out == kNone || in == out) {
        return std::string();  // not closed by its neighbours (a window too small)
      }
      std::array<uint32_t, 3> sorted{uint32_t(i), in, out};
      std::sort(sorted.begin(), sorted.end());
      auto [at, added] = cornerIndex.try_emplace(sorted, uint32_t(corners.size()));
      if (added) corners.push_back(corner(sorted));
      if (face.empty() || face.back() != at->second) face.push_back(at->second);
    }
    while (face.size() > 1 && face.front() == face.back()) face.pop_back();
  }
  std::string text = "# make_hostile convex " + std::to_string(n) + ": one closed convex brush\no convex\n";
  for (const V3& c : corners) text += "v " + number(c.x) + " " + number(c.y) + " " + number(c.z) + "\n";
  for (const std::vector<uint32_t>& face : faces) {
    text += "f";
    for (uint32_t c : face) text += " " + std::to_string(c + 1);
    text += "\n";
  }
  return text;
}

// A box brush of the .map format: the six planes of [lo, hi].
inline std::string mapBox(V3 lo, V3 hi) {
  auto p = [](double x, double y, double z) { return "( " + number(x) + " " + number(y) + " " + number(z) + " ) "; };
  std::string s = "{\n";
  s += p(lo.x, lo.y, lo.z) + p(lo.x, lo.y + 1, lo.z) + p(lo.x, lo.y, lo.z + 1) + "wall 0 0 0 1 1\n";
  s += p(hi.x, lo.y, lo.z) + p(hi.x, lo.y, lo.z + 1) + p(hi.x, lo.y + 1, lo.z) + "wall 0 0 0 1 1\n";
  s += p(lo.x, lo.y, lo.z) + p(lo.x, lo.y, lo.z + 1) + p(lo.x + 1, lo.y, lo.z) + "wall 0 0 0 1 1\n";
  s += p(lo.x, hi.y, lo.z) + p(lo.x + 1, hi.y, lo.z) + p(lo.x, hi.y, lo.z + 1) + "wall 0 0 0 1 1\n";
  s += p(lo.x, lo.y, lo.z) + p(lo.x + 1, lo.y, lo.z) + p(lo.x, lo.y + 1, lo.z) + "wall 0 0 0 1 1\n";
  s += p(lo.x, lo.y, hi.z) + p(lo.x, lo.y + 1, hi.z) + p(lo.x + 1, lo.y, hi.z) + "wall 0 0 0 1 1\n";
  return s + "}\n";
}

// The corridor: legs along x, each LENGTH long, joined by short legs along y (a zig-zag),
// 64 units wide and high inside, walls 16 thick, open at the end of the last leg.
inline std::string corridorMap(long legs, double length) {
  const double w = 64.0, t = 16.0, step = w + t;  // inside width, wall thickness, leg pitch
  std::string text = "{\n\"classname\" \"worldspawn\"\n";
  // Floor and ceiling over the whole zig-zag.
  const double yMax = double(legs) * step + t;
  text += mapBox({-t, -t, -t}, {length + t, yMax, 0});
  text += mapBox({-t, -t, w}, {length + t, yMax, w + t});
  // The outer walls at x = -t and x = length (opened by the legs' turns), y = -t and y = yMax.
  for (long k = 0; k < legs; ++k) {
    const double y0 = double(k) * step;  // the leg runs y0 .. y0 + w
    // The wall between this leg and the next: from one end, leaving a gap at the other.
    const bool gapAtEnd = k % 2 == 0;
    if (k + 1 < legs) {
      text += gapAtEnd ? mapBox({-t, y0 + w, 0}, {length - w, y0 + step, w})
                       : mapBox({w, y0 + w, 0}, {length + t, y0 + step, w});
    }
  }
  text += mapBox({-t, -t, 0}, {length + t, 0, w});  // y = -t side
  text += mapBox({-t, -t, 0}, {0, yMax, w});        // x = -t side
  // The x = length side, open beside the last leg.
  text += mapBox({length, -t, 0}, {length + t, double(legs - 1) * step, w});
  text += mapBox({-t, double(legs - 1) * step + w, 0}, {length + t, yMax, w});  // the far side
  text += "}\n{\n\"classname\" \"info_player_start\"\n\"origin\" \"32 32 32\"\n}\n";
  return text;
}

// A sealed box whose worldspawn and one point entity carry N keys each.
inline std::string keysMap(long count) {
  std::string keys;
  for (long k = 0; k < count; ++k) keys += "\"k" + std::to_string(k) + "\" \"" + std::to_string(k) + "\"\n";
  std::string text = "{\n\"classname\" \"worldspawn\"\n" + keys;
  text += mapBox({-16, -16, -16}, {272, 272, 0}) + mapBox({-16, -16, 256}, {272, 272, 272});
  text += mapBox({-16, -16, 0}, {0, 272, 256}) + mapBox({256, -16, 0}, {272, 272, 256});
  text += mapBox({0, -16, 0}, {256, 0, 256}) + mapBox({0, 256, 0}, {256, 272, 256});
  text += "}\n{\n\"classname\" \"info_player_start\"\n\"origin\" \"128 128 128\"\n" + keys + "}\n";
  return text;
}

// Two unit cubes 1e8 apart along x; their manifest puts a knight between them.
inline std::string farObj() {
  std::string text = "# make_hostile far: two unit cubes 1e8 apart\n";
  const double at[2] = {0.0, 1e8};
  for (int c = 0; c < 2; ++c) {
    text += "o cube" + std::to_string(c) + "\n";
    for (int k = 0; k < 8; ++k) {
      text += "v " + number(at[c] + (k & 1)) + " " + number((k >> 1) & 1) + " " + number((k >> 2) & 1) + "\n";
    }
    const int b = 8 * c;
    auto f = [&](int p, int q, int r, int s) {
      text += "f " + std::to_string(b + p) + " " + std::to_string(b + q) + " " + std::to_string(b + r) + " " +
              std::to_string(b + s) + "\n";
    };
    f(1, 3, 4, 2), f(5, 6, 8, 7), f(1, 2, 6, 5), f(3, 7, 8, 4), f(1, 5, 7, 3), f(2, 4, 8, 6);
  }
  return text;
}

// The manifest beside farObj: a player start in the open space between the cubes.
inline std::string farManifest() {
  return "{\"version\": 1, \"entities\": [{\"classname\": \"info_player_start\", \"origin\": [5e7, 0.5, 0.5]}]}\n";
}
}  // namespace gbsp::hostile
