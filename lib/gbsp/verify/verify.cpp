// The exact oracle: structural checks, then one walk of the tree that tests every fragment
// vertex against its node's plane and against the planes of all its ancestors, then the
// per-source-polygon checks (no overlap, winding, area sums). docs/verify.md.
//
// Vertex-plane tests use a float filter: the signed distance s = n·p − d is evaluated in
// doubles exactly as Plane::signedDistance does, together with a bound on its rounding
// error; when the bound decides the comparison with ±epsilon·|n|, that is the exact answer,
// otherwise the test is redone in rational arithmetic (exact.cpp).
#include "gbsp/verify/verify.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "gbsp/bsp/prepare.h"
#include "gbsp/gbspfile/gbsp_format.h"
#include "gbsp/geom/tolerance.h"
#include "gbsp/verify/box_check.h"
#include "gbsp/verify/clip2d.h"
#include "gbsp/verify/exact.h"
#include "gbsp/verify/hidden_check.h"
#include "gbsp/verify/space_check.h"
#include "gbsp/verify/vis_check.h"

namespace gbsp {

namespace {

using verify_clip::intersectionTwiceArea;
using verify_clip::Point2;
using verify_clip::twiceArea2;

// A plane prepared for the filter: lower <= epsilon·|n| <= upper, proven below.
struct FilterPlane {
  Vec3 normal;
  double distance = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  bool usable = false;
};

// The result of one vertex-plane test.
struct VertexTest {
  Side floatSide = Side::On;
  Side exactSide = Side::On;
  int floatSign = 0;
  int exactSign = 0;
  bool exactUsed = false;
};

int signOf(double v) { return (v > 0.0) - (v < 0.0); }

// Error bound of s = fl(fl(fl(fl(nx·px) + fl(ny·py)) + fl(nz·pz)) − d): with unit roundoff
// u = 2^-53, |s − exact| <= γ4·M + 3η with γ4 = 4u/(1 − 4u), M = Σ|ni·pi| + |d| and η = 2^-1075
// the absolute underflow error of one product. The M computed in floating point, Mf, is at
// least M(1 − u)^4 − 3η, so γ4·M <= 4.0001u·Mf + tiny; 2^-49 = 16u covers it with a margin
// that also absorbs the rounding of this bound's own evaluation (a power-of-two scaling and
// one addition), and 2^-1068 covers every underflow term.
inline double errorBound(double mf) { return mf * 0x1p-49 + 0x1p-1068; }

// The exact sign of n·p − d without rationals, by error-free transformations: each product
// is split into fl(a·b) + fma(a, b, −fl(a·b)) exactly (valid when no product is below 2^-969
// in magnitude unless it is zero, and nothing overflows), and the seven doubles are summed
// into a non-overlapping expansion (Shewchuk's grow-expansion, TwoSum exact in binary64
// round-to-nearest without contraction); the sign of a non-overlapping expansion is the sign
// of its largest component. Returns 2 when the range conditions fail (rationals then).
int expansionSign(const Vec3& n, double d, const Vec3& p) {
  double terms[7];
  const double a[3] = {n.x, n.y, n.z}, b[3] = {p.x, p.y, p.z};
  for (int i = 0; i < 3; ++i) {
    const double product = a[i] * b[i];
    const double magnitude = std::abs(product);
    if (!(magnitude <= 0x1p1000) || (magnitude != 0.0 && magnitude < 0x1p-969)) return 2;
    terms[2 * i] = product;
    terms[2 * i + 1] = std::fma(a[i], b[i], -product);
  }
  if (!(std::abs(d) <= 0x1p1000)) return 2;
  terms[6] = -d;
  double expansion[8];
  int size = 0;
  for (double term : terms) {
    double q = term;
    int out = 0;
    for (int i = 0; i < size; ++i) {
      const double sum = q + expansion[i];
      const double bv = sum - q;
      const double error = (q - (sum - bv)) + (expansion[i] - bv);
      q = sum;
      if (error != 0.0) expansion[out++] = error;
    }
    expansion[out++] = q;
    size = out;
  }
  for (int i = size; i-- > 0;) {
    if (expansion[i] != 0.0) return expansion[i] > 0.0 ? 1 : -1;
  }
  return 0;
}

struct ExactCounters {
  uint64_t& expansions;
  uint64_t& rationals;
};

VertexTest testVertex(const FilterPlane& plane, const Vec3& p, double epsilon, bool wantSign, ExactCounters counters) {
  const Vec3& n = plane.normal;
  const double a = n.x * p.x, b = n.y * p.y, c = n.z * p.z;
  const double s = a + b + c - plane.distance;  // the same operations as Plane::signedDistance
  VertexTest t;
  t.floatSide = classifyDistance(s, epsilon);
  t.floatSign = signOf(s);
  const double mf = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(plane.distance);
  bool sideKnown = false, signKnown = false;
  if (std::isfinite(s) && std::isfinite(mf)) {
    const double e = errorBound(mf);
    // Rounding is monotonic, so fl(x) > U implies x > U, and fl(x) < L implies x < L.
    if (s - e > plane.upper)
      t.exactSide = Side::Front, sideKnown = true;
    else if (s + e < -plane.upper)
      t.exactSide = Side::Back, sideKnown = true;
    else if (s + e < plane.lower && s - e > -plane.lower)
      t.exactSide = Side::On, sideKnown = true;
    if (s > e)
      t.exactSign = 1, signKnown = true;
    else if (s < -e)
      t.exactSign = -1, signKnown = true;
  }
  if (!signKnown && (wantSign || !sideKnown)) {
    const int sign = expansionSign(n, plane.distance, p);
    ++counters.expansions;
    if (sign != 2) {
      t.exactSign = sign;
      signKnown = true;
      // Exactly on the plane: On for every epsilon >= 0.
      if (!sideKnown && sign == 0) t.exactSide = Side::On, sideKnown = true;
    }
  }
  if (!sideKnown || (wantSign && !signKnown)) {
    const exact::PointPlane r = exact::classify(n, plane.distance, p, epsilon);
    t.exactSide = r.side;
    t.exactSign = r.sign;
    t.exactUsed = true;
    ++counters.rationals;
  }
  return t;
}

// Projected signed area (twice the area, along the dominant axis of `normal`): a polynomial
// in the coordinates, positive for a counter-clockwise polygon seen from the front. Computed
// relative to the first vertex; `magnitude` receives Σ|terms| for the rounding bound.
struct ProjectedArea {
  int u = 0, v = 1;
  bool flip = false;
  explicit ProjectedArea(const Vec3& normal) {
    const double ax = std::abs(normal.x), ay = std::abs(normal.y), az = std::abs(normal.z);
    const int drop = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
    u = (drop + 1) % 3;
    v = (drop + 2) % 3;
    flip = normal[drop] < 0.0;
  }
  static const Vec3& positionOf(const Vec3& p) { return p; }
  static const Vec3& positionOf(const Vertex& v) { return v.position; }
  // Of the tree's positions or of a polygon's vertices.
  template <class Point>
  double twice(std::span<const Point> vertices, double& magnitude, double& perimeter) const {
    double sum = 0.0;
    magnitude = 0.0;
    perimeter = 0.0;
    const size_t count = vertices.size();
    if (count == 0) return 0.0;
    const Vec3& o = positionOf(vertices[0]);
    for (size_t i = 0; i < count; ++i) {
      const Vec3& a = positionOf(vertices[i]);
      const Vec3& b = positionOf(vertices[(i + 1) % count]);
      const double term = (a[u] - o[u]) * (b[v] - o[v]) - (a[v] - o[v]) * (b[u] - o[u]);
      sum += term;
      magnitude += std::abs((a[u] - o[u]) * (b[v] - o[v])) + std::abs((a[v] - o[v]) * (b[u] - o[u]));
      perimeter += length(b - a);
    }
    return flip ? -sum : sum;
  }
};

class Checker {
 public:
  Checker(const Tree& tree, const VerifyOptions& options, VerifyReport& report)
      : tree_(tree), options_(options), report_(report) {}

