// Brush closedness with OpenMesh (see brush_topology.h). OpenMesh's add_face prints to its
// error stream when a face would break the mesh; the library prints nothing, so every face
// is checked first against the same conditions add_face enforces, and only faces that pass
// are added.
#include "bsp/brush_topology.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <map>
#include <tuple>

namespace gbsp {

namespace {

using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// The conditions of OpenMesh's add_face, checked without changing the mesh: distinct
// vertices, each still on the boundary (its fan not yet closed), each existing edge still
// free on the new face's side, and, where two consecutive edges exist but are not linked, a
// free gap at their common vertex to move the patch between them into.
bool canAddFace(const Mesh& mesh, const std::vector<Mesh::VertexHandle>& loop) {
  const size_t n = loop.size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if (loop[i] == loop[j]) return false;
    }
  }
  std::vector<Mesh::HalfedgeHandle> inner(n);
  for (size_t i = 0; i < n; ++i) {
    if (!mesh.is_boundary(loop[i])) return false;
    inner[i] = mesh.find_halfedge(loop[i], loop[(i + 1) % n]);
    if (inner[i].is_valid() && !mesh.is_boundary(inner[i])) return false;
  }
  for (size_t i = 0; i < n; ++i) {
    const Mesh::HalfedgeHandle innerPrev = inner[i], innerNext = inner[(i + 1) % n];
    if (!innerPrev.is_valid() || !innerNext.is_valid()) continue;
    if (mesh.next_halfedge_handle(innerPrev) == innerNext) continue;
    Mesh::HalfedgeHandle boundaryPrev = mesh.opposite_halfedge_handle(innerNext);
    size_t guard = 0;
    do {
      boundaryPrev = mesh.opposite_halfedge_handle(mesh.next_halfedge_handle(boundaryPrev));
      if (++guard > mesh.n_halfedges()) return false;
    } while (!mesh.is_boundary(boundaryPrev));
    if (boundaryPrev == innerPrev) return false;
  }
  return true;
}

}  // namespace

BrushTopology checkBrushTopology(std::span<const std::vector<Vec3>> faces) {
  BrushTopology report;
  Mesh mesh;
  std::map<std::tuple<double, double, double>, Mesh::VertexHandle> byPosition;  // ordered: deterministic
  std::vector<Vec3> positions;  // by vertex index: OpenMesh's own points are single precision
  std::vector<Mesh::FaceHandle> added(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    std::vector<Mesh::VertexHandle> loop;
    loop.reserve(faces[f].size());
    for (const Vec3& p : faces[f]) {
      auto [it, isNew] = byPosition.try_emplace(std::make_tuple(p.x, p.y, p.z));
      if (isNew) {
        it->second = mesh.add_vertex(Mesh::Point(0, 0, 0));
        positions.push_back(p);
      }
      loop.push_back(it->second);
    }
    if (loop.size() < 3 || !canAddFace(mesh, loop)) {
      if (report.rejectedFaces++ == 0) report.firstRejectedFace = static_cast<uint32_t>(f);
      continue;
    }
    added[f] = mesh.add_face(loop);
  }
  for (size_t f = 0; f < faces.size(); ++f) {
    if (!added[f].is_valid()) continue;
    for (Mesh::ConstFaceHalfedgeIter h = mesh.cfh_iter(added[f]); h.is_valid(); ++h) {
      if (!mesh.is_boundary(mesh.opposite_halfedge_handle(*h))) continue;
      if (report.openEdges++ == 0) {
        report.openEdgeFace = static_cast<uint32_t>(f);
        report.openEdgeFrom = positions[static_cast<size_t>(mesh.from_vertex_handle(*h).idx())];
        report.openEdgeTo = positions[static_cast<size_t>(mesh.to_vertex_handle(*h).idx())];
      }
    }
  }
  return report;
}

}  // namespace gbsp
