// Default gains, the servo's equilibrium and the cascaded servo law (see
// throw_simulation_servo.hpp).
#include "throw_simulation_servo.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "throw_simulation_actuator.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_dynamics.hpp"

namespace throwmap::sim {

namespace {
std::size_t uz(int i) { return static_cast<std::size_t>(i); }
constexpr double kInf = std::numeric_limits<double>::infinity();

// 1 / ((M + A)^-1)_jj at q: the inertia joint j moves when every other joint is free.
VecX free_inertia(const Model& model, const VecX& q, int grasp, double m_ball, double I_ball, const VecX& armature) {
  Eigen::MatrixXd M = mass_matrix(model, q, grasp, m_ball, I_ball);
  M.diagonal() += armature;
  return M.ldlt().solve(Eigen::MatrixXd::Identity(model.nq(), model.nq())).diagonal().cwiseInverse();
}
}  // namespace

void check_gains(const Model& model, const SimulationOptions& o) {
  const int nq = model.nq();
  const bool given_kp = o.kp.size() != 0, given_kd = o.kd.size() != 0;
  if ((given_kp && o.kp.size() != nq) || (given_kd && o.kd.size() != nq))
    throw InputError("kp/kd", "must have " + std::to_string(nq) + " entries (the model's q) or none");
  if ((given_kp && (!o.kp.allFinite() || (o.kp.array() < 0).any())) ||
      (given_kd && (!o.kd.allFinite() || (o.kd.array() < 0).any())))
    throw InputError("kp/kd", "gains must be finite and >= 0");
  if (!given_kp || !given_kd) {
    if (!(o.bandwidth_hz > 0.0) || !std::isfinite(o.bandwidth_hz)) throw InputError("bandwidth_hz", "must be positive");
    if (!(o.damping_ratio >= 0.0) || !std::isfinite(o.damping_ratio))
      throw InputError("damping_ratio", "must be >= 0");
  }
}

Gains make_gains(const Model& model, const Commands& c, const SimulationOptions& o, const VecX& armature) {
  check_gains(model, o);
  const int nq = model.nq();
  const bool given_kp = o.kp.size() != 0, given_kd = o.kd.size() != 0;
  const VecX A = armature.size() == nq ? armature : VecX(VecX::Zero(nq));
  Gains g;
  // The inertia each joint moves when all the others are free, 1 / ((M + A)^-1)_jj (the
  // smallest it can see; the reflected rotor inertia A is part of it), minimised over up
  // to kGainPoses commands spread over the trajectory, with the ball in the hand and
  // without it (after the release the wrist carries less). Scaling kp and kd with it
  // keeps every coupled closed-loop mode near the bandwidth at every pose of the run;
  // with the diagonal M_jj (all others rigid), or with one pose only, the Hubo's elbow
  // and leg modes reach 4-6x the bandwidth and the explicit damping term blows up at
  // 1 kHz.
  VecX I;
  const double I_ball = 2.0 / 3.0 * o.ball_mass * o.ball_radius * o.ball_radius;
  if (!given_kp || !given_kd) {
    constexpr int kGainPoses = 16;
    const int K = static_cast<int>(c.Q.size());
    const int S = std::min(K, kGainPoses);
    I = VecX::Constant(nq, kInf);
    for (int i = 0; i < S; ++i) {
      const int k = S == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (K - 1) / (S - 1)));
      if (!c.Q[uz(k)].allFinite()) continue;
      I = I.cwiseMin(free_inertia(model, c.Q[uz(k)], c.grasp_link, o.ball_mass, I_ball, A));
      if (c.release_index >= 0) I = I.cwiseMin(free_inertia(model, c.Q[uz(k)], -1, 0.0, 0.0, A));
    }
    if (!I.allFinite()) I = free_inertia(model, model.zero_configuration(), c.grasp_link, o.ball_mass, I_ball, A);
    I = I.cwiseMax(kTinyInertia);
  }
  const double w = 2.0 * M_PI * o.bandwidth_hz;
  g.kp = given_kp ? o.kp : VecX(I * w * w);
  g.kd = given_kd ? o.kd : VecX(I * (2.0 * o.damping_ratio * w));
  return g;
}

VecX servo_equilibrium(const Model& model, const VecX& q0, const Gains& g, Feedforward ff, int grasp,
                       const SimulationOptions& o) {
  if (ff != Feedforward::kNone || !q0.allFinite()) return q0;
  DynamicsOptions dyn;
  dyn.gravity = o.gravity;
  dyn.payload = PointMass{grasp, Vec3::Zero(), o.ball_mass};
  KinematicsData kin(model);
  VecX q = q0;
  for (int it = 0; it < 20; ++it) {
    const VecX tau_g = gravity_torques(model, q, dyn, kin);
    VecX next = q0;
    for (Eigen::Index i = 0; i < q.size(); ++i)
      if (g.kp[i] > 0) next[i] = q0[i] - tau_g[i] / g.kp[i];
    const double change = (next - q).cwiseAbs().maxCoeff();
    q = next;
    if (change < 1e-12) break;
  }
  return q;
}

ServoStep servo_step(double kp, double kd, double q_c, double qd_ref, double q, double qd, double v_max,
                     double tau_ff) {
  ServoStep s;
  const double e = q_c - q;
  double tau = kp * e + kd * (qd_ref - qd);
  if (std::isfinite(v_max)) {
    if (kd > 0) {
      s.v_demand = qd_ref + kp / kd * e;
      if (std::abs(s.v_demand) > v_max) {
        s.v_saturated = true;
        tau = kd * (std::copysign(v_max, s.v_demand) - qd);
      }
    } else if (std::abs(qd) > v_max && tau * qd > 0) {
      s.v_saturated = true;
      s.v_demand = qd;
      tau = 0.0;
    }
  }
  s.demand = tau + tau_ff;
  return s;
}

}  // namespace throwmap::sim