  void run() {
    checkEpsilon();
    checkPlanes();
    checkSourcesAndBrushes();
    checkShape();
    checkFragments();
    checkSplittersAndFacing();
    walkVertices();
    checkOverlapWindingArea();
    checkSpace();
    checkVisibility();
    tally();
  }

 private:
  // --- reporting -------------------------------------------------------------------------
  void add(Violation v) {
    ++report_.violationsByKind[static_cast<size_t>(v.kind)];
    ++report_.totalViolations;
    if (v.brush.empty() && v.sourcePolygon < tree_.sourcePolygons.size()) {
      const uint32_t brush = tree_.sourcePolygons[v.sourcePolygon].brush;
      if (brush < tree_.brushes.size()) v.brush = tree_.brushes[brush].name;
    }
    if (report_.violations.size() < options_.maxStoredViolations) report_.violations.push_back(std::move(v));
  }
  void add(ViolationKind kind, std::string detail, uint32_t node = kNoIndex, uint32_t fragment = kNoIndex,
           uint32_t source = kNoIndex) {
    Violation v;
    v.kind = kind;
    v.node = node;
    v.fragment = fragment;
    v.sourcePolygon = source;
    v.detail = std::move(detail);
    add(std::move(v));
  }
  uint32_t sourceOf(uint32_t fragment) const {
    const uint32_t s = tree_.fragments[fragment].sourcePolygon;
    return s < tree_.sourcePolygons.size() ? s : kNoIndex;
  }

