// Reflected rotor inertia and the drive's implicit velocity loop (see
// throw_simulation_actuator.hpp).
#include "throw_simulation_actuator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace throwmap::sim {

namespace {
// Active-set passes of the torque limits; each pass settles at least one joint, and in
// practice two or three suffice. What is left after the cap is clamped as it stands.
constexpr int kMaxPasses = 12;
}  // namespace

// The reflected rotor inertia a run uses: the limits' J_rotor N^2 where they are for
// this model (0 = unknown = none).
VecX run_armature(const Model& model, const ActuatorLimits& limits, const SimulationOptions& o) {
  VecX A = VecX::Zero(model.nq());
  if (!o.armature || limits.size() != model.nq()) return A;
  const VecX a = limits.armature();
  if (a.size() != model.nq()) return A;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::isfinite(a[i]) && a[i] > 0) A[i] = a[i];
  return A;
}

Eigen::MatrixXd mass_matrix(const Model& model, const VecX& q, int grasp, double m_ball, double I_ball) {
  KinematicsData kin(model);
  return mass_matrix(model, q, grasp, m_ball, I_ball, kin);
}

// The composite-rigid-body algorithm (Walker & Orin 1982) in world-frame vectors: a unit
// speed of joint j moves the subtree below it rigidly; its momentum, projected on the
// axis of j or of any joint i above it, is M_ij. O(n depth) against the n inverse
// dynamics passes of the column method: the simulator needs M every step.
Eigen::MatrixXd mass_matrix(const Model& model, const VecX& q, int grasp, double m_ball, double I_ball,
                            KinematicsData& kin) {
  forward_kinematics(model, q, kin);
  const std::size_t n_links = model.links.size();
  // Subtree sums per link: mass, first moment, inertia about the world origin.
  std::vector<double> m(n_links, 0.0);
  std::vector<Vec3> mc(n_links, Vec3::Zero());
  std::vector<Mat3> J(n_links, Mat3::Zero());
  auto add_body = [&](std::size_t l, double mass, const Vec3& c, const Mat3& I_c) {
    m[l] += mass;
    mc[l] += mass * c;
    J[l] += I_c + mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
  };
  for (std::size_t l = 0; l < n_links; ++l) {
    const Inertial& in = model.links[l].inertial;
    const Iso3& X = kin.X_WL[l];
    if (in.mass > 0) add_body(l, in.mass, X * in.p_LCom, X.linear() * in.I_Com * X.linear().transpose());
    if (grasp >= 0 && static_cast<std::size_t>(grasp) == l && m_ball > 0)
      add_body(l, m_ball, X.translation(), I_ball * Mat3::Identity());
  }
  // Children follow their parents: accumulate from the leaves up.
  for (std::size_t l = n_links; l-- > 1;) {
    const auto p = static_cast<std::size_t>(model.links[l].parent_link);
    m[p] += m[l];
    mc[p] += mc[l];
    J[p] += J[l];
  }
  const int n = model.nq();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int qj = 0; qj < n; ++qj) {
    const Joint& Jj = model.q_joint(qj);
    const auto l = static_cast<std::size_t>(Jj.child_link);
    if (m[l] <= 0) continue;
    const Vec3 C = mc[l] / m[l];
    const Mat3 Ic = J[l] - m[l] * (C.squaredNorm() * Mat3::Identity() - C * C.transpose());
    const Vec3 a_j = kin.X_WL[l].linear() * Jj.axis.normalized();
    const Vec3 o_j = kin.X_WL[l].translation();
    // Momentum of the subtree for a unit speed of joint j: linear P, angular L_C about C.
    Vec3 P, L_C;
    if (Jj.type == JointType::kPrismatic) {
      P = m[l] * a_j;
      L_C.setZero();
    } else {
      P = m[l] * a_j.cross(C - o_j);
      L_C = Ic * a_j;
    }
    // Joint j itself, then every movable joint above it.
    for (int link = static_cast<int>(l); link > 0;) {
      const Joint& Ji = model.joints[static_cast<std::size_t>(model.links[static_cast<std::size_t>(link)].parent_joint)];
      if (Ji.q_index >= 0) {
        const Iso3& X_i = kin.X_WL[static_cast<std::size_t>(Ji.child_link)];
        const Vec3 a_i = X_i.linear() * Ji.axis.normalized();
        const double v = Ji.type == JointType::kPrismatic ? a_i.dot(P)
                                                           : a_i.dot(L_C + (C - X_i.translation()).cross(P));
        M(Ji.q_index, qj) = v;
        M(qj, Ji.q_index) = v;
      }
      link = Ji.parent_link;
    }
  }
  return M;
}

