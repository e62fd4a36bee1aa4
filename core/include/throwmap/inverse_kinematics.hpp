// Position-only inverse kinematics of a chain point (paper section II-D, eqs 10-17):
// the Jacobian-transpose controller q += k J^T e (Wolovich & Elliott; the paper's
// choice), or damped least squares q += J^T (J J^T + lambda^2 I)^-1 e as an option.
// Iterates from a given start (the previous point of the line), clamping the chain's
// joints to their limits after every step. Joints outside the chain never change.
#pragma once

#include <string>

#include "throwmap/chain.hpp"

namespace throwmap {

enum class IkMethod {
  kJacobianTranspose,  // eq (12)/(17)
  kDampedLeastSquares,
};
const char* to_string(IkMethod method);
IkMethod ik_method_from_string(const std::string& s);  // "jt" | "dls"; InputError

struct IkOptions {
  IkMethod method = IkMethod::kJacobianTranspose;
  // JT gain k [1/(m^2)]: > 0 fixed (the paper's k); 0 picks per iteration the step that
  // minimises |e - alpha J J^T e| (Buss & Kim 2005), which never overshoots along J J^T e.
  double gain = 0.0;
  double damping = 0.02;       // DLS lambda [m]
  int max_iterations = 1000;
  double tolerance = 1e-4;     // |e| [m] at which the solve counts as converged (0.1 mm)
  double max_step = 0.2;       // largest |dq| per iteration [rad]; the step is scaled down to it
  bool clamp_to_limits = true;
};

enum class IkStatus {
  kConverged,      // |e| <= tolerance
  kMaxIterations,  // still above tolerance after max_iterations
  kStalled,        // the step vanished before converging (a joint limit or a singularity)
};
const char* to_string(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kMaxIterations;
  VecX q;                 // full configuration (chain joints solved, others as given)
  int iterations = 0;
  double residual = 0.0;  // |p_WG - p_WP(q)| [m]
  bool hit_limit = false; // some chain joint was clamped in the last iteration
  bool converged() const { return status == IkStatus::kConverged; }
};

// Drives chain point P to p_WG from q_start (size nq, finite; InputError otherwise, and
// for non-finite goals or bad options). `data` is the caller's scratch; on return it
// holds the kinematics of result.q.
IkResult solve_ik(const Model& model, const Chain& chain, const Vec3& p_WG, const VecX& q_start,
                  const IkOptions& options, KinematicsData& data);

}  // namespace throwmap
