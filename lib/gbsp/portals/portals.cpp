#include "gbsp/portals/portals.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <limits>
#include <memory>
#include <new>

#include "gbsp/geom/plane_index.h"
#include "gbsp/geom/polyline.h"
#include "gbsp/model/contents.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp {

namespace {

using Winding = std::vector<Vec3>;

// A cell with more boundary portals than this keeps them in a PlaneQueryIndex (plane_index.h):
// cutting it then looks only at the portals the plane reaches.
constexpr size_t kPortalIndexThreshold = 48;

// Cuts `winding` by `plane` (splitConvexPoints); a winding within epsilon of the plane goes
// whole to the front.
void splitWinding(const Winding& winding, const Plane& plane, double epsilon, Winding& back, Winding& front) {
  if (splitConvexPoints(winding, plane, epsilon, back, front) == Classification::Coincident) front = winding;
}

// splitConvexPoints for the cutter's hot loop (its two halves, polygon.h): the distances kept
// in a buffer across calls, and nothing copied for a winding wholly on one side (most of the
// boundary portals a node's plane is tried on). `back` and `front` receive the two pieces only
// when the winding spans the plane (a piece of fewer than three points comes back empty).
class WindingSplitter {
 public:
  Classification split(std::span<const Vec3> points, const Plane& plane, double epsilon, Winding& back,
                       Winding& front) {
    const Classification side = convexPointDistances(points, plane, epsilon, distance_);
    if (side == Classification::Spanning) cutConvexPoints(points, distance_, back, front);
    return side;
  }

 private:
  std::vector<double> distance_;
};

// A list of portal ids in 16 bytes (a std::vector takes 24): the cutter keeps one per cell,
// and a level has millions of cells.
class IdList {
 public:
  IdList() = default;
  IdList(const IdList&) = delete;
  IdList& operator=(const IdList&) = delete;
  IdList(IdList&& other) noexcept : data_(other.data_), size_(other.size_), capacity_(other.capacity_) {
    other.data_ = nullptr;
    other.size_ = other.capacity_ = 0;
  }
  ~IdList() { std::free(data_); }
  void push_back(uint32_t id) {
    if (size_ == capacity_) grow();
    data_[size_++] = id;
  }
  size_t size() const { return size_; }
  const uint32_t* begin() const { return data_; }
  const uint32_t* end() const { return data_ + size_; }
  operator std::span<const uint32_t>() const { return {data_, size_}; }
  // Empties the list and frees its room.
  void release() {
    std::free(data_);
    data_ = nullptr;
    size_ = capacity_ = 0;
  }

