#include "throwmap/inverse_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "throwmap/error.hpp"

namespace throwmap {

const char* to_string(IkMethod method) {
  switch (method) {
    case IkMethod::kJacobianTranspose: return "jt";
    case IkMethod::kDampedLeastSquares: return "dls";
  }
  return "?";
}

IkMethod ik_method_from_string(const std::string& s) {
  if (s == "jt" || s == "jacobian_transpose") return IkMethod::kJacobianTranspose;
  if (s == "dls" || s == "damped_least_squares") return IkMethod::kDampedLeastSquares;
  throw InputError("ik.method", "'" + s + "' is not one of jt, dls");
}

const char* to_string(IkStatus status) {
  switch (status) {
    case IkStatus::kConverged: return "converged";
    case IkStatus::kMaxIterations: return "max_iterations";
    case IkStatus::kStalled: return "stalled";
  }
  return "?";
}

IkResult solve_ik(const Model& model, const Chain& chain, const Vec3& p_WG, const VecX& q_start,
                  const IkOptions& o, KinematicsData& data) {
  if (q_start.size() != model.nq() || !q_start.allFinite())
    throw InputError("q_start", "must be finite with one value per movable joint");
  if (!p_WG.allFinite()) throw InputError("goal", "must be three finite numbers");
  if (!(o.gain >= 0) || !std::isfinite(o.gain)) throw InputError("ik.gain", "must be finite and >= 0");
  if (!(o.damping >= 0) || !std::isfinite(o.damping)) throw InputError("ik.damping", "must be finite and >= 0");
  if (o.max_iterations < 0) throw InputError("ik.max_iterations", "must be >= 0");
  if (!(o.tolerance > 0)) throw InputError("ik.tolerance", "must be > 0");
  if (!(o.max_step > 0)) throw InputError("ik.max_step", "must be > 0");

  const int n = chain.dof();
  IkResult r;
  r.q = q_start;
  VecX lo(n), hi(n);
  for (int c = 0; c < n; ++c) {
    const Joint& j = model.q_joint(chain.q_indices[static_cast<std::size_t>(c)]);
    lo[c] = o.clamp_to_limits ? j.lower : -INFINITY;
    hi[c] = o.clamp_to_limits ? j.upper : INFINITY;
  }
  update_kinematics(model, r.q, data);
  for (;;) {
    const Vec3 e = p_WG - chain_point(chain, data);  // eq (11)
    r.residual = e.norm();
    if (r.residual <= o.tolerance) {
      r.status = IkStatus::kConverged;
      return r;
    }
    if (r.iterations >= o.max_iterations) {
      r.status = IkStatus::kMaxIterations;
      return r;
    }
    const auto J = point_jacobian(model, chain, data);
    VecX dq(n);
    if (o.method == IkMethod::kJacobianTranspose) {
      dq = J.transpose() * e;  // eq (12): q_dot = k J^T e
      double k = o.gain;
      if (k == 0) {
        const Vec3 JJte = J * dq;
        const double den = JJte.squaredNorm();
        k = den > 0 ? e.dot(JJte) / den : 0.0;
      }
      dq *= k;
    } else {
      const Mat3 A = J * J.transpose() + o.damping * o.damping * Mat3::Identity();
      dq = J.transpose() * A.ldlt().solve(e);
    }
    const double step = dq.norm();
    if (step > o.max_step) dq *= o.max_step / step;
    r.hit_limit = false;
    double moved = 0.0;
    for (int c = 0; c < n; ++c) {
      const int qi = chain.q_indices[static_cast<std::size_t>(c)];
      const double next = std::clamp(r.q[qi] + dq[c], lo[c], hi[c]);
      if (next != r.q[qi] + dq[c]) r.hit_limit = true;
      moved = std::max(moved, std::abs(next - r.q[qi]));
      r.q[qi] = next;
    }
    ++r.iterations;
    update_kinematics(model, r.q, data);  // eq (17): q_1 = q_0 + k J^T e
    if (moved < 1e-14) {
      const Vec3 e_now = p_WG - chain_point(chain, data);
      r.residual = e_now.norm();
      r.status = r.residual <= o.tolerance ? IkStatus::kConverged : IkStatus::kStalled;
      return r;
    }
  }
}

}  // namespace throwmap
