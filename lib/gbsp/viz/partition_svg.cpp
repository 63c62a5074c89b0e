// The SVG floor plan of a tree (gbsp/viz/viz.h), drawn in layers, each a step below: the
// leaves' cells cut at the plan's height (and their legend), the coordinate grid, the
// fragments and walls back to front, the vertical splitting planes, the leak, the caption and
// the depth legend. Every layer shares one view: the level's bounds, its scale and the text of
// its coordinates.
#include <algorithm>
#include <cmath>
#include <limits>

#include "gbsp/bsp/traverse.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"
#include "gbsp/portals/cells.h"
#include "gbsp/viz/viz.h"
#include "gbsp/viz/viz_common.h"

namespace gbsp {

using namespace viz_detail;

namespace {

// The picture is drawn in map units: SVG x is the map's x, SVG y is the map's −y (y up). The
// view box is the level's bounds with a margin of 5% of its larger side, a caption band above
// and a legend band below; the width and height attributes give it `options.width` pixels
// across, so a viewer scales the whole level, never crops it.
struct SvgView {
  Box bounds;
  std::vector<uint32_t> depth;
  uint32_t maxDepth = 0;
  double cut = 0.0;
  double levelMinX = 0.0, levelMaxX = 1.0, levelMinY = 0.0, levelMaxY = 1.0, largest = 0.0;
  double minX = 0.0, maxX = 0.0, minY = 0.0, maxY = 0.0;
  double scale = 1.0, pixel = 1.0;  // pixels per map unit, one pixel in map units
  bool drawLeaves = false;
  double viewX = 0.0, viewY = 0.0, viewWidth = 0.0, viewHeight = 0.0;
  int decimals = 0;  // enough for a hundredth of a pixel