  // --- structure -------------------------------------------------------------------------
  void checkEpsilon() {
    ++report_.structure.tested;
    epsilon_ = tree_.epsilon;
    report_.epsilon = epsilon_;
    if (!std::isfinite(epsilon_) || epsilon_ < 0.0) {
      add(ViolationKind::BadEpsilon, "declared epsilon " + formatNumber(epsilon_) + " is not a finite number >= 0");
      epsilon_ = 0.0;  // the strictest reading: geometric checks still run
      return;
    }
    // The file declares its epsilon; the oracle does not take it on trust. No map the
    // compiler accepts gets more than Tolerance::largestFor its largest coordinate (the
    // float32 tolerance), so a larger value would let any vertex sit anywhere.
    double maxAbs = 0.0;
    for (const Vec3& p : tree_.vertices) {
      if (isFinite(p)) {
        maxAbs = std::max({maxAbs, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      }
    }
    for (const Vec3& p : tree_.outlineVertices) {
      if (isFinite(p)) maxAbs = std::max({maxAbs, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    }
    const double largest = Tolerance::largestFor(maxAbs);
    if (epsilon_ > largest) {
      add(ViolationKind::BadEpsilon,
          "declared epsilon " + formatNumber(epsilon_) + " is larger than any map of this extent gets (at most " +
              formatNumber(largest) + " for coordinates up to " + formatNumber(maxAbs) + ")");
      epsilon_ = largest;  // check the geometry with the largest legitimate value
      report_.epsilon = epsilon_;
    }
  }

  void checkPlanes() {
    filterPlanes_.resize(tree_.planes.size());
    // |n|² within 1e-12 of 1 (a normalized double normal is within a few ulps) gives
    // |n| in [1 − 1e-12, 1 + 1e-12]; the factors 1 ∓ 2^-30 (about 9.3e-10) then bound
    // epsilon·|n| with room for the rounding of the two products.
    double lower = epsilon_ * (1.0 - 0x1p-30), upper = epsilon_ * (1.0 + 0x1p-30);
    if (epsilon_ < 1e-290) lower = 0.0, upper = 2.0 * epsilon_;  // subnormal range: loose but valid
    for (uint32_t i = 0; i < tree_.planes.size(); ++i) {
      ++report_.structure.tested;
      const Plane& plane = tree_.planes[i];
      const double nn = dot(plane.normal, plane.normal);
      if (!isFinite(plane.normal) || !std::isfinite(plane.distance) || !(std::abs(nn - 1.0) <= 1e-12)) {
        add(ViolationKind::BadPlane, "plane " + std::to_string(i) + " has a normal of squared length " +
                                         formatNumber(nn) + " or a non-finite value (unit normal expected)");
        continue;
      }
      filterPlanes_[i] = FilterPlane{plane.normal, plane.distance, lower, upper, true};
    }
  }

  bool planeUsable(uint32_t plane) const { return plane < filterPlanes_.size() && filterPlanes_[plane].usable; }

  void checkSourcesAndBrushes() {
    const size_t sourceCount = tree_.sourcePolygons.size();
    for (uint32_t s = 0; s < sourceCount; ++s) {
      ++report_.structure.tested;
      const SourcePolygon& source = tree_.sourcePolygons[s];
      if (source.brush >= tree_.brushes.size()) {
        add(ViolationKind::BrushIndex,
            "names brush " + std::to_string(source.brush) + " of " + std::to_string(tree_.brushes.size()), kNoIndex,
            kNoIndex, s);
      }
      if (source.plane >= tree_.planes.size()) {
        add(ViolationKind::PlaneIndex,
            "names plane " + std::to_string(source.plane) + " of " + std::to_string(tree_.planes.size()), kNoIndex,
            kNoIndex, s);
      }
      if (source.material != kNoMaterial && source.material >= tree_.materials.size()) {
        add(ViolationKind::MaterialIndex,
            "names material " + std::to_string(source.material) + " of " + std::to_string(tree_.materials.size()),
            kNoIndex, kNoIndex, s);
      }
    }
    for (uint32_t b = 0; b < tree_.brushes.size(); ++b) {
      ++report_.structure.tested;
      const BrushRecord& brush = tree_.brushes[b];
      if (uint64_t(brush.firstSourcePolygon) + brush.sourcePolygonCount > sourceCount) {
        add(ViolationKind::BrushIndex,
            "brush " + std::to_string(b) + " \"" + brush.name + "\" has source polygons past the end of the table");
        continue;
      }
      for (uint32_t s = brush.firstSourcePolygon; s < brush.firstSourcePolygon + brush.sourcePolygonCount; ++s) {
        if (tree_.sourcePolygons[s].brush != b) {
          add(ViolationKind::BrushIndex,
              "lies in the range of brush " + std::to_string(b) + " but names brush " +
                  std::to_string(tree_.sourcePolygons[s].brush),
              kNoIndex, kNoIndex, s);
        }
      }
    }
  }

  // The child links, walked as the decoder validates them (walkTreeLinks, lib/gbsp/gbspfile): from
  // the root in pre-order, back first, following each node once; the links followed form a
  // tree that every later check follows. The oracle reports every issue, where the decoder
  // stops at the first, and also a numbering that is not exactly pre-order.
  void checkShape() {
    const size_t n = tree_.nodes.size();
    subtreeSize_.assign(n, 0);
    TreeLinks links;
    walkTreeLinks(tree_.nodes, &links, [&](const LinkIssue& issue) {
      const uint32_t x = issue.node;
      const std::string link = std::string(issue.front ? "front" : "back") + " child " + std::to_string(issue.child);
      switch (issue.kind) {
        case LinkIssueKind::NotPreOrder:
          add(ViolationKind::NotPreOrder,
              "node " + std::to_string(x) + " is at pre-order position " + std::to_string(issue.position), x);
          break;
        case LinkIssueKind::ChildOutOfRange:
          add(ViolationKind::NodeIndex, link + " is out of range (" + std::to_string(n) + " nodes)", x);
          break;
        case LinkIssueKind::ChildReachedTwice:
          add(ViolationKind::NodeReachedTwice, link + " was already reached (a cycle or a shared subtree)", x);
          break;
        case LinkIssueKind::ChildBeforeParent:
          break;  // followed; a child numbered before its parent puts some node off its pre-order position
        case LinkIssueKind::Unreachable:
          ++report_.structure.tested;
          add(ViolationKind::UnreachableNode, "node cannot be reached from the root", x);
          break;
      }
      return true;
    });
    order_ = std::move(links.order);
    back_ = std::move(links.back);
    front_ = std::move(links.front);
    parent_ = std::move(links.parent);
    entry_ = std::move(links.entry);
    report_.structure.tested += order_.size();
    for (uint32_t x : order_) {
      const Node& node = tree_.nodes[x];
      if (node.plane >= tree_.planes.size()) {
        add(ViolationKind::PlaneIndex,
            "node names plane " + std::to_string(node.plane) + " of " + std::to_string(tree_.planes.size()), x);
      }
    }
    for (size_t k = order_.size(); k-- > 0;) {
      const uint32_t x = order_[k];
      subtreeSize_[x] = 1 + (back_[x] != kNoIndex ? subtreeSize_[back_[x]] : 0) +
                        (front_[x] != kNoIndex ? subtreeSize_[front_[x]] : 0);
    }
  }

  bool reachable(uint32_t node) const { return node < entry_.size() && entry_[node] != kNoIndex; }

  void checkFragments() {
    const size_t fragmentCount = tree_.fragments.size();
    owner_.assign(fragmentCount, kNoIndex);
    nodeRangeOk_.assign(tree_.nodes.size(), 0);
    for (uint32_t x = 0; x < tree_.nodes.size(); ++x) {
      const Node& node = tree_.nodes[x];
      const uint64_t end = uint64_t(node.firstFragment) + node.sameCount + node.oppositeCount;
      if (end > fragmentCount) {
        add(ViolationKind::FragmentRange,
            "fragments [" + std::to_string(node.firstFragment) + ", " + std::to_string(end) + ") run past the " +
                std::to_string(fragmentCount) + " fragments",
            x);
        continue;
      }
      nodeRangeOk_[x] = 1;
      for (uint32_t f = node.firstFragment; f < end; ++f) {
        if (owner_[f] != kNoIndex) {
          add(ViolationKind::FragmentOwner,
              "fragment is stored by node " + std::to_string(owner_[f]) + " and by node " + std::to_string(x), x, f,
              sourceOf(f));
          continue;
        }
        owner_[f] = x;
      }
    }
    vertexOk_.assign(tree_.vertices.size(), 1);
    for (uint32_t v = 0; v < tree_.vertices.size(); ++v) {
      if (!isFinite(tree_.vertices[v])) {
        vertexOk_[v] = 0;
        Violation violation;
        violation.kind = ViolationKind::NonFiniteVertex;
        violation.vertex = v;
        violation.detail = "vertex " + std::to_string(v) + " has a NaN or infinite coordinate";
        add(std::move(violation));
      }
    }
    fragmentOk_.assign(fragmentCount, 0);
    for (uint32_t f = 0; f < fragmentCount; ++f) {
      ++report_.structure.tested;
      const Fragment& fragment = tree_.fragments[f];
      const uint32_t source = sourceOf(f);
      if (owner_[f] == kNoIndex) {
        add(ViolationKind::FragmentOwner, "fragment is stored by no node", kNoIndex, f, source);
      } else if (fragment.node != owner_[f]) {
        add(ViolationKind::FragmentOwner,
            "fragment names node " + std::to_string(fragment.node) + " but is stored by node " +
                std::to_string(owner_[f]),
            owner_[f], f, source);
      }
      if (fragment.sourcePolygon >= tree_.sourcePolygons.size()) {
        add(ViolationKind::SourceIndex,
            "fragment names source polygon " + std::to_string(fragment.sourcePolygon) + " of " +
                std::to_string(tree_.sourcePolygons.size()),
            owner_[f], f);
      }
      if (uint64_t(fragment.firstVertex) + fragment.vertexCount > tree_.vertices.size()) {
        add(ViolationKind::VertexRange,
            "vertices [" + std::to_string(fragment.firstVertex) + ", +" + std::to_string(fragment.vertexCount) +
                ") run past the " + std::to_string(tree_.vertices.size()) + " vertices",
            owner_[f], f, source);
        continue;
      }
      if (fragment.vertexCount < 3) {
        add(ViolationKind::DegenerateFragment,
            "fragment has " + std::to_string(fragment.vertexCount) + " vertices (needs 3)", owner_[f], f, source);
      }
      fragmentOk_[f] = 1;  // vertex range usable (non-finite vertices are skipped one by one)
    }
  }

  std::span<const Vec3> verticesOf(uint32_t f) const {
    const Fragment& fragment = tree_.fragments[f];
    return {tree_.vertices.data() + fragment.firstVertex, fragment.vertexCount};
  }
  bool allVerticesFinite(uint32_t f) const {
    const Fragment& fragment = tree_.fragments[f];
    for (uint32_t v = fragment.firstVertex; v < fragment.firstVertex + fragment.vertexCount; ++v) {
      if (!vertexOk_[v]) return false;
    }
    return true;
  }

  // Exact sign of a·b for two plane normals (through the vertex test with d = 0).
  int exactDotSign(const Vec3& a, const Vec3& b) {
    const FilterPlane plane{a, 0.0, 0.0, 0.0, true};
    return testVertex(plane, b, 0.0, true, counters()).exactSign;
  }

  // Autopartition: a node's plane is the supporting plane of one of its fragments' source
  // polygons. Facing: the build stores a coincident polygon in the same-facing part exactly
  // when its own plane's normal has a positive dot product with the node's normal.
  void checkSplittersAndFacing() {
    for (uint32_t x : order_) {
      const Node& node = tree_.nodes[x];
      if (!nodeRangeOk_[x]) continue;
      ++report_.splitter.tested;
      bool found = false;
      for (uint32_t f = node.firstFragment; f < node.firstFragment + node.fragmentCount(); ++f) {
        const uint32_t s = sourceOf(f);
        if (s != kNoIndex && (tree_.sourcePolygons[s].plane >> 1) == (node.plane >> 1)) found = true;
        if (s == kNoIndex || owner_[f] != x || !planeUsable(node.plane) ||
            !planeUsable(tree_.sourcePolygons[s].plane)) {
          continue;
        }
        ++report_.facing.tested;
        const bool inSamePart = f < node.firstFragment + node.sameCount;
        const int sign =
            exactDotSign(tree_.planes[tree_.sourcePolygons[s].plane].normal, tree_.planes[node.plane].normal);
        if (inSamePart != (sign > 0)) {
          add(ViolationKind::Facing,
              std::string("fragment is in the ") + (inSamePart ? "same" : "opposite") +
                  "-facing part but its plane faces " + (sign > 0 ? "the same way" : "the other way"),
              x, f, s);
        }
      }
      if (!found) {
        add(ViolationKind::SplitterMissing,
            "no fragment at the node has the node's plane " + std::to_string(node.plane) + " as its own", x);
      }
    }
  }

  // --- the vertex walk: O(fragment vertices × depth) filtered tests ----------------------
  struct Ancestor {
    uint32_t node;
    Side required;  // Back: the subtree lies behind the plane (no vertex Front); Front: the reverse
  };

  ExactCounters counters() { return ExactCounters{report_.expansionEvaluations, report_.exactEvaluations}; }

  void recordTest(const VertexTest& t) {
    ++report_.classifications;
    if (t.floatSide != t.exactSide) ++report_.classificationDisagreements;
    if (t.floatSign != t.exactSign) ++report_.signDisagreements;
  }

  void vertexViolation(ViolationKind kind, uint32_t node, uint32_t fragment, uint32_t vertex, const VertexTest& t,
                       std::string detail) {
    Violation v;
    v.kind = kind;
    v.node = node;
    v.fragment = fragment;
    v.vertex = vertex;
    v.sourcePolygon = sourceOf(fragment);
    const Plane& plane = tree_.planes[tree_.nodes[node].plane];
    v.value = exact::signedDistance(plane.normal, plane.distance, tree_.vertices[vertex]);
    v.limit = epsilon_;
    v.hasSides = true;
    v.floatSide = t.floatSide;
    v.exactSide = t.exactSide;
    v.detail = std::move(detail);
    add(std::move(v));
  }

  void walkVertices() {
    if (order_.empty()) return;
    struct Visit {
      uint32_t node;
      uint32_t depth;
      Side required;  // relative to the parent's plane
    };
    // The work first (one pass over the nodes): each fragment vertex against every ancestor.
    uint64_t work = 0;
    {
      std::vector<std::pair<uint32_t, uint32_t>> pending{{0u, 0u}};
      while (!pending.empty()) {
        const auto [x, depth] = pending.back();
        pending.pop_back();
        if (nodeRangeOk_[x]) {
          const Node& node = tree_.nodes[x];
          for (uint32_t f = node.firstFragment; f < node.firstFragment + node.fragmentCount(); ++f) {
            if (owner_[f] == x && fragmentOk_[f]) work += uint64_t(tree_.fragments[f].vertexCount) * (depth + 1);
          }
        }
        if (front_[x] != kNoIndex) pending.push_back({front_[x], depth + 1});
        if (back_[x] != kNoIndex) pending.push_back({back_[x], depth + 1});
      }
    }
    if (work > options_.maxSideTests) {
      add(ViolationKind::WorkLimit, "the on-plane and side checks would need " + std::to_string(work) +
                                        " vertex-plane tests, more than the limit of " +
                                        std::to_string(options_.maxSideTests) + "; not run");
      return;
    }
    std::vector<Visit> stack{{0, 0, Side::On}};
    std::vector<Ancestor> path;
    while (!stack.empty()) {
      const Visit visit = stack.back();
      stack.pop_back();
      const uint32_t x = visit.node;
      path.resize(visit.depth > 0 ? visit.depth - 1 : 0);
      if (visit.depth > 0) path.push_back(Ancestor{parent_[x], visit.required});
      checkNodeVertices(x, path);
      if (front_[x] != kNoIndex) stack.push_back(Visit{front_[x], visit.depth + 1, Side::Front});
      if (back_[x] != kNoIndex) stack.push_back(Visit{back_[x], visit.depth + 1, Side::Back});
    }
  }

  void checkNodeVertices(uint32_t x, const std::vector<Ancestor>& path) {
    if (!nodeRangeOk_[x]) return;
    const Node& node = tree_.nodes[x];
    const bool ownUsable = planeUsable(node.plane);
    for (uint32_t f = node.firstFragment; f < node.firstFragment + node.fragmentCount(); ++f) {
      if (owner_[f] != x || !fragmentOk_[f]) continue;
      const Fragment& fragment = tree_.fragments[f];
      for (uint32_t v = fragment.firstVertex; v < fragment.firstVertex + fragment.vertexCount; ++v) {
        if (!vertexOk_[v]) continue;
        const Vec3& p = tree_.vertices[v];
        if (ownUsable) {
          const VertexTest t = testVertex(filterPlanes_[node.plane], p, epsilon_, true, counters());
          ++report_.onPlane.tested;
          recordTest(t);
          if (t.exactSide != Side::On) {
            vertexViolation(
                ViolationKind::OffPlane, x, f, v, t,
                std::string("vertex is ") + sideName(t.exactSide) + " of its node's plane by more than epsilon");
          }
        }
        for (const Ancestor& a : path) {
          const uint32_t planeId = tree_.nodes[a.node].plane;
          if (!planeUsable(planeId)) continue;
          const VertexTest t = testVertex(filterPlanes_[planeId], p, epsilon_, true, counters());
          ++report_.sides.tested;
          recordTest(t);
          const Side forbidden = a.required == Side::Back ? Side::Front : Side::Back;
          if (t.exactSide == forbidden) {
            vertexViolation(ViolationKind::WrongSide, a.node, f, v, t,
                            std::string("vertex of a fragment at node ") + std::to_string(x) + " in the " +
                                (a.required == Side::Back ? "back" : "front") + " subtree is " + sideName(forbidden) +
                                " of the plane by more than epsilon");
          }
        }
      }
    }
  }

  // Whether two fragments at one node are separated, within epsilon, by the line through an
  // edge of one of them (in the node's plane): for convex polygons whose interiors do not
  // meet, such an edge always exists.
  bool separatedInPlane(uint32_t a, uint32_t b) const {
    const Node& node = tree_.nodes[owner_[a]];
    if (!planeUsable(node.plane)) return true;
    const Vec3 n = tree_.planes[node.plane].normal;
    auto separates = [&](std::span<const Vec3> from, std::span<const Vec3> other) {
      for (const Plane& line : verify_clip::outwardEdgeLines(verify_clip::cornersOf(from, epsilon_), n)) {
        if (std::all_of(other.begin(), other.end(), [&](const Vec3& v) { return line.signedDistance(v) >= -epsilon_; }))
          return true;
      }
      return false;
    };
    const std::span<const Vec3> va = verticesOf(a), vb = verticesOf(b);
    if (va.size() < 3 || vb.size() < 3) return true;
    return separates(va, vb) || separates(vb, va);
  }

  // --- per source polygon ----------------------------------------------------------------
  // The original polygons indexed by source, when they match the tree one to one (else empty,
  // and a SourceCount violation says why). Given by the caller, or else the outlines the tree
  // carries (a version 2 file keeps them), built into `fromOutlines`; `originals` receives
  // the list used.
  std::vector<const BuildPolygon*> originalPolygons(std::vector<BuildPolygon>& fromOutlines,
                                                    std::span<const BuildPolygon>& originals) {
    const size_t sourceCount = tree_.sourcePolygons.size();
    originals = options_.originals;
    if (originals.empty() && !tree_.outlines.empty()) {
      if (tree_.outlines.size() != sourceCount) {
        add(ViolationKind::SourceCount, std::to_string(tree_.outlines.size()) + " outlines for " +
                                            std::to_string(sourceCount) + " source polygons");
      } else {
        fromOutlines.resize(sourceCount);
        for (uint32_t s = 0; s < sourceCount; ++s) {
          const Outline& o = tree_.outlines[s];
          fromOutlines[s].source = s;
          if (uint64_t(o.firstVertex) + o.vertexCount > tree_.outlineVertices.size()) {
            add(ViolationKind::SourceCount, "outline of source polygon " + std::to_string(s) + " runs past the table");
            fromOutlines.clear();
            break;
          }
          for (uint32_t k = 0; k < o.vertexCount; ++k) {
            fromOutlines[s].vertices.push_back(Vertex{tree_.outlineVertices[o.firstVertex + k], {}, {}});
          }
        }
        originals = fromOutlines;
      }
    }
    std::vector<const BuildPolygon*> original;
    if (!originals.empty()) {
      original.assign(sourceCount, nullptr);
      bool match = originals.size() == sourceCount;
      for (const BuildPolygon& polygon : originals) {
        if (!match) break;
        if (polygon.source >= sourceCount || original[polygon.source])
          match = false;
        else
          original[polygon.source] = &polygon;
      }
      if (!match) {
        add(ViolationKind::SourceCount, std::to_string(originals.size()) +
                                            " original polygons do not match the tree's " +
                                            std::to_string(sourceCount) + " source polygons one to one");
        original.clear();
      }
    }
    return original;
  }

  void checkOverlapWindingArea() {
    const size_t sourceCount = tree_.sourcePolygons.size();
    // Fragments of each source in tree order (entry time of the storing node).
    struct Item {
      uint32_t source, entry, fragment;
    };
    std::vector<Item> items;
    items.reserve(tree_.fragments.size());
    for (uint32_t f = 0; f < tree_.fragments.size(); ++f) {
      const uint32_t s = sourceOf(f);
      if (s == kNoIndex || owner_[f] == kNoIndex || !reachable(owner_[f])) continue;
      items.push_back(Item{s, entry_[owner_[f]], f});
    }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
      return a.source != b.source ? a.source < b.source
                                  : (a.entry != b.entry ? a.entry < b.entry : a.fragment < b.fragment);
    });

    // Two fragments of one source are separated when their nodes lie in different subtrees
    // of their lowest common ancestor: both then lie within epsilon on opposite sides of its
    // plane (checked by the walk). They are not when one node is the other's ancestor.
    // Subtree intervals are nested, so checking neighbours in tree order finds every case.
    // Fragments of one source at one node (the pieces the fill cuts a fragment into) lie in
    // one plane: each pair must be separated by a line through an edge of one of them.
    auto overlapViolation = [&](uint32_t a, uint32_t b, std::string why) {
      Violation v;
      v.kind = ViolationKind::Overlap;
      v.node = owner_[a];
      v.fragment = a;
      v.otherFragment = b;
      v.sourcePolygon = sourceOf(a);
      v.detail = "fragments " + std::to_string(a) + " (node " + std::to_string(owner_[a]) + ") and " +
                 std::to_string(b) + " (node " + std::to_string(owner_[b]) + ") of one source polygon " + why;
      add(std::move(v));
    };
    for (size_t k = 0; k + 1 < items.size(); ++k) {
      if (items[k].source != items[k + 1].source) continue;
      const uint32_t nodeA = owner_[items[k].fragment];
      if (owner_[items[k + 1].fragment] == nodeA) {
        if (k > 0 && items[k - 1].source == items[k].source && owner_[items[k - 1].fragment] == nodeA) continue;
        size_t end = k + 1;
        while (end < items.size() && items[end].source == items[k].source && owner_[items[end].fragment] == nodeA)
          ++end;
        for (size_t i = k; i < end; ++i) {
          for (size_t j = i + 1; j < end; ++j) {
            ++report_.overlap.tested;
            if (!separatedInPlane(items[i].fragment, items[j].fragment))
              overlapViolation(items[i].fragment, items[j].fragment, "at one node are not separated by any edge line");
          }
        }
        continue;
      }
      ++report_.overlap.tested;
      if (items[k + 1].entry < items[k].entry + subtreeSize_[nodeA]) {
        overlapViolation(items[k].fragment, items[k + 1].fragment, "are not separated by any plane");
      }
    }

    std::vector<BuildPolygon> fromOutlines;
    std::span<const BuildPolygon> originals;
    const std::vector<const BuildPolygon*> original = originalPolygons(fromOutlines, originals);
    report_.coverageChecked = !original.empty() || (sourceCount == 0 && !originals.empty());

    std::vector<uint32_t> stamp(tree_.nodes.size(), kNoIndex);
    size_t k = 0;
    for (uint32_t s = 0; s < sourceCount; ++s) {
      const size_t begin = k;
      while (k < items.size() && items[k].source == s) ++k;
      const bool planeOk = planeUsable(tree_.sourcePolygons[s].plane);
      if (begin == k) ++report_.sourcesWithoutFragments;
      if (!planeOk) continue;
      const ProjectedArea projection(tree_.planes[tree_.sourcePolygons[s].plane].normal);
      double areaSum = 0.0, roundingSum = 0.0;
      uint32_t pathNodes = 0;
      bool complete = true;
      for (size_t i = begin; i < k; ++i) {
        const uint32_t f = items[i].fragment;
        if (!fragmentOk_[f] || !allVerticesFinite(f)) {
          complete = false;
          continue;
        }
        double magnitude = 0.0, perimeter = 0.0;
        const double twice = projection.twice(verticesOf(f), magnitude, perimeter);
        areaSum += twice;
        roundingSum += magnitude;
        // Moving each vertex by at most epsilon (how far the build may place a vertex from
        // where exact arithmetic would) changes twice the area by at most 2·epsilon·perimeter
        // plus second-order terms; a larger negative area is a reversed fragment.
        ++report_.winding.tested;
        const double windingLimit = 4.0 * epsilon_ * perimeter + 0x1p-40 * magnitude;
        if (twice < -windingLimit) {
          Violation v;
          v.kind = ViolationKind::Winding;
          v.node = owner_[f];
          v.fragment = f;
          v.sourcePolygon = s;
          v.value = 0.5 * twice;
          v.limit = 0.5 * windingLimit;
          v.detail = "fragment winds against its source polygon (negative projected area)";
          add(std::move(v));
        }
        for (uint32_t y = owner_[f]; y != kNoIndex && stamp[y] != s; y = parent_[y]) {
          stamp[y] = s;
          ++pathNodes;
        }
      }
      checkGeometricOverlap(s, begin, k, items, projection);
      if (original.empty() || !complete) continue;
      checkArea(s, *original[s], projection, areaSum, roundingSum, std::max<uint32_t>(pathNodes, 1));
    }
  }

  // Geometric overlap (docs/verify.md): the structural check proves that two fragments of
  // one source lie within epsilon on opposite sides of a plane, which bounds their overlap
  // only when that plane is not nearly parallel to the source's. So every two fragments of
  // one source whose projected bounding boxes meet are clipped against each other, and an
  // intersection larger than an epsilon-wide strip along the shorter boundary is an overlap.
  template <typename Items>
  void checkGeometricOverlap(uint32_t s, size_t begin, size_t end, const Items& items,
                             const ProjectedArea& projection) {
    if (end - begin < 2) return;
    struct Piece {
      uint32_t fragment;
      std::vector<Point2> points;
      double lo[2], hi[2];
      double perimeter, magnitude;
    };
    std::vector<Piece> pieces;
    for (size_t i = begin; i < end; ++i) {
      const uint32_t f = items[i].fragment;
      if (!fragmentOk_[f] || !allVerticesFinite(f)) continue;
      Piece piece{f, {}, {HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL}, 0.0, 0.0};
      const std::span<const Vec3> vertices = verticesOf(f);
      for (const Vec3& position : verify_clip::cornersOf(vertices, epsilon_)) {
        const Point2 point{position[projection.u], position[projection.v]};
        piece.points.push_back(point);
        piece.lo[0] = std::min(piece.lo[0], point.u), piece.hi[0] = std::max(piece.hi[0], point.u);
        piece.lo[1] = std::min(piece.lo[1], point.v), piece.hi[1] = std::max(piece.hi[1], point.v);
      }
      projection.twice(vertices, piece.magnitude, piece.perimeter);
      if (twiceArea2(piece.points) < 0.0) std::reverse(piece.points.begin(), piece.points.end());
      pieces.push_back(std::move(piece));
    }
    std::sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) {
      return a.lo[0] != b.lo[0] ? a.lo[0] < b.lo[0] : a.fragment < b.fragment;
    });
    // Fragments that tile a polygon meet few neighbours; a source whose boxes meet far more
    // often than that (fragments stacked on each other, or crafted slivers) stops at its first
    // overlap, and in any case after 64 tests per fragment, so the check stays near-linear.
    uint64_t budget = 64 * uint64_t(pieces.size()) + 4096;
    for (size_t a = 0; a < pieces.size() && budget > 0; ++a) {
      for (size_t b = a + 1; b < pieces.size() && pieces[b].lo[0] <= pieces[a].hi[0]; ++b) {
        if (pieces[b].lo[1] > pieces[a].hi[1] || pieces[a].lo[1] > pieces[b].hi[1]) continue;
        if (budget == 0) {
          ++report_.overlapSourcesCut;
          return;
        }
        --budget;
        ++report_.overlap.tested;
        const double twice = intersectionTwiceArea(pieces[a].points, pieces[b].points);
        const double limit = 4.0 * 2.0 * epsilon_ * std::min(pieces[a].perimeter, pieces[b].perimeter) +
                             0x1p-40 * (pieces[a].magnitude + pieces[b].magnitude);
        if (twice > limit) {
          Violation v;
          v.kind = ViolationKind::Overlap;
          v.node = owner_[pieces[a].fragment];
          v.fragment = pieces[a].fragment;
          v.otherFragment = pieces[b].fragment;
          v.sourcePolygon = s;
          v.value = 0.5 * twice;
          v.limit = 0.5 * limit;
          v.detail = "fragments " + std::to_string(pieces[a].fragment) + " and " + std::to_string(pieces[b].fragment) +
                     " of one source polygon overlap by " + formatNumber(0.5 * twice) + " (projected area)";
          add(std::move(v));
          return;  // one overlap per source is enough to fail it
        }
      }
    }
  }

