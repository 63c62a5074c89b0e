// Convex cells (lib/gbsp/geom/convex_cell.h).
#include "gbsp/geom/convex_cell.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "gbsp/geom/polygon.h"

namespace gbsp {

ConvexCell boxCell(const Vec3& lo, const Vec3& hi) {
  ConvexCell cell;
  cell.faces = {{{lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, lo.y, lo.z}},
                {{lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}},
                {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z}},
                {{lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z}},
                {{lo.x, lo.y, lo.z}, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {lo.x, hi.y, lo.z}},
                {{hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}}};
  return cell;
}

namespace {

// The cap of a cut: the points on the plane in angular order about their mean, points within
// epsilon of the one before dropped; empty when fewer than three are left.
std::vector<Vec3> capFace(const std::vector<Vec3>& cut, const Plane& plane, double epsilon) {
  if (cut.size() < 3) return {};
  Vec3 center;
  for (const Vec3& p : cut) center = center + p;
  center = center * (1.0 / double(cut.size()));
  const Vec3& n = plane.normal;
  const Vec3 helper = std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : (std::abs(n.y) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  Vec3 u = cross(n, helper);
  u = u * (1.0 / length(u));
  const Vec3 v = cross(n, u);
  std::vector<std::pair<double, Vec3>> ordered;
  ordered.reserve(cut.size());
  for (const Vec3& p : cut) ordered.push_back({std::atan2(dot(p - center, v), dot(p - center, u)), p});
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return std::tie(a.second.x, a.second.y, a.second.z) < std::tie(b.second.x, b.second.y, b.second.z);
  });
  std::vector<Vec3> cap;
  for (const auto& [angle, p] : ordered) {
    if (!cap.empty() && length(p - cap.back()) <= epsilon) continue;
    cap.push_back(p);
  }
  while (cap.size() > 1 && length(cap.front() - cap.back()) <= epsilon) cap.pop_back();
  if (cap.size() < 3) cap.clear();
  return cap;
}

}  // namespace

void splitCell(const ConvexCell& cell, const Plane& plane, double epsilon, ConvexCell& back, ConvexCell& front) {
  back.faces.clear();
  front.faces.clear();
  bool anyBack = false, anyFront = false;
  for (const std::vector<Vec3>& face : cell.faces) {
    for (const Vec3& p : face) {
      const double d = plane.signedDistance(p);
      anyBack |= d < -epsilon;
      anyFront |= d > epsilon;
    }
  }
  if (!anyFront) {
    back = cell;
    return;
  }
  if (!anyBack) {
    front = cell;
    return;
  }
  std::vector<Vec3> cut;  // the points on the plane: the cap's corners
  std::vector<Vec3> backPart, frontPart;
  for (const std::vector<Vec3>& face : cell.faces) {
    switch (splitConvexPoints(face, plane, epsilon, backPart, frontPart, &cut)) {
      case Classification::Coincident:  // on the plane: the cap replaces it
        break;
      case Classification::Back:
        back.faces.push_back(std::move(backPart));
        break;
      case Classification::Front:
        front.faces.push_back(std::move(frontPart));
        break;
      case Classification::Spanning:
        if (!backPart.empty()) back.faces.push_back(std::move(backPart));
        if (!frontPart.empty()) front.faces.push_back(std::move(frontPart));
        break;
    }
  }
  std::vector<Vec3> cap = capFace(cut, plane, epsilon);
  if (!cap.empty()) {
    back.faces.push_back(cap);
    front.faces.push_back(std::move(cap));
  }
}

// A cell of more faces than this keeps them in an index (CellCutter).
constexpr size_t kCutterIndexThreshold = 48;

CellCutter::CellCutter(ConvexCell cell) {
  for (std::vector<Vec3>& face : cell.faces) add(std::move(face));
  if (live_ > kCutterIndexThreshold) indexAll();
}

void CellCutter::indexAll() {
  indexed_ = true;
  for (uint32_t slot = 0; slot < faces_.size(); ++slot) {
    if (faces_[slot].empty()) continue;
    enter(slot);
    track(slot, true);
  }
}

// The per-axis bounds of the live faces, kept only for an indexed cell (a small one is scanned).
void CellCutter::track(uint32_t slot, bool added) {
  const Vec3 lo = slotMin_[slot], hi = slotMax_[slot];
  for (int axis = 0; axis < 3; ++axis) {
    const double a = axis == 0 ? lo.x : axis == 1 ? lo.y : lo.z;
    const double b = axis == 0 ? hi.x : axis == 1 ? hi.y : hi.z;
    if (added) {
      lo_[axis].insert(a);
      hi_[axis].insert(b);
    } else {
      lo_[axis].erase(lo_[axis].find(a));
      hi_[axis].erase(hi_[axis].find(b));
    }
  }
}

void CellCutter::enter(uint32_t slot) {
  const uint32_t entry = static_cast<uint32_t>(entrySlot_.size());
  entrySlot_.push_back(slot);
  slotEntry_[slot] = entry;
  index_.insert(entry, slotMin_[slot], slotMax_[slot], [this](uint32_t e) { return current(e); });
}