 private:
  void grow() {
    const uint32_t capacity = capacity_ == 0 ? 4 : 2 * capacity_;
    void* data = std::realloc(data_, sizeof(uint32_t) * capacity);
    if (!data) throw std::bad_alloc();
    data_ = static_cast<uint32_t*>(data);
    capacity_ = capacity;
  }
  uint32_t* data_ = nullptr;
  uint32_t size_ = 0, capacity_ = 0;
};

// A square on `plane`, large enough to cover the box, wound counter-clockwise seen from the
// plane's front.
Winding baseWinding(const Plane& plane, const Box& box) {
  const Vec3 n = plane.normal;
  const Vec3 centre = (box.min + box.max) * 0.5;
  const double radius = length(box.max - box.min) + 1.0;
  const Vec3 onPlane = centre - n * plane.signedDistance(centre);
  // Any vector not parallel to the normal: the axis it is least aligned with.
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const Vec3 axis = (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  Vec3 u = cross(n, axis);
  u = u * (radius / length(u));
  Vec3 v = cross(n, u);  // n × u: u, v, n right-handed, so u → v turns counter-clockwise about n
  return {onPlane + u, onPlane + v, onPlane - u, onPlane - v};
}

Vec3 centroid(std::span<const Vec3> winding) {
  Vec3 sum{0, 0, 0};
  for (const Vec3& p : winding) sum = sum + p;
  return sum * (1.0 / double(winding.size()));
}

// The bounds of the tree's geometry, with a margin on every side.
Box treeBox(const Tree& tree) {
  const double inf = std::numeric_limits<double>::infinity();
  Box box{{inf, inf, inf}, {-inf, -inf, -inf}};
  auto grow = [&box](const Vec3& p) {
    box.min = {std::min(box.min.x, p.x), std::min(box.min.y, p.y), std::min(box.min.z, p.z)};
    box.max = {std::max(box.max.x, p.x), std::max(box.max.y, p.y), std::max(box.max.z, p.z)};
  };
  for (const Vec3& p : tree.vertices) grow(p);
  for (const Vec3& p : tree.outlineVertices) grow(p);
  if (!(box.min.x <= box.max.x)) box = Box{{-1, -1, -1}, {1, 1, 1}};
  const double margin = 8.0 + 1e-3 * length(box.max - box.min);
  box.min = box.min - Vec3{margin, margin, margin};
  box.max = box.max + Vec3{margin, margin, margin};
  return box;
}

// The six faces of the box as portals between the root cell and the outside, their planes
// the first six of `planes`.
void addBoxPortals(const Box& box, uint32_t rootCell, std::span<const Plane> planes, std::vector<Portal>& portals,
                   std::vector<Winding>& windings) {
  const Vec3 lo = box.min, hi = box.max;
  for (int axis = 0; axis < 3; ++axis) {
    for (int upper = 0; upper < 2; ++upper) {
      Portal portal;
      portal.plane = static_cast<uint32_t>(2 * axis + upper);  // portalPlanes' order
      // The inside is in front of the lower face and behind the upper one.
      portal.cells =
          upper ? std::array<uint32_t, 2>{rootCell, kOutsideCell} : std::array<uint32_t, 2>{kOutsideCell, rootCell};
      Winding winding = baseWinding(planes[portal.plane], box);
      Winding back, front;
      // Clip the square to the face of the box: keep what lies within the other two slabs.
      for (int other = 0; other < 3; ++other) {
        if (other == axis) continue;
        Vec3 n{0, 0, 0};
        (other == 0 ? n.x : other == 1 ? n.y : n.z) = 1.0;
        const double min = other == 0 ? lo.x : other == 1 ? lo.y : lo.z;
        const double max = other == 0 ? hi.x : other == 1 ? hi.y : hi.z;
        splitWinding(winding, Plane{n, min}, 0.0, back, front);
        winding = front;
        splitWinding(winding, Plane{n, max}, 0.0, back, front);
        winding = back;
      }
      portals.push_back(std::move(portal));
      windings.push_back(std::move(winding));
    }
  }
}

}  // namespace

uint32_t leafAt(const Tree& tree, const Box& box, const Vec3& p) {
  if (!box.contains(p)) return kOutsideCell;
  uint32_t child = tree.rootChild();
  while (!isLeaf(child)) {
    const Node& n = tree.nodes[child];
    child = tree.planes[n.plane].signedDistance(p) >= 0.0 ? n.front : n.back;
  }
  return leafIndex(child);
}

void leavesNear(const Tree& tree, const Box& box, const Vec3& p, double tolerance, std::vector<uint32_t>& out) {
  out.clear();
  if (!box.contains(p)) {
    out.push_back(kOutsideCell);
    return;
  }
  std::vector<uint32_t> stack{tree.rootChild()};
  while (!stack.empty()) {
    const uint32_t child = stack.back();
    stack.pop_back();
    if (isLeaf(child)) {
      out.push_back(leafIndex(child));
      continue;
    }
    const Node& n = tree.nodes[child];
    const double distance = tree.planes[n.plane].signedDistance(p);
    // Back pushed first: the front side (where leafAt goes) comes first in `out`.
    if (distance <= tolerance) stack.push_back(n.back);
    if (distance >= -tolerance) stack.push_back(n.front);
  }
}

bool sealsTheVoid(uint32_t contents) {
  return contents == uint32_t(Contents::Solid) || contents == uint32_t(Contents::Sky);
}

std::vector<uint8_t> openLeaves(const Tree& tree) {
  std::vector<uint8_t> open(tree.leaves.size());
  for (size_t leaf = 0; leaf < open.size(); ++leaf) open[leaf] = !sealsTheVoid(tree.leaves[leaf].contents);
  return open;
}

Box portalBox(const Tree& tree) { return treeBox(tree); }

namespace {

// The graph's plane table: the box's faces (lower x, upper x, lower y, ...), then the tree's.
std::vector<Plane> portalPlanes(const Tree& tree, const Box& box) {
  std::vector<Plane> planes;
  planes.reserve(kBoxPlanes + tree.planes.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (int upper = 0; upper < 2; ++upper) {
      Vec3 normal{0, 0, 0};
      (axis == 0 ? normal.x : axis == 1 ? normal.y : normal.z) = 1.0;
      const Vec3& corner = upper ? box.max : box.min;
      planes.push_back(Plane{normal, axis == 0 ? corner.x : axis == 1 ? corner.y : corner.z});
    }
  }
  planes.insert(planes.end(), tree.planes.begin(), tree.planes.end());
  return planes;
}

}  // namespace

static_assert(sizeof(Portal) == 24, "a portal is its node, its plane's index, its cells and its winding's place");

void PortalGraph::setWinding(Portal& portal, std::span<const Vec3> winding) {
  assert(points.size() + winding.size() <= std::numeric_limits<uint32_t>::max());
  portal.firstPoint = static_cast<uint32_t>(points.size());
  portal.pointCount = static_cast<uint32_t>(winding.size());
  points.insert(points.end(), winding.begin(), winding.end());
}

void PortalGraph::addLeafPortals(std::span<const uint32_t> list) {
  if (leafPortalStart.empty()) leafPortalStart.push_back(0);
  leafPortalList.insert(leafPortalList.end(), list.begin(), list.end());
  leafPortalStart.push_back(static_cast<uint32_t>(leafPortalList.size()));
}

namespace {

// The walk of buildPortals: the cells still to be cut (nodes, by their index) and the leaves
// (nodeCount + leaf), each with its boundary portals in a list or, for a large cell, in an
// index that passes down to its heavier child.
class PortalCutter {
 public:
  PortalCutter(const Tree& tree, PortalGraph& graph, const PortalOptions& options)
      : tree_(tree),
        graph_(graph),
        portals_(graph.portals),
        nodeCount_(static_cast<uint32_t>(tree.nodes.size())),
        leafCount_(static_cast<uint32_t>(tree.leaves.size())),
        cellCount_(nodeCount_ + leafCount_),
        keepWindings_(options.windings),
        sumVolumes_(options.leafVolumes),
        epsilon_(std::max(tree.epsilon, 1e-12)),
        cellPortals_(cellCount_),
        weight_(nodeCount_, 1),
        alias_(cellCount_, kNoLeaf),
        indexNumber_(cellCount_, kNoIndex) {
    // Subtree sizes (nodes are in pre-order: children after their parent).
    for (uint32_t i = nodeCount_; i-- > 0;) {
      for (const uint32_t c : {tree.nodes[i].back, tree.nodes[i].front}) {
        if (!isLeaf(c) && c > i && c < nodeCount_) weight_[i] += weight_[c];
      }
    }
    // Room for eight portals a leaf (levels have about five): the table then never moves while
    // it grows, which would hold it twice; room never written is never made resident.
    portals_.reserve(size_t(8) * (size_t(leafCount_) + 1));
    // The tables per portal side and per index entry likewise (a move at the end of the cut,
    // the old table beside the new one, was the portal stage's peak).
    latestEntry_.reserve(2 * portals_.capacity());
    cutSinceEntry_.reserve(2 * portals_.capacity());
    entryKey_.reserve(portals_.capacity());
    // The windings' table likewise, at six points a portal (levels have about five).
    if (keepWindings_) graph_.points.reserve(size_t(6) * portals_.capacity());
    graph_.hasWindings = keepWindings_;
    if (sumVolumes_) {
      graph_.volumes.assign(leafCount_, 0.0);
      volumeSums_.resize(leafCount_);
    }
    std::vector<Winding> box;
    addBoxPortals(graph.box, 0, graph.planes, portals_, box);
    for (uint32_t i = 0; i < portals_.size(); ++i) {
      addWorking(i, box[i]);
      cellPortals_[0].push_back(i);
    }
  }

