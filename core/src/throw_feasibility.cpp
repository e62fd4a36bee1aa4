// The feasibility report of a commanded trajectory against the physical actuator model,
// and the one definition of "executable" (every peak / limit ratio <= 1).
#include <algorithm>
#include <cmath>

#include "throw_planner_detail.hpp"
#include "throwmap/inverse_dynamics.hpp"

namespace throwmap {

namespace {

constexpr double kSlack = 1e-9;

// Commands at T_r, at rest before the first and after the last: the finite differences
// the report (and the servo's references) use at command k.
//
// The servo tracks the cubic (Catmull-Rom) reference through the commands
// (throw_simulation_commands.cpp, `reference`): C1, with the central difference as the
// velocity at a command and an acceleration linear within each period that jumps at the
// commands. Its extremes are therefore the two one-sided values at each command k,
//   left  (end of the period before):  (-q[k-2] + 4 q[k-1] - 5 q[k] + 2 q[k+1]) / T_r^2,
//   right (start of the period after): ( 2 q[k-1] - 5 q[k] + 4 q[k+1] - q[k+2]) / T_r^2,
// which exceed the central second difference where the motion turns sharply (a line's end).
struct Differences {
  const std::vector<VecX>& q;
  double T_r;
  const VecX& at(int k) const { return q[static_cast<std::size_t>(std::clamp(k, 0, static_cast<int>(q.size()) - 1))]; }
  VecX velocity_back(int k) const { return (at(k) - at(k - 1)) / T_r; }
  VecX velocity_mid(int k) const { return (at(k + 1) - at(k - 1)) / (2 * T_r); }
  VecX acceleration_left(int k) const {
    return (-at(k - 2) + 4 * at(k - 1) - 5 * at(k) + 2 * at(k + 1)) / (T_r * T_r);
  }
  VecX acceleration_right(int k) const {
    return (2 * at(k - 1) - 5 * at(k) + 4 * at(k + 1) - at(k + 2)) / (T_r * T_r);
  }
};

// The larger magnitude of a and b, per joint, with its sign.
VecX larger(const VecX& a, const VecX& b) {
  VecX out = a;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::abs(b[i]) > std::abs(a[i])) out[i] = b[i];
  return out;
}

// Which sides of command k are known: a side's stencil reaches two commands away, which
// beyond the ends of q are at rest only where the caller says so (a whole trajectory; a
// probe of a part of one knows only its own commands).
struct Known {
  bool rest_before = true, rest_after = true;
  bool left(int k) const { return rest_before || k >= 2; }
  bool right(int k, int M) const { return rest_after || k + 2 <= M - 1; }
};

// The reference's peak acceleration at command k (per joint, the larger side).
VecX reference_acceleration(const Differences& d, int k) { return larger(d.acceleration_left(k), d.acceleration_right(k)); }

// tau = ID(q, qd, qdd; ball while held) + J_a qdd on the known sides of command k, per
// joint the larger: the torque the servo must give to follow its reference there.
VecX joint_torque(const Model& model, const Differences& d, int k, const VecX& armature, const DynamicsOptions& with_ball,
                  const DynamicsOptions& without, int release_step, const Known& known, KinematicsData& data) {
  const VecX qd = d.velocity_mid(k);
  const DynamicsOptions& dyn = k <= release_step ? with_ball : without;
  auto side = [&](const VecX& acc) {
    VecX tau = inverse_dynamics(model, d.at(k), qd, acc, dyn, data);
    if (armature.size() == tau.size()) tau += armature.cwiseProduct(acc);
    return tau;
  };
  const int M = static_cast<int>(d.q.size());
  const bool l = known.left(k), r = known.right(k, M);
  if (l && r) return larger(side(d.acceleration_left(k)), side(d.acceleration_right(k)));
  if (l) return side(d.acceleration_left(k));
  if (r) return side(d.acceleration_right(k));
  return VecX::Zero(d.at(k).size());
}

}  // namespace

double limit_ratio(const std::vector<JointFeasibility>& report) {
  double r = 0.0;
  for (const JointFeasibility& f : report) r = std::max(r, f.ratio());
  return r;
}