  std::string num(double v) const { return fixed(v, decimals); }
  std::string sx(double x) const { return num(x); }
  std::string sy(double y) const { return num(-y); }
  std::string px(double pixels) const { return num(pixels * pixel); }  // a length given in pixels
};

SvgView svgView(const Tree& tree, const SvgOptions& options) {
  SvgView v;
  v.bounds = fragmentBounds(tree);
  v.depth = nodeDepths(tree);
  v.maxDepth = v.depth.empty() ? 0 : *std::max_element(v.depth.begin(), v.depth.end());
  v.cut = svgCutHeight(tree, options);
  const Box& bounds = v.bounds;
  v.levelMinX = bounds.empty() ? 0.0 : bounds.min.x, v.levelMaxX = bounds.empty() ? 1.0 : bounds.max.x;
  v.levelMinY = bounds.empty() ? 0.0 : bounds.min.y, v.levelMaxY = bounds.empty() ? 1.0 : bounds.max.y;
  v.largest = std::max(v.levelMaxX - v.levelMinX, v.levelMaxY - v.levelMinY);
  const double margin = v.largest > 0.0 ? 0.05 * v.largest : 1.0;
  v.minX = v.levelMinX - margin, v.maxX = v.levelMaxX + margin;
  v.minY = v.levelMinY - margin, v.maxY = v.levelMaxY + margin;
  v.scale = options.width / (v.maxX - v.minX);
  v.pixel = 1.0 / v.scale;
  v.drawLeaves = options.leaves != SvgLeaves::None;
  const double captionHeight = (v.drawLeaves ? 54.0 : 38.0) * v.pixel;
  const double legendHeight = (v.drawLeaves ? 52.0 : 28.0) * v.pixel;
  v.viewX = v.minX, v.viewY = -v.maxY - captionHeight;
  v.viewWidth = v.maxX - v.minX, v.viewHeight = (v.maxY - v.minY) + captionHeight + legendHeight;
  v.decimals = std::clamp(int(std::ceil(std::log10(v.scale * 100.0))), 0, 12);
  return v;
}

std::string svgHeader(const Tree& tree, const SvgOptions& options, const SvgView& v) {
  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(options.width, 0) + "\" height=\"" +
         fixed(v.viewHeight * v.scale, 0) + "\" viewBox=\"" + v.num(v.viewX) + " " + v.num(v.viewY) + " " +
         v.num(v.viewWidth) + " " + v.num(v.viewHeight) + "\" data-level-bounds=\"" + formatNumber(v.levelMinX) + " " +
         formatNumber(v.levelMinY) + " " + formatNumber(v.levelMaxX) + " " + formatNumber(v.levelMaxY) +
         "\" data-cut-height=\"" + formatNumber(v.cut) + "\">\n";
  svg += "<title>BSP partition seen from above (x right, y up), cut at z = " + formatNumber(v.cut) + ": " +
         std::to_string(tree.nodes.size()) + " nodes, " + std::to_string(tree.fragments.size()) + " fragments, depth " +
         std::to_string(v.maxDepth) + "</title>\n";
  svg += "<rect x=\"" + v.num(v.viewX) + "\" y=\"" + v.num(v.viewY) + "\" width=\"" + v.num(v.viewWidth) +
         "\" height=\"" + v.num(v.viewHeight) + "\" fill=\"#ffffff\"/>\n";
  return svg;
}

// What the leaf layer drew, for its legend.
struct LeavesDrawn {
  std::string polygons;
  CountClasses classes;
  std::vector<uint8_t> contents = std::vector<uint8_t>(kContentsCount + 1, 0);  // the last: an unknown value
  bool outside = false, rowless = false;
};

// Each leaf's cell cut at the plan's height, clipped to the plan area, filled by its contents
// or by how many leaves it sees.
LeavesDrawn leafPolygons(const Tree& tree, const SvgOptions& options, const SvgView& v) {
  LeavesDrawn drawn;
  const LeafCells cells = leafCells(tree);
  const double epsilon = std::max(tree.epsilon, 1e-12);
  const bool byVisible = options.leaves == SvgLeaves::Visible;
  const bool countsGiven = options.visibleCounts.size() == tree.leaves.size();
  drawn.classes = countClasses(byVisible && countsGiven ? options.visibleCounts : std::vector<uint32_t>{});
  for (uint32_t leaf = 0; leaf < cells.cells.size() && leaf < tree.leaves.size(); ++leaf) {
    const std::vector<Vec3> section = cellSection(cells.cells[leaf], v.cut, epsilon);
    if (section.empty()) continue;
    std::vector<Point2> plan;
    for (const Vec3& p : section) plan.push_back({p.x, p.y});
    plan = clipHalfPlane(plan, 1, 0, v.maxX);
    plan = clipHalfPlane(plan, -1, 0, -v.minX);
    plan = clipHalfPlane(plan, 0, 1, v.maxY);
    plan = clipHalfPlane(plan, 0, -1, -v.minY);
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
        drawn.rowless = true;
      } else {
        fill = svgColor(drawn.classes.color(drawn.classes.classOf(count)));
        title += ", sees " + std::to_string(count) + " lea" + (count == 1 ? "f" : "ves");
        data = " data-visible=\"" + std::to_string(count) + "\"";
      }
    } else if (record.outside) {
      fill = "url(#outside-hatch)";
      drawn.outside = true;
    } else {
      fill = svgColor(contentsColor(record.contents));
      drawn.contents[std::min<uint32_t>(record.contents, kContentsCount)] = 1;
    }
    std::string points;
    for (const Point2& p : plan) points += (points.empty() ? "" : " ") + v.sx(p.x) + "," + v.sy(p.y);
    drawn.polygons += "<polygon data-leaf=\"" + std::to_string(leaf) + "\" data-contents=\"" + contents + "\"" + data +
                      " points=\"" + points + "\" fill=\"" + fill + "\"><title>" + xmlText(title) +
                      "</title></polygon>\n";
  }
  return drawn;
}