  // Cuts every node's cell by its plane, from the root down.
  void cutAll() {
    std::vector<uint32_t> stack{0};
    while (!stack.empty()) {
      const uint32_t node = stack.back();
      stack.pop_back();
      cutNode(node);
      if (!isLeaf(tree_.nodes[node].front)) stack.push_back(tree_.nodes[node].front);
      if (!isLeaf(tree_.nodes[node].back)) stack.push_back(tree_.nodes[node].back);
    }
  }

  // Every cell is a leaf now: numbers the portals' cells as leaves and lists each leaf's portals.
  // The cut's working set goes as the lists are made (the bounds of the index entries were
  // for the cut alone), so that it and the leaves' lists are not alive together.
  void numberLeaves() {
    for (uint32_t id = 0; id < portals_.size(); ++id) {
      if (isWorking(id)) settle(id);
    }
    std::vector<uint32_t>().swap(freeSlots_);
    std::vector<Winding>().swap(working_);
    std::vector<bool>().swap(cutSinceEntry_);
    std::vector<uint32_t>().swap(weight_);
    finishVolumes();
    for (Portal& portal : portals_) {
      for (uint32_t& cell : portal.cells) {
        cell = resolve(cell);
        if (cell != kOutsideCell) cell -= nodeCount_;
      }
    }
    graph_.leafPortalStart.reserve(size_t(leafCount_) + 1);
    graph_.leafPortalList.reserve(2 * portals_.size());  // a portal borders at most two leaves
    std::vector<uint32_t> list;
    for (uint32_t leaf = 0; leaf < leafCount_; ++leaf) {
      const uint32_t cell = nodeCount_ + leaf;
      if (PlaneQueryIndex* index = indexOf(cell)) {
        list.clear();
        index->forEach(
            [&](uint32_t entry) {
              const uint32_t key = entryKey_[entry];
              return latestEntry_[key] == entry && portals_[key >> 1].cells[key & 1] == leaf;
            },
            [&](uint32_t entry) { list.push_back(entryKey_[entry] >> 1); });
        list.insert(list.end(), cellPortals_[cell].begin(), cellPortals_[cell].end());
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
        graph_.addLeafPortals(list);
        indexes_[indexNumber_[cell]].reset();
      } else {
        graph_.addLeafPortals(cellPortals_[cell]);
      }
      cellPortals_[cell].release();
    }
  }

