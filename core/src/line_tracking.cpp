#include "throwmap/line_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "throwmap/error.hpp"
#include "throwmap/velocity_capability.hpp"

namespace throwmap {

const char* to_string(LineTrackingStatus status) {
  switch (status) {
    case LineTrackingStatus::kOk: return "ok";
    case LineTrackingStatus::kSingular: return "singular";
    case LineTrackingStatus::kNotConverged: return "not_converged";
    case LineTrackingStatus::kJointLimit: return "joint_limit";
  }
  return "?";
}

namespace {

using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// The per-point objective on the chain's joint values c (chain order):
// sum u^(2k) + w sum x^4 + w_s sum (u - u_before)^2, u = (c - prev) / (T_r v),
// x the excess of (c - mid) / half over 0.9 (a barrier in the last 10 % of the range).
// How far past 90 % of its half range a joint is, in units of the last 10 %.
double limit_excess(double r) { return std::max(0.0, (std::abs(r) - 0.9) / 0.1); }

struct PointObjective {
  const VecX& prev;
  const VecX& scale;  // T_r v
  const VecX& mid;
  const VecX& half;   // +inf for unlimited joints
  int k;
  double w;
  const VecX* step_before = nullptr;  // the previous step's motion (same direction of travel)
  double w_smooth = 0.0;

