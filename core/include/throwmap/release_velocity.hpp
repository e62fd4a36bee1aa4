// The release velocity V_e of a throw (paper section II-C, III): projectile motion under
// gravity from a release point to a target point, for a chosen launch pitch or for the
// least release speed. No drag, point projectile, gravity along -z of the world frame W.
//
// Angles: pitch is the elevation of V_e above the horizontal plane, yaw the heading of
// its horizontal part measured from +x towards +y (the paper's Psi and Phi).
#pragma once

#include <string>

#include "throwmap/model.hpp"

namespace throwmap {

enum class LaunchMode {
  kPitch,         // the caller fixes the pitch, the speed follows
  kMinimumSpeed,  // the pitch that needs the least speed (45 deg + half the elevation angle)
};
const char* to_string(LaunchMode mode);
LaunchMode launch_mode_from_string(const std::string& s);  // "pitch" | "min_speed"; InputError

enum class ReleaseStatus {
  kOk,
  kPitchTooLow,       // the pitch line passes at or below the target: no speed reaches it
  kNoHorizontalReach, // target (nearly) straight above or below the release: yaw undefined
};
const char* to_string(ReleaseStatus status);

struct ReleaseRequest {
  Vec3 p_WT = Vec3::Zero();  // target (ball centre at landing) [m]
  Vec3 p_WR = Vec3::Zero();  // release point [m]
  LaunchMode mode = LaunchMode::kPitch;
  double pitch = 0.7853981633974483;  // [rad], kPitch only, in (-pi/2, pi/2)
  double gravity = 9.81;              // [m/s^2] > 0
};

// Landing error in the target's horizontal plane, along the throw direction, for small
// release errors (first-order, analytic partial derivatives of the landing range).
struct LandingSensitivity {
  double per_percent_speed = 0.0;  // [m] per +1 % of |V_e|
  double per_ms_timing = 0.0;      // [m] per 1 ms late release (the hand keeps moving at V_e)
  double per_deg_pitch = 0.0;      // [m] per +1 deg of pitch
  double per_deg_yaw = 0.0;        // [m] sideways per 1 deg of yaw
};

struct ReleaseVelocity {
  ReleaseStatus status = ReleaseStatus::kOk;
  double speed = 0.0;  // |V_e| [m/s]
  double pitch = 0.0;  // [rad]
  double yaw = 0.0;    // [rad]
  Vec3 V_W = Vec3::Zero();  // V_e in the world frame [m/s]
  double flight_time = 0.0;            // release to target [s]
  double horizontal_distance = 0.0;    // |p_WT - p_WR| in the xy plane [m]
  double height_difference = 0.0;      // p_WT.z - p_WR.z [m] (negative: target below)
  double apex_height = 0.0;            // highest ball-centre z above the release [m] (0 when descending)
  LandingSensitivity sensitivity;
  bool ok() const { return status == ReleaseStatus::kOk; }
};

// Throws InputError for non-finite points, gravity <= 0 or a pitch outside (-pi/2, pi/2).
// Expected impossibilities (pitch too low, no horizontal reach) are status values.
ReleaseVelocity solve_release_velocity(const ReleaseRequest& request);

// Ball centre at time t after release from p_WR with velocity V_W (the oracle the tests
// and the simulator share).
Vec3 ballistic_position(const Vec3& p_WR, const Vec3& V_W, double t, double gravity);
// Horizontal range from the release until the ball centre comes down to height
// `height_difference` relative to the release (descending branch); NaN when it never does.
double ballistic_range(double speed, double pitch, double height_difference, double gravity);

}  // namespace throwmap
