// The PRT1 / PRT2 portal file (lib/gbsp/vis/portal_file.h).
#include "gbsp/vis/portal_file.h"

#include "gbsp/model/diagnostics.h"

namespace gbsp {

namespace {

// The winding rotated to start at the corner whose triangle with its next two corners has the
// largest area (the three points vis takes its plane from).
std::vector<Vec3> wellConditioned(std::span<const Vec3> winding) {
  const size_t n = winding.size();
  size_t best = 0;
  double bestArea = -1.0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = winding[i];
    const Vec3& b = winding[(i + 1) % n];
    const Vec3& c = winding[(i + 2) % n];
    const double area = length(cross(a - b, c - b));
    if (area > bestArea) bestArea = area, best = i;
  }
  std::vector<Vec3> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(winding[(best + i) % n]);
  return out;
}

}  // namespace

std::string formatPortalFile(const VisInput& input) {
  const LeafClusters& clusters = input.clusters;
  const bool prt2 = clusters.anyShared();
  std::vector<uint32_t> number(clusters.leafCluster.size(), kNoLeaf);
  std::vector<std::vector<uint32_t>> leavesOf(clusters.count);
  uint32_t leaves = 0;
  for (uint32_t leaf = 0; leaf < clusters.leafCluster.size(); ++leaf) {
    const uint32_t c = clusters.leafCluster[leaf];
    if (c == kNoCluster) continue;
    number[leaf] = leaves++;
    leavesOf[c].push_back(number[leaf]);
  }
  std::string text = prt2 ? "PRT2\n" : "PRT1\n";
  text += std::to_string(leaves) + "\n";
  if (prt2) text += std::to_string(clusters.count) + "\n";
  text += std::to_string(input.portals.portals.size()) + "\n";
  for (const Portal& portal : input.portals.portals) {
    const std::vector<Vec3> winding = wellConditioned(input.portals.winding(portal));
    const Vec3 visNormal = cross(winding[0] - winding[1], winding[2] - winding[1]);
    // cells[1] lies in front of the portal's plane: first when vis's plane points that way.
    const bool frontFirst = dot(visNormal, input.portals.plane(portal).normal) > 0.0;
    const uint32_t first = portal.cells[frontFirst ? 1 : 0], second = portal.cells[frontFirst ? 0 : 1];
    text += std::to_string(winding.size()) + " " + std::to_string(first) + " " + std::to_string(second);
    for (const Vec3& p : winding) {
      text += " (" + formatNumber(p.x) + " " + formatNumber(p.y) + " " + formatNumber(p.z) + ")";
    }
    text += "\n";
  }
  if (prt2) {
    for (const std::vector<uint32_t>& members : leavesOf) {
      for (uint32_t leaf : members) text += std::to_string(leaf) + " ";
      text += "-1\n";
    }
  }
  return text;
}

}  // namespace gbsp