// The leaves' legend: a row below the depth ramp.
std::string leafLegend(const SvgOptions& options, const SvgView& v, const LeavesDrawn& drawn) {
  const bool byVisible = options.leaves == SvgLeaves::Visible;
  const double pixel = v.pixel;
  const double rowTop = -v.minY + 28.0 * pixel;
  std::string legend = "<text x=\"" + v.sx(v.minX + 4 * pixel) + "\" y=\"" + v.num(rowTop + 18 * pixel) +
                       "\" fill=\"#000000\">" + (byVisible ? "leaves seen" : "leaves") + "</text>\n";
  double x = v.minX + 80.0 * pixel;
  auto swatch = [&](const std::string& fill, const std::string& label, double labelPixels) {
    legend += "<rect x=\"" + v.num(x) + "\" y=\"" + v.num(rowTop + 6 * pixel) + "\" width=\"" + v.px(16) +
              "\" height=\"" + v.px(16) + "\" fill=\"" + fill + "\" stroke=\"#808080\" stroke-width=\"" + v.px(0.5) +
              "\"/>\n";
    legend += "<text x=\"" + v.num(x + 20 * pixel) + "\" y=\"" + v.num(rowTop + 18 * pixel) + "\" fill=\"#000000\">" +
              xmlText(label) + "</text>\n";
    x += (24.0 + labelPixels) * pixel;
  };
  if (byVisible) {
    const CountClasses& classes = drawn.classes;
    for (size_t c = 0; c < classes.starts.size(); ++c) {
      const uint32_t first = classes.starts[c], last = classes.last(c);
      const std::string label =
          first == last ? std::to_string(first) : std::to_string(first) + "\u2013" + std::to_string(last);
      legend += "<g data-visible-class=\"" + std::to_string(first) + " " + std::to_string(last) + "\">\n";
      swatch(svgColor(classes.color(c)), label, 7.0 * double(label.size()) + 4.0);
      legend += "</g>\n";
    }
    if (drawn.rowless) swatch("none", "no row", 45.0);
  } else {
    for (uint32_t c = 0; c < kContentsCount; ++c) {
      if (!drawn.contents[c]) continue;
      const std::string name(contentsName(c));
      swatch(svgColor(contentsColor(c)), name, 7.0 * double(name.size()) + 4.0);
    }
    if (drawn.contents[kContentsCount]) swatch("#000000", "unknown", 53.0);
    if (drawn.outside) swatch("url(#outside-hatch)", "outside (the void)", 112.0);
  }
  return legend;
}

// The leaf layer (its hatch pattern and polygons), appended to `svg`; returns the leaves' legend.
std::string leafLayer(const Tree& tree, const SvgOptions& options, const SvgView& v, std::string& svg) {
  const LeavesDrawn drawn = leafPolygons(tree, options, v);
  svg += "<defs><pattern id=\"outside-hatch\" patternUnits=\"userSpaceOnUse\" width=\"" + v.px(8) + "\" height=\"" +
         v.px(8) + "\" patternTransform=\"rotate(45)\"><rect width=\"" + v.px(8) + "\" height=\"" + v.px(8) +
         "\" fill=\"#e4e4e4\"/><rect width=\"" + v.px(3) + "\" height=\"" + v.px(8) +
         "\" fill=\"#a0a0a0\"/></pattern></defs>\n";
  svg += "<g id=\"leaves\" stroke=\"#a8a8a8\" stroke-width=\"" + v.px(0.5) + "\">\n" + drawn.polygons + "</g>\n";
  return leafLegend(options, v, drawn);
}

