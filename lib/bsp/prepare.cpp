// Input preparation for the BSP build: validation, repair, the tolerance, the plane table.
#include "bsp/prepare.h"

#include <cmath>
#include <string>

namespace gbsp {

namespace {

std::string faceLabel(const Brush& brush, size_t faceIndex) {
  return "brush \"" + brush.name + "\" face " + std::to_string(faceIndex + 1);
}

// Projects onto the plane of the largest normal component: a 2D polygon with the same
// orientation (counter-clockwise when seen from the front).
struct Projection {
  int u = 0, v = 1;
  bool flip = false;
  explicit Projection(const Vec3& normal) {
    const double ax = std::abs(normal.x), ay = std::abs(normal.y), az = std::abs(normal.z);
    int drop = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
    u = (drop + 1) % 3;
    v = (drop + 2) % 3;
    flip = normal[drop] < 0.0;
  }
  double cross2(const Vec3& o, const Vec3& a, const Vec3& b) const {
    const double c = (a[u] - o[u]) * (b[v] - o[v]) - (a[v] - o[v]) * (b[u] - o[u]);
    return flip ? -c : c;
  }
};

bool isConvex(const std::vector<Vertex>& vertices, const Plane& plane, double epsilon) {
  const Projection projection(plane.normal);
  const size_t n = vertices.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = vertices[i].position;
    const Vec3& b = vertices[(i + 1) % n].position;
    const Vec3& c = vertices[(i + 2) % n].position;
    // Signed distance of c from the directed edge a→b, in the polygon's plane.
    const double edge = std::hypot(b[projection.u] - a[projection.u], b[projection.v] - a[projection.v]);
    if (edge == 0.0) continue;
    if (projection.cross2(a, b, c) / edge < -epsilon) return false;
  }
  return true;
}

bool pointInTriangle(const Projection& p, const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
  return p.cross2(a, b, x) >= 0.0 && p.cross2(b, c, x) >= 0.0 && p.cross2(c, a, x) >= 0.0;
}

// Ear clipping in the projection plane; returns triangles in the input's winding.
std::vector<std::vector<Vertex>> triangulate(const std::vector<Vertex>& vertices, const Vec3& normal) {
  const Projection projection(normal);
  std::vector<size_t> remaining(vertices.size());
  for (size_t i = 0; i < remaining.size(); ++i) remaining[i] = i;
  std::vector<std::vector<Vertex>> triangles;
  size_t guard = 0;
  while (remaining.size() > 3 && guard < 4 * vertices.size() * vertices.size()) {
    ++guard;
    bool clipped = false;
    for (size_t k = 0; k < remaining.size(); ++k) {
      const size_t ia = remaining[(k + remaining.size() - 1) % remaining.size()];
      const size_t ib = remaining[k];
      const size_t ic = remaining[(k + 1) % remaining.size()];
      const Vec3& a = vertices[ia].position;
      const Vec3& b = vertices[ib].position;
      const Vec3& c = vertices[ic].position;
      if (projection.cross2(a, b, c) <= 0.0) continue;  // reflex or flat corner
      bool containsOther = false;
      for (size_t j : remaining) {
        if (j == ia || j == ib || j == ic) continue;
        if (pointInTriangle(projection, vertices[j].position, a, b, c)) {
          containsOther = true;
          break;
        }
      }
      if (containsOther) continue;
      triangles.push_back({vertices[ia], vertices[ib], vertices[ic]});
      remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
      break;
    }
    if (!clipped) break;  // self-intersecting outline: fall back to a fan below
  }
  if (remaining.size() == 3) {
    triangles.push_back({vertices[remaining[0]], vertices[remaining[1]], vertices[remaining[2]]});
  } else {
    for (size_t k = 1; k + 1 < remaining.size(); ++k) {
      triangles.push_back({vertices[remaining[0]], vertices[remaining[k]], vertices[remaining[k + 1]]});
    }
  }
  return triangles;
}

// Merges vertices closer than epsilon to their predecessor (cyclically).
std::vector<Vertex> weldNearDuplicates(const std::vector<Vertex>& vertices, double epsilon) {
  std::vector<Vertex> out;
  out.reserve(vertices.size());
  for (const Vertex& v : vertices) {
    if (out.empty() || length(out.back().position - v.position) > epsilon) out.push_back(v);
  }
  while (out.size() > 1 && length(out.front().position - out.back().position) <= epsilon) out.pop_back();
  return out;
}

}  // namespace

