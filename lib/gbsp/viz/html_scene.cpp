// The viewer page's tables (docs/viewer.md, "The page's data"): what the page draws and what it
// needs to walk the world's tree, packed as typed arrays.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <map>

#include "gbsp/geom/polygon.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/map.h"
#include "gbsp/portals/portals.h"
#include "gbsp/viz/html_viewer.h"
#include "gbsp/viz/viz.h"

namespace gbsp {

namespace {

using nlohmann::ordered_json;

// The binary sections: each starts at a multiple of 8 bytes (so a Float64Array can view it),
// and `index` says where: name → {type, offset, count}.
class Sections {
 public:
  template <typename T>
  void add(const char* name, const char* type, const std::vector<T>& values) {
    while (data_.size() % 8 != 0) data_.push_back(0);
    const size_t offset = data_.size();
    data_.resize(offset + values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(data_.data() + offset, values.data(), values.size() * sizeof(T));
    if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
      for (size_t at = offset; at < data_.size(); at += sizeof(T)) std::reverse(&data_[at], &data_[at] + sizeof(T));
    }
    index_[name] = {{"type", type}, {"offset", offset}, {"count", values.size()}};
  }
  ordered_json& index() { return index_; }
  std::vector<uint8_t>& data() { return data_; }

 private:
  std::vector<uint8_t> data_;
  ordered_json index_ = ordered_json::object();
};

// The page's polygon flags (the low bits of the model word).
constexpr uint32_t kPolygonHidden = 1;        // a hidden fragment (out of the draw order)
constexpr uint32_t kPolygonFacedOutside = 2;  // hidden, and an outside leaf was among those it faces
constexpr uint32_t kPolygonModelShift = 2;
// The page's source polygon flags: drawn from both sides (a liquid's surface, _mirrorinside), so
// the page draws its back too while it culls every other polygon's.
constexpr uint8_t kSourceDrawnBothSides = 1;

ordered_json vec(const Vec3& v) { return ordered_json::array({v.x, v.y, v.z}); }

// Everything the page draws of one model, appended to the page's tables.
struct Collector {
  std::vector<float> vertices;
  std::vector<uint32_t> polygons;  // 6 per polygon: firstVertex, vertexCount, source, node, index, model word
  std::vector<uint32_t> sources;   // 2 per source polygon: brush, material
  std::vector<float> sourceNormals;
  std::vector<uint8_t> sourceFlags;  // 1 per source polygon: bit 0, drawn from both sides (kDrawnBothSides)
  std::vector<uint8_t> brushContents;
  std::vector<std::string> brushNames;
  std::vector<std::string> materials;
  std::map<std::string, uint32_t> materialIndex;
  std::vector<float> portalVertices;
  std::vector<uint32_t>
      portals;  // 4 per portal: vertexCount, model, cell 0, cell 1 (its vertices follow the previous')

  uint32_t polygonCount() const { return uint32_t(polygons.size() / 6); }

  void addPolygon(const Tree& tree, const Fragment& fragment, const Vec3& origin, uint32_t sourceBase, uint32_t index,
                  uint32_t modelWord, Box& bounds) {
    polygons.insert(polygons.end(), {uint32_t(vertices.size() / 3), fragment.vertexCount,
                                     sourceBase + fragment.sourcePolygon, fragment.node, index, modelWord});
    for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
      const Vec3 p = tree.vertices[fragment.firstVertex + v] + origin;
      vertices.insert(vertices.end(), {float(p.x), float(p.y), float(p.z)});
      bounds.extend(p);
    }
  }

