// Joint-space solution of the paper's velocity line L_d(n) (eq 7) that uses the arm's
// redundancy to stay within the joint speed limits (beyond the paper: its
// Jacobian-transpose IK takes whatever pose the iteration reaches first).
//
// At each line point n the pose q_n satisfies p_WP(q_n) = L_d(n) and minimises
//   f(q_n) = sum_i (u_i)^(2k),  u_i = (q_n - q_{n-1})_i / (T_r v_i),
// a smooth stand-in for the largest joint-velocity-to-limit ratio max_i |u_i| (k = 8:
// ||u||_16, within 7^(1/16) = 1.13 of the max for 7 joints, and strictly convex, so the minimiser
// moves continuously from point to point and the joint accelerations stay small).
// Plus a smoothness term on the change of u from the previous step (see options).
// Solved by sequential linearisation: J d = e (3 rows) with d = J^+ e + N z, N the
// null space of J (SVD), Newton on z; then minimum-norm corrections put P on the line to 1e-6 m.
// The solve runs outward from an anchor point (the SRM sample) in both directions.
#pragma once

#include <vector>

#include "throwmap/chain.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

struct LineTrackingOptions {
  int norm_half_power = 8;     // k of the (2k)-norm: within 13 % of the max for 7 joints
  int outer_iterations = 12;   // optimising linearisation passes per point
  int correction_iterations = 10;  // then minimum-norm steps onto the point
  int newton_iterations = 12;  // on z per pass
  double tolerance = 1e-6;     // |p_WP - L_d(n)| [m]
  double max_null_step = 0.05; // largest null-space move per pass [rad]: the trust region
  double min_singular_value = 0.03;  // of J [m/rad]: below it the pose counts as singular (a 1 mm
                                     // correction would cost > 0.03 rad)
  // Weight of a joint-range term sum ((q - mid) / half range)^(2 k_l) that keeps the
  // joints off their limits (0 switches it off).
  double limit_weight = 1e-3;
  // Weight of sum (u - u_before)^2, u_before the previous step's ratio vector: keeps the
  // joint velocities continuous from point to point (small accelerations, small torques).
  double smooth_weight = 4.0;
  int limit_half_power = 8;
};

enum class LineTrackingStatus {
  kOk,
  kSingular,      // J lost rank on the way
  kNotConverged,  // the point could not be reached to tolerance
  kJointLimit,    // a pose outside the joint limits
};
const char* to_string(LineTrackingStatus status);

struct LineTrackingResult {
  LineTrackingStatus status = LineTrackingStatus::kOk;
  int failed_point = -1;          // first line point that failed
  std::vector<VecX> q;            // full-model poses, one per line point
  std::vector<double> residual;   // |p_WP(q_n) - L_d(n)| [m]
  double max_velocity_ratio = 0;  // max over points and chain joints of |dq| / (T_r v)
  bool ok() const { return status == LineTrackingStatus::kOk; }
};

// line_W: the points; anchor: the index whose pose is q_anchor (taken as is, P need not
// sit exactly on the point: it is re-solved too); v_max: per chain joint (chain order, > 0).
LineTrackingResult track_line(const Model& model, const Chain& chain, const std::vector<Vec3>& line_W, int anchor,
                              const VecX& q_anchor, const VecX& v_max, double T_r, const LineTrackingOptions& options,
                              KinematicsData& data);

}  // namespace throwmap