  // Area tolerance (docs/verify.md): each plane that cut the polygon's pieces can move the
  // pieces' common boundary by at most epsilon (ON vertices go to both parts uncut; cut points
  // are within a few ulps of the plane), so it changes the covered area by at most
  // 2·epsilon·D, D the polygon's bounding-box diagonal. Every such plane belongs to a node on
  // a root path of one of the fragments' nodes: `pathNodes` bounds the number of cuts. The
  // bound is doubled for the rounding of cut points, plus a float rounding term for the sums.
  void checkArea(uint32_t s, const BuildPolygon& original, const ProjectedArea& projection, double areaSum,
                 double roundingSum, uint32_t pathNodes) {
    ++report_.area.tested;
    double magnitude = 0.0, perimeter = 0.0;
    const double originalTwice = projection.twice(std::span<const Vertex>(original.vertices), magnitude, perimeter);
    Vec3 lo = original.vertices.empty() ? Vec3{} : original.vertices[0].position, hi = lo;
    for (const Vertex& v : original.vertices) {
      lo = {std::min(lo.x, v.position.x), std::min(lo.y, v.position.y), std::min(lo.z, v.position.z)};
      hi = {std::max(hi.x, v.position.x), std::max(hi.y, v.position.y), std::max(hi.z, v.position.z)};
    }
    const double diagonal = length(hi - lo);
    const double limitTwice = 2.0 * (2.0 * 2.0 * epsilon_ * diagonal * pathNodes) + 0x1p-40 * (roundingSum + magnitude);
    const double difference = areaSum - originalTwice;
    if (!(std::abs(difference) <= limitTwice)) {
      Violation v;
      v.kind = ViolationKind::AreaMismatch;
      v.sourcePolygon = s;
      v.value = 0.5 * difference;
      v.limit = 0.5 * limitTwice;
      v.detail = "fragments cover " + std::to_string(0.5 * areaSum) + " of projected area " +
                 std::to_string(0.5 * originalTwice) + " (difference beyond the tolerance)";
      add(std::move(v));
    }
  }