  // The model's tables; returns its record for the meta document.
  ordered_json addModel(const Tree& tree, const Vec3& origin, uint32_t model, uint32_t entity) {
    ordered_json record;
    record["index"] = model;
    record["origin"] = vec(origin);
    if (entity != 0xFFFFFFFFu) record["entity"] = entity;
    const uint32_t sourceBase = uint32_t(sources.size() / 2), brushBase = uint32_t(brushContents.size());
    record["first_source"] = sourceBase;
    record["first_brush"] = brushBase;
    record["first_polygon"] = polygonCount();
    for (const BrushRecord& brush : tree.brushes) {
      brushContents.push_back(uint8_t(std::min<uint32_t>(brush.contents, 255)));
      brushNames.push_back(brush.name);
    }
    for (const SourcePolygon& source : tree.sourcePolygons) {
      uint32_t material = 0xFFFFFFFFu;
      if (source.material < tree.materials.size()) {
        const std::string& name = tree.materials[source.material];
        const auto [at, added] = materialIndex.try_emplace(name, uint32_t(materials.size()));
        if (added) materials.push_back(name);
        material = at->second;
      }
      sources.insert(sources.end(), {brushBase + source.brush, material});
      const Vec3 n = source.plane < tree.planes.size() ? tree.planes[source.plane].normal : Vec3{};
      sourceNormals.insert(sourceNormals.end(), {float(n.x), float(n.y), float(n.z)});
      sourceFlags.push_back((source.attributes & kDrawnBothSides) != 0 ? kSourceDrawnBothSides : 0);
    }
    Box bounds;
    const uint32_t modelWord = model << kPolygonModelShift;
    for (uint32_t f = 0; f < tree.fragments.size(); ++f) {
      addPolygon(tree, tree.fragments[f], origin, sourceBase, f, modelWord, bounds);
    }
    record["drawn"] = tree.fragments.size();
    for (uint32_t h = 0; h < tree.hiddenFragments.size(); ++h) {
      const HiddenFragment& hidden = tree.hiddenFragments[h];
      addPolygon(tree, hidden.fragment, origin, sourceBase, h,
                 modelWord | kPolygonHidden | (hidden.facedOutside ? kPolygonFacedOutside : 0u), bounds);
    }
    record["hidden"] = tree.hiddenFragments.size();
    if (!bounds.empty()) record["bounds"] = {vec(bounds.min), vec(bounds.max)};
    return record;
  }

  void addPortal(const PortalGraph& graph, const Portal& portal, const Vec3& origin, uint32_t model) {
    portals.insert(portals.end(), {portal.pointCount, model, portal.cells[0], portal.cells[1]});
    for (const Vec3& q : graph.winding(portal)) {
      const Vec3 p = q + origin;
      portalVertices.insert(portalVertices.end(), {float(p.x), float(p.y), float(p.z)});
    }
  }
};

bool isLeafCell(const Tree& tree, uint32_t cell) { return cell < tree.leaves.size(); }

// A leaf one can stand in: not opaque and not outside a sealed level.
bool openInside(const Tree& tree, uint32_t cell) {
  if (!isLeafCell(tree, cell)) return false;
  const Leaf& leaf = tree.leaves[cell];
  return !leaf.outside && !contentsOpaque(Contents(leaf.contents));
}

// A leaf drawn as a volume: contents neither empty nor solid.
bool volumeLeaf(const Tree& tree, uint32_t cell) {
  if (!isLeafCell(tree, cell)) return false;
  const uint32_t contents = tree.leaves[cell].contents;
  return contents != uint32_t(Contents::Empty) && contents != uint32_t(Contents::Solid);
}

uint32_t cellContents(const Tree& tree, uint32_t cell) {
  return isLeafCell(tree, cell) ? tree.leaves[cell].contents : 0xFFFFFFFFu;
}

}  // namespace

std::vector<uint32_t> fragmentFacedLeaves(const Tree& tree, uint32_t fragmentIndex) {
  std::vector<uint32_t> leaves;
  if (fragmentIndex >= tree.fragments.size()) return leaves;
  const Fragment& fragment = tree.fragments[fragmentIndex];
  if (fragment.node >= tree.nodes.size()) return leaves;
  const Node& node = tree.nodes[fragment.node];
  const bool same = fragmentIndex < node.firstFragment + node.sameCount;
  const Vec3 facing = same ? tree.planes[node.plane].normal : -tree.planes[node.plane].normal;
  struct Piece {
    uint32_t child;
    std::vector<Vec3> points;
  };
  std::vector<Piece> stack;
  Piece first{same ? node.front : node.back, {}};
  for (uint32_t v = 0; v < fragment.vertexCount; ++v) {
    first.points.push_back(tree.vertices[fragment.firstVertex + v]);
  }
  stack.push_back(std::move(first));
  std::vector<Vec3> back, front;
  while (!stack.empty()) {
    Piece piece = std::move(stack.back());
    stack.pop_back();
    if (isLeaf(piece.child)) {
      leaves.push_back(leafIndex(piece.child));
      continue;
    }
    const Node& at = tree.nodes[piece.child];
    const Plane& plane = tree.planes[at.plane];
    back.clear();
    front.clear();
    switch (splitConvexPoints(piece.points, plane, tree.epsilon, back, front)) {
      case Classification::Coincident:
        // In the plane: it faces the side its normal points to (as the fill decides, space/fill.cpp).
        stack.push_back({dot(facing, plane.normal) >= 0.0 ? at.front : at.back, std::move(piece.points)});
        break;
      case Classification::Back:
        stack.push_back({at.back, std::move(piece.points)});
        break;
      case Classification::Front:
        stack.push_back({at.front, std::move(piece.points)});
        break;
      case Classification::Spanning:
        if (back.size() >= 3) stack.push_back({at.back, back});
        if (front.size() >= 3) stack.push_back({at.front, front});
        break;
    }
  }
  std::sort(leaves.begin(), leaves.end());
  leaves.erase(std::unique(leaves.begin(), leaves.end()), leaves.end());
  return leaves;
}

