#include "gbsp/formats/quake/brush_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace gbsp::quake {

namespace {

using Triple = std::array<uint32_t, 3>;

Triple sorted(uint32_t a, uint32_t b, uint32_t c) {
  Triple t{a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}

uint64_t key(const Triple& t) {
  return (static_cast<uint64_t>(t[0]) << 42) | (static_cast<uint64_t>(t[1]) << 21) | static_cast<uint64_t>(t[2]);
}

double maxAbs(const Vec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

struct FloatPlane {
  Vec3 normal;  // (c − a) × (b − a) in doubles
  double distance = 0.0;
  Vec3 unitNormal;
  double unitDistance = 0.0;
};

struct Corner {
  Vec3 position;
  bool doubtful = false;  // nearly dependent planes: decide every side exactly
};

// Below this |det| / (|n_a| |n_b| |n_c|) the float corner is not trusted.
constexpr double kConditionLimit = 1e-3;
// A float distance within this many units (relative to the corner's size) is in doubt.
constexpr double kDoubtBand = 1e-7;

class Builder {
 public:
  Builder(std::span<const PlanePoints> planes, ExactPlanes& exact) : input_(planes), exact_(exact) {}

  BrushGeometry run() {
    BrushGeometry result;
    const uint32_t count = static_cast<uint32_t>(input_.size());
    exact_.clear();
    planes_.clear();
    for (const PlanePoints& p : input_) addPlane(p);
    // The clipping box: for axis k, +H then −H.
    for (int k = 0; k < 3; ++k) {
      const Vec3 ek = axis(k), eu = axis((k + 1) % 3), ew = axis((k + 2) % 3);
      const Vec3 high = ek * kClipBoxHalfSize, low = ek * -kClipBoxHalfSize;
      addPlane(PlanePoints{high, high + ew, high + eu});
      addPlane(PlanePoints{low, low + eu, low + ew});
    }

    std::vector<uint32_t> active;
    for (uint32_t i = 0; i < count; ++i) {
      const FloatPlane& f = planes_[i];
      if (exact_.collinear(i) || !(length(f.normal) > 0.0) || !isFinite(f.unitNormal)) {
        result.collinearPlanes.push_back(i);
        continue;
      }
      bool repeat = false;
      for (uint32_t j : active) {
        if (exact_.coincidence(j, i) == 1) {
          result.duplicatePlanes.emplace_back(i, j);
          repeat = true;
          break;
        }
      }
      if (!repeat) active.push_back(i);
    }
    std::vector<uint32_t> clippers = active;
    for (uint32_t b = 0; b < 6; ++b) clippers.push_back(count + b);

    struct RawFace {
      uint32_t plane;
      std::vector<uint32_t> edges;
    };
    std::vector<RawFace> raw;
    bool unbounded = false;
    for (uint32_t i : active) {
      std::vector<uint32_t> edges = initialWinding(i, count);
      for (uint32_t m : clippers) {
        if (m == i) continue;
        if (!clip(i, edges, m)) break;
      }
      if (edges.size() < 3) continue;
      for (uint32_t e : edges) unbounded |= e >= count;
      raw.push_back(RawFace{i, std::move(edges)});
    }
    result.exactDecisions = exactDecisions_;
    if (raw.empty()) {
      result.status = BrushStatus::Empty;
      return result;
    }
    if (unbounded) {
      result.status = BrushStatus::Unbounded;
      return result;
    }

    // Canonical corners: one position per point, whichever three planes name it.
    std::vector<Triple> triples;
    std::unordered_map<uint64_t, uint32_t> index;
    std::vector<std::vector<uint32_t>> faceCorners;
    for (const RawFace& face : raw) {
      std::vector<uint32_t> corners;
      const size_t n = face.edges.size();
      for (size_t k = 0; k < n; ++k) {
        const Triple t = sorted(face.plane, face.edges[(k + n - 1) % n], face.edges[k]);
        auto [it, added] = index.try_emplace(key(t), static_cast<uint32_t>(triples.size()));
        if (added) triples.push_back(t);
        corners.push_back(it->second);
      }
      faceCorners.push_back(std::move(corners));
    }
    std::vector<uint32_t> representative(triples.size());
    std::iota(representative.begin(), representative.end(), 0u);
    std::vector<Vec3> positions;
    for (const Triple& t : triples) positions.push_back(corner(t).position);
    for (uint32_t a = 0; a < triples.size(); ++a) {
      if (representative[a] != a) continue;
      for (uint32_t b = a + 1; b < triples.size(); ++b) {
        if (representative[b] != b) continue;
        const double band = 1e-6 * (1.0 + maxAbs(positions[a]));
        if (maxAbs(positions[a] - positions[b]) > band) continue;
        bool same = true;
        for (uint32_t plane : triples[b]) {
          if (std::find(triples[a].begin(), triples[a].end(), plane) != triples[a].end()) continue;
          ++exactDecisions_;
          if (exact_.side(triples[a][0], triples[a][1], triples[a][2], plane) != 0) {
            same = false;
            break;
          }
        }
        if (same) representative[b] = a;
      }
    }
    result.exactDecisions = exactDecisions_;
    for (size_t f = 0; f < raw.size(); ++f) {
      BrushFace face;
      face.plane = raw[f].plane;
      face.normal = planes_[raw[f].plane].unitNormal;
      for (uint32_t c : faceCorners[f]) {
        const Vec3& p = positions[representative[c]];
        if (face.polygon.empty() || !(face.polygon.back() == p)) face.polygon.push_back(p);
      }
      while (face.polygon.size() > 1 && face.polygon.front() == face.polygon.back()) face.polygon.pop_back();
      if (face.polygon.size() >= 3) result.faces.push_back(std::move(face));
    }
    if (result.faces.size() < 4) result.status = BrushStatus::Empty;
    return result;
  }

 private:
  static Vec3 axis(int k) { return {k == 0 ? 1.0 : 0.0, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0}; }

  void addPlane(const PlanePoints& p) {
    exact_.add(p);
    FloatPlane f;
    f.normal = cross(p.c - p.a, p.b - p.a);
    f.distance = dot(f.normal, p.a);
    const double len = length(f.normal);
    f.unitNormal = f.normal * (1.0 / len);
    f.unitDistance = f.distance / len;
    planes_.push_back(f);
  }

  uint32_t box(uint32_t count, int axisIndex, bool positive) const {
    return count + static_cast<uint32_t>(2 * axisIndex + (positive ? 0 : 1));
  }

  // The square |u|, |w| <= H on plane i (k its dominant axis, u and w the others), as the
  // planes of its edges; corner k is the point of plane i, edge k − 1 and edge k.
  // Counter-clockwise seen from the front of plane i.
  std::vector<uint32_t> initialWinding(uint32_t i, uint32_t count) const {
    const Vec3& n = planes_[i].normal;
    const double a[3] = {std::abs(n.x), std::abs(n.y), std::abs(n.z)};
    const int k = a[0] >= a[1] && a[0] >= a[2] ? 0 : (a[1] >= a[2] ? 1 : 2);
    const int u = (k + 1) % 3, w = (k + 2) % 3;
    const uint32_t up = box(count, u, true), um = box(count, u, false);
    const uint32_t wp = box(count, w, true), wm = box(count, w, false);
    // Corners (+u,+w), (−u,+w), (−u,−w), (+u,−w) run counter-clockwise about +k.
    if (n[k] > 0) return {wp, um, wm, up};
    return {up, wm, um, wp};
  }

  const Corner& corner(const Triple& t) {
    auto [it, added] = corners_.try_emplace(key(t));
    if (!added) return it->second;
    const FloatPlane &a = planes_[t[0]], &b = planes_[t[1]], &c = planes_[t[2]];
    const Vec3 bc = cross(b.normal, c.normal), ca = cross(c.normal, a.normal), ab = cross(a.normal, b.normal);
    const double det = dot(a.normal, bc);
    const double scale = length(a.normal) * length(b.normal) * length(c.normal);
    Corner& result = it->second;
    if (std::abs(det) < kConditionLimit * scale || !std::isfinite(det)) {
      result.doubtful = true;
      result.position = exact_.point(t[0], t[1], t[2]);
    } else {
      result.position = (bc * a.distance + ca * b.distance + ab * c.distance) * (1.0 / det);
      if (!isFinite(result.position)) {
        result.doubtful = true;
        result.position = exact_.point(t[0], t[1], t[2]);
      }
    }
    return result;
  }

  int sideOf(const Triple& t, uint32_t m) {
    if (t[0] == m || t[1] == m || t[2] == m) return 0;
    const Corner& c = corner(t);
    if (!c.doubtful) {
      const FloatPlane& p = planes_[m];
      const double distance = dot(p.unitNormal, c.position) - p.unitDistance;
      if (std::abs(distance) > kDoubtBand * (1.0 + maxAbs(c.position))) return distance > 0 ? 1 : -1;
    }
    ++exactDecisions_;
    return exact_.side(t[0], t[1], t[2], m);
  }

  // Keeps the part of the winding behind plane m. False when nothing is left.
  bool clip(uint32_t i, std::vector<uint32_t>& edges, uint32_t m) {
    const size_t n = edges.size();
    signs_.resize(n);
    bool anyBehind = false, anyFront = false;
    for (size_t k = 0; k < n; ++k) {
      signs_[k] = sideOf(sorted(i, edges[(k + n - 1) % n], edges[k]), m);
      anyBehind |= signs_[k] < 0;
      anyFront |= signs_[k] > 0;
    }
    if (!anyBehind) {
      edges.clear();
      return false;
    }
    if (!anyFront) return true;
    std::vector<uint32_t> out;
    out.reserve(n + 1);
    for (size_t k = 0; k < n; ++k) {
      const int current = signs_[k], next = signs_[(k + 1) % n];
      if (current <= 0) {
        if (next > 0) {
          if (current < 0) out.push_back(edges[k]);
          out.push_back(m);  // the new edge along m starts here (at the crossing or at this corner)
        } else {
          out.push_back(edges[k]);
        }
      } else if (next < 0) {
        out.push_back(edges[k]);  // re-entering: the crossing of edge k with m
      }
    }
    edges = std::move(out);
    return edges.size() >= 3;
  }

  std::span<const PlanePoints> input_;
  ExactPlanes& exact_;
  std::vector<FloatPlane> planes_;
  std::unordered_map<uint64_t, Corner> corners_;
  std::vector<int> signs_;
  uint32_t exactDecisions_ = 0;
};

}  // namespace

BrushGeometry BrushBuilder::build(std::span<const PlanePoints> planes) { return Builder(planes, exact_).run(); }

}  // namespace gbsp::quake
