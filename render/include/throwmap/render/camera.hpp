// The camera of a scene: perspective or orthographic, presets that frame a bounding box,
// and the projection of world points to pixels (for tests and overlays).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "throwmap/model.hpp"

namespace throwmap::render {

enum class Projection { kPerspective, kOrthographic };
Projection projection_from_string(const std::string& s);  // perspective | ortho; InputError "projection"

// Axis-aligned box in the world frame; empty until extended.
struct Bounds {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return !(min.array() <= max.array()).all(); }
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Bounds& b) {
    if (!b.empty()) extend(b.min), extend(b.max);
  }
  Vec3 center() const { return 0.5 * (min + max); }
  double radius() const { return 0.5 * (max - min).norm(); }
};

struct Camera {
  Vec3 eye = Vec3(3, -3, 1);
  Vec3 look_at = Vec3::Zero();
  Vec3 up = Vec3::UnitZ();
  Projection projection = Projection::kPerspective;
  double fov_deg = 40.0;      // vertical field of view (perspective)
  double ortho_height = 2.0;  // world height of the view [m] (orthographic)
  double near_m = 0.01, far_m = 100.0;
};

// InputError naming the field: eye == look_at, up parallel to the view, fov outside
// (1, 170) degrees, non-positive ortho height, near/far not 0 < near < far.
void validate_camera(const Camera& camera);

// Presets, W = the robot's root frame (+x forward, +z up): front looks back at the robot
// from +x, side from -y (the x-z plane, +x to the right), top down from +z (+x up the
// image), oblique from front-right-above.
enum class CameraPreset { kFront, kSide, kTop, kOblique };
CameraPreset camera_preset_from_string(const std::string& s);  // InputError "camera"
const char* to_string(CameraPreset preset);

// A camera of the preset's direction that frames `bounds` for the aspect ratio
// width / height, with near/far covering `depth_bounds` (the ground as well).
Camera preset_camera(CameraPreset preset, const Bounds& bounds, double aspect, Projection projection,
                     const Bounds& depth_bounds, double fov_deg = 40.0);

Eigen::Matrix4d view_matrix(const Camera& camera);  // world -> camera (OpenGL convention)
Eigen::Matrix4d projection_matrix(const Camera& camera, double aspect);

// Pixel position (x right, y down, pixel centres at +0.5) of p_W; false when behind the camera.
bool project_to_pixel(const Camera& camera, int width, int height, const Vec3& p_W, Eigen::Vector2d& pixel);

}  // namespace throwmap::render