namespace {

// The PVS tables of the page: each leaf's row, the leaves some row holds (the columns), and the
// rows as bit sets over the columns.
struct PvsTables {
  bool present = false;
  std::vector<uint32_t> rowOfLeaf, columns;
  std::vector<uint8_t> rows;
  size_t rowBytes = 0;
};

PvsTables pvsTables(const ViewerVisibility& vis, size_t leafCount) {
  PvsTables out;
  std::vector<uint32_t>&pvsRowOfLeaf = out.rowOfLeaf, &pvsColumns = out.columns;
  std::vector<uint8_t>& pvsRows = out.rows;
  if (!vis.mode.empty() && vis.rowOfLeaf.size() == leafCount) {
    out.present = true;
    pvsRowOfLeaf = vis.rowOfLeaf;
    std::vector<uint32_t> columnOf(leafCount, 0xFFFFFFFFu);
    for (const std::vector<uint32_t>& row : vis.rows) {
      for (const uint32_t leaf : row) {
        if (leaf < columnOf.size()) columnOf[leaf] = 0;
      }
    }
    for (uint32_t leaf = 0; leaf < columnOf.size(); ++leaf) {
      if (columnOf[leaf] == 0) {
        columnOf[leaf] = uint32_t(pvsColumns.size());
        pvsColumns.push_back(leaf);
      }
    }
    const size_t rowBytes = (pvsColumns.size() + 7) / 8;
    out.rowBytes = rowBytes;
    pvsRows.assign(rowBytes * vis.rows.size(), 0);
    for (size_t r = 0; r < vis.rows.size(); ++r) {
      for (const uint32_t leaf : vis.rows[r]) {
        if (leaf >= columnOf.size()) continue;
        const uint32_t column = columnOf[leaf];
        pvsRows[r * rowBytes + column / 8] |= uint8_t(1u << (column % 8));
      }
    }
  }

  return out;
}

// The portals: the world's around every leaf one can stand in (the cell of the camera's leaf,
// the windings the PVS flows through, the faces of the volumes), and the faces of each
// submodel's volumes (a trigger's touch volume, a clip brush).
void collectPortals(const ViewerInput& input, const Tree& world, Collector& collect) {
  if (!world.empty()) {
    const PortalGraph graph = buildPortals(world);
    for (const Portal& portal : graph.portals) {
      if (openInside(world, portal.cells[0]) || openInside(world, portal.cells[1])) {
        collect.addPortal(graph, portal, Vec3{}, 0);
      }
    }
  }
  for (size_t k = 0; k < input.submodels.size(); ++k) {
    const ViewerModel& model = input.submodels[k];
    if (!model.tree || model.tree->empty()) continue;
    const Tree& tree = *model.tree;
    const PortalGraph graph = buildPortals(tree);
    for (const Portal& portal : graph.portals) {
      const bool boundary = cellContents(tree, portal.cells[0]) != cellContents(tree, portal.cells[1]);
      if (boundary && (volumeLeaf(tree, portal.cells[0]) || volumeLeaf(tree, portal.cells[1]))) {
        collect.addPortal(graph, portal, model.origin, uint32_t(k + 1));
      }
    }
  }
}

}  // namespace

