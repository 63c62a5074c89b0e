#include "gbsp/viz/viz.h"

#include "gbsp/model/diagnostics.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "gbsp/bsp/traverse.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/map.h"
#include "gbsp/portals/cells.h"

namespace gbsp {

uint32_t contentsColorRgb(uint32_t contents) {
  static constexpr uint32_t kColors[kContentsCount] = {
      0xfff8dc,  // empty: pale cream
      0x8a7f73,  // solid: stone
      0x3f7fd8,  // water
      0x7cc43c,  // slime
      0xe4572e,  // lava
      0x9ad4f0,  // sky
      0xc46fd0,  // clip
      0xf0b43c,  // trigger
      0xb8b8f0,  // hint
      0xd0d0d0,  // skip
      0xf08cc0,  // origin
      0xc7a774,  // detail
  };
  return contents < kContentsCount ? kColors[contents] : 0x000000;
}

namespace {

// Fixed-point text with `decimals` digits, "-0.00" written as "0.00".
std::string fixed(double value, int decimals) {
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
Rgb hueColor(double hue, double v = 1.0) {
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
double depthHue(uint32_t depth, uint32_t maxDepth) {
  return maxDepth == 0 ? 240.0 : 240.0 * (1.0 - double(depth) / double(maxDepth));
}

std::string svgColor(const Rgb& c) {
  auto channel = [](double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", channel(c.r), channel(c.g), channel(c.b));
  return buffer;
}

struct Point2 {
  double x = 0.0, y = 0.0;
};

// Keeps the part of convex polygon `in` where a·p <= d (Sutherland–Hodgman, one plane).
std::vector<Point2> clipHalfPlane(const std::vector<Point2>& in, double ax, double ay, double d) {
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

struct Bounds {
  Vec3 min{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 max{std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
           std::numeric_limits<double>::lowest()};
  bool empty = true;
  void add(const Vec3& p) {
    min = {std::min(min.x, p.x), std::min(min.y, p.y), std::min(min.z, p.z)};
    max = {std::max(max.x, p.x), std::max(max.y, p.y), std::max(max.z, p.z)};
    empty = false;
  }
};

Bounds fragmentBounds(const Tree& tree) {
  Bounds b;
  for (const Fragment& f : tree.fragments) {
    for (uint32_t v = 0; v < f.vertexCount; ++v) b.add(tree.vertices[f.firstVertex + v].position);
  }
  return b;
}

}  // namespace

std::vector<uint32_t> nodeDepths(const Tree& tree) {
  std::vector<uint32_t> depth(tree.nodes.size(), 0);
  // Pre-order: a child always comes after its parent, so one forward pass suffices.
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    const Node& node = tree.nodes[i];
    if (!isLeaf(node.back) && node.back < depth.size()) depth[node.back] = depth[i] + 1;
    if (!isLeaf(node.front) && node.front < depth.size()) depth[node.front] = depth[i] + 1;
  }
  return depth;
}

namespace {

// Black or white, whichever contrasts more with `background` (WCAG 2 relative luminance and
// contrast ratio; for any colour the better of the two reaches at least 4.5:1).
std::string readableTextColor(const Rgb& background) {
  auto linear = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double l = 0.2126 * linear(background.r) + 0.7152 * linear(background.g) + 0.0722 * linear(background.b);
  return (l + 0.05) / 0.05 >= 1.05 / (l + 0.05) ? "#000000" : "#ffffff";
}

// The grid step: 1, 2 or 5 × 10^k, the smallest giving at most about 10 lines across `span`.
double gridStep(double span) {
  const double raw = std::max(span, 1e-300) / 10.0;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10.0 * power;
}

// Text for an SVG <title> or <text>: & < > escaped (brush and material names come from the map).
std::string xmlText(const std::string& text) {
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
bool extremeSegment(const std::vector<Point2>& points, double dx, double dy, Point2& a, Point2& b) {
  if (points.empty()) return false;
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (const Point2& p : points) {
    const double t = dx * p.x + dy * p.y;
    if (t < lo) lo = t, a = p;
    if (t > hi) hi = t, b = p;
  }
  return true;
}

Rgb hexColor(uint32_t rgb) { return {((rgb >> 16) & 255) / 255.0, ((rgb >> 8) & 255) / 255.0, (rgb & 255) / 255.0}; }

// One fill per contents value (lib/gbsp/model/contents.h), in value order.
Rgb contentsColor(uint32_t contents) { return hexColor(contentsColorRgb(contents)); }

// A sequential ramp from few (dark blue) to many (yellow), through the anchors of viridis.
Rgb rampColor(double t) {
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

CountClasses countClasses(const std::vector<uint32_t>& counts) {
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

}  // namespace

double svgCutHeight(const Tree& tree, const SvgOptions& options) {
  if (std::isfinite(options.cutHeight)) return options.cutHeight;
  const Bounds bounds = fragmentBounds(tree);
  return bounds.empty ? 0.0 : (bounds.min.z + bounds.max.z) / 2;
}

std::string partitionSvg(const Tree& tree, const SvgOptions& options) {
  const Bounds bounds = fragmentBounds(tree);
  const std::vector<uint32_t> depth = nodeDepths(tree);
  const uint32_t maxDepth = depth.empty() ? 0 : *std::max_element(depth.begin(), depth.end());
  const double cut = svgCutHeight(tree, options);

  // The picture is drawn in map units: SVG x is the map's x, SVG y is the map's −y (y up). The
  // view box is the level's bounds with a margin of 5% of its larger side, a caption band above
  // and a legend band below; the width and height attributes give it `options.width` pixels
  // across, so a viewer scales the whole level, never crops it.
  const double levelMinX = bounds.empty ? 0.0 : bounds.min.x, levelMaxX = bounds.empty ? 1.0 : bounds.max.x;
  const double levelMinY = bounds.empty ? 0.0 : bounds.min.y, levelMaxY = bounds.empty ? 1.0 : bounds.max.y;
  const double largest = std::max(levelMaxX - levelMinX, levelMaxY - levelMinY);
  const double margin = largest > 0.0 ? 0.05 * largest : 1.0;
  const double minX = levelMinX - margin, maxX = levelMaxX + margin;
  const double minY = levelMinY - margin, maxY = levelMaxY + margin;
  const double scale = options.width / (maxX - minX);  // pixels per map unit
  const double pixel = 1.0 / scale;                    // one pixel in map units
  const bool drawLeaves = options.leaves != SvgLeaves::None;
  const double captionHeight = (drawLeaves ? 54.0 : 38.0) * pixel, legendHeight = (drawLeaves ? 52.0 : 28.0) * pixel;
  const double viewX = minX, viewY = -maxY - captionHeight;
  const double viewWidth = maxX - minX, viewHeight = (maxY - minY) + captionHeight + legendHeight;
  // Enough decimals for a hundredth of a pixel.
  const int decimals = std::clamp(int(std::ceil(std::log10(scale * 100.0))), 0, 12);
  auto num = [&](double v) { return fixed(v, decimals); };
  auto sx = [&](double x) { return num(x); };
  auto sy = [&](double y) { return num(-y); };
  auto px = [&](double pixels) { return num(pixels * pixel); };  // a length given in pixels

  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(options.width, 0) + "\" height=\"" +
         fixed(viewHeight * scale, 0) + "\" viewBox=\"" + num(viewX) + " " + num(viewY) + " " + num(viewWidth) + " " +
         num(viewHeight) + "\" data-level-bounds=\"" + formatNumber(levelMinX) + " " + formatNumber(levelMinY) + " " +
         formatNumber(levelMaxX) + " " + formatNumber(levelMaxY) + "\" data-cut-height=\"" + formatNumber(cut) +
         "\">\n";
  svg += "<title>BSP partition seen from above (x right, y up), cut at z = " + formatNumber(cut) + ": " +
         std::to_string(tree.nodes.size()) + " nodes, " + std::to_string(tree.fragments.size()) + " fragments, depth " +
         std::to_string(maxDepth) + "</title>\n";
  svg += "<rect x=\"" + num(viewX) + "\" y=\"" + num(viewY) + "\" width=\"" + num(viewWidth) + "\" height=\"" +
         num(viewHeight) + "\" fill=\"#ffffff\"/>\n";

  // Leaves, under everything: each leaf's cell cut at the plan's height, clipped to the plan area.
  std::string leafLegend;
  if (drawLeaves && !tree.empty()) {
    const LeafCells cells = leafCells(tree);
    const double epsilon = std::max(tree.epsilon, 1e-12);
    const bool byVisible = options.leaves == SvgLeaves::Visible;
    const bool countsGiven = options.visibleCounts.size() == tree.leaves.size();
    const CountClasses classes =
        countClasses(byVisible && countsGiven ? options.visibleCounts : std::vector<uint32_t>{});
    std::vector<uint8_t> contentsDrawn(kContentsCount + 1, 0);  // the last: an unknown value
    bool outsideDrawn = false, rowlessDrawn = false;
    std::string leafPolygons;
    for (uint32_t leaf = 0; leaf < cells.cells.size() && leaf < tree.leaves.size(); ++leaf) {
      const std::vector<Vec3> section = cellSection(cells.cells[leaf], cut, epsilon);
      if (section.empty()) continue;
      std::vector<Point2> plan;
      for (const Vec3& p : section) plan.push_back({p.x, p.y});
      plan = clipHalfPlane(plan, 1, 0, maxX);
      plan = clipHalfPlane(plan, -1, 0, -minX);
      plan = clipHalfPlane(plan, 0, 1, maxY);
      plan = clipHalfPlane(plan, 0, -1, -minY);
      if (plan.size() < 3) continue;
      const Leaf& record = tree.leaves[leaf];
      const std::string contents(contentsName(record.contents));
      std::string fill, title = "leaf " + std::to_string(leaf) + ": " + contents, data;
      if (record.outside) title += ", outside (the void around the sealed level)";
      if (byVisible) {
        const uint32_t count = countsGiven ? options.visibleCounts[leaf] : kNoVisibleCount;
        if (count == kNoVisibleCount) {
          fill = "none";
          title += ", no visibility row";
          rowlessDrawn = true;
        } else {
          fill = svgColor(classes.color(classes.classOf(count)));
          title += ", sees " + std::to_string(count) + " lea" + (count == 1 ? "f" : "ves");
          data = " data-visible=\"" + std::to_string(count) + "\"";
        }
      } else if (record.outside) {
        fill = "url(#outside-hatch)";
        outsideDrawn = true;
      } else {
        fill = svgColor(contentsColor(record.contents));
        contentsDrawn[std::min<uint32_t>(record.contents, kContentsCount)] = 1;
      }
      std::string points;
      for (const Point2& p : plan) points += (points.empty() ? "" : " ") + sx(p.x) + "," + sy(p.y);
      leafPolygons += "<polygon data-leaf=\"" + std::to_string(leaf) + "\" data-contents=\"" + contents + "\"" + data +
                      " points=\"" + points + "\" fill=\"" + fill + "\"><title>" + xmlText(title) +
                      "</title></polygon>\n";
    }
    svg += "<defs><pattern id=\"outside-hatch\" patternUnits=\"userSpaceOnUse\" width=\"" + px(8) + "\" height=\"" +
           px(8) + "\" patternTransform=\"rotate(45)\"><rect width=\"" + px(8) + "\" height=\"" + px(8) +
           "\" fill=\"#e4e4e4\"/><rect width=\"" + px(3) + "\" height=\"" + px(8) +
           "\" fill=\"#a0a0a0\"/></pattern></defs>\n";
    svg += "<g id=\"leaves\" stroke=\"#a8a8a8\" stroke-width=\"" + px(0.5) + "\">\n" + leafPolygons + "</g>\n";

    // Their legend: a row below the depth ramp.
    const double rowTop = -minY + 28.0 * pixel;
    leafLegend += "<text x=\"" + sx(minX + 4 * pixel) + "\" y=\"" + num(rowTop + 18 * pixel) + "\" fill=\"#000000\">" +
                  (byVisible ? "leaves seen" : "leaves") + "</text>\n";
    double x = minX + 80.0 * pixel;
    auto swatch = [&](const std::string& fill, const std::string& label, double labelPixels) {
      leafLegend += "<rect x=\"" + num(x) + "\" y=\"" + num(rowTop + 6 * pixel) + "\" width=\"" + px(16) +
                    "\" height=\"" + px(16) + "\" fill=\"" + fill + "\" stroke=\"#808080\" stroke-width=\"" + px(0.5) +
                    "\"/>\n";
      leafLegend += "<text x=\"" + num(x + 20 * pixel) + "\" y=\"" + num(rowTop + 18 * pixel) + "\" fill=\"#000000\">" +
                    xmlText(label) + "</text>\n";
      x += (24.0 + labelPixels) * pixel;
    };
    if (byVisible) {
      for (size_t c = 0; c < classes.starts.size(); ++c) {
        const uint32_t first = classes.starts[c], last = classes.last(c);
        const std::string label =
            first == last ? std::to_string(first) : std::to_string(first) + "\u2013" + std::to_string(last);
        leafLegend += "<g data-visible-class=\"" + std::to_string(first) + " " + std::to_string(last) + "\">\n";
        swatch(svgColor(classes.color(c)), label, 7.0 * double(label.size()) + 4.0);
        leafLegend += "</g>\n";
      }
      if (rowlessDrawn) swatch("none", "no row", 45.0);
    } else {
      for (uint32_t c = 0; c < kContentsCount; ++c) {
        if (!contentsDrawn[c]) continue;
        const std::string name(contentsName(c));
        swatch(svgColor(contentsColor(c)), name, 7.0 * double(name.size()) + 4.0);
      }
      if (contentsDrawn[kContentsCount]) swatch("#000000", "unknown", 53.0);
      if (outsideDrawn) swatch("url(#outside-hatch)", "outside (the void)", 112.0);
    }
  }

  // The coordinate grid, in map units, across the plan area.
  const double step = gridStep(largest > 0.0 ? largest : 1.0);
  svg += "<g id=\"grid\" stroke=\"#d8d8d8\" stroke-width=\"" + px(1) + "\" font-family=\"sans-serif\" font-size=\"" +
         px(10) + "\" fill=\"#707070\">\n";
  std::string gridPath, gridLabels;
  for (double k = std::ceil(minX / step); k * step <= maxX; ++k) {
    const double x = k * step;
    gridPath += "M" + sx(x) + " " + sy(minY) + "V" + sy(maxY);
    gridLabels += "<text x=\"" + sx(x + 2 * pixel) + "\" y=\"" + sy(minY + 3 * pixel) + "\" stroke=\"none\">" +
                  formatNumber(x) + "</text>\n";
  }
  for (double k = std::ceil(minY / step); k * step <= maxY; ++k) {
    const double y = k * step;
    gridPath += "M" + sx(minX) + " " + sy(y) + "H" + sx(maxX);
    gridLabels += "<text x=\"" + sx(minX + 2 * pixel) + "\" y=\"" + sy(y + 2 * pixel) + "\" stroke=\"none\">" +
                  formatNumber(y) + "</text>\n";
  }
  svg += "<path fill=\"none\" d=\"" + gridPath + "\"/>\n" + gridLabels + "</g>\n";

  // Fragments painted back to front as seen from above the map, so what is on top shows. A
  // vertical fragment (a wall) has no area from above: it is drawn as the thick segment where
  // it stands below the cut, like a wall cut in an architect's plan, so that a map of walls
  // alone still shows its rooms.
  std::string polygons, walls;
  if (!tree.empty() && !bounds.empty) {
    const Vec3 eye{(bounds.min.x + bounds.max.x) / 2, (bounds.min.y + bounds.max.y) / 2,
                   bounds.max.z + 1.0 + (bounds.max.z - bounds.min.z)};
    for (uint32_t f : drawOrder(tree, eye, DrawOrder::BackToFront)) {
      const Fragment& fragment = tree.fragments[f];
      double lowest = std::numeric_limits<double>::max();
      for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
        lowest = std::min(lowest, tree.vertices[fragment.firstVertex + v].position.z);
      }
      if (lowest > cut || fragment.vertexCount < 3) continue;
      const uint32_t d = fragment.node < depth.size() ? depth[fragment.node] : 0;
      const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
      std::string tooltip = "fragment " + std::to_string(f);
      if (source.brush < tree.brushes.size()) {
        const BrushRecord& brush = tree.brushes[source.brush];
        tooltip += ", brush \"" + brush.name + "\" (" + std::to_string(source.brush) + ")";
        if (fragment.sourcePolygon >= brush.firstSourcePolygon) {
          tooltip +=
              ", face " + std::to_string(fragment.sourcePolygon - brush.firstSourcePolygon + 1) + " of the brush";
        }
      }
      tooltip += " (source polygon " + std::to_string(fragment.sourcePolygon) + ")";
      if (source.material < tree.materials.size()) tooltip += ", material " + tree.materials[source.material];
      tooltip += ", node " + std::to_string(fragment.node) + ", depth " + std::to_string(d);
      const std::string colour = svgColor(hueColor(depthHue(d, maxDepth)));
      const Vec3 normal = tree.planes[source.plane].normal;
      const double horizontal = std::hypot(normal.x, normal.y);
      if (std::fabs(normal.z) < 1e-6 * std::max(horizontal, 1e-300)) {
        // The wall's points at or below the cut: its vertices there and its edges' crossings.
        std::vector<Point2> below;
        for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
          const Vec3& p = tree.vertices[fragment.firstVertex + v].position;
          const Vec3& q = tree.vertices[fragment.firstVertex + (v + 1) % fragment.vertexCount].position;
          if (p.z <= cut) below.push_back({p.x, p.y});
          if ((p.z < cut && q.z > cut) || (p.z > cut && q.z < cut)) {
            const double t = (cut - p.z) / (q.z - p.z);
            below.push_back({p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t});
          }
        }
        Point2 a, b;
        if (!extremeSegment(below, -normal.y / horizontal, normal.x / horizontal, a, b)) continue;
        walls += "<polyline points=\"" + sx(a.x) + "," + sy(a.y) + " " + sx(b.x) + "," + sy(b.y) + "\" stroke=\"" +
                 colour + "\"><title>" + xmlText(tooltip) + " (a wall)</title></polyline>\n";
        continue;
      }
      std::string points;
      for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
        const Vec3& p = tree.vertices[fragment.firstVertex + v].position;
        points += (v ? " " : "") + sx(p.x) + "," + sy(p.y);
      }
      polygons += "<polygon points=\"" + points + "\" fill=\"" + colour + "\"><title>" + xmlText(tooltip) +
                  "</title></polygon>\n";
    }
  }
  svg += "<g id=\"fragments\" stroke=\"#202020\" stroke-width=\"" + px(0.5) + "\" fill-opacity=\"" +
         (drawLeaves ? "0" : "0.85") + "\">\n" + polygons + "</g>\n";
  svg += "<g id=\"walls\" fill=\"none\" stroke-width=\"" + px(4) + "\" stroke-linecap=\"square\">\n" + walls + "</g>\n";

  // Splitting planes: a vertical plane is a line in this view; it is drawn across its node's
  // region inside the level: the level's bounds cut by its ancestors' vertical planes.
  // (Ancestors with non-vertical planes cut in height only, which this view cannot show.)
  if (options.planes && !tree.empty() && !bounds.empty) {
    svg += "<g id=\"planes\" fill=\"none\" stroke-linecap=\"round\">\n";
    struct Item {
      uint32_t node;
      std::vector<Point2> cell;
    };
    std::vector<Item> stack;
    stack.push_back(
        {0, {{levelMinX, levelMinY}, {levelMaxX, levelMinY}, {levelMaxX, levelMaxY}, {levelMinX, levelMaxY}}});
    std::vector<std::string> lines(tree.nodes.size());
    while (!stack.empty()) {
      Item item = std::move(stack.back());
      stack.pop_back();
      const Node& node = tree.nodes[item.node];
      const Plane& plane = tree.planes[node.plane];
      const double horizontal = std::hypot(plane.normal.x, plane.normal.y);
      const bool vertical = std::fabs(plane.normal.z) < 1e-6 && horizontal > 0.0;
      std::vector<Point2> backCell = item.cell, frontCell = item.cell;
      if (vertical) {
        const double ax = plane.normal.x / horizontal, ay = plane.normal.y / horizontal;
        const double d = plane.distance / horizontal;
        backCell = clipHalfPlane(item.cell, ax, ay, d);
        frontCell = clipHalfPlane(item.cell, -ax, -ay, -d);
        // The segment: the cell's points on the line, extreme along its direction.
        double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
        const size_t n = item.cell.size();
        for (size_t i = 0; i < n; ++i) {
          const Point2& p = item.cell[i];
          const Point2& q = item.cell[(i + 1) % n];
          const double sp = ax * p.x + ay * p.y - d, sq = ax * q.x + ay * q.y - d;
          auto along = [&](double x, double y) {
            const double t = -ay * x + ax * y;
            lo = std::min(lo, t);
            hi = std::max(hi, t);
          };
          if (sp == 0.0) along(p.x, p.y);
          if ((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0)) {
            const double t = sp / (sp - sq);
            along(p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t);
          }
        }
        if (lo < hi) {
          // The end points, kept inside the level's bounds against rounding.
          auto clampX = [&](double x) { return std::clamp(x, levelMinX, levelMaxX); };
          auto clampY = [&](double y) { return std::clamp(y, levelMinY, levelMaxY); };
          const double x0 = clampX(ax * d - ay * lo), y0 = clampY(ay * d + ax * lo);
          const double x1 = clampX(ax * d - ay * hi), y1 = clampY(ay * d + ax * hi);
          const uint32_t nodeDepth = depth[item.node];
          const double strokeWidth = std::max(0.75, 3.0 - 0.25 * nodeDepth);
          lines[item.node] = "<line x1=\"" + sx(x0) + "\" y1=\"" + sy(y0) + "\" x2=\"" + sx(x1) + "\" y2=\"" + sy(y1) +
                             "\" stroke=\"" + svgColor(hueColor(depthHue(nodeDepth, maxDepth), 0.6)) +
                             "\" stroke-width=\"" + px(strokeWidth) + "\"><title>node " + std::to_string(item.node) +
                             ", plane " + std::to_string(node.plane) + ": (" + formatNumber(plane.normal.x) + ", " +
                             formatNumber(plane.normal.y) + ", " + formatNumber(plane.normal.z) +
                             ")·p = " + formatNumber(plane.distance) + ", depth " + std::to_string(nodeDepth) +
                             "</title></line>\n";
        }
      }
      if (!isLeaf(node.front) && frontCell.size() >= 3) stack.push_back({node.front, std::move(frontCell)});
      if (!isLeaf(node.back) && backCell.size() >= 3) stack.push_back({node.back, std::move(backCell)});
    }
    // Deepest first, so the root's plane is drawn on top.
    std::vector<uint32_t> byDepth(tree.nodes.size());
    for (uint32_t i = 0; i < byDepth.size(); ++i) byDepth[i] = i;
    std::stable_sort(byDepth.begin(), byDepth.end(), [&](uint32_t a, uint32_t b) { return depth[a] > depth[b]; });
    for (uint32_t i : byDepth) svg += lines[i];
    svg += "</g>\n";
  }

  // The leak, on top of the plan: a red line from the entity (a circle) to outside.
  if (!options.leakPath.empty()) {
    const Vec3& from = options.leakPath.front();
    svg += "<g id=\"leak\" fill=\"none\" stroke=\"#e00000\" stroke-width=\"" + px(3) +
           "\">\n<title>leak: " + std::to_string(options.leakPath.size()) + " points from (" + formatNumber(from.x) +
           " " + formatNumber(from.y) + " " + formatNumber(from.z) + ") to outside the level</title>\n";
    svg += "<circle cx=\"" + sx(from.x) + "\" cy=\"" + sy(from.y) + "\" r=\"" + px(6) + "\"/>\n";
    svg += "<polyline points=\"";
    for (size_t i = 0; i < options.leakPath.size(); ++i) {
      svg += (i ? " " : "") + sx(options.leakPath[i].x) + "," + sy(options.leakPath[i].y);
    }
    svg += "\"/>\n</g>\n";
  }

  // The caption: what is shown, the cut height, the scale and the grid step.
  svg += "<g id=\"caption\" font-family=\"sans-serif\" font-size=\"" + px(12) + "\" fill=\"#000000\">\n";
  svg += "<text x=\"" + sx(minX + 4 * pixel) + "\" y=\"" + num(viewY + 15 * pixel) +
         "\">BSP partition seen from above (x right, y up), cut at z = " + formatNumber(cut) +
         ": fragments wholly above it are left out, walls drawn where they stand below it</text>\n";
  svg += "<text x=\"" + sx(minX + 4 * pixel) + "\" y=\"" + num(viewY + 31 * pixel) + "\">scale: 1 map unit = " +
         fixed(scale, scale >= 10    ? 1
                      : scale >= 0.1 ? 3
                                     : 6) +
         " px; grid every " + formatNumber(step) + " units" +
         (options.planes ? "; lines: vertical splitting planes across their node's region"
          : drawLeaves   ? "; the leaves' edges show the partition"
                         : "") +
         "</text>\n";
  if (drawLeaves) {
    svg += "<text x=\"" + sx(minX + 4 * pixel) + "\" y=\"" + num(viewY + 47 * pixel) +
           "\">under the fragments: each leaf's cell cut at z = " + formatNumber(cut) + ", filled by " +
           (options.leaves == SvgLeaves::Visible ? "how many leaves its potentially visible set holds"
                                                 : "its contents (hatched: outside the sealed level)") +
           "</text>\n";
  }
  svg += "</g>\n";

  // The legend: the depth colour ramp, each label in black or white, whichever reads on it.
  const double legendTop = -minY;  // SVG y of the plan area's bottom edge
  svg += "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"" + px(12) + "\">\n";
  svg += "<text x=\"" + sx(minX + 4 * pixel) + "\" y=\"" + num(legendTop + 18 * pixel) +
         "\" fill=\"#000000\">node depth</text>\n";
  const int steps = int(std::min<uint32_t>(maxDepth, 10)) + 1;
  const double cellWidth = 40.0;
  for (int i = 0; i < steps; ++i) {
    const uint32_t d = steps == 1 ? 0 : uint32_t(std::lround(double(i) * maxDepth / (steps - 1)));
    const Rgb colour = hueColor(depthHue(d, maxDepth));
    const double x = minX + (80.0 + i * cellWidth) * pixel;
    svg += "<rect x=\"" + num(x) + "\" y=\"" + num(legendTop + 6 * pixel) + "\" width=\"" + px(cellWidth - 2) +
           "\" height=\"" + px(16) + "\" fill=\"" + svgColor(colour) + "\"/>\n";
    svg += "<text x=\"" + num(x + 4 * pixel) + "\" y=\"" + num(legendTop + 18 * pixel) + "\" fill=\"" +
           readableTextColor(colour) + "\">" + std::to_string(d) + "</text>\n";
  }
  svg += leafLegend + "</g>\n</svg>\n";
  return svg;
}

std::string treeDot(const Tree& tree, uint32_t levels) {
  const std::vector<uint32_t> depth = nodeDepths(tree);
  // Subtree sizes from the pre-order layout: walk backwards, children before parents.
  std::vector<uint32_t> size(tree.nodes.size(), 1);
  for (size_t i = tree.nodes.size(); i-- > 0;) {
    const Node& node = tree.nodes[i];
    if (!isLeaf(node.back)) size[i] += size[node.back];
    if (!isLeaf(node.front)) size[i] += size[node.front];
  }
  uint32_t maxDepth = 0;
  for (uint32_t d : depth) maxDepth = std::max(maxDepth, d);

  std::string dot = "digraph bsp {\n";
  dot += "  graph [ordering=out, label=\"BSP tree: " + std::to_string(tree.nodes.size()) + " nodes, depth " +
         std::to_string(maxDepth) + "; back child left, front child right\"];\n";
  dot += "  node [shape=box, style=filled, fontname=\"monospace\", fontsize=10];\n";
  for (size_t i = 0; i < tree.nodes.size(); ++i) {
    if (depth[i] > levels) continue;
    const Node& node = tree.nodes[i];
    const Plane& plane = tree.planes[node.plane];
    const std::string color = svgColor(hueColor(depthHue(depth[i], maxDepth), 1.0));
    dot += "  n" + std::to_string(i) + " [fillcolor=\"" + color + "40\", label=\"node " + std::to_string(i) +
           "\\nplane " + std::to_string(node.plane) + ": (" + formatNumber(plane.normal.x) + ", " +
           formatNumber(plane.normal.y) + ", " + formatNumber(plane.normal.z) +
           ")·p = " + formatNumber(plane.distance) + "\\n" + std::to_string(node.fragmentCount()) + " fragment" +
           (node.fragmentCount() == 1 ? "" : "s") + "\"];\n";
    const uint32_t children[2] = {node.back, node.front};
    const char* side[2] = {"back", "front"};
    for (int c = 0; c < 2; ++c) {
      const uint32_t child = children[c];
      const std::string from = "n" + std::to_string(i);
      if (isLeaf(child)) {
        const std::string leaf = from + (c == 0 ? "b" : "f");
        dot += "  " + leaf + " [shape=point, width=0.08, label=\"\"];\n";
        dot += "  " + from + " -> " + leaf + " [label=\"" + side[c] + "\", style=dotted];\n";
      } else if (depth[child] > levels) {
        const std::string cut = "n" + std::to_string(child);
        dot += "  " + cut + " [shape=ellipse, style=dashed, label=\"" + std::to_string(size[child]) + " node" +
               (size[child] == 1 ? "" : "s") + "\"];\n";
        dot += "  " + from + " -> " + cut + " [label=\"" + side[c] + "\"];\n";
      } else {
        dot += "  " + from + " -> n" + std::to_string(child) + " [label=\"" + side[c] + "\"];\n";
      }
    }
  }
  dot += "}\n";
  return dot;
}

namespace {

std::string base64(const std::vector<uint8_t>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t a = bytes[i];
    const uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const uint32_t triple = a << 16 | b << 8 | c;
    out += kAlphabet[triple >> 18 & 63];
    out += kAlphabet[triple >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[triple >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

void appendFloat(std::vector<uint8_t>& out, float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(bits >> (8 * i)));
}

void appendU32(std::vector<uint8_t>& out, uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(value >> (8 * i)));
}

}  // namespace

std::vector<uint8_t> fragmentsGltf(const Tree& tree, GltfContainer container, const std::string& generator,
                                   std::span<const Vec3> leakPath, bool leavesByContents) {
  using nlohmann::ordered_json;
  // One node per brush, in brush order and named after it, with its own mesh (none when the
  // brush has no fragments); the mesh has one primitive per material its fragments use (a glTF primitive has one
  // material). Every fragment is fan-triangulated (fragments are convex) with its own vertices, so each carries its
  // node's colour and its flat normal; a primitive's extras.fragments gives each triangle's fragment. The attributes of
  // all primitives share five buffer views, one per attribute.
  struct Primitive {
    uint32_t material = kNoMaterial;
    bool uvs = true;  // every source polygon of the primitive has texture coordinates
    std::vector<uint32_t> fragments;
  };
  std::vector<std::vector<Primitive>> byBrush(tree.brushes.size());
  std::vector<bool> materialUsed(tree.materials.size() + 1, false);  // the last: no material
  for (uint32_t f = 0; f < tree.fragments.size(); ++f) {
    const Fragment& fragment = tree.fragments[f];
    if (fragment.vertexCount < 3) continue;
    const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
    if (source.brush >= byBrush.size()) continue;
    const uint32_t material = source.material < tree.materials.size() ? source.material : kNoMaterial;
    std::vector<Primitive>& primitives = byBrush[source.brush];
    auto it =
        std::find_if(primitives.begin(), primitives.end(), [&](const Primitive& p) { return p.material == material; });
    if (it == primitives.end()) it = primitives.insert(primitives.end(), Primitive{material, true, {}});
    it->fragments.push_back(f);
    it->uvs = it->uvs && (source.attributes & kHasUv) != 0;
    materialUsed[material == kNoMaterial ? tree.materials.size() : material] = true;
  }
  // glTF material indices: the map's materials in their order, then "no material", each only
  // when some fragment uses it.
  std::vector<uint32_t> gltfMaterial(materialUsed.size(), 0);
  ordered_json materials = ordered_json::array();
  for (size_t m = 0; m < materialUsed.size(); ++m) {
    if (!materialUsed[m]) continue;
    gltfMaterial[m] = uint32_t(materials.size());
    materials.push_back(
        {{"name", m < tree.materials.size() ? tree.materials[m] : std::string("no material")},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
         {"doubleSided", true}});
  }

  std::vector<uint8_t> positions, normals, colors, uvs, indices;
  ordered_json accessors = ordered_json::array(), meshes = ordered_json::array(), nodes = ordered_json::array();
  ordered_json sceneNodes = ordered_json::array();
  for (uint32_t b = 0; b < byBrush.size(); ++b) {
    // Node b is brush b; a brush without fragments (clip, trigger, ...) has a node without a mesh.
    sceneNodes.push_back(nodes.size());
    if (byBrush[b].empty()) {
      nodes.push_back({{"name", tree.brushes[b].name}, {"extras", {{"brush", b}}}});
      continue;
    }
    ordered_json primitives = ordered_json::array();
    for (const Primitive& primitive : byBrush[b]) {
      float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                       std::numeric_limits<float>::max()};
      float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                       std::numeric_limits<float>::lowest()};
      const size_t positionOffset = positions.size(), normalOffset = normals.size(), colorOffset = colors.size();
      const size_t uvOffset = uvs.size(), indexOffset = indices.size();
      uint32_t vertexCount = 0, indexCount = 0;
      ordered_json triangleFragments = ordered_json::array();
      for (uint32_t f : primitive.fragments) {
        const Fragment& fragment = tree.fragments[f];
        const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
        const Vec3 n = tree.planes[source.plane].normal;
        const float normal[3] = {float(n.x), float(n.z), float(-n.y)};
        const double nl =
            std::sqrt(double(normal[0]) * normal[0] + double(normal[1]) * normal[1] + double(normal[2]) * normal[2]);
        // The golden angle walks the hue circle without repeating, so neighbouring node
        // indices get clearly different colours.
        const Rgb color = hueColor(double(fragment.node) * 137.50776405, 0.9);
        for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
          const Vertex& vertex = tree.vertices[fragment.firstVertex + v];
          const Vec3& p = vertex.position;
          const float q[3] = {float(p.x), float(p.z), float(-p.y)};
          for (int k = 0; k < 3; ++k) {
            appendFloat(positions, q[k]);
            minP[k] = std::min(minP[k], q[k]);
            maxP[k] = std::max(maxP[k], q[k]);
            appendFloat(normals, nl > 0 ? float(normal[k] / nl) : (k == 1 ? 1.0f : 0.0f));
          }
          appendFloat(colors, float(color.r));
          appendFloat(colors, float(color.g));
          appendFloat(colors, float(color.b));
          if (primitive.uvs) {
            appendFloat(uvs, float(vertex.uv.u));
            appendFloat(uvs, float(vertex.uv.v));
          }
        }
        for (uint32_t v = 1; v + 1 < fragment.vertexCount; ++v) {
          appendU32(indices, vertexCount);
          appendU32(indices, vertexCount + v);
          appendU32(indices, vertexCount + v + 1);
          indexCount += 3;
          triangleFragments.push_back(f);
        }
        vertexCount += fragment.vertexCount;
      }
      const auto accessor = [&](uint32_t view, size_t offset, uint32_t componentType, uint32_t count,
                                const char* type) {
        accessors.push_back({{"bufferView", view},
                             {"byteOffset", offset},
                             {"componentType", componentType},
                             {"count", count},
                             {"type", type}});
        return accessors.size() - 1;
      };
      ordered_json attributes;
      attributes["POSITION"] = accessor(0, positionOffset, 5126, vertexCount, "VEC3");
      accessors.back()["min"] = {minP[0], minP[1], minP[2]};
      accessors.back()["max"] = {maxP[0], maxP[1], maxP[2]};
      attributes["NORMAL"] = accessor(1, normalOffset, 5126, vertexCount, "VEC3");
      attributes["COLOR_0"] = accessor(2, colorOffset, 5126, vertexCount, "VEC3");
      if (primitive.uvs) attributes["TEXCOORD_0"] = accessor(3, uvOffset, 5126, vertexCount, "VEC2");
      const size_t indexAccessor = accessor(4, indexOffset, 5125, indexCount, "SCALAR");
      const size_t materialSlot = primitive.material == kNoMaterial ? tree.materials.size() : primitive.material;
      primitives.push_back({{"attributes", attributes},
                            {"indices", indexAccessor},
                            {"material", gltfMaterial[materialSlot]},
                            {"mode", 4},
                            {"extras", {{"fragments", triangleFragments}}}});
    }
    meshes.push_back({{"name", tree.brushes[b].name}, {"primitives", primitives}});
    nodes.push_back({{"name", tree.brushes[b].name}, {"mesh", meshes.size() - 1}, {"extras", {{"brush", b}}}});
  }

  if (leakPath.size() >= 2) {
    // The leak: a line strip through the pointfile's points, in a material of its own.
    float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                     std::numeric_limits<float>::max()};
    float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                     std::numeric_limits<float>::lowest()};
    const size_t offset = positions.size();
    for (const Vec3& p : leakPath) {
      const float q[3] = {float(p.x), float(p.z), float(-p.y)};
      for (int k = 0; k < 3; ++k) {
        appendFloat(positions, q[k]);
        minP[k] = std::min(minP[k], q[k]);
        maxP[k] = std::max(maxP[k], q[k]);
      }
    }
    accessors.push_back({{"bufferView", 0},
                         {"byteOffset", offset},
                         {"componentType", 5126},
                         {"count", leakPath.size()},
                         {"type", "VEC3"},
                         {"min", {minP[0], minP[1], minP[2]}},
                         {"max", {maxP[0], maxP[1], maxP[2]}}});
    materials.push_back(
        {{"name", "leak path"},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {1.0, 0.0, 0.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
         {"emissiveFactor", {1.0, 0.0, 0.0}}});
    ordered_json primitive = {
        {"attributes", {{"POSITION", accessors.size() - 1}}}, {"material", materials.size() - 1}, {"mode", 3}};
    meshes.push_back({{"name", "leak_path"}, {"primitives", ordered_json::array({primitive})}});
    sceneNodes.push_back(nodes.size());
    nodes.push_back(
        {{"name", "leak_path"},
         {"mesh", meshes.size() - 1},
         {"extras",
          {{"points", leakPath.size()}, {"from", {leakPath.front().x, leakPath.front().y, leakPath.front().z}}}}});
  }

  if (leavesByContents && !tree.empty()) {
    // The leaves of each contents but empty and solid: where their cells meet other contents.
    const LeafCells cells = leafCells(tree);
    for (uint32_t contents = 0; contents < kContentsCount; ++contents) {
      if (contents == uint32_t(Contents::Empty) || contents == uint32_t(Contents::Solid)) continue;
      uint32_t leaves = 0, vertexCount = 0, indexCount = 0;
      double volume = 0.0;
      float minP[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                       std::numeric_limits<float>::max()};
      float maxP[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                       std::numeric_limits<float>::lowest()};
      const size_t positionOffset = positions.size(), normalOffset = normals.size(), indexOffset = indices.size();
      for (uint32_t leaf = 0; leaf < tree.leaves.size() && leaf < cells.cells.size(); ++leaf) {
        if (tree.leaves[leaf].contents != contents) continue;
        ++leaves;
        volume += cellVolume(cells.cells[leaf]);
        for (const CellFace& face : cells.cells[leaf].faces) {
          const bool inner = face.neighbour < tree.leaves.size() && tree.leaves[face.neighbour].contents == contents;
          if (inner) continue;
          const float normal[3] = {float(face.outward.x), float(face.outward.z), float(-face.outward.y)};
          for (const Vec3& p : face.polygon) {
            const float q[3] = {float(p.x), float(p.z), float(-p.y)};
            for (int k = 0; k < 3; ++k) {
              appendFloat(positions, q[k]);
              appendFloat(normals, normal[k]);
              minP[k] = std::min(minP[k], q[k]);
              maxP[k] = std::max(maxP[k], q[k]);
            }
          }
          const uint32_t corners = uint32_t(face.polygon.size());
          for (uint32_t v = 1; v + 1 < corners; ++v) {
            appendU32(indices, vertexCount);
            appendU32(indices, vertexCount + v);
            appendU32(indices, vertexCount + v + 1);
            indexCount += 3;
          }
          vertexCount += corners;
        }
      }
      if (leaves == 0) continue;
      const std::string name(contentsName(contents));
      ordered_json extras = {{"contents", name}, {"leaves", leaves}, {"volume", volume}};
      sceneNodes.push_back(nodes.size());
      if (indexCount == 0) {
        nodes.push_back({{"name", name}, {"extras", extras}});
        continue;
      }
      accessors.push_back({{"bufferView", 0},
                           {"byteOffset", positionOffset},
                           {"componentType", 5126},
                           {"count", vertexCount},
                           {"type", "VEC3"},
                           {"min", {minP[0], minP[1], minP[2]}},
                           {"max", {maxP[0], maxP[1], maxP[2]}}});
      const size_t positionAccessor = accessors.size() - 1;
      accessors.push_back({{"bufferView", 1},
                           {"byteOffset", normalOffset},
                           {"componentType", 5126},
                           {"count", vertexCount},
                           {"type", "VEC3"}});
      const size_t normalAccessor = accessors.size() - 1;
      accessors.push_back({{"bufferView", 4},
                           {"byteOffset", indexOffset},
                           {"componentType", 5125},
                           {"count", indexCount},
                           {"type", "SCALAR"}});
      const size_t indexAccessor = accessors.size() - 1;
      const Rgb colour = contentsColor(contents);
      materials.push_back({{"name", "leaves: " + name},
                           {"pbrMetallicRoughness",
                            {{"baseColorFactor", {colour.r, colour.g, colour.b, 0.35}},
                             {"metallicFactor", 0.0},
                             {"roughnessFactor", 1.0}}},
                           {"alphaMode", "BLEND"},
                           {"doubleSided", true}});
      ordered_json primitive = {{"attributes", {{"POSITION", positionAccessor}, {"NORMAL", normalAccessor}}},
                                {"indices", indexAccessor},
                                {"material", materials.size() - 1},
                                {"mode", 4}};
      meshes.push_back({{"name", name}, {"primitives", ordered_json::array({primitive})}});
      nodes.push_back({{"name", name}, {"mesh", meshes.size() - 1}, {"extras", extras}});
    }
  }

  ordered_json gltf;
  gltf["asset"] = {{"version", "2.0"}, {"generator", generator}};
  gltf["scene"] = 0;
  std::vector<uint8_t> buffer;
  if (meshes.empty()) {
    gltf["scenes"] = ordered_json::array({ordered_json::object({{"name", "empty BSP"}})});
  } else {
    gltf["scenes"] = ordered_json::array({{{"name", "BSP fragments by brush"}, {"nodes", sceneNodes}}});
    gltf["nodes"] = nodes;
    gltf["materials"] = materials;
    gltf["meshes"] = meshes;
    const std::vector<uint8_t>* parts[5] = {&positions, &normals, &colors, &uvs, &indices};
    ordered_json bufferViews = ordered_json::array();
    // Views without bytes (no texture coordinates anywhere) are left out; the accessors name
    // views by their index in `parts`, renumbered here.
    std::vector<int> viewIndex(5, -1);
    for (int i = 0; i < 5; ++i) {
      if (parts[i]->empty()) continue;
      viewIndex[i] = int(bufferViews.size());
      ordered_json view = {{"buffer", 0}, {"byteOffset", buffer.size()}, {"byteLength", parts[i]->size()}};
      // Vertex attributes: the stride of one element (several accessors share the view).
      if (i < 4) view["byteStride"] = i == 3 ? 8 : 12;
      view["target"] = i < 4 ? 34962 : 34963;
      bufferViews.push_back(std::move(view));
      buffer.insert(buffer.end(), parts[i]->begin(), parts[i]->end());
    }
    for (ordered_json& a : accessors) a["bufferView"] = viewIndex[a["bufferView"].get<int>()];
    gltf["bufferViews"] = bufferViews;
    gltf["accessors"] = accessors;
    ordered_json bufferJson = {{"byteLength", buffer.size()}};
    if (container == GltfContainer::Text) bufferJson["uri"] = "data:application/octet-stream;base64," + base64(buffer);
    gltf["buffers"] = ordered_json::array({bufferJson});
  }

  std::string json = gltf.dump(container == GltfContainer::Text ? 1 : -1);
  if (container == GltfContainer::Text) {
    json += "\n";
    return std::vector<uint8_t>(json.begin(), json.end());
  }
  // GLB: 12-byte header, a JSON chunk padded with spaces, a BIN chunk padded with zeros.
  while (json.size() % 4) json += ' ';
  while (buffer.size() % 4) buffer.push_back(0);
  const bool hasBin = !buffer.empty();
  const uint32_t total = uint32_t(12 + 8 + json.size() + (hasBin ? 8 + buffer.size() : 0));
  std::vector<uint8_t> glb;
  glb.reserve(total);
  appendU32(glb, 0x46546C67u);  // "glTF"
  appendU32(glb, 2);
  appendU32(glb, total);
  appendU32(glb, uint32_t(json.size()));
  appendU32(glb, 0x4E4F534Au);  // "JSON"
  glb.insert(glb.end(), json.begin(), json.end());
  if (hasBin) {
    appendU32(glb, uint32_t(buffer.size()));
    appendU32(glb, 0x004E4942u);  // "BIN\0"
    glb.insert(glb.end(), buffer.begin(), buffer.end());
  }
  return glb;
}

}  // namespace gbsp
