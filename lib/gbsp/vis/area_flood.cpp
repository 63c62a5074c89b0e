#include "gbsp/vis/area_flood.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "gbsp/model/contents.h"

namespace gbsp {

namespace {

bool isAreaPortalClass(std::string_view classname) {
  if (classname.size() != 15) return false;
  for (size_t i = 0; i < classname.size(); ++i) {
    const char c = classname[i];
    if ((c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c) != "func_areaportal"[i]) return false;
  }
  return true;
}

// A func_areaportal of the map: its number ("style") and where messages name it.
struct PortalEntity {
  uint32_t number = 0;
  const MapEntity* entity = nullptr;
};

// Per brush of the map, the areaportal number of the func_areaportal it belongs to (0: none).
std::vector<uint32_t> brushPortalNumbers(const Map& map, std::vector<PortalEntity>& portals) {
  std::unordered_map<uint32_t, uint32_t> byEntity;  // entity number -> portal number
  for (const MapEntity& entity : map.entities) {
    const std::string* classname = entity.find("classname");
    const std::string* style = entity.find("style");
    if (!classname || !style || !isAreaPortalClass(*classname)) continue;
    uint32_t number = 0;
    const auto [end, error] = std::from_chars(style->data(), style->data() + style->size(), number);
    if (error != std::errc() || end != style->data() + style->size() || number == 0 || number > (1u << 20)) continue;
    byEntity.emplace(entity.number, number);
    if (portals.size() < number) portals.resize(number);
    portals[number - 1] = PortalEntity{number, &entity};
  }
  std::vector<uint32_t> numbers(map.brushes.size(), 0);
  for (size_t b = 0; b < map.brushes.size(); ++b) {
    const Brush& brush = map.brushes[b];
    if (brush.contents != uint32_t(Contents::AreaPortal)) continue;
    const auto it = byEntity.find(brush.entity);
    if (it != byEntity.end()) numbers[b] = it->second;
  }
  return numbers;
}

// A point inside the convex cell of `leaf`: the mean of its portals' corners.
bool leafPoint(const PortalGraph& graph, uint32_t leaf, Vec3& point) {
  if (leaf >= graph.leafCount()) return false;
  Vec3 sum;
  size_t count = 0;
  for (uint32_t p : graph.leafPortals(leaf)) {
    for (const Vec3& v : graph.winding(p)) {
      sum = sum + v;
      ++count;
    }
  }
  if (count == 0) return false;
  point = sum * (1.0 / double(count));
  return true;
}

// The areaportal number of an areaportal leaf: that of the areaportal brush holding its point
// (the nearest one when rounding leaves it just outside every brush); 0 when none is numbered.
uint32_t leafPortalNumber(const Tree& tree, const PortalGraph& graph, uint32_t leaf,
                          const std::vector<uint32_t>& portalBrushes, const std::vector<uint32_t>& brushNumbers) {
  Vec3 point;
  if (portalBrushes.empty() || !leafPoint(graph, leaf, point)) return 0;
  uint32_t best = 0;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (uint32_t b : portalBrushes) {
    const double d = brushOutsideDistance(tree, b, point);
    if (d < bestDistance) {
      bestDistance = d;
      best = brushNumbers[b];
    }
    if (d <= 0.0) break;
  }
  return best;
}

std::string areaList(const std::vector<uint32_t>& areas) {
  std::string text;
  for (size_t k = 0; k < areas.size(); ++k) text += (k ? ", " : "") + std::to_string(areas[k]);
  return text;
}

void reportPortals(const std::vector<std::vector<uint32_t>>& touched, const std::vector<PortalEntity>& entities,
                   const Map& map, Diagnostics& diagnostics) {
  for (size_t k = 0; k < touched.size(); ++k) {
    const std::vector<uint32_t>& areas = touched[k];
    if (areas.size() == 2) continue;
    const MapEntity* entity = k < entities.size() ? entities[k].entity : nullptr;
    const std::string file = entity && !entity->location.file.empty() ? entity->location.file : map.sourceFile;
    const uint32_t line = entity ? entity->location.line : 0;
    const std::string place = entity ? entity->place : std::string();
    const std::string name = "areaportal " + std::to_string(k + 1) + " (func_areaportal)";
    if (areas.size() < 2) {
      diagnostics.warn(file, line, place,
                       name + (areas.empty() ? " touches no area" : " touches only area " + areaList(areas)) +
                           "; it must separate two areas (a doorway between two rooms)");
    } else {
      diagnostics.warn(file, line, place,
                       name + " touches more than two areas (" + areaList(areas) + "); it joins only " +
                           std::to_string(areas[0]) + " and " + std::to_string(areas[1]));
    }
  }
}

}  // namespace

Areas floodAreas(const Tree& tree, const PortalGraph& graph, const std::vector<uint8_t>& inside, const Map& map,
                 Diagnostics& diagnostics) {
  Areas areas;
  const bool anyPortal = std::any_of(map.brushes.begin(), map.brushes.end(), [](const Brush& brush) {
    return brush.contents == uint32_t(Contents::AreaPortal);
  });
  if ((!map.quake2 && !anyPortal) || tree.leaves.empty()) return areas;
  std::vector<PortalEntity> entities;
  const std::vector<uint32_t> brushNumbers =
      tree.brushes.size() == map.brushes.size() ? brushPortalNumbers(map, entities) : std::vector<uint32_t>{};
  std::vector<uint32_t> portalBrushes;
  for (uint32_t b = 0; b < brushNumbers.size(); ++b) {
    if (brushNumbers[b] != 0) portalBrushes.push_back(b);
  }
  const uint32_t leafCount = static_cast<uint32_t>(tree.leaves.size());
  auto open = [&](uint32_t leaf) {
    return leaf < leafCount && leaf < inside.size() && inside[leaf] &&
           !contentsOpaque(static_cast<Contents>(tree.leaves[leaf].contents));
  };
  auto isPortalLeaf = [&](uint32_t leaf) { return tree.leaves[leaf].contents == uint32_t(Contents::AreaPortal); };
  areas.leafAreas.assign(leafCount, kNoArea);
  std::vector<uint32_t> leafPortal(leafCount, 0);
  uint32_t unnumbered = 0;
  for (uint32_t leaf = 0; leaf < leafCount; ++leaf) {
    if (!open(leaf) || !isPortalLeaf(leaf)) continue;
    leafPortal[leaf] = leafPortalNumber(tree, graph, leaf, portalBrushes, brushNumbers);
    if (leafPortal[leaf] == 0) ++unnumbered;
  }
  std::vector<std::vector<uint32_t>> touched(entities.size());
  std::vector<uint32_t> stack;
  for (uint32_t seed = 0; seed < leafCount; ++seed) {
    if (!open(seed) || isPortalLeaf(seed) || areas.leafAreas[seed] != kNoArea) continue;
    const uint32_t area = ++areas.count;
    areas.leafAreas[seed] = area;
    stack.push_back(seed);
    while (!stack.empty()) {
      const uint32_t leaf = stack.back();
      stack.pop_back();
      if (leaf >= graph.leafCount()) continue;
      for (uint32_t p : graph.leafPortals(leaf)) {
        const Portal& portal = graph.portals[p];
        const uint32_t other = portal.cells[0] == leaf ? portal.cells[1] : portal.cells[0];
        if (!open(other)) continue;
        if (isPortalLeaf(other)) {
          const uint32_t number = leafPortal[other];
          if (number == 0) continue;
          std::vector<uint32_t>& list = touched[number - 1];
          if (std::find(list.begin(), list.end(), area) == list.end()) list.push_back(area);
          continue;
        }
        if (areas.leafAreas[other] != kNoArea) continue;
        areas.leafAreas[other] = area;
        stack.push_back(other);
      }
    }
  }
  areas.portals.assign(entities.size(), {kNoArea, kNoArea});
  for (size_t k = 0; k < touched.size(); ++k) {
    std::sort(touched[k].begin(), touched[k].end());
    for (size_t s = 0; s < 2 && s < touched[k].size(); ++s) areas.portals[k][s] = touched[k][s];
  }
  reportPortals(touched, entities, map, diagnostics);
  if (unnumbered > 0) {
    diagnostics.warn(map.sourceFile, 0, "",
                     std::to_string(unnumbered) +
                         " areaportal leaves lie in no func_areaportal's brush (an areaportal texture or "
                         "CONTENTS_AREAPORTAL on a brush of another entity); they separate areas but join none");
  }
  return areas;
}

}  // namespace gbsp
