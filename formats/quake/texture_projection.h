// Texel coordinates of a point on a .map face from the face's texinfo (model/map.h
// TextureInfo), as Quake's qbsp computes them: s = p·S + sOffset, t = p·T + tOffset.
//  - Standard (Quake 1/2) faces: S and T are the axes of the axis-aligned texture plane
//    closest to the face (the first of floor, ceiling, west, east, south, north whose axis
//    has the largest positive dot product with the normal), rotated by `rotation` degrees
//    about that plane's normal and divided by the scales (0 means 1).
//  - Valve 220 faces: S = uAxis / uScale, T = vAxis / vScale; the rotation is informative
//    only (the axes are already rotated).
#pragma once

#include "gbsp/geom/vec.h"
#include "gbsp/model/map.h"

namespace gbsp::quake {

struct TextureAxes {
  Vec3 s, t;
  double sOffset = 0.0, tOffset = 0.0;
};

// `normal`: the face's unit outward normal.
TextureAxes textureAxes(const TextureInfo& texinfo, const Vec3& normal);
Vec2 texelCoordinates(const TextureAxes& axes, const Vec3& position);

}  // namespace gbsp::quake
