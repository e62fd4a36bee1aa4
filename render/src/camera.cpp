#include "throwmap/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "throwmap/error.hpp"

namespace throwmap::render {

Projection projection_from_string(const std::string& s) {
  if (s == "perspective") return Projection::kPerspective;
  if (s == "ortho" || s == "orthographic") return Projection::kOrthographic;
  throw InputError("projection", "'" + s + "' is not perspective or ortho");
}

CameraPreset camera_preset_from_string(const std::string& s) {
  if (s == "front") return CameraPreset::kFront;
  if (s == "side") return CameraPreset::kSide;
  if (s == "top") return CameraPreset::kTop;
  if (s == "oblique") return CameraPreset::kOblique;
  throw InputError("camera", "'" + s + "' is not front, side, top or oblique");
}

const char* to_string(CameraPreset preset) {
  switch (preset) {
    case CameraPreset::kFront: return "front";
    case CameraPreset::kSide: return "side";
    case CameraPreset::kTop: return "top";
    case CameraPreset::kOblique: return "oblique";
  }
  return "?";
}

void validate_camera(const Camera& c) {
  if (!c.eye.allFinite()) throw InputError("eye", "must be finite");
  if (!c.look_at.allFinite()) throw InputError("look_at", "must be finite");
  if (!c.up.allFinite() || c.up.norm() < 1e-9) throw InputError("up", "must be a finite non-zero vector");
  const Vec3 view = c.look_at - c.eye;
  if (view.norm() < 1e-9) throw InputError("look_at", "must differ from eye");
  if (view.normalized().cross(c.up.normalized()).norm() < 1e-6) throw InputError("up", "must not be parallel to the view");
  if (!(c.fov_deg > 1.0 && c.fov_deg < 170.0)) throw InputError("fov_deg", "must lie in (1, 170) degrees");
  if (!(c.ortho_height > 0.0) || !std::isfinite(c.ortho_height)) throw InputError("ortho_height", "must be positive");
  if (!(c.near_m > 0.0 && c.far_m > c.near_m) || !std::isfinite(c.far_m)) throw InputError("near", "needs 0 < near < far");
}

Eigen::Matrix4d view_matrix(const Camera& c) {
  const Vec3 f = (c.look_at - c.eye).normalized();
  const Vec3 s = f.cross(c.up).normalized();
  const Vec3 u = s.cross(f);
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V(0, 3) = -s.dot(c.eye);
  V(1, 3) = -u.dot(c.eye);
  V(2, 3) = f.dot(c.eye);
  return V;
}

Eigen::Matrix4d projection_matrix(const Camera& c, double aspect) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  const double n = c.near_m, f = c.far_m;
  if (c.projection == Projection::kPerspective) {
    const double t = 1.0 / std::tan(0.5 * c.fov_deg * std::numbers::pi / 180.0);
    P(0, 0) = t / aspect;
    P(1, 1) = t;
    P(2, 2) = (f + n) / (n - f);
    P(2, 3) = 2 * f * n / (n - f);
    P(3, 2) = -1;
  } else {
    const double h = 0.5 * c.ortho_height, w = h * aspect;
    P(0, 0) = 1 / w;
    P(1, 1) = 1 / h;
    P(2, 2) = -2 / (f - n);
    P(2, 3) = -(f + n) / (f - n);
    P(3, 3) = 1;
  }
  return P;
}

bool project_to_pixel(const Camera& camera, int width, int height, const Vec3& p_W, Eigen::Vector2d& pixel) {
  const double aspect = static_cast<double>(width) / height;
  const Eigen::Vector4d clip = projection_matrix(camera, aspect) * view_matrix(camera) * p_W.homogeneous();
  if (clip.w() <= 0) return false;
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  pixel = {(x + 1) * 0.5 * width, (1 - y) * 0.5 * height};
  return true;
}

Camera preset_camera(CameraPreset preset, const Bounds& bounds, double aspect, Projection projection,
                     const Bounds& depth_bounds, double fov_deg) {
  Camera c;
  c.projection = projection;
  c.fov_deg = fov_deg;
  Vec3 dir = Vec3::UnitX(), up = Vec3::UnitZ();
  switch (preset) {
    case CameraPreset::kFront: dir = Vec3::UnitX(); break;
    case CameraPreset::kSide: dir = -Vec3::UnitY(); break;
    case CameraPreset::kTop:
      dir = Vec3::UnitZ();
      up = Vec3::UnitX();
      break;
    case CameraPreset::kOblique: dir = Vec3(1.0, -0.9, 0.55).normalized(); break;
  }
  const Vec3 center = bounds.empty() ? Vec3::Zero() : bounds.center();
  const double r = std::max(bounds.empty() ? 1.0 : bounds.radius(), 0.05);
  // Fit the bounding sphere into the smaller of the two view angles.
  const double half_v = 0.5 * c.fov_deg * std::numbers::pi / 180.0;
  const double half = std::min(half_v, std::atan(std::tan(half_v) * aspect));
  const double dist = 1.08 * r / std::sin(half);
  c.eye = center + dir * dist;
  c.look_at = center;
  c.up = up;
  c.ortho_height = 2.1 * r * std::max(1.0, 1.0 / aspect);
  // Tight near/far from what must be visible, for depth precision.
  Bounds all = bounds;
  all.extend(depth_bounds);
  const double reach = all.empty() ? r : (all.center() - c.eye).norm() + all.radius();
  c.near_m = std::max(1e-3, std::min(dist - 1.5 * r, 0.1 * dist));
  c.far_m = std::max(reach * 1.05, dist + 2 * r);
  if (projection == Projection::kOrthographic) c.near_m = std::max(1e-3, c.near_m);
  return c;
}

}  // namespace throwmap::render