 private:
  uint32_t childCell(uint32_t node, int side) const {
    const uint32_t child = side ? tree_.nodes[node].front : tree_.nodes[node].back;
    return isLeaf(child) ? nodeCount_ + leafIndex(child) : child;
  }
  PlaneQueryIndex* indexOf(uint32_t cell) const {
    return indexNumber_[cell] == kNoIndex ? nullptr : indexes_[indexNumber_[cell]].get();
  }
  uint32_t cellWeight(uint32_t cell) const { return cell < nodeCount_ ? weight_[cell] : 0u; }
  // A cell whose index went to its child is an alias of that child: portal sides naming it are
  // read as the child, so the portals that stay need no update.
  uint32_t resolve(uint32_t cell) {
    if (cell == kOutsideCell || cell >= cellCount_) return cell;
    uint32_t root = cell;
    while (alias_[root] != kNoLeaf) root = alias_[root];
    while (alias_[cell] != kNoLeaf) {
      const uint32_t next = alias_[cell];
      alias_[cell] = root;
      cell = next;
    }
    return root;
  }
  // Index entries: each names a portal, the side of it the indexed cell is on, and the bounds
  // its winding had when it was entered; a portal whose winding shrank is entered again with
  // its new bounds, and only the latest entry of a portal's side counts.
  bool current(uint32_t entry, uint32_t cell) {
    const uint32_t key = entryKey_[entry];
    return latestEntry_[key] == entry && resolve(portals_[key >> 1].cells[key & 1]) == cell;
  }
  static void windingBounds(std::span<const Vec3> w, Vec3& lo, Vec3& hi) {
    lo = hi = w.empty() ? Vec3{} : w[0];
    for (const Vec3& p : w) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
  }
  // A portal's winding: a working copy while a cell it borders is still to be cut, then its
  // place in the graph's table.
  // A portal not settled names its working winding's slot in its firstPoint, its pointCount
  // kWorking (the table it will have its place in has no room for it yet).
  bool isWorking(uint32_t id) const { return portals_[id].pointCount == kWorking; }
  Winding& workingWinding(uint32_t id) { return working_[portals_[id].firstPoint]; }
  std::span<const Vec3> windingOf(uint32_t id) const {
    assert(isWorking(id) || keepWindings_);  // a settled portal is never cut again
    return isWorking(id) ? std::span<const Vec3>(working_[portals_[id].firstPoint]) : graph_.winding(portals_[id]);
  }
  // The working copy of the winding of portal `id`, new (in a slot a settled portal freed,
  // whose buffer it reuses, when there is one).
  void addWorking(uint32_t id, std::span<const Vec3> winding) {
    uint32_t slot;
    if (freeSlots_.empty()) {
      slot = static_cast<uint32_t>(working_.size());
      working_.emplace_back();
    } else {
      slot = freeSlots_.back();
      freeSlots_.pop_back();
    }
    working_[slot].assign(winding.begin(), winding.end());
    portals_[id].firstPoint = slot;
    portals_[id].pointCount = kWorking;
  }
  // A portal whose two sides are leaves (or the outside) is cut no more: its winding adds to
  // the volumes of its leaves and goes to the graph's table (when kept), and its slot is freed.
  void settle(uint32_t id) {
    if (!isWorking(id)) return;
    for (const uint32_t cell : portals_[id].cells) {
      if (resolve(cell) < nodeCount_) return;
    }
    const uint32_t slot = portals_[id].firstPoint;
    if (sumVolumes_) addVolumes(portals_[id], working_[slot]);
    portals_[id].firstPoint = portals_[id].pointCount = 0;
    if (keepWindings_) graph_.setWinding(portals_[id], working_[slot]);
    freeSlots_.push_back(slot);
  }
  // The settled winding's pyramids, one for each leaf it bounds: its area times its height
  // above the leaf's origin (the first corner settled on it) over 3, with the outward normal and
  // the corners in the order leafVolumes (cells.h) takes them. Beside them the leaf's corners
  // and its faces' outward area vectors over 3, so that finishVolumes can move the apex to the
  // mean of the corners, where leafVolumes puts it: the same volume where a thin piece dropped
  // by the cut leaves the cell not quite closed (its faces' area vectors do not sum to zero).
  // 64 bytes a leaf while the cut runs.
  void addVolumes(const Portal& portal, std::span<const Vec3> w) {
    const size_t n = w.size();
    if (n < 3) return;
    const Vec3& normal = graph_.plane(portal).normal;
    const double normalLength = length(normal);
    const Vec3 unit = normal * (1.0 / (normalLength > 0.0 ? normalLength : 1.0));
    Vec3 areaVector;
    for (size_t i = 1; i + 1 < n; ++i) areaVector = areaVector + cross(w[i] - w[0], w[i + 1] - w[0]);
    const double area = 0.5 * std::fabs(dot(areaVector, unit));
    for (int side = 0; side < 2; ++side) {
      const uint32_t cell = resolve(portal.cells[side]);
      if (cell == kOutsideCell || (side == 1 && resolve(portal.cells[0]) == cell)) continue;
      const uint32_t leaf = cell - nodeCount_;
      VolumeSums& sums = volumeSums_[leaf];
      const Vec3& corner = side == 0 ? w[0] : w[n - 1];  // the first corner seen from the leaf
      if (sums.corners == 0) sums.origin = corner;
      const Vec3 outward = side == 0 ? unit : unit * -1.0;
      graph_.volumes[leaf] += dot(corner - sums.origin, outward) * area / 3.0;
      sums.closure = sums.closure + outward * (area / 3.0);
      Vec3 corners;
      for (const Vec3& p : w) corners = corners + (p - sums.origin);
      sums.cornerSum[0] += float(corners.x);
      sums.cornerSum[1] += float(corners.y);
      sums.cornerSum[2] += float(corners.z);
      sums.corners += static_cast<uint32_t>(n);
    }
  }
  // Each leaf's pyramids about the mean of its corners: Σ (p − c)·a = Σ (p − o)·a − (c − o)·Σ a.
  void finishVolumes() {
    for (uint32_t leaf = 0; leaf < volumeSums_.size(); ++leaf) {
      const VolumeSums& sums = volumeSums_[leaf];
      if (sums.corners == 0) continue;
      const Vec3 centre = Vec3{sums.cornerSum[0], sums.cornerSum[1], sums.cornerSum[2]} * (1.0 / double(sums.corners));
      graph_.volumes[leaf] -= dot(centre, sums.closure);
    }
    std::vector<VolumeSums>().swap(volumeSums_);
  }
  uint32_t sideIn(uint32_t id, uint32_t cell) { return resolve(portals_[id].cells[1]) == cell ? 1u : 0u; }
  void indexInsert(uint32_t cell, uint32_t id) {
    Vec3 lo, hi;
    windingBounds(windingOf(id), lo, hi);
    const uint32_t entry = static_cast<uint32_t>(entryKey_.size());
    const uint32_t key = 2 * id + sideIn(id, cell);
    entryKey_.push_back(key);
    if (latestEntry_.size() <= key) {
      latestEntry_.resize(size_t(key) + 2, kNoLeaf);
      cutSinceEntry_.resize(latestEntry_.size(), false);
    }
    latestEntry_[key] = entry;
    cutSinceEntry_[key] = false;
    indexOf(cell)->insert(entry, lo, hi, [&](uint32_t item) { return current(item, cell); });
  }
  // An indexed portal that stays: entered again when its winding was cut since its entry (its
  // bounds may have shrunk), so that planes missing it stop finding it. An entry whose bounds
  // did not change is entered again too: the index then holds one more dead entry, and finds
  // the same portals.
  void refresh(uint32_t cell, uint32_t id) {
    const uint32_t key = 2 * id + sideIn(id, cell);
    const uint32_t entry = key < latestEntry_.size() ? latestEntry_[key] : kNoLeaf;
    if (entry == kNoLeaf || cutSinceEntry_[key]) indexInsert(cell, id);
  }
  // The portal's winding was just cut: its entries (of either side) have bounds it may no longer reach.
  void markCut(uint32_t id) {
    for (uint32_t key = 2 * id; key < 2 * id + 2 && key < cutSinceEntry_.size(); ++key) cutSinceEntry_[key] = true;
  }
  // A portal now bordering `cell` (its side already says so).
  void addToCell(uint32_t cell, uint32_t id) {
    cell = resolve(cell);
    if (cell == kOutsideCell) return;
    if (indexOf(cell))
      indexInsert(cell, id);
    else
      cellPortals_[cell].push_back(id);
  }

