// A minimal 3-vector for the generator: the output must not depend on any library's
// expression-template evaluation order, so every operation here is spelled out.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

namespace genmodel {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;

  double operator[](std::size_t i) const { return i == 0 ? x : (i == 1 ? y : z); }
  double& operator[](std::size_t i) { return i == 0 ? x : (i == 1 ? y : z); }
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? (1.0 / n) * a : Vec3{};
}

// Rotation matrix stored by columns: R * v = c0 * v.x + c1 * v.y + c2 * v.z.
struct Rot3 {
  Vec3 c0{1.0, 0.0, 0.0};
  Vec3 c1{0.0, 1.0, 0.0};
  Vec3 c2{0.0, 0.0, 1.0};

  Vec3 operator*(const Vec3& v) const { return v.x * c0 + v.y * c1 + v.z * c2; }
};

// Rodrigues: rotation by `angle` about the unit vector `k`, applied to v.
inline Vec3 rotate_about(const Vec3& v, const Vec3& k, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return c * v + s * cross(k, v) + ((1.0 - c) * dot(k, v)) * k;
}

}  // namespace genmodel