// The coordinate grid, in map units, across the plan area.
std::string gridLayer(const SvgView& v, double step) {
  const double pixel = v.pixel;
  std::string svg = "<g id=\"grid\" stroke=\"#d8d8d8\" stroke-width=\"" + v.px(1) +
                    "\" font-family=\"sans-serif\" font-size=\"" + v.px(10) + "\" fill=\"#707070\">\n";
  std::string gridPath, gridLabels;
  for (double k = std::ceil(v.minX / step); k * step <= v.maxX; ++k) {
    const double x = k * step;
    gridPath += "M" + v.sx(x) + " " + v.sy(v.minY) + "V" + v.sy(v.maxY);
    gridLabels += "<text x=\"" + v.sx(x + 2 * pixel) + "\" y=\"" + v.sy(v.minY + 3 * pixel) + "\" stroke=\"none\">" +
                  formatNumber(x) + "</text>\n";
  }
  for (double k = std::ceil(v.minY / step); k * step <= v.maxY; ++k) {
    const double y = k * step;
    gridPath += "M" + v.sx(v.minX) + " " + v.sy(y) + "H" + v.sx(v.maxX);
    gridLabels += "<text x=\"" + v.sx(v.minX + 2 * pixel) + "\" y=\"" + v.sy(y + 2 * pixel) + "\" stroke=\"none\">" +
                  formatNumber(y) + "</text>\n";
  }
  return svg + "<path fill=\"none\" d=\"" + gridPath + "\"/>\n" + gridLabels + "</g>\n";
}

// A fragment's tooltip: its brush, face, source polygon, material, node and depth.
std::string fragmentTooltip(const Tree& tree, uint32_t f, uint32_t depth) {
  const Fragment& fragment = tree.fragments[f];
  const SourcePolygon& source = tree.sourcePolygons[fragment.sourcePolygon];
  std::string tooltip = "fragment " + std::to_string(f);
  if (source.brush < tree.brushes.size()) {
    const BrushRecord& brush = tree.brushes[source.brush];
    tooltip += ", brush \"" + brush.name + "\" (" + std::to_string(source.brush) + ")";
    if (fragment.sourcePolygon >= brush.firstSourcePolygon) {
      tooltip += ", face " + std::to_string(fragment.sourcePolygon - brush.firstSourcePolygon + 1) + " of the brush";
    }
  }
  tooltip += " (source polygon " + std::to_string(fragment.sourcePolygon) + ")";
  if (source.material < tree.materials.size()) tooltip += ", material " + tree.materials[source.material];
  tooltip += ", node " + std::to_string(fragment.node) + ", depth " + std::to_string(depth);
  return tooltip;
}

// A vertical fragment (a wall) as the thick segment where it stands below the cut: its
// vertices there and its edges' crossings, extreme along the wall. False when none is below.
bool wallSegment(const Tree& tree, const Fragment& fragment, const Vec3& normal, double cut, Point2& a, Point2& b) {
  const double horizontal = std::hypot(normal.x, normal.y);
  std::vector<Point2> below;
  for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
    const Vec3& p = tree.vertices[fragment.firstVertex + v];
    const Vec3& q = tree.vertices[fragment.firstVertex + (v + 1) % fragment.vertexCount];
    if (p.z <= cut) below.push_back({p.x, p.y});
    if ((p.z < cut && q.z > cut) || (p.z > cut && q.z < cut)) {
      const double t = (cut - p.z) / (q.z - p.z);
      below.push_back({p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t});
    }
  }
  return extremeSegment(below, -normal.y / horizontal, normal.x / horizontal, a, b);
}