  // --- space: the leaf table, leaf contents and traces (space_check.cpp) -------------------
  void checkSpace() {
    if (tree_.leaves.empty()) return;  // a tree built by hand without leaves
    verify_space::Output out;
    verify_space::checkSpace(tree_, epsilon_, options_, out);
    report_.spaceChecked = out.ran;
    report_.leaves.tested = out.leaves.tested;
    report_.leafContents.tested = out.leafContents.tested;
    report_.traces.tested = out.traces.tested;
    report_.leavesUncertified = out.leavesUncertified;
    report_.tracesAmbiguous = out.tracesAmbiguous;
    for (Violation& v : out.violations) add(std::move(v));
    if (!out.ran) return;
    verify_box::Output boxes;
    verify_box::checkBoxTraces(tree_, epsilon_, options_.boxTraceSegments, boxes);
    report_.boxTraces.tested = boxes.traces.tested;
    report_.boxTracesAmbiguous = boxes.ambiguous;
    for (Violation& v : boxes.violations) add(std::move(v));
  }

  // --- visibility: the PVS is conservative (vis_check.cpp) --------------------------------
  void checkVisibility() {
    if (!options_.visibility || !report_.spaceChecked) return;
    verify_vis::Output out;
    verify_vis::checkVisibility(tree_, *options_.visibility, options_.visibilityPairs, options_.visibilitySeed, out);
    report_.visibilityChecked = out.ran;
    report_.visibility.tested = out.pairs.tested;
    report_.visibilityPairsBlocked = out.pairsBlocked;
    // Each stored violation counts once; those past the stored ones are counted by kind.
    for (Violation& v : out.violations) add(std::move(v));
    const uint64_t unstored = out.pairs.violations - out.violations.size();
    report_.violationsByKind[static_cast<size_t>(ViolationKind::PvsMissing)] += unstored;
    report_.totalViolations += unstored;
  }

