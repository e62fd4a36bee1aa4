#include "throwmap/velocity_capability.hpp"

#include <glpk.h>

#include <Eigen/SVD>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"

namespace throwmap {

const char* to_string(CapabilityStatus status) {
  switch (status) {
    case CapabilityStatus::kOptimal: return "optimal";
    case CapabilityStatus::kInfeasible: return "infeasible";
    case CapabilityStatus::kUnbounded: return "unbounded";
    case CapabilityStatus::kFailed: return "failed";
  }
  return "failed";
}

namespace {

constexpr double kMinDirectionNorm = 1e-12;
// A perpendicular row whose singular value is below this fraction of |J diag(v_max)|
// is round-off: the hand can move along d with it violated by at most that fraction.
constexpr double kRankTolerance = 1e-10;

// Validates the input and returns d / |d|.
Vec3 check_input(const Jacobian3X& J, const VecX& v_max, const Vec3& d, Eigen::Index n) {
  if (J.cols() != n)
    throw InputError("jacobian", "must have " + std::to_string(n) + " columns, got " + std::to_string(J.cols()));
  if (!J.allFinite()) throw InputError("jacobian", "entries must be finite");
  if (v_max.size() != n)
    throw InputError("v_max", "must have " + std::to_string(n) + " entries, got " + std::to_string(v_max.size()));
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(v_max[i]) || !(v_max[i] > 0.0))
      throw InputError("v_max", "entry " + std::to_string(i) + " must be finite and > 0");
  if (!d.allFinite()) throw InputError("direction", "must be finite");
  const double norm = d.norm();
  if (!(norm >= kMinDirectionNorm)) throw InputError("direction", "must be a non-zero vector");
  return d / norm;
}

glp_prob* as_lp(void* p) { return static_cast<glp_prob*>(p); }

}  // namespace

double capability_upper_bound(const Jacobian3X& J, const VecX& v_max, const Vec3& d) {
  if (J.cols() == 0) throw InputError("jacobian", "must have at least one column");
  const Vec3 u = check_input(J, v_max, d, J.cols());
  return ((u.transpose() * J).cwiseAbs().transpose().array() * v_max.array()).sum();
}

VelocityCapability::VelocityCapability(int n) : n_(n) {
  if (n < 1) throw InputError("joints", "the velocity capability needs at least one joint");
  glp_term_out(GLP_OFF);
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  glp_add_rows(lp, 2);
  for (int r = 1; r <= 2; ++r) glp_set_row_bnds(lp, r, GLP_FX, 0.0, 0.0);
  glp_add_cols(lp, n);
  for (int c = 1; c <= n; ++c) glp_set_col_bnds(lp, c, GLP_DB, -1.0, 1.0);
  lp_ = lp;
  owner_ = std::this_thread::get_id();
  ind_.assign(3, 0);
  val_.assign(3, 0.0);
}

VelocityCapability::~VelocityCapability() {
  if (lp_ == nullptr) return;
  // GLPK's memory lives in a thread-local environment: free it where it was allocated.
  TM_ASSERT(owner_ == std::this_thread::get_id());
  glp_delete_prob(as_lp(lp_));
}

VelocityCapability::VelocityCapability(VelocityCapability&& other) noexcept
    : n_(other.n_), lp_(other.lp_), owner_(other.owner_), ind_(std::move(other.ind_)), val_(std::move(other.val_)) {
  other.lp_ = nullptr;
}

VelocityCapability& VelocityCapability::operator=(VelocityCapability&& other) noexcept {
  if (this != &other) {
    if (lp_ != nullptr) {
      TM_ASSERT(owner_ == std::this_thread::get_id());
      glp_delete_prob(as_lp(lp_));
    }
    n_ = other.n_;
    lp_ = other.lp_;
    owner_ = other.owner_;
    ind_ = std::move(other.ind_);
    val_ = std::move(other.val_);
    other.lp_ = nullptr;
  }
  return *this;
}

void VelocityCapability::reset() {
  TM_ASSERT(lp_ != nullptr && owner_ == std::this_thread::get_id());
  glp_std_basis(as_lp(lp_));
}