// Fragments painted back to front as seen from above the map, so what is on top shows. A
// vertical fragment (a wall) has no area from above: it is drawn as the thick segment where it
// stands below the cut, like a wall cut in an architect's plan, so that a map of walls alone
// still shows its rooms.
std::string fragmentLayer(const Tree& tree, const SvgView& v) {
  std::string polygons, walls;
  if (!tree.empty() && !v.bounds.empty()) {
    const Box& bounds = v.bounds;
    const Vec3 eye{(bounds.min.x + bounds.max.x) / 2, (bounds.min.y + bounds.max.y) / 2,
                   bounds.max.z + 1.0 + (bounds.max.z - bounds.min.z)};
    for (uint32_t f : drawOrder(tree, eye, DrawOrder::BackToFront)) {
      const Fragment& fragment = tree.fragments[f];
      double lowest = std::numeric_limits<double>::max();
      for (uint32_t i = 0; i < fragment.vertexCount; ++i) {
        lowest = std::min(lowest, tree.vertices[fragment.firstVertex + i].z);
      }
      if (lowest > v.cut || fragment.vertexCount < 3) continue;
      const uint32_t d = fragment.node < v.depth.size() ? v.depth[fragment.node] : 0;
      const std::string tooltip = fragmentTooltip(tree, f, d);
      const std::string colour = svgColor(hueColor(depthHue(d, v.maxDepth)));
      const Vec3 normal = tree.planes[tree.sourcePolygons[fragment.sourcePolygon].plane].normal;
      const double horizontal = std::hypot(normal.x, normal.y);
      if (std::fabs(normal.z) < 1e-6 * std::max(horizontal, 1e-300)) {
        Point2 a, b;
        if (!wallSegment(tree, fragment, normal, v.cut, a, b)) continue;
        walls += "<polyline points=\"" + v.sx(a.x) + "," + v.sy(a.y) + " " + v.sx(b.x) + "," + v.sy(b.y) +
                 "\" stroke=\"" + colour + "\"><title>" + xmlText(tooltip) + " (a wall)</title></polyline>\n";
        continue;
      }
      std::string points;
      for (uint32_t i = 0; i < fragment.vertexCount; ++i) {
        const Vec3& p = tree.vertices[fragment.firstVertex + i];
        points += (i ? " " : "") + v.sx(p.x) + "," + v.sy(p.y);
      }
      polygons += "<polygon points=\"" + points + "\" fill=\"" + colour + "\"><title>" + xmlText(tooltip) +
                  "</title></polygon>\n";
    }
  }
  std::string svg = "<g id=\"fragments\" stroke=\"#202020\" stroke-width=\"" + v.px(0.5) + "\" fill-opacity=\"" +
                    (v.drawLeaves ? "0" : "0.85") + "\">\n" + polygons + "</g>\n";
  svg +=
      "<g id=\"walls\" fill=\"none\" stroke-width=\"" + v.px(4) + "\" stroke-linecap=\"square\">\n" + walls + "</g>\n";
  return svg;
}

