// Private helpers shared by the route files: core values to JSON.
#pragma once

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "throwmap/kinematics.hpp"
#include "throwmap/model.hpp"

namespace throwmap::server {

inline nlohmann::json pose_json(const Iso3& X) {
  const Eigen::Quaterniond q(X.rotation());
  return {{"xyz", {X.translation().x(), X.translation().y(), X.translation().z()}},
          {"quat_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

inline nlohmann::json vec3_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Infinite limits (continuous joints) as null: JSON has no infinity.
inline nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Playback frames: every link pose as [x, y, z, qw, qx, qy, qz] (world frame), compact
// beside the {xyz, quat_wxyz} objects of /api/robot/fk.
inline nlohmann::json pose_layout_json() { return {"x", "y", "z", "qw", "qx", "qy", "qz"}; }

inline nlohmann::json link_poses_json(const KinematicsData& data) {
  nlohmann::json poses = nlohmann::json::array();
  for (const Iso3& X_WL : data.X_WL) {
    const Eigen::Quaterniond q(X_WL.rotation());
    poses.push_back({X_WL.translation().x(), X_WL.translation().y(), X_WL.translation().z(), q.w(), q.x(), q.y(), q.z()});
  }
  return poses;
}

inline nlohmann::json link_names_json(const Model& model) {
  nlohmann::json names = nlohmann::json::array();
  for (const Link& l : model.links) names.push_back(l.name);
  return names;
}

inline std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace throwmap::server