  void tally() {
    auto sum = [&](std::initializer_list<ViolationKind> kinds) {
      uint64_t total = 0;
      for (ViolationKind kind : kinds) total += report_.violationsByKind[static_cast<size_t>(kind)];
      return total;
    };
    using K = ViolationKind;
    report_.structure.violations =
        sum({K::WorkLimit, K::BadEpsilon, K::BadPlane, K::PlaneIndex, K::NodeIndex, K::NodeReachedTwice,
             K::UnreachableNode, K::NotPreOrder, K::FragmentRange, K::FragmentOwner, K::VertexRange,
             K::DegenerateFragment, K::NonFiniteVertex, K::SourceIndex, K::BrushIndex, K::MaterialIndex});
    report_.splitter.violations = sum({K::SplitterMissing});
    report_.facing.violations = sum({K::Facing});
    report_.onPlane.violations = sum({K::OffPlane});
    report_.sides.violations = sum({K::WrongSide});
    report_.overlap.violations = sum({K::Overlap});
    report_.winding.violations = sum({K::Winding});
    report_.area.violations = sum({K::AreaMismatch, K::SourceCount});
    report_.leaves.violations = sum({K::LeafIndex});
    report_.leafContents.violations = sum({K::LeafContents});
    report_.traces.violations = sum({K::TraceMismatch});
    report_.boxTraces.violations = sum({K::BoxTraceMismatch});
    report_.visibility.violations = sum({K::PvsMissing});
  }