PreparedInput prepareInput(const Map& map, Diagnostics& diagnostics) {
  PreparedInput input;
  input.materials = map.materials;

  // The tolerance follows the map's extent (docs/epsilon-policy.md); non-finite
  // coordinates are rejected first so that they cannot poison it.
  double maxAbs = 0.0;
  for (const Brush& brush : map.brushes) {
    for (size_t f = 0; f < brush.faces.size(); ++f) {
      for (const Vertex& v : brush.faces[f].vertices) {
        if (!isFinite(v.position)) {
          throwInputError(map.sourceFile, brush.faces[f].line, faceLabel(brush, f),
                          "vertex coordinate is not a finite number (NaN or infinity)");
        }
        maxAbs = std::max({maxAbs, std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)});
      }
    }
  }
  input.tolerance = Tolerance::forExtent(maxAbs);
  const double epsilon = input.tolerance.distance;
  input.planes = PlaneTable(epsilon);

  auto addPolygon = [&](std::vector<Vertex> vertices, const Plane& plane, uint32_t brushIndex, const Face& face) {
    const uint32_t planeId = input.planes.insert(plane, vertices);
    const uint32_t source = static_cast<uint32_t>(input.sources.size());
    input.sources.push_back(SourcePolygon{brushIndex, face.material, planeId, face.attributes});
    input.polygons.push_back(BuildPolygon{std::move(vertices), planeId, source});
  };

  for (uint32_t b = 0; b < map.brushes.size(); ++b) {
    const Brush& brush = map.brushes[b];
    BrushRecord record;
    record.name = brush.name;
    record.firstSourcePolygon = static_cast<uint32_t>(input.sources.size());
    for (size_t f = 0; f < brush.faces.size(); ++f) {
      const Face& face = brush.faces[f];
      ++input.inputFaces;
      std::vector<Vertex> vertices = weldNearDuplicates(face.vertices, epsilon);
      const std::optional<Plane> plane = polygonPlane(vertices);
      if (vertices.size() < 3 || !plane || polygonArea(vertices) <= epsilon * epsilon) {
        ++input.droppedFaces;
        diagnostics.warn(map.sourceFile, face.line, faceLabel(brush, f),
                         vertices.size() < 3 ? "face has " + std::to_string(vertices.size()) +
                                                   " distinct vertices (needs 3); dropped"
                                             : "face has no area (collinear vertices); dropped");
        continue;
      }
      const bool planar = maxPlaneDeviation(vertices, *plane) <= 0.5 * epsilon;
      const bool convex = planar && isConvex(vertices, *plane, epsilon);
      if (planar && convex) {
        addPolygon(std::move(vertices), *plane, b, face);
        continue;
      }
      ++input.repairedFaces;
      uint32_t kept = 0;
      for (std::vector<Vertex>& triangle : triangulate(vertices, plane->normal)) {
        const std::optional<Plane> trianglePlane = polygonPlane(triangle);
        if (!trianglePlane || polygonArea(triangle) <= epsilon * epsilon) continue;
        addPolygon(std::move(triangle), *trianglePlane, b, face);
        ++kept;
      }
      diagnostics.warn(map.sourceFile, face.line, faceLabel(brush, f),
                       std::string(planar ? "face is not convex" : "face is not planar") + "; split into " +
                           std::to_string(kept) + " triangles");
    }
    record.sourcePolygonCount = static_cast<uint32_t>(input.sources.size()) - record.firstSourcePolygon;
    input.brushes.push_back(std::move(record));
  }
  return input;
}

}  // namespace gbsp
