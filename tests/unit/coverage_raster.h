// A watertight coverage rasterizer: which pixels of a view no drawn fragment covers.
//
// It renders the way graphics hardware does, so that a crack it finds is one a renderer would
// show. A fragment facing away from the eye is culled (the side it faces is its node's plane's
// front for the node's same-facing fragments, its back for the others; a tree without nodes
// draws every fragment). Fragments are clipped in camera space by the near plane and by a
// guard band twice the view's width (a cut point of an edge is computed from its endpoints in
// one fixed order, so two fragments sharing the edge get the same point), projected, their
// corners rounded to a fixed-point grid of 1/256 pixel, and drawn as fans of triangles.
// Coverage is decided by edge functions in exact integer arithmetic with the top-left fill
// rule: a pixel centre on an edge belongs to the triangle for which the edge is a top or a left
// edge, so two fragments sharing an edge (the same two corners) never both cover a pixel centre
// on it and never both leave it. A fragment whose edge runs past a corner of its neighbour (a
// T-junction) does not share that edge, and the two edges round to slightly different lines:
// pixel centres between them are covered by neither, and what lies behind shows through (in a
// sealed level, nothing: the void). No depth test: a pixel is covered when any fragment facing
// the eye covers it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gbsp/bsp/tree.h"
#include "gbsp/geom/vec.h"

namespace gbsp::testing {

struct CoverageView {
  Vec3 eye;
  Vec3 forward;  // unit
  Vec3 right;    // unit, perpendicular to forward
  Vec3 up;       // unit, perpendicular to both
  int width = 120;
  int height = 90;
  double tanHalfWidth = 1.0;  // 90° across the width; pixels are square
  // A view from `eye` along one of the six axis directions (0: +x, 1: −x, 2: +y, 3: −y, 4: +z,
  // 5: −z), up being +z (or +y looking up or down), the whole set of six turned by `yaw`
  // about z and then `pitch` about the turned x axis (radians; 0, 0: the axes themselves).
  static CoverageView cube(const Vec3& eye, int direction, int width, int height, double yaw = 0.0, double pitch = 0.0);
  // The world direction through the centre of pixel (x, y) (not unit).
  Vec3 pixelRay(int x, int y) const;
};

// One byte per pixel, row by row: 1 where some fragment of `fragments` (indices into
// tree.fragments) covers the pixel's centre.
std::vector<uint8_t> renderCoverage(const Tree& tree, std::span<const uint32_t> fragments, const CoverageView& view);

// Every drawn fragment of the tree, in table order.
std::vector<uint32_t> allFragments(const Tree& tree);

}  // namespace gbsp::testing
