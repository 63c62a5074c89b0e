// What the pictures of lib/gbsp/viz share (partition_svg.cpp, tree_dot.cpp, fragments_gltf.cpp):
// number text, colours (the depth hue ramp, the contents fills, the visible-count ramp and its
// classes), 2D points and half-plane clipping, the fragments' bounds. Not part of the API.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/box.h"
#include "gbsp/viz/viz.h"

namespace gbsp::viz_detail {

// Fixed-point text with `decimals` digits, "-0.00" written as "0.00".
inline std::string fixed(double value, int decimals) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  std::string text = ec == std::errc() ? std::string(buffer, end) : std::string("0");
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};

// Hue in degrees (0 red, 120 green, 240 blue), full saturation, value `v`.
inline Rgb hueColor(double hue, double v = 1.0) {
  hue = std::fmod(std::fmod(hue, 360.0) + 360.0, 360.0);
  const double c = v;
  const double x = c * (1.0 - std::fabs(std::fmod(hue / 60.0, 2.0) - 1.0));
  const int sector = std::min(5, int(hue / 60.0));
  Rgb out;
  switch (sector) {
    case 0:
      out = {c, x, 0};
      break;
    case 1:
      out = {x, c, 0};
      break;
    case 2:
      out = {0, c, x};
      break;
    case 3:
      out = {0, x, c};
      break;
    case 4:
      out = {x, 0, c};
      break;
    default:
      out = {c, 0, x};
      break;
  }
  return out;
}

// Root blue, deepest red.
inline double depthHue(uint32_t depth, uint32_t maxDepth) {
  return maxDepth == 0 ? 240.0 : 240.0 * (1.0 - double(depth) / double(maxDepth));
}

inline std::string svgColor(const Rgb& c) {
  auto channel = [](double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", channel(c.r), channel(c.g), channel(c.b));
  return buffer;
}

struct Point2 {
  double x = 0.0, y = 0.0;
};

// Keeps the part of convex polygon `in` where a·p <= d (Sutherland–Hodgman, one plane).
inline std::vector<Point2> clipHalfPlane(const std::vector<Point2>& in, double ax, double ay, double d) {
  std::vector<Point2> out;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Point2& p = in[i];
    const Point2& q = in[(i + 1) % n];
    const double sp = ax * p.x + ay * p.y - d;
    const double sq = ax * q.x + ay * q.y - d;
    if (sp <= 0.0) out.push_back(p);
    if ((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0)) {
      const double t = sp / (sp - sq);
      out.push_back({p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t});
    }
  }
  return out;
}

inline Box fragmentBounds(const Tree& tree) {
  Box b;
  for (const Fragment& f : tree.fragments) {
    for (uint32_t v = 0; v < f.vertexCount; ++v) b.extend(tree.vertices[f.firstVertex + v]);
  }
  return b;
}

// Black or white, whichever contrasts more with `background` (WCAG 2 relative luminance and
// contrast ratio; for any colour the better of the two reaches at least 4.5:1).
inline std::string readableTextColor(const Rgb& background) {
  auto linear = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double l = 0.2126 * linear(background.r) + 0.7152 * linear(background.g) + 0.0722 * linear(background.b);
  return (l + 0.05) / 0.05 >= 1.05 / (l + 0.05) ? "#000000" : "#ffffff";
}

// The grid step: 1, 2 or 5 × 10^k, the smallest giving at most about 10 lines across `span`.
inline double gridStep(double span) {
  const double raw = std::max(span, 1e-300) / 10.0;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10.0 * power;
}

// Text for an SVG <title> or <text>, or HTML text and attribute values: & < > " escaped (brush,
// material and file names come from the user).
inline std::string xmlText(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The extreme points along direction (dx, dy) of a set of points: the segment a vertical
// polygon makes in a top-down view.
inline bool extremeSegment(const std::vector<Point2>& points, double dx, double dy, Point2& a, Point2& b) {
  if (points.empty()) return false;
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (const Point2& p : points) {
    const double t = dx * p.x + dy * p.y;
    if (t < lo) lo = t, a = p;
    if (t > hi) hi = t, b = p;
  }
  return true;
}

inline Rgb hexColor(uint32_t rgb) {
  return {((rgb >> 16) & 255) / 255.0, ((rgb >> 8) & 255) / 255.0, (rgb & 255) / 255.0};
}

// One fill per contents value (lib/gbsp/model/contents.h), in value order.
inline Rgb contentsColor(uint32_t contents) { return hexColor(contentsColorRgb(contents)); }

// A sequential ramp from few (dark blue) to many (yellow), through the anchors of viridis.
inline Rgb rampColor(double t) {
  static constexpr uint32_t kAnchors[] = {0x440154, 0x3b528b, 0x21918c, 0x5ec962, 0xfde725};
  constexpr int kLast = int(std::size(kAnchors)) - 1;
  t = std::clamp(t, 0.0, 1.0) * kLast;
  const int i = std::min(int(t), kLast - 1);
  const Rgb a = hexColor(kAnchors[i]), b = hexColor(kAnchors[i + 1]);
  const double f = t - i;
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}

// The visible-count classes of the legend: at most eight ranges of whole numbers, as even as
// whole numbers allow, covering lowest..highest; starts[i] is the first count of class i.
struct CountClasses {
  std::vector<uint32_t> starts;
  uint32_t highest = 0;
  size_t classOf(uint32_t count) const {
    size_t c = 0;
    while (c + 1 < starts.size() && starts[c + 1] <= count) ++c;
    return c;
  }
  uint32_t last(size_t c) const { return c + 1 < starts.size() ? starts[c + 1] - 1 : highest; }
  Rgb color(size_t c) const { return rampColor(starts.size() > 1 ? double(c) / double(starts.size() - 1) : 0.0); }
};

inline CountClasses countClasses(const std::vector<uint32_t>& counts) {
  CountClasses classes;
  uint32_t lowest = kNoVisibleCount, highest = 0;
  for (uint32_t count : counts) {
    if (count == kNoVisibleCount) continue;
    lowest = std::min(lowest, count);
    highest = std::max(highest, count);
  }
  if (lowest == kNoVisibleCount) return classes;
  const uint64_t span = uint64_t(highest) - lowest + 1;
  const uint64_t n = std::min<uint64_t>(8, span);
  for (uint64_t c = 0; c < n; ++c) classes.starts.push_back(uint32_t(lowest + (c * span + n - 1) / n));
  classes.highest = highest;
  return classes;
}

}  // namespace gbsp::viz_detail