  double value(const VecX& c) const {
    double f = 0;
    for (Eigen::Index i = 0; i < c.size(); ++i) {
      const double u = (c[i] - prev[i]) / scale[i];
      f += std::pow(u, 2 * k);
      if (std::isfinite(half[i])) f += w * std::pow(limit_excess((c[i] - mid[i]) / half[i]), 4);
      if (step_before) f += w_smooth * std::pow(u - (*step_before)[i] / scale[i], 2);
    }
    return f;
  }
  void derivatives(const VecX& c, VecX& g, VecX& h) const {
    g.resize(c.size());
    h.resize(c.size());
    for (Eigen::Index i = 0; i < c.size(); ++i) {
      const double u = (c[i] - prev[i]) / scale[i];
      g[i] = 2 * k * std::pow(u, 2 * k - 1) / scale[i];
      h[i] = 2 * k * (2 * k - 1) * std::pow(u, 2 * k - 2) / (scale[i] * scale[i]);
      if (step_before) {
        g[i] += 2 * w_smooth * (u - (*step_before)[i] / scale[i]) / scale[i];
        h[i] += 2 * w_smooth / (scale[i] * scale[i]);
      }
      if (std::isfinite(half[i])) {
        // d/dc of w x^4, x = (|r| - 0.9) / 0.1 beyond 90 % of the half range.
        const double r = (c[i] - mid[i]) / half[i], x = limit_excess(r), dx = (r >= 0 ? 1.0 : -1.0) / (0.1 * half[i]);
        g[i] += w * 4 * x * x * x * dx;
        h[i] += w * 12 * x * x * dx * dx;
      }
    }
  }
};

VecX chain_values(const VecX& q, const std::vector<int>& idx) {
  VecX c(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t j = 0; j < idx.size(); ++j) c[static_cast<Eigen::Index>(j)] = q[idx[j]];
  return c;
}
void set_chain_values(VecX& q, const std::vector<int>& idx, const VecX& c) {
  for (std::size_t j = 0; j < idx.size(); ++j) q[idx[j]] = c[static_cast<Eigen::Index>(j)];
}

// One line point: from the estimate q (full model), reach p_goal minimising the objective.
LineTrackingStatus solve_point(const Model& model, const Chain& chain, const Vec3& p_goal, const PointObjective& obj,
                               const LineTrackingOptions& o, VecX& q, double& residual, KinematicsData& data,
                               VelocityCapability* minmax) {
  const auto n = static_cast<Eigen::Index>(chain.q_indices.size());
  VecX c = chain_values(q, chain.q_indices);
  VecX g, h;
  // Optimising passes, then pure minimum-norm corrections onto the point (the objective
  // moves the pose along the null space, which the linearisation sees only to first order).
  for (int pass = 0; pass < o.outer_iterations + o.correction_iterations; ++pass) {
    const bool optimise = pass < o.outer_iterations;
    update_kinematics(model, q, data);
    const Vec3 e = p_goal - chain_point(chain, data);
    const Mat3X J = point_jacobian(model, chain, data);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV | Eigen::ComputeFullU);
    const VecX& s = svd.singularValues();
    if (s.size() < 3 || s[2] < o.min_singular_value) return LineTrackingStatus::kSingular;
    const Eigen::MatrixXd& V = svd.matrixV();
    // d0 = J^+ e (minimum norm), N = the last n - 3 right singular vectors.
    VecX d0 = V.leftCols(3) * (svd.matrixU().transpose() * e).cwiseQuotient(s.head(3));
    // First pass: start from the exact min-max step instead (min t: J d = e, |d_i| <= t
    // scale_i, the capability LP along e with limits scale: d = qd |e| / speed), taken in
    // kSubsteps linearised pieces so the path's curvature leaves a small residual, and the
    // descent on the smooth norm starts where the largest ratio is already least.
    if (pass == 0 && minmax && e.norm() > 1e-9) {
      constexpr int kSubsteps = 4;
      const Vec3 p_from = p_goal - e;
      VecX q_sub = q;
      bool lp_ok = true;
      for (int k = 1; k <= kSubsteps && lp_ok; ++k) {
        update_kinematics(model, q_sub, data);
        const Vec3 e_k = p_from + (static_cast<double>(k) / kSubsteps) * e - chain_point(chain, data);
        const Mat3X J_k = point_jacobian(model, chain, data);
        const CapabilityResult lp = minmax->solve(J_k, obj.scale, e_k);
        lp_ok = lp.ok() && lp.speed > 1e-12;
        if (lp_ok) set_chain_values(q_sub, chain.q_indices, chain_values(q_sub, chain.q_indices) + lp.qd * (e_k.norm() / lp.speed));
      }
      if (lp_ok) {
        q = q_sub;
        c = chain_values(q, chain.q_indices);
        continue;  // re-linearise at the LP path's end
      }
    }
    const Eigen::MatrixXd N = V.rightCols(n - 3);
    VecX z = VecX::Zero(n - 3);
    const VecX base = c + d0;
    double f = obj.value(base);
    if (!optimise && e.norm() <= 0.1 * o.tolerance) break;
    for (int it = 0; optimise && it < o.newton_iterations && N.cols() > 0; ++it) {
      obj.derivatives(base + N * z, g, h);
      const VecX gz = N.transpose() * g;
      Eigen::MatrixXd Hz = N.transpose() * h.asDiagonal() * N;
      Hz.diagonal().array() += 1e-12 * (1.0 + Hz.diagonal().cwiseAbs().maxCoeff());
      VecX dz = -Hz.ldlt().solve(gz);
      if (!dz.allFinite()) break;
      // Trust region: the objective lives on the linearisation, valid near the estimate.
      const double move = (N * (z + dz)).cwiseAbs().maxCoeff();
      if (move > o.max_null_step) dz *= std::max(0.0, (o.max_null_step - (N * z).cwiseAbs().maxCoeff())) /
                                         std::max(1e-12, (N * dz).cwiseAbs().maxCoeff());
      double step = 1.0, f_new = obj.value(base + N * (z + dz));
      while (f_new > f && step > 1e-4) {
        step *= 0.5;
        f_new = obj.value(base + N * (z + step * dz));
      }
      if (f_new > f) break;
      z += step * dz;
      const bool small = std::abs(f - f_new) <= 1e-12 * std::max(1.0, f);
      f = f_new;
      if (small) break;
    }
    c = base + N * z;
    set_chain_values(q, chain.q_indices, c);
  }
  update_kinematics(model, q, data);
  residual = (p_goal - chain_point(chain, data)).norm();
  if (!q.allFinite() || residual > o.tolerance) return LineTrackingStatus::kNotConverged;
  if (!model.within_limits(q, 1e-9)) return LineTrackingStatus::kJointLimit;
  return LineTrackingStatus::kOk;
}

}  // namespace