ActuatorDynamics::ActuatorDynamics(const Model& model, const VecX& armature, int grasp, double m_ball,
                                   double I_ball, double gravity)
    : model_(model), A_(armature.size() == model.nq() ? armature : VecX(VecX::Zero(model.nq()))), grasp_(grasp),
      m_ball_(m_ball), I_ball_(I_ball), kin_(model) {
  if (!A_.allFinite()) A_.setZero();
  A_ = A_.cwiseMax(0.0);
  active_ = (A_.array() > 0.0).any();
  dyn_.gravity = gravity;
}

void ActuatorDynamics::refresh(const VecX& q, bool held) {
  M_ = mass_matrix(model_, q, held ? grasp_ : -1, m_ball_, I_ball_, kin_);
  M_.diagonal() += A_;
  have_M_ = true;
}

VecX ActuatorDynamics::bias(const VecX& q, const VecX& qd, bool held) {
  dyn_.payload = held ? PointMass{grasp_, Vec3::Zero(), m_ball_} : PointMass{};
  return inverse_dynamics(model_, q, qd, VecX::Zero(q.size()), dyn_, kin_);
}

VecX ActuatorDynamics::link_torque(const VecX& q, const VecX& qd, const VecX& tau_m, bool held) {
  if (!active_ || !have_M_) return tau_m;
  ldlt_.compute(M_);
  const VecX qdd = ldlt_.solve(tau_m - bias(q, qd, held));
  return tau_m - A_.cwiseProduct(qdd);
}

void ActuatorDynamics::solve_implicit(const VecX& q, const VecX& qd, double h, bool held, const DriveInput& in,
                                      DriveOutput& out) {
  const Eigen::Index n = q.size();
  const VecX b = bias(q, qd, held);
  // Per joint: 0 linear range, +1 / -1 at the upper / lower torque limit, 2 off.
  std::vector<signed char> st(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i)
    if (in.off[static_cast<std::size_t>(i)]) st[static_cast<std::size_t>(i)] = 2;
  Eigen::MatrixXd K(n, n);
  VecX rhs(n), want(n);
  out.qdd.resize(n);
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    K = M_;
    rhs = -b;
    for (Eigen::Index i = 0; i < n; ++i) {
      const signed char s = st[static_cast<std::size_t>(i)];
      if (s == 0) {
        K(i, i) += h * in.kd[i];
        rhs[i] += in.kd[i] * (in.v[i] - qd[i]) + in.tau_ff[i];
      } else if (s == 1 || s == -1) {
        rhs[i] += s * in.tau_max[i];
      }
    }
    ldlt_.compute(K);
    out.qdd = ldlt_.solve(rhs);
    want = in.kd.cwiseProduct(in.v - qd - h * out.qdd) + in.tau_ff;
    // Joints past their limit go to it; only when none is, joints at a limit the loop no
    // longer pushes against come back (no cycling between the two).
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      signed char& s = st[static_cast<std::size_t>(i)];
      if (s == 0 && std::abs(want[i]) > in.tau_max[i]) {
        s = want[i] > 0 ? 1 : -1;
        changed = true;
      }
    }
    if (!changed)
      for (Eigen::Index i = 0; i < n; ++i) {
        signed char& s = st[static_cast<std::size_t>(i)];
        if ((s == 1 && want[i] < in.tau_max[i]) || (s == -1 && want[i] > -in.tau_max[i])) {
          s = 0;
          changed = true;
        }
      }
    if (!changed) break;
  }
  out.tau_m.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const signed char s = st[static_cast<std::size_t>(i)];
    out.tau_m[i] = s == 2 ? 0.0 : s == 0 ? std::clamp(want[i], -in.tau_max[i], in.tau_max[i]) : s * in.tau_max[i];
  }
  out.demand = want;
  // The torques actually applied: when the pass cap left a joint out of place, the
  // acceleration follows the clamped torques, not the last solve.
  out.qdd = [&] {
    const VecX r = out.tau_m - b;
    ldlt_.compute(M_);
    return VecX(ldlt_.solve(r));
  }();
  out.tau_link = out.tau_m - A_.cwiseProduct(out.qdd);
}

}  // namespace throwmap::sim
