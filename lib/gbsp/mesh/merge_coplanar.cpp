// Coplanar triangle merging with an OpenMesh half-edge mesh (see merge_coplanar.h).
#include "gbsp/mesh/merge_coplanar.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "gbsp/geom/mesh_face_check.h"
#include "gbsp/geom/polygon.h"
#include "gbsp/geom/tolerance.h"

namespace gbsp {

namespace {

using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// What a mesh face stands for: the input faces it was merged from share these.
struct FaceInfo {
  uint32_t firstIndex = 0;  // index of its first input face in the brush
  uint32_t material = kNoMaterial;
  uint32_t attributes = 0;
  uint32_t line = 0;
  std::array<Vertex, 3> reference;  // an input triangle of the face: its attribute mapping
};

using VertexKey = std::array<double, 8>;

VertexKey keyOf(const Vertex& v) {
  return {v.position.x, v.position.y, v.position.z, v.normal.x, v.normal.y, v.normal.z, v.uv.u, v.uv.v};
}

bool isFiniteVertex(const Vertex& v) {
  return isFinite(v.position) && isFinite(v.normal) && std::isfinite(v.uv.u) && std::isfinite(v.uv.v);
}

// The vertices of a face in winding order.
std::vector<Mesh::VertexHandle> faceLoop(const Mesh& mesh, Mesh::FaceHandle face) {
  std::vector<Mesh::VertexHandle> loop;
  const Mesh::HalfedgeHandle start = mesh.halfedge_handle(face);
  Mesh::HalfedgeHandle h = start;
  do {
    loop.push_back(mesh.from_vertex_handle(h));
    h = mesh.next_halfedge_handle(h);
  } while (h != start && loop.size() <= mesh.n_halfedges());
  return loop;
}

// Signed distance of r from the line p→q inside the plane with unit normal n (positive on
// the left, i.e. inside a counter-clockwise polygon).
double turnDistance(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& n) {
  const Vec3 edge = q - p;
  const double edgeLength = length(edge);
  if (edgeLength == 0.0) return 0.0;
  return dot(cross(edge, r - p), n) / edgeLength;
}

bool isConvexPolygon(const std::vector<Vertex>& polygon, const Vec3& normal, double epsilon) {
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    if (turnDistance(polygon[i].position, polygon[(i + 1) % n].position, polygon[(i + 2) % n].position, normal) <
        -epsilon) {
      return false;
    }
  }
  return true;
}

// Whether the attributes of `v` are what the affine map of the plane defined by the
// reference triangle predicts at v's position.
// Whether v's attributes are the linear interpolation of the reference triangle's at v's
// position. Positions may be off by up to `epsilon` from where they were when the attributes
// were computed (float32 rounding of an exported level): the tolerance includes what that
// displacement changes in an attribute, its gradient over the reference times epsilon.
bool attributesFollowReference(const std::array<Vertex, 3>& reference, const Vertex& v, double epsilon) {
  const Vec3 e1 = reference[1].position - reference[0].position;
  const Vec3 e2 = reference[2].position - reference[0].position;
  const Vec3 n = cross(e1, e2);
  const double nn = dot(n, n);
  if (!(nn > 0.0)) return false;
  const Vec3 w = v.position - reference[0].position;
  const double l1 = dot(cross(w, e2), n) / nn;
  const double l2 = dot(cross(e1, w), n) / nn;
  // |gradient| <= (largest attribute difference) / (smallest height), and the smallest height
  // is twice the area over the longest edge.
  const double longestEdge = std::max({length(e1), length(e2), length(reference[2].position - reference[1].position)});
  const double perUnit = 2.0 * epsilon * longestEdge / std::sqrt(nn);
  auto close = [&](double a0, double a1, double a2, double actual) {
    const double predicted = a0 + l1 * (a1 - a0) + l2 * (a2 - a0);
    const double spread = std::max({std::abs(a1 - a0), std::abs(a2 - a0), std::abs(a2 - a1)});
    return std::abs(predicted - actual) <=
           1e-6 * (1.0 + std::max(std::abs(predicted), std::abs(actual))) + perUnit * spread;
  };
  const Vertex& r0 = reference[0];
  const Vertex& r1 = reference[1];
  const Vertex& r2 = reference[2];
  return close(r0.uv.u, r1.uv.u, r2.uv.u, v.uv.u) && close(r0.uv.v, r1.uv.v, r2.uv.v, v.uv.v) &&
         close(r0.normal.x, r1.normal.x, r2.normal.x, v.normal.x) &&
         close(r0.normal.y, r1.normal.y, r2.normal.y, v.normal.y) &&
         close(r0.normal.z, r1.normal.z, r2.normal.z, v.normal.z);
}

class BrushMerger {
 public:
  explicit BrushMerger(double epsilon) : epsilon_(epsilon) {
    mesh_.request_vertex_status();
    mesh_.request_edge_status();
    mesh_.request_face_status();
  }

