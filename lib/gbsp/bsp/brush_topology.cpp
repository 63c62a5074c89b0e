// Brush closedness with OpenMesh (see brush_topology.h). OpenMesh's add_face prints to its
// error stream when a face would break the mesh; the library prints nothing, so every face
// is checked first against the same conditions add_face enforces, and only faces that pass
// are added.
#include "gbsp/bsp/brush_topology.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "gbsp/geom/mesh_face_check.h"

#include <map>
#include <span>
#include <tuple>

namespace gbsp {

namespace {

using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;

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