LineTrackingResult track_line(const Model& model, const Chain& chain, const std::vector<Vec3>& line_W, int anchor,
                              const VecX& q_anchor, const VecX& v_max, double T_r, const LineTrackingOptions& o,
                              KinematicsData& data) {
  const int P = static_cast<int>(line_W.size());
  const auto n = static_cast<Eigen::Index>(chain.q_indices.size());
  if (P < 1 || anchor < 0 || anchor >= P) throw InputError("anchor", "must index a line point");
  if (v_max.size() != n || (v_max.array() <= 0).any() || !v_max.allFinite())
    throw InputError("v_max", "needs one positive speed per chain joint");
  if (n < 3) throw InputError("chain", "needs at least 3 joints for a point line");
  if (!(T_r > 0)) throw InputError("T_r", "must be > 0");
  LineTrackingResult R;
  R.q.assign(static_cast<std::size_t>(P), q_anchor);
  R.residual.assign(static_cast<std::size_t>(P), 0.0);
  VecX mid(n), half(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Joint& J = model.q_joint(chain.q_indices[static_cast<std::size_t>(j)]);
    const bool limited = std::isfinite(J.lower) && std::isfinite(J.upper) && J.upper > J.lower;
    mid[j] = limited ? 0.5 * (J.lower + J.upper) : 0.0;
    half[j] = limited ? 0.5 * (J.upper - J.lower) : std::numeric_limits<double>::infinity();
  }
  const VecX scale = T_r * v_max;
  VelocityCapability minmax(static_cast<int>(n));
  auto fail = [&](LineTrackingStatus s, int point) {
    R.status = s;
    R.failed_point = point;
    return R;
  };
  // The anchor: its own pose is the previous one (no speed cost), so only the limit
  // term and the minimum-norm correction onto the point act.
  {
    const VecX prev = chain_values(q_anchor, chain.q_indices);
    const PointObjective obj{prev, scale, mid, half, o.norm_half_power, 0.0};
    const auto s = solve_point(model, chain, line_W[static_cast<std::size_t>(anchor)], obj, o,
                               R.q[static_cast<std::size_t>(anchor)], R.residual[static_cast<std::size_t>(anchor)], data,
                               nullptr);
    if (s != LineTrackingStatus::kOk) return fail(s, anchor);
  }
  // Forward first, then backward; the first backward step continues the first forward
  // step's joint velocity, so the two halves join without a velocity jump.
  VecX first_forward;
  for (int dir : {+1, -1}) {
    VecX step_before;
    if (dir < 0 && first_forward.size() > 0) step_before = -first_forward;
    for (int pt = anchor + dir; pt >= 0 && pt < P; pt += dir) {
      const auto i = static_cast<std::size_t>(pt), from = static_cast<std::size_t>(pt - dir);
      const VecX prev = chain_values(R.q[from], chain.q_indices);
      // Linearised at the previous pose: the first pass's min-max step is then the whole
      // step's (see solve_point).
      VecX q = R.q[from];
      PointObjective obj{prev, scale, mid, half, o.norm_half_power, o.limit_weight};
      if (step_before.size() > 0) {
        obj.step_before = &step_before;
        obj.w_smooth = o.smooth_weight;
      }
      const auto s = solve_point(model, chain, line_W[i], obj, o, q, R.residual[i], data, &minmax);
      if (s != LineTrackingStatus::kOk) return fail(s, pt);
      R.q[i] = q;
      const VecX dq = chain_values(R.q[i], chain.q_indices) - prev;
      step_before = dq;
      if (dir > 0 && first_forward.size() == 0) first_forward = dq;
      R.max_velocity_ratio = std::max(R.max_velocity_ratio, dq.cwiseQuotient(scale).cwiseAbs().maxCoeff());
    }
  }
  return R;
}

}  // namespace throwmap
