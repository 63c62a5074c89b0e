#include "gbsp/formats/quake/texture_projection.h"

#include <cmath>
#include <numbers>

namespace gbsp::quake {

namespace {

// qbsp's baseaxis table: the plane's normal, then its S and T axes.
constexpr double kBaseAxes[18][3] = {
    {0, 0, 1},  {1, 0, 0}, {0, -1, 0},  // floor
    {0, 0, -1}, {1, 0, 0}, {0, -1, 0},  // ceiling
    {1, 0, 0},  {0, 1, 0}, {0, 0, -1},  // west wall
    {-1, 0, 0}, {0, 1, 0}, {0, 0, -1},  // east wall
    {0, 1, 0},  {1, 0, 0}, {0, 0, -1},  // south wall
    {0, -1, 0}, {1, 0, 0}, {0, 0, -1},  // north wall
};

double scaleOrOne(double scale) { return scale == 0.0 ? 1.0 : scale; }

}  // namespace

TextureAxes textureAxes(const TextureInfo& texinfo, const Vec3& normal) {
  TextureAxes out;
  out.sOffset = texinfo.uOffset;
  out.tOffset = texinfo.vOffset;
  if (texinfo.valve) {
    out.s = texinfo.uAxis * (1.0 / scaleOrOne(texinfo.uScale));
    out.t = texinfo.vAxis * (1.0 / scaleOrOne(texinfo.vScale));
    return out;
  }
  int best = 0;
  double bestDot = 0.0;
  for (int i = 0; i < 6; ++i) {
    const double d = normal.x * kBaseAxes[3 * i][0] + normal.y * kBaseAxes[3 * i][1] + normal.z * kBaseAxes[3 * i][2];
    if (d > bestDot) {
      bestDot = d;
      best = i;
    }
  }
  double vecs[2][3];
  for (int v = 0; v < 2; ++v) {
    for (int j = 0; j < 3; ++j) vecs[v][j] = kBaseAxes[3 * best + 1 + v][j];
  }
  double sine = 0.0, cosine = 1.0;
  const double rotation = texinfo.rotation;
  if (rotation == 0.0) {
  } else if (rotation == 90.0) {
    sine = 1.0, cosine = 0.0;
  } else if (rotation == 180.0) {
    sine = 0.0, cosine = -1.0;
  } else if (rotation == 270.0) {
    sine = -1.0, cosine = 0.0;
  } else {
    const double radians = rotation / 180.0 * std::numbers::pi;
    sine = std::sin(radians);
    cosine = std::cos(radians);
  }
  const int sAxis = vecs[0][0] != 0.0 ? 0 : (vecs[0][1] != 0.0 ? 1 : 2);
  const int tAxis = vecs[1][0] != 0.0 ? 0 : (vecs[1][1] != 0.0 ? 1 : 2);
  for (int v = 0; v < 2; ++v) {
    const double ns = cosine * vecs[v][sAxis] - sine * vecs[v][tAxis];
    const double nt = sine * vecs[v][sAxis] + cosine * vecs[v][tAxis];
    vecs[v][sAxis] = ns;
    vecs[v][tAxis] = nt;
  }
  const double sScale = 1.0 / scaleOrOne(texinfo.uScale), tScale = 1.0 / scaleOrOne(texinfo.vScale);
  out.s = Vec3{vecs[0][0], vecs[0][1], vecs[0][2]} * sScale;
  out.t = Vec3{vecs[1][0], vecs[1][1], vecs[1][2]} * tScale;
  return out;
}

Vec2 texelCoordinates(const TextureAxes& axes, const Vec3& position) {
  return {dot(position, axes.s) + axes.sOffset, dot(position, axes.t) + axes.tOffset};
}

}  // namespace gbsp::quake
