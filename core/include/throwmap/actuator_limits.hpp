// The actuator model per movable joint (q order), in two named parts:
//  * the physical model: what the motor, drive and gear can do. No-load speed, peak
//    torque (the drive's current limit at the joint output), continuous torque, the gear
//    reduction, the rotor inertia at the motor shaft (reflected to the joint as
//    J_a = J_rotor N^2, an armature on the diagonal of the joint-space mass matrix) and
//    the over-torque shutdown rule of the motor controller. Feasibility is judged
//    against this model; accelerations are bounded through torque (inverse dynamics
//    + J_a qdd), never by an invented rad/s^2 figure.
//  * a software trajectory-cap profile (`caps`): velocity and acceleration caps a motion
//    generator applies (for the Hubo: openHubo's, the limits the paper's TMP used).
//    They shape the paper method's setup phase only; they are not motor physics.
// The URDF's <limit velocity effort> give no-load speed and peak torque; the sidecar
// actuators.json (or a robot profile) adds the rest. 0 means "unknown" everywhere
// (not checked, not usable).
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

// A named set of software caps on commanded motion (not motor physics).
struct TrajectoryCaps {
  std::string name;       // e.g. "openhubo"; empty when none were given
  std::string source;     // where the numbers come from
  VecX max_velocity;      // [rad/s or m/s], 0 unknown
  VecX max_acceleration;  // [rad/s^2 or m/s^2], 0 unknown
};

struct ActuatorLimits {
  // Physical model.
  VecX max_velocity;       // no-load speed at the joint (motor speed / reduction) [rad/s or m/s]
  VecX max_torque;         // peak torque at the joint output [N m or N]
  VecX continuous_torque;  // thermally sustainable torque [N m]; reported, not a throw limit
  VecX reduction;          // gear ratio N, 0 unknown
  VecX rotor_inertia;      // at the motor shaft (rotor + gear input) [kg m^2], 0 unknown
  // Over-torque shutdown (the motor controller's protection): a joint whose demanded
  // torque stays above shutdown_torque for longer than shutdown_window_s is switched off
  // (no torque from then on). 0 torque: no rule for that joint.
  VecX shutdown_torque;            // [N m]
  double shutdown_window_s = 0.0;  // [s]
  // Software caps: the trajectory-cap profile (the paper method's TMP).
  TrajectoryCaps caps;

  // Per q index: where the values came from ("actuators.json", "urdf", "urdf+actuators.json").
  std::vector<std::string> source;
  std::string sidecar_path;             // empty when none was read
  std::vector<std::string> unmatched;   // sidecar joint names the model does not have (ignored)

  int size() const { return static_cast<int>(max_velocity.size()); }
  // Reflected rotor inertia J_rotor N^2 per joint [kg m^2] (0 where either is unknown).
  VecX armature() const;
};

// URDF values only (caps, rotor inertia, continuous torque and shutdown unknown).
ActuatorLimits urdf_actuator_limits(const Model& model);

// The URDF values overlaid with the sidecar. Format:
// {"caps_profile": {"name": "openhubo", "source": "..."},
//  "shutdown_window_s": 0.02,
//  "joints": {NAME: {"max_velocity_rad_s", "max_torque_Nm", "continuous_torque_Nm",
//                    "reduction", "rotor_inertia_kgm2", "shutdown_torque_Nm",
//                    "max_acceleration_rad_s2" (a software cap of the caps profile),
//                    "cap_velocity_rad_s" (a software cap; default max_velocity_rad_s)}}}
// Every key optional; a top-level object of joints without "joints" is accepted too.
// InputError for an unreadable file, bad JSON or a negative / non-numeric value.
ActuatorLimits load_actuator_limits(const Model& model, const std::filesystem::path& sidecar);

// The same from parsed JSON (a robot profile's "actuators"); `where` names it in errors.
ActuatorLimits actuator_limits_from_json(const Model& model, const nlohmann::json& j, const std::string& where);

// actuators.json next to the model's URDF.
std::filesystem::path default_actuators_path(const Model& model);
// load_actuator_limits(default path) when that file exists, else urdf_actuator_limits.
ActuatorLimits default_actuator_limits(const Model& model);

}  // namespace throwmap