CapabilityResult VelocityCapability::solve(const Jacobian3X& J, const VecX& v_max, const Vec3& d) {
  TM_ASSERT(lp_ != nullptr && owner_ == std::this_thread::get_id());
  const Vec3 u = check_input(J, v_max, d, n_);
  // An orthonormal pair perpendicular to u, from the axis least aligned with it.
  Eigen::Index least;
  u.cwiseAbs().minCoeff(&least);
  const Vec3 e1 = u.cross(Vec3::Unit(least)).normalized();
  const Vec3 e2 = u.cross(e1);

  glp_prob* lp = as_lp(lp_);
  // Scaled columns a_i = J_i v_max_i (u_i = qd_i / v_max_i) and their components
  // perpendicular to u, M (2 x n). Its rows are rotated onto M's left singular vectors:
  // a direction whose singular value is round-off (d in the span of fewer columns, a
  // singular pose) is a dependent row and is dropped, or the LP would read the
  // round-off as a constraint and pin the rates to 0.
  Eigen::Matrix<double, 3, Eigen::Dynamic> A = J * v_max.asDiagonal();
  Eigen::Matrix<double, 2, Eigen::Dynamic> M(2, n_);
  M.row(0) = e1.transpose() * A;
  M.row(1) = e2.transpose() * A;
  // SVD of M itself (M M^T would square the round-off up to 1e-8 of the largest value).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU);
  const double ref = A.norm();
  Eigen::Matrix<double, 2, Eigen::Dynamic> R(2, n_);
  for (int k = 0; k < 2; ++k) {
    if (svd.singularValues()[k] > kRankTolerance * ref)
      R.row(k) = svd.matrixU().col(k).transpose() * M;
    else
      R.row(k).setZero();
  }
  for (int c = 0; c < n_; ++c) {
    glp_set_obj_coef(lp, c + 1, u.dot(A.col(c)));
    // Only non-zeros go to GLPK (it stores none).
    int len = 0;
    for (int k = 0; k < 2; ++k) {
      if (R(k, c) == 0.0) continue;
      ++len;
      ind_[static_cast<std::size_t>(len)] = k + 1;
      val_[static_cast<std::size_t>(len)] = R(k, c);
    }
    glp_set_mat_col(lp, c + 1, len, ind_.data(), val_.data());
  }

  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;
  parm.meth = GLP_DUALP;  // measured: 4.9 us warm vs 5.6 us primal (bench_capability)
  parm.pricing = GLP_PT_STD;
  parm.it_lim = 100 * (n_ + 2);  // a 2-row LP needs a handful of pivots; never hang
  int rc = glp_simplex(lp, &parm);
  if (rc != 0 && rc != GLP_EITLIM) {
    // The warm-start basis became singular or ill-conditioned for the new matrix: the
    // standard basis (all rows basic) is always valid.
    glp_std_basis(lp);
    rc = glp_simplex(lp, &parm);
  }

  CapabilityResult result;
  result.qd = VecX::Zero(n_);
  if (rc != 0) {
    glp_std_basis(lp);  // don't warm-start the next solve from a failed one
    result.status = CapabilityStatus::kFailed;
    return result;
  }
  switch (glp_get_status(lp)) {
    case GLP_OPT: result.status = CapabilityStatus::kOptimal; break;
    case GLP_NOFEAS: result.status = CapabilityStatus::kInfeasible; return result;
    case GLP_UNBND: result.status = CapabilityStatus::kUnbounded; return result;
    default:
      glp_std_basis(lp);
      result.status = CapabilityStatus::kFailed;
      return result;
  }
  for (int c = 0; c < n_; ++c) result.qd[c] = glp_get_col_prim(lp, c + 1) * v_max[c];
  // qd = 0 is feasible, so the optimum is >= 0; a tiny negative is solver round-off.
  result.speed = std::max(0.0, glp_get_obj_val(lp));
  return result;
}

// ---- over a map --------------------------------------------------------------------------

CapabilityColumns capability_columns(const Model& model, const SparseReachableMap& map, const ActuatorLimits& limits,
                                     const std::vector<std::string>& extra_joints) {
  CapabilityColumns out;
  out.binding = bind_srm(model, map.header);
  if (limits.max_velocity.size() != model.nq())
    throw InputError("limits", "max_velocity must have one entry per movable joint (" + std::to_string(model.nq()) +
                                   "), got " + std::to_string(limits.max_velocity.size()));
  const Chain& chain = out.binding.chain;
  std::vector<double> v;
  auto speed_limit = [&](int qi, const std::string& name, const char* field) {
    const double vm = limits.max_velocity[qi];
    if (!std::isfinite(vm) || !(vm > 0.0))
      throw InputError(field, "joint '" + name + "' has no known speed limit (max_velocity must be > 0)");
    return vm;
  };
  // Active joints on the chain, in header order (static chain joints do not move).
  for (std::size_t k = 0; k < out.binding.active_q.size(); ++k) {
    const int qi = out.binding.active_q[k];
    const auto it = std::find(chain.q_indices.begin(), chain.q_indices.end(), qi);
    if (it == chain.q_indices.end()) continue;
    out.chain_cols.push_back(static_cast<int>(it - chain.q_indices.begin()));
    v.push_back(speed_limit(qi, map.header.active[k].name, "limits"));
  }
  // Joints between the root and the chain tip: an extra one there moves the chain.
  std::vector<int> above;
  for (int l = chain.tip_link; l >= 0; l = model.links[static_cast<std::size_t>(l)].parent_link) {
    const int j = model.links[static_cast<std::size_t>(l)].parent_joint;
    if (j >= 0) above.push_back(j);
  }
  for (const auto& name : extra_joints) {
    const auto j = model.find_joint(name);
    if (!j) throw InputError("extra_joints", "unknown joint '" + name + "'");
    const Joint& joint = model.joints[static_cast<std::size_t>(*j)];
    if (!joint.movable()) throw InputError("extra_joints", "joint '" + name + "' is fixed");
    if (std::find(out.extra_joints.begin(), out.extra_joints.end(), *j) != out.extra_joints.end())
      throw InputError("extra_joints", "joint '" + name + "' is listed twice");
    const auto cq = std::find(chain.q_indices.begin(), chain.q_indices.end(), joint.q_index);
    if (cq != chain.q_indices.end() &&
        std::find(out.chain_cols.begin(), out.chain_cols.end(), static_cast<int>(cq - chain.q_indices.begin())) !=
            out.chain_cols.end())
      throw InputError("extra_joints", "joint '" + name + "' is already an active joint of the map");
    out.extra_joints.push_back(*j);
    out.extra_sign.push_back(std::find(above.begin(), above.end(), *j) != above.end() ? 1.0 : -1.0);
    v.push_back(speed_limit(joint.q_index, name, "extra_joints"));
  }
  if (v.empty()) throw InputError("active_joints", "the map has no active joint on its chain");
  out.v_max = Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
  return out;
}

