// Whether a brush's faces close up into a solid: a half-edge mesh (OpenMesh) of the brush,
// with vertices identified by exact position. A brush is closed when every edge of every
// face is shared with exactly one other face, run the other way (so the faces are
// consistently wound). Faces that cannot join the surface without making it non-manifold
// (an edge used by a third face, or twice the same way, or a vertex whose fan is already
// closed) are counted and left out; their edges then show as open too.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/geom/vec.h"

namespace gbsp {

inline constexpr uint32_t kNoFace = 0xFFFFFFFFu;

struct BrushTopology {
  uint32_t openEdges = 0;      // edges with a face on one side only
  uint32_t rejectedFaces = 0;  // faces left out (non-manifold or inconsistent winding)
  // The first open edge in face order: the face it belongs to and its ends, in that face's
  // winding; openEdgeFace is kNoFace when there is none.
  uint32_t openEdgeFace = kNoFace;
  Vec3 openEdgeFrom, openEdgeTo;
  uint32_t firstRejectedFace = kNoFace;
  bool closed() const { return openEdges == 0 && rejectedFaces == 0; }
};

// `faces` are the brush's face outlines (positions in winding order, at least 3 each).
BrushTopology checkBrushTopology(std::span<const std::vector<Vec3>> faces);

}  // namespace gbsp
