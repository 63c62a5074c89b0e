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
  if (cut.size() < 3) return;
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
  if (cap.size() >= 3) {
    back.faces.push_back(cap);
    front.faces.push_back(std::move(cap));
  }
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