namespace {

void fill_jacobian(const Model& model, const CapabilityColumns& columns, const KinematicsData& data, Jacobian3X& J) {
  const Chain& chain = columns.binding.chain;
  const Vec3 p_WP = chain_point(chain, data);
  const Jacobian3X Jc = point_jacobian(model, chain, data);
  Eigen::Index c = 0;
  for (int col : columns.chain_cols) J.col(c++) = Jc.col(col);
  for (std::size_t k = 0; k < columns.extra_joints.size(); ++k) {
    const Joint& joint = model.joints[static_cast<std::size_t>(columns.extra_joints[k])];
    // The joint frame is the child link frame (as in geometric_jacobian).
    const Iso3& X_WC = data.X_WL[static_cast<std::size_t>(joint.child_link)];
    const Vec3 a_W = X_WC.linear() * joint.axis;
    const Vec3 v = joint.type == JointType::kPrismatic ? a_W : Vec3(a_W.cross(p_WP - X_WC.translation()));
    J.col(c++) = columns.extra_sign[k] * v;
  }
}

}  // namespace

Jacobian3X capability_jacobian(const Model& model, const CapabilityColumns& columns, const VecX& q,
                               KinematicsData& data) {
  update_kinematics(model, q, data);
  Jacobian3X J(3, columns.size());
  fill_jacobian(model, columns, data, J);
  return J;
}

std::vector<float> srm_velocity_capability(const Model& model, const SparseReachableMap& map, const Vec3& d_W,
                                           const ActuatorLimits& limits, int threads,
                                           const std::vector<std::string>& extra_joints) {
  if (!d_W.allFinite() || !(d_W.norm() >= kMinDirectionNorm))
    throw InputError("direction", "must be a finite, non-zero vector");
  const CapabilityColumns columns = capability_columns(model, map, limits, extra_joints);
  const std::size_t n = map.size();
  std::vector<float> out(n, 0.0f);
  if (n == 0) return out;

  // Fixed chunks, each starting from GLPK's standard basis: a sample's value depends on
  // its chunk only, never on which thread ran it or how many there are.
  constexpr std::size_t kChunk = 2048;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  unsigned t = threads > 0 ? static_cast<unsigned>(threads) : std::max(1u, std::thread::hardware_concurrency());
  t = static_cast<unsigned>(std::min<std::size_t>(t, chunks));
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;

  auto work = [&] {
    try {
      VelocityCapability lp(columns.size());
      KinematicsData data(model);
      Jacobian3X J(3, columns.size());
      for (std::size_t c = next.fetch_add(1); c < chunks; c = next.fetch_add(1)) {
        lp.reset();
        const std::size_t end = std::min(n, (c + 1) * kChunk);
        for (std::size_t i = c * kChunk; i < end; ++i) {
          update_kinematics(model, srm_configuration(columns.binding, map.joints(i)), data);
          fill_jacobian(model, columns, data, J);
          const CapabilityResult r = lp.solve(J, columns.v_max, d_W);
          out[i] = r.ok() ? static_cast<float>(r.speed) : 0.0f;
        }
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!error) error = std::current_exception();
      next.store(chunks);
    }
    // This thread's GLPK environment (its problem is gone by now).
    glp_free_env();
  };
  // Always worker threads (never the caller's): glp_free_env() must not free an
  // environment the caller may still use.
  std::vector<std::thread> pool;
  pool.reserve(t);
  for (unsigned k = 0; k < t; ++k) pool.emplace_back(work);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace throwmap