// The line of node `index`'s vertical plane (unit direction ax, ay, distance d) across its
// region `cell`: the cell's points on the line, extreme along its direction; empty when the
// line misses the cell.
std::string planeLine(const Tree& tree, const SvgView& v, uint32_t index, const std::vector<Point2>& cell, double ax,
                      double ay, double d) {
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  const size_t n = cell.size();
  for (size_t i = 0; i < n; ++i) {
    const Point2& p = cell[i];
    const Point2& q = cell[(i + 1) % n];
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
  if (!(lo < hi)) return "";
  // The end points, kept inside the level's bounds against rounding.
  auto clampX = [&](double x) { return std::clamp(x, v.levelMinX, v.levelMaxX); };
  auto clampY = [&](double y) { return std::clamp(y, v.levelMinY, v.levelMaxY); };
  const double x0 = clampX(ax * d - ay * lo), y0 = clampY(ay * d + ax * lo);
  const double x1 = clampX(ax * d - ay * hi), y1 = clampY(ay * d + ax * hi);
  const Node& node = tree.nodes[index];
  const Plane& plane = tree.planes[node.plane];
  const uint32_t nodeDepth = v.depth[index];
  const double strokeWidth = std::max(0.75, 3.0 - 0.25 * nodeDepth);
  return "<line x1=\"" + v.sx(x0) + "\" y1=\"" + v.sy(y0) + "\" x2=\"" + v.sx(x1) + "\" y2=\"" + v.sy(y1) +
         "\" stroke=\"" + svgColor(hueColor(depthHue(nodeDepth, v.maxDepth), 0.6)) + "\" stroke-width=\"" +
         v.px(strokeWidth) + "\"><title>node " + std::to_string(index) + ", plane " + std::to_string(node.plane) +
         ": (" + formatNumber(plane.normal.x) + ", " + formatNumber(plane.normal.y) + ", " +
         formatNumber(plane.normal.z) + ")·p = " + formatNumber(plane.distance) + ", depth " +
         std::to_string(nodeDepth) + "</title></line>\n";
}

// Splitting planes: a vertical plane is a line in this view; it is drawn across its node's
// region inside the level: the level's bounds cut by its ancestors' vertical planes.
// (Ancestors with non-vertical planes cut in height only, which this view cannot show.)
std::string planeLayer(const Tree& tree, const SvgView& v) {
  std::string svg = "<g id=\"planes\" fill=\"none\" stroke-linecap=\"round\">\n";
  struct Item {
    uint32_t node;
    std::vector<Point2> cell;
  };
  std::vector<Item> stack;
  stack.push_back({0,
                   {{v.levelMinX, v.levelMinY},
                    {v.levelMaxX, v.levelMinY},
                    {v.levelMaxX, v.levelMaxY},
                    {v.levelMinX, v.levelMaxY}}});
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
      lines[item.node] = planeLine(tree, v, item.node, item.cell, ax, ay, d);
    }
    if (!isLeaf(node.front) && frontCell.size() >= 3) stack.push_back({node.front, std::move(frontCell)});
    if (!isLeaf(node.back) && backCell.size() >= 3) stack.push_back({node.back, std::move(backCell)});
  }
  // Deepest first, so the root's plane is drawn on top.
  std::vector<uint32_t> byDepth(tree.nodes.size());
  for (uint32_t i = 0; i < byDepth.size(); ++i) byDepth[i] = i;
  std::stable_sort(byDepth.begin(), byDepth.end(), [&](uint32_t a, uint32_t b) { return v.depth[a] > v.depth[b]; });
  for (uint32_t i : byDepth) svg += lines[i];
  return svg + "</g>\n";
}

// The leak, on top of the plan: a red line from the entity (a circle) to outside.
std::string leakLayer(const SvgOptions& options, const SvgView& v) {
  const Vec3& from = options.leakPath.front();
  std::string svg = "<g id=\"leak\" fill=\"none\" stroke=\"#e00000\" stroke-width=\"" + v.px(3) +
                    "\">\n<title>leak: " + std::to_string(options.leakPath.size()) + " points from (" +
                    formatNumber(from.x) + " " + formatNumber(from.y) + " " + formatNumber(from.z) +
                    ") to outside the level</title>\n";
  svg += "<circle cx=\"" + v.sx(from.x) + "\" cy=\"" + v.sy(from.y) + "\" r=\"" + v.px(6) + "\"/>\n";
  svg += "<polyline points=\"";
  for (size_t i = 0; i < options.leakPath.size(); ++i) {
    svg += (i ? " " : "") + v.sx(options.leakPath[i].x) + "," + v.sy(options.leakPath[i].y);
  }
  return svg + "\"/>\n</g>\n";
}