  const Tree& tree_;
  const VerifyOptions& options_;
  VerifyReport& report_;
  double epsilon_ = 0.0;
  std::vector<FilterPlane> filterPlanes_;
  std::vector<uint32_t> back_, front_, parent_, entry_, subtreeSize_, order_;
  std::vector<uint32_t> owner_;
  std::vector<uint8_t> nodeRangeOk_, vertexOk_, fragmentOk_;
};

}  // namespace

VerifyReport verifyTree(const Tree& tree, const VerifyOptions& options) {
  VerifyReport report;
  if (tree.hiddenFragments.empty()) {
    Checker(tree, options, report).run();
    return report;
  }
  // Hidden fragments are checked where they were (tiling, sides, overlap) and for what they
  // face; the fragment numbers of the first checks are those of the tree with them put back.
  Checker(verify_hidden::withHiddenFragments(tree), options, report).run();
  verify_hidden::Output hidden;
  const double epsilon = report.epsilon > 0.0 ? report.epsilon : tree.epsilon;
  verify_hidden::checkHidden(tree, epsilon, hidden);
  // The z-fight check is for a filled tree: one that hides more than its never-drawn
  // brushes' fragments (those the build hides itself).
  if (hidden.hidden.tested > 0) verify_hidden::checkCoplanar(tree, epsilon, hidden);
  report.hidden = hidden.hidden;
  report.coplanar = hidden.coplanar;
  report.hiddenCovered = hidden.covered;
  report.hiddenNeverDrawn = hidden.neverDrawn;
  report.exactEvaluations += hidden.exactEvaluations;
  for (Violation& v : hidden.violations) {
    ++report.violationsByKind[static_cast<size_t>(v.kind)];
    ++report.totalViolations;
    if (v.sourcePolygon < tree.sourcePolygons.size() &&
        tree.sourcePolygons[v.sourcePolygon].brush < tree.brushes.size())
      v.brush = tree.brushes[tree.sourcePolygons[v.sourcePolygon].brush].name;
    if (report.violations.size() < options.maxStoredViolations) report.violations.push_back(std::move(v));
  }
  return report;
}

VerifyReport verifyCompiled(const Map& map, const Tree& tree, VerifyOptions options) {
  // A tree from buildTree carries its prepared outlines: nothing to re-derive.
  if (!tree.outlines.empty() || !options.originals.empty()) return verifyTree(tree, options);
  Diagnostics scratch;  // the compile already reported these warnings
  const PreparedInput input = prepareInput(map, scratch);
  options.originals = input.polygons;
  return verifyTree(tree, options);
}

}  // namespace gbsp