void CellCutter::add(std::vector<Vec3> face) {
  const uint32_t slot = static_cast<uint32_t>(faces_.size());
  faces_.push_back({});
  slotEntry_.push_back(0xFFFFFFFFu);
  slotMin_.emplace_back();
  slotMax_.emplace_back();
  replace(slot, std::move(face));
}

void CellCutter::replace(uint32_t slot, std::vector<Vec3> face) {
  if (!faces_[slot].empty()) remove(slot);
  Vec3 lo = face[0], hi = face[0];
  for (const Vec3& p : face) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  faces_[slot] = std::move(face);
  slotMin_[slot] = lo;
  slotMax_[slot] = hi;
  ++live_;
  if (indexed_) {
    enter(slot);
    track(slot, true);
  }
}

void CellCutter::remove(uint32_t slot) {
  if (indexed_) track(slot, false);
  std::vector<Vec3>().swap(faces_[slot]);
  slotEntry_[slot] = 0xFFFFFFFFu;  // its entries no longer count
  --live_;
}

bool CellCutter::bounds(Vec3& lo, Vec3& hi) const {
  if (live_ == 0) return false;
  if (indexed_) {
    lo = {*lo_[0].begin(), *lo_[1].begin(), *lo_[2].begin()};
    hi = {*hi_[0].rbegin(), *hi_[1].rbegin(), *hi_[2].rbegin()};
    return true;
  }
  bool first = true;
  for (uint32_t slot = 0; slot < faces_.size(); ++slot) {
    if (faces_[slot].empty()) continue;
    const Vec3 &a = slotMin_[slot], &b = slotMax_[slot];
    if (first) {
      lo = a, hi = b, first = false;
      continue;
    }
    lo = {std::min(lo.x, a.x), std::min(lo.y, a.y), std::min(lo.z, a.z)};
    hi = {std::max(hi.x, b.x), std::max(hi.y, b.y), std::max(hi.z, b.z)};
  }
  return true;
}

ConvexCell CellCutter::cell() const {
  ConvexCell out;
  out.faces.reserve(live_);
  for (const std::vector<Vec3>& face : faces_) {
    if (!face.empty()) out.faces.push_back(face);
  }
  return out;
}

ConvexCell CellCutter::cut(const Plane& plane, double epsilon, bool keepFront, bool& keptEmpty) {
  keptEmpty = false;
  // The faces that may reach the other side (or lie within epsilon of the plane); the others
  // lie wholly beyond epsilon on the kept side and stay as they are.
  std::vector<uint32_t> reached;
  if (indexed_) {
    index_.query(
        keepFront ? plane.flipped() : plane, -epsilon, [this](uint32_t e) { return current(e); },
        [&](uint32_t e) { reached.push_back(entrySlot_[e]); });
    std::sort(reached.begin(), reached.end());
  } else {
    for (uint32_t slot = 0; slot < faces_.size(); ++slot) {
      if (!faces_[slot].empty()) reached.push_back(slot);
    }
  }
  bool anyKept = reached.size() < live_, anyOther = false;
  for (uint32_t slot : reached) {
    work_ += faces_[slot].size();
    for (const Vec3& p : faces_[slot]) {
      const double d = plane.signedDistance(p);
      (keepFront ? anyKept : anyOther) |= d > epsilon;
      (keepFront ? anyOther : anyKept) |= d < -epsilon;
    }
  }
  ConvexCell other;
  if (!anyOther) return other;  // nothing on the other side
  if (!anyKept) {
    keptEmpty = true;
    return cell();
  }
  std::vector<Vec3> cut;
  std::vector<Vec3> backPart, frontPart;
  for (uint32_t slot : reached) {
    const Classification c = splitConvexPoints(faces_[slot], plane, epsilon, backPart, frontPart, &cut);
    std::vector<Vec3>& keptPart = keepFront ? frontPart : backPart;
    std::vector<Vec3>& otherPart = keepFront ? backPart : frontPart;
    const Classification keptSide = keepFront ? Classification::Front : Classification::Back;
    if (c == Classification::Coincident) {
      remove(slot);  // on the plane: the cap replaces it
    } else if (c == keptSide) {
      // stays as it is
    } else if (c != Classification::Spanning) {
      other.faces.push_back(std::move(otherPart));
      remove(slot);
    } else {
      if (!otherPart.empty()) other.faces.push_back(std::move(otherPart));
      if (keptPart.empty())
        remove(slot);
      else
        replace(slot, std::move(keptPart));
    }
  }
  std::vector<Vec3> cap = capFace(cut, plane, epsilon);
  if (!cap.empty()) {
    other.faces.push_back(cap);
    add(std::move(cap));
  }
  if (!indexed_ && live_ > kCutterIndexThreshold) indexAll();
  return other;
}

Vec3 meanPoint(const ConvexCell& cell) {
  Vec3 sum;
  size_t count = 0;
  for (const std::vector<Vec3>& face : cell.faces) {
    for (const Vec3& p : face) sum = sum + p;
    count += face.size();
  }
  return count ? sum * (1.0 / double(count)) : sum;
}

}  // namespace gbsp