// The caption: what is shown, the cut height, the scale and the grid step.
std::string captionLayer(const SvgOptions& options, const SvgView& v, double step) {
  const double pixel = v.pixel, scale = v.scale;
  std::string svg = "<g id=\"caption\" font-family=\"sans-serif\" font-size=\"" + v.px(12) + "\" fill=\"#000000\">\n";
  svg += "<text x=\"" + v.sx(v.minX + 4 * pixel) + "\" y=\"" + v.num(v.viewY + 15 * pixel) +
         "\">BSP partition seen from above (x right, y up), cut at z = " + formatNumber(v.cut) +
         ": fragments wholly above it are left out, walls drawn where they stand below it</text>\n";
  svg += "<text x=\"" + v.sx(v.minX + 4 * pixel) + "\" y=\"" + v.num(v.viewY + 31 * pixel) + "\">scale: 1 map unit = " +
         fixed(scale, scale >= 10    ? 1
                      : scale >= 0.1 ? 3
                                     : 6) +
         " px; grid every " + formatNumber(step) + " units" +
         (options.planes ? "; lines: vertical splitting planes across their node's region"
          : v.drawLeaves ? "; the leaves' edges show the partition"
                         : "") +
         "</text>\n";
  if (v.drawLeaves) {
    svg += "<text x=\"" + v.sx(v.minX + 4 * pixel) + "\" y=\"" + v.num(v.viewY + 47 * pixel) +
           "\">under the fragments: each leaf's cell cut at z = " + formatNumber(v.cut) + ", filled by " +
           (options.leaves == SvgLeaves::Visible ? "how many leaves its potentially visible set holds"
                                                 : "its contents (hatched: outside the sealed level)") +
           "</text>\n";
  }
  return svg + "</g>\n";
}

// The legend: the depth colour ramp, each label in black or white, whichever reads on it, then
// the leaves' legend.
std::string legendLayer(const SvgView& v, const std::string& leafLegendText) {
  const double pixel = v.pixel;
  const double legendTop = -v.minY;  // SVG y of the plan area's bottom edge
  std::string svg = "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"" + v.px(12) + "\">\n";
  svg += "<text x=\"" + v.sx(v.minX + 4 * pixel) + "\" y=\"" + v.num(legendTop + 18 * pixel) +
         "\" fill=\"#000000\">node depth</text>\n";
  const int steps = int(std::min<uint32_t>(v.maxDepth, 10)) + 1;
  const double cellWidth = 40.0;
  for (int i = 0; i < steps; ++i) {
    const uint32_t d = steps == 1 ? 0 : uint32_t(std::lround(double(i) * v.maxDepth / (steps - 1)));
    const Rgb colour = hueColor(depthHue(d, v.maxDepth));
    const double x = v.minX + (80.0 + i * cellWidth) * pixel;
    svg += "<rect x=\"" + v.num(x) + "\" y=\"" + v.num(legendTop + 6 * pixel) + "\" width=\"" + v.px(cellWidth - 2) +
           "\" height=\"" + v.px(16) + "\" fill=\"" + svgColor(colour) + "\"/>\n";
    svg += "<text x=\"" + v.num(x + 4 * pixel) + "\" y=\"" + v.num(legendTop + 18 * pixel) + "\" fill=\"" +
           readableTextColor(colour) + "\">" + std::to_string(d) + "</text>\n";
  }
  return svg + leafLegendText + "</g>\n</svg>\n";
}

}  // namespace

double svgCutHeight(const Tree& tree, const SvgOptions& options) {
  if (std::isfinite(options.cutHeight)) return options.cutHeight;
  const Box bounds = fragmentBounds(tree);
  return bounds.empty() ? 0.0 : (bounds.min.z + bounds.max.z) / 2;
}

std::string partitionSvg(const Tree& tree, const SvgOptions& options) {
  const SvgView view = svgView(tree, options);
  std::string svg = svgHeader(tree, options, view);
  // Leaves, under everything.
  const std::string leavesLegend = view.drawLeaves && !tree.empty() ? leafLayer(tree, options, view, svg) : "";
  const double step = gridStep(view.largest > 0.0 ? view.largest : 1.0);
  svg += gridLayer(view, step);
  svg += fragmentLayer(tree, view);
  if (options.planes && !tree.empty() && !view.bounds.empty()) svg += planeLayer(tree, view);
  if (!options.leakPath.empty()) svg += leakLayer(options, view);
  svg += captionLayer(options, view, step);
  svg += legendLayer(view, leavesLegend);
  return svg;
}

}  // namespace gbsp
