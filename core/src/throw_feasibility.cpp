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
struct Differences {
  const std::vector<VecX>& q;
  double T_r;
  const VecX& at(int k) const { return q[static_cast<std::size_t>(std::clamp(k, 0, static_cast<int>(q.size()) - 1))]; }
  VecX velocity_back(int k) const { return (at(k) - at(k - 1)) / T_r; }
  VecX velocity_mid(int k) const { return (at(k + 1) - at(k - 1)) / (2 * T_r); }
  VecX acceleration(int k) const { return (at(k + 1) - 2 * at(k) + at(k - 1)) / (T_r * T_r); }
};

// tau = ID(q, qd, qdd; ball while held) + J_a qdd.
VecX joint_torque(const Model& model, const Differences& d, int k, const VecX& armature, const DynamicsOptions& with_ball,
                  const DynamicsOptions& without, int release_step, KinematicsData& data) {
  const VecX acc = d.acceleration(k);
  VecX tau = inverse_dynamics(model, d.at(k), d.velocity_mid(k), acc, k <= release_step ? with_ball : without, data);
  if (armature.size() == tau.size()) tau += armature.cwiseProduct(acc);
  return tau;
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
    const VecX acc = d.acceleration(k);
    const VecX tau = joint_torque(model, d, k, armature, with_ball, without, release_step, data);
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
                           const ActuatorLimits& limits, KinematicsData& data) {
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
    const VecX tau = joint_torque(model, d, k, armature, with_ball, without, release_step, data);
    for (int qi : chain_q)
      if (limits.max_torque[qi] > 0) worst = std::max(worst, std::abs(tau[qi]) / limits.max_torque[qi]);
  }
  return worst;
}

}  // namespace detail

}  // namespace throwmap
