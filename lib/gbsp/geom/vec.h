// Small fixed-size vectors for map geometry. Doubles throughout: positions are stored
// as IEEE binary64 in .gbsp so the exact oracle sees the very numbers the build used.
#pragma once

#include <cmath>

namespace gbsp {

// The largest magnitude of a coordinate (position or texture coordinate) in a level: the
// readers refuse larger ones and the .gbsp decoder too, so that every figure derived from
// them stays finite (volumes are cubes of lengths; glTF stores 32-bit floats, at most 3.4e38).
inline constexpr double kMaxCoordinateMagnitude = 1e30;

struct Vec2 {
  double u = 0.0;
  double v = 0.0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  friend bool operator==(const Vec3&, const Vec3&) = default;
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  Vec3 operator-() const { return {-x, -y, -z}; }
  double operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
};

inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline bool isFinite(const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// Linear interpolation a + (b - a) * t, written so that t = 0 gives a and t = 1 gives b exactly.
inline double lerp(double a, double b, double t) { return t == 1.0 ? b : a + (b - a) * t; }
inline Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  return {lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
}
inline Vec2 lerp(const Vec2& a, const Vec2& b, double t) { return {lerp(a.u, b.u, t), lerp(a.v, b.v, t)}; }

}  // namespace gbsp