  std::vector<Face> run(const std::vector<Face>& faces, MergeReport* report) {
    std::vector<std::pair<uint32_t, Face>> passThrough;  // (input index, face)
    for (uint32_t index = 0; index < faces.size(); ++index) {
      const Face& face = faces[index];
      if (face.vertices.size() != 3) {
        passThrough.emplace_back(index, face);
        if (report) ++report->otherFaces;
        continue;
      }
      if (report) ++report->inputTriangles;
      if (!addTriangle(face, index)) passThrough.emplace_back(index, face);
    }
    mergeUntilStable();

    std::vector<std::pair<uint32_t, Face>> output = std::move(passThrough);
    for (Mesh::FaceHandle fh : mesh_.faces()) {
      if (mesh_.status(fh).deleted()) continue;
      const FaceInfo& info = info_[fh.idx()];
      Face face;
      face.material = info.material;
      face.attributes = info.attributes;
      face.line = info.line;
      std::vector<Mesh::VertexHandle> loop = faceLoop(mesh_, fh);
      // Start at the vertex met first in the input, so the output does not depend on which
      // half-edge OpenMesh keeps for the face.
      std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
      for (Mesh::VertexHandle vh : loop) face.vertices.push_back(vertices_[vh.idx()]);
      output.emplace_back(info.firstIndex, std::move(face));
    }
    std::stable_sort(output.begin(), output.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Face> result;
    result.reserve(output.size());
    for (auto& [index, face] : output) {
      if (report && face.vertices.size() >= 3 && faces[index].vertices.size() == 3) ++report->mergedPolygons;
      result.push_back(std::move(face));
    }
    return result;
  }

 private:
  Mesh::VertexHandle vertexFor(const Vertex& v) {
    auto [it, inserted] = vertexIndex_.try_emplace(keyOf(v));
    if (inserted) {
      it->second = mesh_.add_vertex(Mesh::Point(0.0f, 0.0f, 0.0f));
      vertices_.push_back(v);
    }
    return it->second;
  }

  bool addTriangle(const Face& face, uint32_t index) {
    for (const Vertex& v : face.vertices) {
      if (!isFiniteVertex(v)) return false;
    }
    if (!polygonPlane(face.vertices)) return false;  // no area: the build drops it with a warning
    std::array<Mesh::VertexHandle, 3> handles;
    for (int i = 0; i < 3; ++i) {
      // Look up without inserting first: a triangle that cannot join the mesh must not leave
      // isolated vertices behind.
      auto it = vertexIndex_.find(keyOf(face.vertices[i]));
      handles[i] = it == vertexIndex_.end() ? Mesh::VertexHandle() : it->second;
    }
    std::array<Mesh::VertexHandle, 3> probe = handles;
    for (int i = 0; i < 3; ++i) {
      if (probe[i].is_valid()) continue;
      // A new vertex is isolated, hence boundary; stand-ins keep the check meaningful.
      probe[i] = Mesh::VertexHandle(static_cast<int>(mesh_.n_vertices()) + i);
    }
    if (!canAddFaceWithNew(probe)) return false;
    for (int i = 0; i < 3; ++i) handles[i] = vertexFor(face.vertices[i]);
    const Mesh::FaceHandle fh = mesh_.add_face(handles[0], handles[1], handles[2]);
    if (!fh.is_valid()) return false;
    if (info_.size() <= static_cast<size_t>(fh.idx())) info_.resize(fh.idx() + 1);
    info_[fh.idx()] = FaceInfo{
        index, face.material, face.attributes, face.line, {face.vertices[0], face.vertices[1], face.vertices[2]}};
    return true;
  }

  // canAddFace for handles of which some may not exist yet (index >= n_vertices): those
  // are isolated, so only the existing ones are checked against the mesh.
  bool canAddFaceWithNew(const std::array<Mesh::VertexHandle, 3>& handles) const {
    const int existing = static_cast<int>(mesh_.n_vertices());
    if (handles[0] == handles[1] || handles[1] == handles[2] || handles[0] == handles[2]) return false;
    if (handles[0].idx() < existing && handles[1].idx() < existing && handles[2].idx() < existing) {
      return canAddFace(mesh_, handles);
    }
    for (const Mesh::VertexHandle& vh : handles) {
      if (vh.idx() < existing && !mesh_.is_boundary(vh)) return false;
    }
    // With at least one new vertex, at most one edge of the triangle exists already; it
    // must still have a free side.
    for (int i = 0; i < 3; ++i) {
      const Mesh::VertexHandle a = handles[i], b = handles[(i + 1) % 3];
      if (a.idx() >= existing || b.idx() >= existing) continue;
      const Mesh::HalfedgeHandle h = mesh_.find_halfedge(a, b);
      if (h.is_valid() && !mesh_.is_boundary(h)) return false;
    }
    return true;
  }

  void mergeUntilStable() {
    bool changed = true;
    while (changed) {
      changed = false;
      for (Mesh::EdgeHandle eh : mesh_.edges()) {
        if (mesh_.status(eh).deleted() || mesh_.is_boundary(eh)) continue;
        if (tryRemoveEdge(eh)) changed = true;
      }
    }
  }

  // Merges the two faces of `eh` when the result is one planar convex polygon with a
  // consistent attribute mapping (see merge_coplanar.h).
  bool tryRemoveEdge(Mesh::EdgeHandle eh) {
    const Mesh::HalfedgeHandle h0 = mesh_.halfedge_handle(eh, 0);
    const Mesh::HalfedgeHandle h1 = mesh_.halfedge_handle(eh, 1);
    const Mesh::FaceHandle f0 = mesh_.face_handle(h0);
    const Mesh::FaceHandle f1 = mesh_.face_handle(h1);
    if (f0 == f1) return false;
    const FaceInfo& info0 = info_[f0.idx()];
    const FaceInfo& info1 = info_[f1.idx()];
    if (info0.material != info1.material || info0.attributes != info1.attributes) return false;
    if (!mesh_.is_simple_link(eh)) return false;

    // The merged loop: f0 from the end of h0 round to its start, then f1 likewise.
    std::vector<Vertex> merged;
    std::vector<Mesh::VertexHandle> mergedHandles;
    std::vector<Vertex> face0, face1;
    std::vector<Vertex> added;  // f1's vertices that are not on the shared edge
    for (Mesh::HalfedgeHandle h = mesh_.next_halfedge_handle(h0); h != h0; h = mesh_.next_halfedge_handle(h)) {
      mergedHandles.push_back(mesh_.from_vertex_handle(h));
    }
    for (Mesh::HalfedgeHandle h = mesh_.next_halfedge_handle(h1); h != h1; h = mesh_.next_halfedge_handle(h)) {
      const Mesh::VertexHandle vh = mesh_.from_vertex_handle(h);
      mergedHandles.push_back(vh);
      if (vh != mesh_.from_vertex_handle(h1) && vh != mesh_.to_vertex_handle(h1)) added.push_back(vertices_[vh.idx()]);
    }
    std::vector<Mesh::VertexHandle> sorted = mergedHandles;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;  // touches itself
    for (Mesh::VertexHandle vh : mergedHandles) merged.push_back(vertices_[vh.idx()]);
    for (Mesh::VertexHandle vh : faceLoop(mesh_, f0)) face0.push_back(vertices_[vh.idx()]);
    for (Mesh::VertexHandle vh : faceLoop(mesh_, f1)) face1.push_back(vertices_[vh.idx()]);

    const std::optional<Plane> plane = polygonPlane(merged);
    const std::optional<Plane> plane0 = polygonPlane(face0);
    const std::optional<Plane> plane1 = polygonPlane(face1);
    if (!plane || !plane0 || !plane1) return false;
    if (dot(plane0->normal, plane1->normal) <= 0.0) return false;  // folded over the edge
    if (maxPlaneDeviation(merged, *plane) > 0.5 * epsilon_) return false;
    if (!isConvexPolygon(merged, plane->normal, epsilon_)) return false;
    // The union's area must be the sum: no overlap hidden by a fold.
    const double area = polygonArea(merged), sum = polygonArea(face0) + polygonArea(face1);
    if (std::abs(area - sum) > 1e-9 * std::max(1.0, sum)) return false;
    for (const Vertex& v : added) {
      if (!attributesFollowReference(info0.reference, v, epsilon_)) return false;
    }

    FaceInfo kept = info0.firstIndex <= info1.firstIndex ? info0 : info1;
    const Mesh::FaceHandle remaining = mesh_.remove_edge(eh);
    if (!remaining.is_valid()) return false;
    info_[remaining.idx()] = kept;
    return true;
  }

  double epsilon_;
  Mesh mesh_;
  std::map<VertexKey, Mesh::VertexHandle> vertexIndex_;
  std::vector<Vertex> vertices_;  // by vertex handle index
  std::vector<FaceInfo> info_;    // by face handle index
};

}  // namespace

std::vector<Face> mergeCoplanarFaces(const std::vector<Face>& faces, double epsilon, MergeReport* report) {
  return BrushMerger(epsilon).run(faces, report);
}

Map mergeCoplanarTriangles(Map map, MergeReport* report, uint32_t threads) {
  // The same tolerance the build's input preparation derives (docs/epsilon-policy.md).
  const double epsilon = mapTolerance(map).distance;
  // Each brush is merged on its own, in parallel; a brush without triangles keeps its faces
  // as they are (the merge would give them back unchanged, in their order).
  const unsigned wanted = threads ? threads : unsigned(tbb::info::default_concurrency());
  const unsigned allowed =
      static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  tbb::task_arena arena(static_cast<int>(std::clamp(wanted, 1u, std::max(1u, allowed))));
  std::vector<MergeReport> reports(map.brushes.size());
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, map.brushes.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t b = r.begin(); b != r.end(); ++b) {
        std::vector<Face>& faces = map.brushes[b].faces;
        if (std::none_of(faces.begin(), faces.end(), [](const Face& f) { return f.vertices.size() == 3; })) {
          reports[b].otherFaces = static_cast<uint32_t>(faces.size());
          continue;
        }
        faces = mergeCoplanarFaces(faces, epsilon, &reports[b]);
      }
    });
  });
  if (report) {
    for (const MergeReport& r : reports) {
      report->inputTriangles += r.inputTriangles;
      report->mergedPolygons += r.mergedPolygons;
      report->otherFaces += r.otherFaces;
    }
  }
  return map;
}

}  // namespace gbsp