  // The boundary portals of the node's cell that its plane may meet, each with the side of it
  // the cell is on; an indexed cell's index passes to the heavier child.
  void collectBoundary(uint32_t node, const Plane& plane, bool heavyBack, uint32_t heavy) {
    if (!indexOf(node) && cellPortals_[node].size() > kPortalIndexThreshold) {
      indexNumber_[node] = static_cast<uint32_t>(indexes_.size());
      indexes_.push_back(std::make_unique<PlaneQueryIndex>());
      for (uint32_t id : cellPortals_[node]) indexInsert(node, id);
      cellPortals_[node].release();
    }
    boundary_.clear();
    const bool indexed = indexOf(node) != nullptr;
    if (indexed) {
      // Only the portals reaching the lighter child's side (or within epsilon of the plane)
      // are looked at; the others stay in the index, which the heavier child inherits. The
      // node's plane within the cell is bounded by these alone: a boundary portal wholly on
      // one side of the plane does not meet it.
      const Plane toward = heavyBack ? plane : plane.flipped();
      indexOf(node)->query(
          toward, -epsilon_, [&](uint32_t entry) { return current(entry, node); },
          [&](uint32_t entry) {
            boundary_.push_back({entryKey_[entry] >> 1, 0});
          });
      std::sort(boundary_.begin(), boundary_.end());
      indexNumber_[heavy] = indexNumber_[node];
      indexNumber_[node] = kNoIndex;
      alias_[node] = heavy;
    } else {
      for (uint32_t id : cellPortals_[node]) boundary_.push_back({id, 0});
      cellPortals_[node].release();
    }
    for (auto& [id, mine] : boundary_) mine = resolve(portals_[id].cells[1]) == (indexed ? heavy : node) ? 1 : 0;
  }

  // One node: its plane within its cell becomes a portal between its children, and the cell's
  // boundary portals go to the child (or both children) they border.
  void cutNode(uint32_t node) {
    const Plane& plane = tree_.planes[tree_.nodes[node].plane];
    const uint32_t backCell = childCell(node, 0), frontCell = childCell(node, 1);
    const bool heavyBack = cellWeight(backCell) >= cellWeight(frontCell);
    const uint32_t heavy = heavyBack ? backCell : frontCell;
    const bool indexed = indexOf(node) != nullptr || cellPortals_[node].size() > kPortalIndexThreshold;
    collectBoundary(node, plane, heavyBack, heavy);

    // The node's plane within its cell: a portal between its two children (none when the
    // plane misses the cell: no boundary portal reaches it).
    Winding winding = indexed && boundary_.empty() ? Winding{} : baseWinding(plane, graph_.box);
    for (const auto& [id, mine] : boundary_) {
      if (winding.empty()) break;
      // Keep the cell's side of each boundary (a winding on the plane goes to its front).
      switch (splitter_.split(winding, graph_.plane(portals_[id]), epsilon_, back_, front_)) {
        case Classification::Spanning:
          winding.swap(mine == 1 ? front_ : back_);
          break;
        case Classification::Back:
          if (mine == 1) winding.clear();
          break;
        case Classification::Front:
        case Classification::Coincident:
          if (mine != 1) winding.clear();
          break;
      }
    }
    // A piece of the cell's boundary now bordering `cell`: the heavier child's pieces of an
    // indexed cell stay in (or join) the index it inherited.
    auto place = [&](uint32_t id, uint32_t cell, bool isNew) {
      if (indexed && cell == heavy) {
        if (isNew)
          indexInsert(heavy, id);
        else
          refresh(heavy, id);
        return;
      }
      cellPortals_[cell].push_back(id);
    };
    for (const auto& [id, mine] : boundary_) {
      const Classification side = splitter_.split(windingOf(id), plane, epsilon_, back_, front_);
      // Wholly on one side, or a piece too thin to keep: the portal stays whole on the other.
      const bool whole = side != Classification::Spanning || front_.empty() || back_.empty();
      if (whole) {
        const bool behind = side == Classification::Back || (side == Classification::Spanning && front_.empty());
        const uint32_t cell = behind ? backCell : frontCell;
        portals_[id].cells[mine] = cell;
        place(id, cell, false);
        settle(id);
        continue;
      }
      Portal frontPart{portals_[id].node, portals_[id].plane, portals_[id].cells};
      frontPart.cells[mine] = frontCell;
      workingWinding(id) = back_;
      markCut(id);
      portals_[id].cells[mine] = backCell;
      place(id, backCell, false);
      const uint32_t other = frontPart.cells[1 - mine];
      const uint32_t frontId = static_cast<uint32_t>(portals_.size());
      portals_.push_back(frontPart);
      addWorking(frontId, front_);
      place(frontId, frontCell, true);
      addToCell(other, frontId);
      settle(id);
      settle(frontId);
    }
    if (!winding.empty()) {
      const uint32_t id = static_cast<uint32_t>(portals_.size());
      portals_.push_back(Portal{node, kBoxPlanes + tree_.nodes[node].plane, {backCell, frontCell}});
      addWorking(id, winding);
      place(id, backCell, true);
      place(id, frontCell, true);
      settle(id);
    }
  }