bool within_limits(const std::vector<JointFeasibility>& report) { return limit_ratio(report) <= 1.0 + kSlack; }

std::vector<JointFeasibility> trajectory_feasibility(const Model& model, const Chain& chain,
                                                     const std::vector<VecX>& q, double T_r, int release_step,
                                                     double ball_mass, double gravity, const ActuatorLimits& limits) {
  std::vector<JointFeasibility> out;
  for (int qi : chain.q_indices) {
    JointFeasibility f;
    f.name = model.q_joint(qi).name;
    f.q_index = qi;
    f.max_velocity = limits.max_velocity[qi];
    f.max_acceleration = 0.0;  // the physical model bounds acceleration through torque
    f.max_torque = limits.max_torque[qi];
    f.continuous_torque = limits.continuous_torque.size() > qi ? limits.continuous_torque[qi] : 0.0;
    f.caps_acceleration = limits.caps.max_acceleration.size() > qi ? limits.caps.max_acceleration[qi] : 0.0;
    out.push_back(f);
  }
  if (q.empty()) return out;
  const int M = static_cast<int>(q.size());
  KinematicsData data(model);
  DynamicsOptions with_ball;
  with_ball.gravity = gravity;
  with_ball.payload = {chain.tip_link, chain.p_TP, ball_mass};
  DynamicsOptions without = with_ball;
  without.payload = PointMass{};
  const VecX armature = limits.armature();
  const Differences d{q, T_r};
  std::vector<double> sum_sq(out.size(), 0.0);
  for (int k = 0; k < M; ++k) {
    const VecX v_back = d.velocity_back(k);
    const VecX acc = reference_acceleration(d, k);
    const VecX tau = joint_torque(model, d, k, armature, with_ball, without, release_step, Known{}, data);
    for (std::size_t j = 0; j < out.size(); ++j) {
      JointFeasibility& f = out[j];
      const double v = std::abs(v_back[f.q_index]), a = std::abs(acc[f.q_index]), t = std::abs(tau[f.q_index]);
      if (v > f.peak_velocity) f.peak_velocity = v, f.peak_velocity_step = k;
      if (a > f.peak_acceleration) f.peak_acceleration = a, f.peak_acceleration_step = k;
      if (t > f.peak_torque) f.peak_torque = t, f.peak_torque_step = k;
      sum_sq[j] += t * t;
    }
  }
  for (std::size_t j = 0; j < out.size(); ++j) {
    JointFeasibility& f = out[j];
    f.rms_torque = std::sqrt(sum_sq[j] / M);
    f.velocity_ok = f.max_velocity <= 0 || f.peak_velocity <= f.max_velocity * (1 + kSlack);
    f.acceleration_ok = f.max_acceleration <= 0 || f.peak_acceleration <= f.max_acceleration * (1 + kSlack);
    f.torque_ok = f.max_torque <= 0 || f.peak_torque <= f.max_torque * (1 + kSlack);
  }
  return out;
}

namespace detail {

double torque_ratio_window(const Model& model, const std::vector<int>& chain_q, const PointMass& ball,
                           const std::vector<VecX>& q, int k0, int k1, double T_r, int release_step, double gravity,
                           const ActuatorLimits& limits, KinematicsData& data, bool rest_before, bool rest_after) {
  DynamicsOptions with_ball;
  with_ball.gravity = gravity;
  with_ball.payload = ball;
  DynamicsOptions without = with_ball;
  without.payload = PointMass{};
  const VecX armature = limits.armature();
  const Differences d{q, T_r};
  double worst = 0.0;
  k0 = std::max(k0, 0);
  k1 = std::min(k1, static_cast<int>(q.size()));
  for (int k = k0; k < k1; ++k) {
    const VecX tau = joint_torque(model, d, k, armature, with_ball, without, release_step, Known{rest_before, rest_after}, data);
    for (int qi : chain_q)
      if (limits.max_torque[qi] > 0) worst = std::max(worst, std::abs(tau[qi]) / limits.max_torque[qi]);
  }
  return worst;
}

}  // namespace detail

}  // namespace throwmap
