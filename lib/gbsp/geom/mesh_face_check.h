// The conditions under which OpenMesh's add_face succeeds, checked without changing the
// mesh. add_face reports a failure on OpenMesh's error stream, and the library prints
// nothing, so callers test each face first and add only those that pass.
#pragma once

#include <span>
#include <vector>

namespace gbsp {

// Distinct vertices, each still on the boundary (its fan not yet closed), each existing edge
// still free on the new face's side, and, where two consecutive edges exist but are not
// linked, a free gap at their common vertex to move the patch between them into.
template <class Mesh>
bool canAddFace(const Mesh& mesh, std::span<const typename Mesh::VertexHandle> loop) {
  const size_t n = loop.size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      if (loop[i] == loop[j]) return false;
    }
  }
  std::vector<typename Mesh::HalfedgeHandle> inner(n);
  for (size_t i = 0; i < n; ++i) {
    if (!mesh.is_boundary(loop[i])) return false;
    inner[i] = mesh.find_halfedge(loop[i], loop[(i + 1) % n]);
    if (inner[i].is_valid() && !mesh.is_boundary(inner[i])) return false;
  }
  for (size_t i = 0; i < n; ++i) {
    const typename Mesh::HalfedgeHandle innerPrev = inner[i], innerNext = inner[(i + 1) % n];
    if (!innerPrev.is_valid() || !innerNext.is_valid()) continue;
    if (mesh.next_halfedge_handle(innerPrev) == innerNext) continue;
    typename Mesh::HalfedgeHandle boundaryPrev = mesh.opposite_halfedge_handle(innerNext);
    size_t guard = 0;
    do {
      boundaryPrev = mesh.opposite_halfedge_handle(mesh.next_halfedge_handle(boundaryPrev));
      if (++guard > mesh.n_halfedges()) return false;
    } while (!mesh.is_boundary(boundaryPrev));
    if (boundaryPrev == innerPrev) return false;
  }
  return true;
}

}  // namespace gbsp
