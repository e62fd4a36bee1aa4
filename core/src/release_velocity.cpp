#include "throwmap/release_velocity.hpp"

#include <cmath>
#include <limits>

#include "throwmap/error.hpp"

namespace throwmap {

const char* to_string(LaunchMode mode) {
  switch (mode) {
    case LaunchMode::kPitch: return "pitch";
    case LaunchMode::kMinimumSpeed: return "min_speed";
  }
  return "?";
}

LaunchMode launch_mode_from_string(const std::string& s) {
  if (s == "pitch") return LaunchMode::kPitch;
  if (s == "min_speed") return LaunchMode::kMinimumSpeed;
  throw InputError("launch", "'" + s + "' is not one of pitch, min_speed");
}

const char* to_string(ReleaseStatus status) {
  switch (status) {
    case ReleaseStatus::kOk: return "ok";
    case ReleaseStatus::kPitchTooLow: return "pitch_too_low";
    case ReleaseStatus::kNoHorizontalReach: return "no_horizontal_reach";
  }
  return "?";
}

Vec3 ballistic_position(const Vec3& p_WR, const Vec3& V_W, double t, double gravity) {
  return p_WR + V_W * t - Vec3(0, 0, 0.5 * gravity * t * t);
}

double ballistic_range(double speed, double pitch, double height_difference, double gravity) {
  const double vz = speed * std::sin(pitch);
  const double disc = vz * vz - 2.0 * gravity * height_difference;
  if (disc < 0) return std::numeric_limits<double>::quiet_NaN();
  // z(t) = vz t - g t^2 / 2 = dz, later root.
  const double t = (vz + std::sqrt(disc)) / gravity;
  return speed * std::cos(pitch) * t;
}

ReleaseVelocity solve_release_velocity(const ReleaseRequest& r) {
  if (!r.p_WT.allFinite()) throw InputError("target", "must be three finite numbers");
  if (!r.p_WR.allFinite()) throw InputError("release_point", "must be three finite numbers");
  if (!std::isfinite(r.gravity) || r.gravity <= 0) throw InputError("gravity", "must be a finite number > 0");
  if (r.mode == LaunchMode::kPitch && !(std::isfinite(r.pitch) && std::abs(r.pitch) < M_PI / 2))
    throw InputError("pitch", "must be finite and strictly between -90 and 90 deg");

  ReleaseVelocity out;
  const Vec3 d_W = r.p_WT - r.p_WR;
  const double D = std::hypot(d_W.x(), d_W.y());
  const double dz = d_W.z();
  const double g = r.gravity;
  out.horizontal_distance = D;
  out.height_difference = dz;
  if (D < 1e-9) {
    out.status = ReleaseStatus::kNoHorizontalReach;
    return out;
  }
  out.yaw = std::atan2(d_W.y(), d_W.x());

  double v = 0.0;
  double pitch = 0.0;
  if (r.mode == LaunchMode::kPitch) {
    pitch = r.pitch;
    // z(D) = D tan(pitch) - g D^2 / (2 v^2 cos^2(pitch)) = dz  =>  v^2 = g D^2 / (2 cos^2 (D tan - dz)).
    const double rise = D * std::tan(pitch) - dz;
    if (rise <= 0) {
      out.status = ReleaseStatus::kPitchTooLow;
      out.pitch = pitch;
      return out;
    }
    const double c = std::cos(pitch);
    v = std::sqrt(g * D * D / (2.0 * c * c * rise));
  } else {
    // Least speed through (D, dz): v^2 = g (dz + |d|), tan(pitch) = (dz + |d|) / D.
    const double dist = std::hypot(D, dz);
    pitch = std::atan2(dz + dist, D);
    v = std::sqrt(g * (dz + dist));
  }
  out.speed = v;
  out.pitch = pitch;
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  out.V_W = v * Vec3(cp * std::cos(out.yaw), cp * std::sin(out.yaw), sp);
  out.flight_time = D / (v * cp);
  out.apex_height = sp > 0 ? (v * sp) * (v * sp) / (2.0 * g) : 0.0;

  // Range R(v, pitch, dz) = v cos t_f with t_f the time the ball reaches height dz;
  // s = -v_z at the target (> 0 descending). Partial derivatives of t_f from
  // g t_f = v sin + s with s^2 = v^2 sin^2 - 2 g dz.
  const double t_f = out.flight_time;
  const double s = g * t_f - v * sp;
  const double dtf_dv = (sp + v * sp * sp / s) / g;
  const double dtf_dpitch = (v * cp + v * v * sp * cp / s) / g;
  const double dtf_ddz = -1.0 / s;
  const double dR_dv = cp * t_f + v * cp * dtf_dv;
  const double dR_dpitch = -v * sp * t_f + v * cp * dtf_dpitch;
  const double dR_ddz = v * cp * dtf_ddz;
  // A release dt late starts the flight V_e dt further along: the horizontal part adds
  // directly, the vertical part raises the release (dz falls by v sin dt).
  const double dR_dt = v * cp - v * sp * dR_ddz;
  out.sensitivity.per_percent_speed = dR_dv * 0.01 * v;
  out.sensitivity.per_ms_timing = dR_dt * 1e-3;
  out.sensitivity.per_deg_pitch = dR_dpitch * M_PI / 180.0;
  out.sensitivity.per_deg_yaw = D * M_PI / 180.0;
  return out;
}

}  // namespace throwmap
