// Private helpers shared by the route files: core values to JSON.
#pragma once

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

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

inline std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace throwmap::server
