// Velocity capability: the largest hand speed reachable exactly in a direction d from
// one pose within the joint speed limits (issue 12: prunes throw candidates and proves
// a target out of reach). For a 3 x n positional Jacobian J and limits v_max:
//     maximise s  subject to  J qd = s d,  |qd_i| <= v_max_i.
// A small LP, solved with GLPK's simplex on one problem object per VelocityCapability
// (one per thread). With u_i = qd_i / v_max_i and e1, e2 an orthonormal pair
// perpendicular to d it has 2 rows and n columns in [-1, 1]:
//     maximise sum_i (d . J_i) v_i u_i  subject to  (e_k . J_i) v_i u_i summed = 0, k = 1, 2
// (s = d . J qd follows from the constraint; the scaling keeps the LP well conditioned).
// The two rows are taken along the singular vectors of their 2 x n matrix; a row whose
// singular value is round-off (below 1e-10 |J diag(v_max)|: d in the span of fewer
// columns, a singular pose) is dependent and dropped.
#pragma once

#include <Eigen/Core>

#include <string>
#include <thread>
#include <vector>

#include "throwmap/actuator_limits.hpp"
#include "throwmap/model.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap {

using Jacobian3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

enum class CapabilityStatus {
  kOptimal,     // speed is the LP optimum
  kInfeasible,  // no feasible joint rates (not reachable with valid input: qd = 0 is feasible)
  kUnbounded,   // no finite optimum (not reachable with finite v_max)
  kFailed,      // the solver gave up (numerical trouble); speed 0
};
const char* to_string(CapabilityStatus status);

struct CapabilityResult {
  double speed = 0.0;  // largest s >= 0 [m/s]
  VecX qd;             // joint rates reaching it (J qd = speed d within the solver's tolerance)
  CapabilityStatus status = CapabilityStatus::kFailed;
  bool ok() const { return status == CapabilityStatus::kOptimal; }
};

// sum_i v_max_i |d . J_i|: the best speed along d ignoring the perpendicular constraint,
// so always >= the LP optimum (cheap pruning before the LP). Same input checks as solve().
double capability_upper_bound(const Jacobian3X& J, const VecX& v_max, const Vec3& d);

// One GLPK problem, built once for n columns; each solve() only rewrites coefficients
// and warm-starts from the previous basis. Not thread-safe: GLPK allocates from a
// thread-local environment, so an instance is created, used and destroyed on one thread
// (checked: another thread aborts). One per thread; movable, not copyable.
class VelocityCapability {
 public:
  // n >= 1 joints (InputError otherwise).
  explicit VelocityCapability(int n);
  ~VelocityCapability();
  VelocityCapability(VelocityCapability&& other) noexcept;
  VelocityCapability& operator=(VelocityCapability&& other) noexcept;
  VelocityCapability(const VelocityCapability&) = delete;
  VelocityCapability& operator=(const VelocityCapability&) = delete;

  int size() const { return n_; }

  // InputError ("jacobian", "v_max", "direction") for: J not 3 x size(), non-finite
  // entries, v_max not of size() or not > 0 and finite, d not finite or |d| < 1e-12.
  // d need not be unit length: it is normalised, and speed is along d / |d|.
  CapabilityResult solve(const Jacobian3X& J, const VecX& v_max, const Vec3& d);

  // Forgets the warm-start basis: the next solve() starts from GLPK's standard basis,
  // so its result depends on its input only (used per chunk for thread-count
  // independent maps).
  void reset();

 private:
  int n_ = 0;
  void* lp_ = nullptr;  // glp_prob*, kept out of the header so glpk.h stays private
  std::thread::id owner_;
  std::vector<int> ind_;
  std::vector<double> val_;
};

// Per kept sample of the map, the capability in direction d_W (world = model root
// frame) from the sample's pose: FK, point_jacobian of the map's chain restricted to its
// active joints, speed limits limits.max_velocity (q order). `extra_joints` names more
// movable joints (not in the chain) whose rates are added, each at its map value:
//  * a joint on the path from the root to the chain base moves the chain (column
//    a x (p - o), the usual one);
//  * any other joint (e.g. the Hubo's torso yaw TY, whose child side is the hip and legs
//    when Torso is the root) is taken as a support joint: its child side stands still
//    in the world and the rest of the robot turns about it (column -a x (p - o)).
// InputError: the map not built for this model, limits of the wrong size, a chain/extra
// joint without a known (> 0) speed limit, an unknown, fixed, duplicate or in-chain
// extra joint, a degenerate d_W. Deterministic and independent of `threads` (<= 0: all
// cores). Samples whose LP fails get 0.
std::vector<float> srm_velocity_capability(const Model& model, const SparseReachableMap& map, const Vec3& d_W,
                                           const ActuatorLimits& limits, int threads = 0,
                                           const std::vector<std::string>& extra_joints = {});

// The Jacobian columns srm_velocity_capability() uses, for one sample: one per active
// chain joint (header order) then one per extra joint, with the matching speed limits.
// Exposed so a planner and the tests use the same definition.
struct CapabilityColumns {
  SrmBinding binding;
  std::vector<int> chain_cols;    // columns of point_jacobian() (chain order) of the active joints
  std::vector<int> extra_joints;  // Model::joints indices
  std::vector<double> extra_sign; // +1 (moves the chain) or -1 (support joint)
  VecX v_max;                     // chain_cols then extra_joints
  int size() const { return static_cast<int>(v_max.size()); }
};
CapabilityColumns capability_columns(const Model& model, const SparseReachableMap& map, const ActuatorLimits& limits,
                                     const std::vector<std::string>& extra_joints = {});
// J (3 x columns.size()) of the configuration q, world frame.
Jacobian3X capability_jacobian(const Model& model, const CapabilityColumns& columns, const VecX& q,
                               KinematicsData& data);

}  // namespace throwmap