  const Tree& tree_;
  PortalGraph& graph_;
  std::vector<Portal>& portals_;
  const uint32_t nodeCount_, leafCount_, cellCount_;
  const bool keepWindings_, sumVolumes_;
  const double epsilon_;
  std::vector<IdList> cellPortals_;
  std::vector<uint32_t> weight_;  // per node: its subtree's node count
  std::vector<uint32_t> alias_;
  static constexpr uint32_t kNoIndex = 0xFFFFFFFFu;
  std::vector<uint32_t> indexNumber_;                      // per cell: its index in indexes_, or kNoIndex
  std::vector<std::unique_ptr<PlaneQueryIndex>> indexes_;  // the large cells' indexes, as made
  std::vector<uint32_t> entryKey_;                         // per entry: 2 × portal + side
  std::vector<uint32_t> latestEntry_;                      // per 2 × portal + side (kNoLeaf: none)
  std::vector<bool> cutSinceEntry_;  // per 2 × portal + side: its winding was cut since its latest entry
  static constexpr uint32_t kWorking = 0xFFFFFFFFu;  // Portal::pointCount of a portal not settled
  std::vector<Winding> working_;                     // the working windings of the portals not settled
  std::vector<uint32_t> freeSlots_;                  // the slots of working_ no portal holds
  Winding back_, front_;
  WindingSplitter splitter_;
  std::vector<std::pair<uint32_t, int>> boundary_;  // (portal, the side of it the cell is on)
  struct VolumeSums {                               // per leaf (PortalOptions::leafVolumes), see addVolumes
    Vec3 origin;                                    // the first corner settled on the leaf
    Vec3 closure;                                   // Σ outward area vector / 3 of its faces
    // Σ (corner − origin), in floats: it only moves the apex by the mean, and the volume by
    // that times the closure (zero but for rounding, or a dropped sliver's area).
    float cornerSum[3] = {0, 0, 0};
    uint32_t corners = 0;
  };
  std::vector<VolumeSums> volumeSums_;
};

}  // namespace

PortalGraph buildPortals(const Tree& tree, const PortalOptions& options) {
  PortalGraph graph;
  graph.box = treeBox(tree);
  graph.planes = portalPlanes(tree, graph.box);
  graph.hasWindings = options.windings;
  if (tree.nodes.empty()) {
    graph.leafPortalStart.assign(tree.leaves.size() + 1, 0);
    if (options.leafVolumes) graph.volumes.assign(tree.leaves.size(), 0.0);
    return graph;
  }
  PortalCutter cutter(tree, graph, options);
  cutter.cutAll();
  cutter.numberLeaves();
  return graph;
}

namespace {

// Breadth-first from the outside through portals between open cells: for each leaf reached,
// the portal it was first reached through (kNoLeaf where not reached).
std::vector<uint32_t> floodParents(const PortalGraph& graph, const std::vector<uint8_t>& open) {
  std::vector<uint32_t> parent(graph.leafCount(), kNoLeaf);
  std::deque<uint32_t> queue;
  for (uint32_t id = 0; id < graph.portals.size(); ++id) {
    const Portal& portal = graph.portals[id];
    for (int side = 0; side < 2; ++side) {
      const uint32_t leaf = portal.cells[side];
      if (portal.cells[1 - side] == kOutsideCell && leaf != kOutsideCell && open[leaf] && parent[leaf] == kNoLeaf) {
        parent[leaf] = id;
        queue.push_back(leaf);
      }
    }
  }
  while (!queue.empty()) {
    const uint32_t leaf = queue.front();
    queue.pop_front();
    for (uint32_t id : graph.leafPortals(leaf)) {
      const Portal& portal = graph.portals[id];
      const uint32_t next = portal.cells[0] == leaf ? portal.cells[1] : portal.cells[0];
      if (next == kOutsideCell || !open[next] || parent[next] != kNoLeaf) continue;
      parent[next] = id;
      queue.push_back(next);
    }
  }
  return parent;
}

}  // namespace

std::vector<uint8_t> floodOutside(const PortalGraph& graph, const std::vector<uint8_t>& open) {
  const std::vector<uint32_t> parent = floodParents(graph, open);
  std::vector<uint8_t> reached(parent.size(), 0);
  for (size_t leaf = 0; leaf < parent.size(); ++leaf) reached[leaf] = parent[leaf] != kNoLeaf;
  return reached;
}

namespace {

// Where a source stands (docs/cli.md, "Leaks"): the leaves within the tree's tolerance of its
// origin (one, unless it lies on a node's plane), judged against the outside flood.
enum class Standing : uint8_t {
  Beyond,    // beyond the box: in the void
  Void,      // every leaf near it is open and reached by the outside flood
  OnWall,    // near a sealing leaf (solid, sky) and open leaves the outside flood reaches only:
             // on the outer face of a wall, or on the floor of a room that leaks
  InWall,    // every leaf near it seals
  Occupant,  // an open leaf near it is not reached by the outside flood: it occupies those
};

struct Placement {
  Standing standing = Standing::Void;
  uint32_t leaf = kNoLeaf;  // Void, OnWall: the open leaf a path out would start from
};

Placement placeSource(const Tree& tree, const PortalGraph& graph, const std::vector<uint8_t>& open,
                      const std::vector<uint32_t>& parent, const Vec3& origin, std::vector<uint32_t>& near,
                      std::vector<uint32_t>* occupied) {
  leavesNear(tree, graph.box, origin, tree.epsilon, near);
  if (near.size() == 1 && near[0] == kOutsideCell) return {Standing::Beyond, kOutsideCell};
  Placement placement;
  bool sealing = false;
  for (uint32_t leaf : near) {
    if (!open[leaf]) {
      sealing = true;
    } else if (parent[leaf] == kNoLeaf) {
      placement.standing = Standing::Occupant;
      if (occupied) occupied->push_back(leaf);
    } else if (placement.leaf == kNoLeaf) {
      placement.leaf = leaf;
    }
  }
  if (placement.standing == Standing::Occupant || !sealing) return placement;
  placement.standing = placement.leaf == kNoLeaf ? Standing::InWall : Standing::OnWall;
  return placement;
}

// The void beside a source beyond the box: from its origin 16 units on, away from the box.
std::vector<Vec3> lineIntoTheVoid(const Box& box, const Vec3& origin) {
  const Vec3 nearest{std::clamp(origin.x, box.min.x, box.max.x), std::clamp(origin.y, box.min.y, box.max.y),
                     std::clamp(origin.z, box.min.z, box.max.z)};
  const Vec3 away = origin - nearest;
  const double distance = length(away);
  const Vec3 direction = distance > 0.0 ? away * (1.0 / distance) : Vec3{0, 0, 1};
  return {origin, origin + direction * 16.0};
}

// The path from `leaf`, reached by the flood, back out through the flood's parent portals.
void appendPathOut(const PortalGraph& graph, const std::vector<uint32_t>& parent, uint32_t leaf, LeakReport& report) {
  for (uint32_t at = leaf;;) {
    const Portal& portal = graph.portals[parent[at]];
    const Vec3 centre = centroid(graph.winding(portal));
    report.path.push_back(centre);
    ++report.portalsCrossed;
    const uint32_t next = portal.cells[0] == at ? portal.cells[1] : portal.cells[0];
    if (next == kOutsideCell) {
      // A last point beyond the box face, on the outside's side of it.
      const double step = 16.0;
      const Vec3& normal = graph.plane(portal).normal;
      report.path.push_back(portal.cells[0] == kOutsideCell ? centre - normal * step : centre + normal * step);
      return;
    }
    at = next;
  }
}

// The leak from the flood's parent portals (floodParents): the first source in the void, and
// its path back out. A source on a wall (Standing::OnWall) stands on the wall's side, as qbsp
// decides a point on a plane, when some source stands in open space the outside does not
// reach; when none does, nothing would be inside, and the first source on a wall leaks
// through its open side (entities standing on the floor of a room open to the void).
// `occupied` (may be null) gets the leaves the sources occupy; `inWalls` counts the sources on
// or in a wall.
LeakReport leakFromFlood(const Tree& tree, const PortalGraph& graph, const std::vector<uint8_t>& open,
                         const std::vector<uint32_t>& parent, std::span<const LeakSource> sources,
                         std::vector<uint32_t>* occupied = nullptr, uint32_t* inWalls = nullptr) {
  LeakReport report;
  std::vector<uint32_t> near, found;
  std::vector<uint32_t>& occupants = occupied ? *occupied : found;
  uint32_t firstOnWall = kNoLeaf, onWallLeaf = kNoLeaf, walls = 0;
  auto leak = [&](uint32_t s, const Placement& placement) {
    report.leaked = true;
    report.source = s;
    if (placement.standing == Standing::Beyond) {
      report.path = lineIntoTheVoid(graph.box, sources[s].origin);
    } else {
      report.path.push_back(sources[s].origin);
      appendPathOut(graph, parent, placement.leaf, report);
    }
  };
  for (uint32_t s = 0; s < sources.size(); ++s) {
    const Placement placement = placeSource(tree, graph, open, parent, sources[s].origin, near, &occupants);
    if (placement.standing == Standing::Beyond || placement.standing == Standing::Void) {
      leak(s, placement);
      return report;
    }
    if (placement.standing == Standing::OnWall || placement.standing == Standing::InWall) ++walls;
    if (placement.standing == Standing::OnWall && firstOnWall == kNoLeaf) firstOnWall = s, onWallLeaf = placement.leaf;
  }
  if (inWalls) *inWalls = walls;
  if (occupants.empty() && firstOnWall != kNoLeaf) leak(firstOnWall, Placement{Standing::OnWall, onWallLeaf});
  return report;
}

}  // namespace

LeakReport findLeak(const Tree& tree, const PortalGraph& graph, const std::vector<uint8_t>& open,
                    std::span<const LeakSource> sources) {
  return leakFromFlood(tree, graph, open, floodParents(graph, open), sources);
}

SealCheck checkSeal(const Tree& tree, const PortalGraph& graph, std::vector<LeakSource> sources) {
  SealCheck check;
  const std::vector<uint8_t> open = openLeaves(tree);
  const std::vector<uint32_t> parent = floodParents(graph, open);  // one flood for every answer
  const size_t leafCount = open.size();
  check.inside.assign(leafCount, 0);
  check.unreached.assign(leafCount, 0);
  for (size_t leaf = 0; leaf < leafCount; ++leaf) check.outsideLeaves += parent[leaf] != kNoLeaf;
  check.sources = std::move(sources);
  // Entities beyond the bounds are strays when some entity is within them: not checked.
  std::vector<LeakSource> within;
  std::vector<uint32_t> index;
  for (uint32_t s = 0; s < check.sources.size(); ++s) {
    if (graph.box.contains(check.sources[s].origin)) {
      within.push_back(check.sources[s]);
      index.push_back(s);
    }
  }
  std::vector<uint32_t> occupied;
  if (within.empty()) {
    check.leak = leakFromFlood(tree, graph, open, parent, check.sources);
  } else {
    for (uint32_t s = 0; s < check.sources.size(); ++s) {
      if (!graph.box.contains(check.sources[s].origin)) check.strays.push_back(s);
    }
    check.leak = leakFromFlood(tree, graph, open, parent, within, &occupied, &check.sourcesInWalls);
    if (check.leak.leaked) check.leak.source = index[check.leak.source];
  }
  // Checked: some source leaks or stands in open space (a level whose every entity is in a
  // wall has nothing to be checked from).
  check.checked = check.leak.leaked || !occupied.empty();
  if (!check.checked || check.leak.leaked) return check;
  // Inside: what the occupied leaves reach through open portals (never the outside flood's
  // leaves: those would have made it a leak).
  std::deque<uint32_t> queue;
  for (uint32_t leaf : occupied) {
    if (check.inside[leaf]) continue;
    check.inside[leaf] = 1;
    queue.push_back(leaf);
  }
  check.occupiedLeaves = static_cast<uint32_t>(queue.size());
  while (!queue.empty()) {
    const uint32_t leaf = queue.front();
    queue.pop_front();
    for (uint32_t id : graph.leafPortals(leaf)) {
      const Portal& portal = graph.portals[id];
      const uint32_t next = portal.cells[0] == leaf ? portal.cells[1] : portal.cells[0];
      if (next == kOutsideCell || !open[next] || check.inside[next]) continue;
      check.inside[next] = 1;
      queue.push_back(next);
    }
  }
  for (size_t leaf = 0; leaf < leafCount; ++leaf) {
    check.insideLeaves += check.inside[leaf];
    check.unreached[leaf] = open[leaf] && !check.inside[leaf] && parent[leaf] == kNoLeaf;
    check.unreachedLeaves += check.unreached[leaf];
  }
  return check;
}

std::vector<uint8_t> sealedOutside(const Tree& tree, const SealCheck& seal, bool fillUnreached) {
  std::vector<uint8_t> outside;
  if (!seal.checked || seal.leak.leaked || seal.inside.size() != tree.leaves.size() ||
      seal.unreached.size() != tree.leaves.size())
    return outside;
  const std::vector<uint8_t> open = openLeaves(tree);
  outside.resize(open.size());
  for (size_t leaf = 0; leaf < open.size(); ++leaf) {
    outside[leaf] = open[leaf] && !seal.inside[leaf] && (fillUnreached || !seal.unreached[leaf]);
  }
  return outside;
}

std::string formatPointfile(std::span<const Vec3> path, double spacing, size_t maxPoints) {
  std::string text;
  if (path.empty()) return text;
  maxPoints = std::max<size_t>(maxPoints, 2);
  // The path's shape in at most maxPoints corners: straight runs (the portals of a corridor)
  // become one segment; beyond that, the corners that matter least go.
  Vec3 lo = path[0], hi = path[0];
  for (const Vec3& p : path) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const std::vector<Vec3> corners = simplifyPolyline(path, maxPoints, 1e-9 * std::max(length(hi - lo), 1.0));
  // Then points along each segment at most `spacing` apart, the spacing widened so that the
  // whole file keeps within maxPoints.
  const double total = polylineLength(corners);
  const size_t spare = maxPoints - corners.size();
  const double step = spare == 0 ? HUGE_VAL : std::max(spacing, total / double(spare));
  auto line = [&text](const Vec3& p) {
    text += formatNumber(p.x) + " " + formatNumber(p.y) + " " + formatNumber(p.z) + "\n";
  };
  line(corners[0]);
  for (size_t i = 1; i < corners.size(); ++i) {
    const Vec3 from = corners[i - 1], to = corners[i];
    const double distance = length(to - from);
    const double steps = std::max(1.0, std::ceil(distance / step));
    const int count = steps < 1e9 ? int(steps) : 1;
    for (int k = 1; k <= count; ++k) line(k == count ? to : from + (to - from) * (double(k) / count));
  }
  return text;
}

}  // namespace gbsp