ViewerTables viewerTables(const ViewerInput& input) {
  static const Tree kEmptyTree = [] {
    Tree tree;
    attachLeaves(tree);
    return tree;
  }();
  const Tree& world = input.world ? *input.world : kEmptyTree;
  Collector collect;
  ordered_json meta;
  meta["format"] = 1;
  meta["title"] = input.title;
  meta["epsilon"] = world.epsilon;
  ordered_json models = ordered_json::array();
  models.push_back(collect.addModel(world, Vec3{}, 0, 0xFFFFFFFFu));
  for (size_t k = 0; k < input.submodels.size(); ++k) {
    const ViewerModel& model = input.submodels[k];
    if (!model.tree) continue;
    models.push_back(collect.addModel(*model.tree, model.origin, uint32_t(k + 1), model.entity));
  }
  meta["models"] = models;

  // The world's tree, for the draw order and the camera's leaf.
  std::vector<uint32_t> nodes;
  nodes.reserve(world.nodes.size() * 6);
  for (const Node& node : world.nodes) {
    nodes.insert(nodes.end(),
                 {node.plane, node.back, node.front, node.firstFragment, node.sameCount, node.oppositeCount});
  }
  std::vector<double> planes;
  planes.reserve(world.planes.size() * 4);
  for (const Plane& plane : world.planes) {
    planes.insert(planes.end(), {plane.normal.x, plane.normal.y, plane.normal.z, plane.distance});
  }
  std::vector<uint8_t> leafContents, leafFlags;
  for (const Leaf& leaf : world.leaves) {
    leafContents.push_back(uint8_t(std::min<uint32_t>(leaf.contents, 255)));
    leafFlags.push_back(leaf.outside ? 1 : 0);
  }

  // The leaves each drawn world fragment faces: the PVS hides a fragment none of them sees.
  std::vector<uint32_t> facedStart{0}, facedLeaves;
  for (uint32_t f = 0; f < world.fragments.size(); ++f) {
    const std::vector<uint32_t> leaves = fragmentFacedLeaves(world, f);
    facedLeaves.insert(facedLeaves.end(), leaves.begin(), leaves.end());
    facedStart.push_back(uint32_t(facedLeaves.size()));
  }

  // The PVS rows: bit sets over the leaves some row holds (the columns), one per distinct row.
  const PvsTables pvs = pvsTables(input.visibility, world.leaves.size());
  if (pvs.present)
    meta["pvs"] = {
        {"mode", input.visibility.mode}, {"rows", input.visibility.rows.size()}, {"row_bytes", pvs.rowBytes}};
  collectPortals(input, world, collect);
  // Of each submodel, its leaves' contents (the volumes' colours).
  std::vector<uint32_t> modelLeafStart{0};
  std::vector<uint8_t> modelLeafContents;
  for (const ViewerModel& model : input.submodels) {
    if (model.tree) {
      for (const Leaf& leaf : model.tree->leaves)
        modelLeafContents.push_back(uint8_t(std::min<uint32_t>(leaf.contents, 255)));
    }
    modelLeafStart.push_back(uint32_t(modelLeafContents.size()));
  }

  ordered_json contents = ordered_json::array();
  for (uint32_t c = 0; c < kContentsCount; ++c) {
    char colour[8];
    std::snprintf(colour, sizeof colour, "#%06x", unsigned(contentsColorRgb(c)));
    contents.push_back(
        {{"name", std::string(contentsName(c))}, {"colour", colour}, {"opaque", contentsOpaque(Contents(c))}});
  }
  meta["contents"] = contents;
  meta["materials"] = collect.materials;
  meta["brush_names"] = collect.brushNames;
  ordered_json entities = ordered_json::array();
  for (const ViewerEntity& e : input.entities) {
    ordered_json item{{"classname", e.classname}, {"origin", vec(e.origin)}, {"yaw", e.yaw}};
    if (!e.name.empty()) item["name"] = e.name;
    if (e.model != kNoViewerModel) item["model"] = e.model;
    entities.push_back(std::move(item));
  }
  meta["entities"] = entities;
  if (!input.leakPath.empty()) {
    ordered_json points = ordered_json::array();
    for (const Vec3& p : input.leakPath) points.push_back(vec(p));
    meta["leak"] = {{"source", input.leakSource}, {"points", points}};
  }

  Sections sections;
  sections.add("vertices", "f32", collect.vertices);
  sections.add("polygons", "u32", collect.polygons);
  sections.add("sources", "u32", collect.sources);
  sections.add("source_normals", "f32", collect.sourceNormals);
  sections.add("source_flags", "u8", collect.sourceFlags);
  sections.add("brush_contents", "u8", collect.brushContents);
  sections.add("nodes", "u32", nodes);
  sections.add("planes", "f64", planes);
  sections.add("leaf_contents", "u8", leafContents);
  sections.add("leaf_flags", "u8", leafFlags);
  sections.add("faced_start", "u32", facedStart);
  sections.add("faced_leaves", "u32", facedLeaves);
  sections.add("pvs_row_of_leaf", "u32", pvs.rowOfLeaf);
  sections.add("pvs_columns", "u32", pvs.columns);
  sections.add("pvs_rows", "u8", pvs.rows);
  sections.add("portals", "u32", collect.portals);
  sections.add("portal_vertices", "f32", collect.portalVertices);
  sections.add("model_leaf_start", "u32", modelLeafStart);
  sections.add("model_leaf_contents", "u8", modelLeafContents);
  meta["sections"] = sections.index();
  meta["data_bytes"] = sections.data().size();

  ViewerTables tables;
  tables.meta = meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  tables.data = std::move(sections.data());
  return tables;
}

}  // namespace gbsp
