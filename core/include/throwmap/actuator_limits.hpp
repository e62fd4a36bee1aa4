// Actuator limits per movable joint (q order): velocity, acceleration, torque and the
// gear reduction. The URDF's <limit velocity effort> give velocity and torque; the
// sidecar actuators.json next to the URDF adds accelerations (a URDF has none) and may
// override the other two. 0 means "unknown" everywhere (not checked, not usable by the TMP).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

struct ActuatorLimits {
  VecX max_velocity;      // [rad/s or m/s]
  VecX max_acceleration;  // [rad/s^2 or m/s^2]
  VecX max_torque;        // [N m or N]
  VecX reduction;         // gear ratio, 0 unknown
  // Per q index: where the values came from ("actuators.json", "urdf", "urdf+actuators.json").
  std::vector<std::string> source;
  std::string sidecar_path;             // empty when none was read
  std::vector<std::string> unmatched;   // sidecar joint names the model does not have (ignored)

  int size() const { return static_cast<int>(max_velocity.size()); }
};

// URDF values only (accelerations unknown).
ActuatorLimits urdf_actuator_limits(const Model& model);

// The URDF values overlaid with the sidecar. Format: {"joints": {NAME: {"max_velocity_rad_s",
// "max_acceleration_rad_s2", "max_torque_Nm", "reduction"}}} (every key optional; a
// top-level object of joints without "joints" is accepted too). InputError for an
// unreadable file, bad JSON or a negative / non-numeric value.
ActuatorLimits load_actuator_limits(const Model& model, const std::filesystem::path& sidecar);

// actuators.json next to the model's URDF.
std::filesystem::path default_actuators_path(const Model& model);
// load_actuator_limits(default path) when that file exists, else urdf_actuator_limits.
ActuatorLimits default_actuator_limits(const Model& model);

}  // namespace throwmap
