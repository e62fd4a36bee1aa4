#include "throwmap/line_optimizer.hpp"

#include <glpk.h>

#include <Eigen/SVD>

#include <algorithm>
#include <initializer_list>
#include <cmath>
#include <limits>
#include <optional>

#include "throwmap/error.hpp"

namespace throwmap {

const char* to_string(LineOptimizerStatus status) {
  switch (status) {
    case LineOptimizerStatus::kOk: return "ok";
    case LineOptimizerStatus::kSingular: return "singular";
    case LineOptimizerStatus::kRejectedStart: return "rejected_start";
  }
  return "?";
}

namespace {

using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using MatX = Eigen::MatrixXd;

std::size_t uz(Eigen::Index i) { return static_cast<std::size_t>(i); }

VecX chain_values(const VecX& q, const std::vector<int>& idx) {
  VecX c(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t j = 0; j < idx.size(); ++j) c[static_cast<Eigen::Index>(j)] = q[idx[j]];
  return c;
}
void set_chain_values(VecX& q, const std::vector<int>& idx, const VecX& c) {
  for (std::size_t j = 0; j < idx.size(); ++j) q[idx[j]] = c[static_cast<Eigen::Index>(j)];
}

// The line's poses and everything the LP linearises about them.
struct LineState {
  std::vector<VecX> q;           // full model
  Vec3 delta = Vec3::Zero();
  Vec3 V = Vec3::Zero();         // V_e(delta)
  double velocity_ratio = 0, torque_ratio = 0, ratio = 0;
  double jerk = 0;   // mean over the line of sum_i |c'''_i| jerk_scale_i
  double merit = 0;  // ratio + jerk_weight jerk: what an accepted step lowers
  bool slow = true;  // the entry keeps the hand's speed along V_e at or below |V_e|
};

class Problem {
 public:
  Problem(const Model& model, const Chain& chain, const Vec3& p_0, const LineVelocity& velocity, double T_r,
          const LineDynamics& dyn, const LineOptimizerOptions& o, KinematicsData& data, const LineProximity& proximity)
      : model_(model), chain_(chain), p_0_(p_0), velocity_(velocity), T_r_(T_r), dyn_(dyn), o_(o), data_(data),
        nc_(static_cast<Eigen::Index>(chain.q_indices.size())), proximity_(proximity) {
    lower_.resize(nc_);
    upper_.resize(nc_);
    for (Eigen::Index i = 0; i < nc_; ++i) {
      const Joint& J = model.q_joint(chain.q_indices[uz(i)]);
      lower_[i] = J.lower;
      upper_[i] = J.upper;
    }
    without_ball_ = dyn.with_ball;
    without_ball_.payload = PointMass{};
    K_ = o.entry_points;
    S_ = o.stop_points;
    // Which chain joints move each link: joint c moves the links below its child.
    affects_.assign(model.links.size(), std::vector<char>(uz(nc_), 0));
    for (std::size_t l = 0; l < model.links.size(); ++l)
      for (int up = static_cast<int>(l); up >= 0; up = model.links[uz(up)].parent_link)
        for (Eigen::Index c = 0; c < nc_; ++c)
          if (model.joints[uz(chain.joints[uz(c)])].child_link == up) affects_[l][uz(c)] = 1;
  }

  // d p_W / d c for a world point fixed to `link`, from updated kinematics.
  Mat3X link_point_jacobian(int link, const Vec3& p_W) const {
    Mat3X J = Mat3X::Zero(3, nc_);
    for (Eigen::Index c = 0; c < nc_; ++c) {
      if (!affects_[uz(link)][uz(c)]) continue;
      const Joint& joint = model_.joints[uz(chain_.joints[uz(c)])];
      const Iso3& X_WC = data_.X_WL[uz(joint.child_link)];
      const Vec3 a_W = X_WC.linear() * joint.axis;
      J.col(c) = joint.type == JointType::kPrismatic ? a_W : Vec3(a_W.cross(p_W - X_WC.translation()));
    }
    return J;
  }

  // Pose n is line point n - K: the first K poses are the entry, the last S the stop,
  // both off the line; P_ poses in all.
  bool on_line(int n) const { return n >= K_ && n < P_ - S_; }
  Vec3 target(const LineState& st, int n) const {
    return p_0_ + st.delta + static_cast<double>(n - K_) * T_r_ * st.V;
  }
  // The torque share at pose n: the entry's up to and including L_d(0), the stop's from
  // L_d(N) on, the line's between.
  double torque_share(int n) const {
    if (K_ > 0 && n <= K_) return o_.entry_torque_share;
    if (S_ > 0 && n >= P_ - 1 - S_) return o_.stop_torque_share;
    return o_.torque_share;
  }
  // Poses with a torque row: all whose neighbours are known (at rest before an entry's
  // first pose and after a stop's last one).
  int first_torque_point() const { return K_ > 0 ? 0 : 1; }
  int last_torque_point() const { return S_ > 0 ? P_ - 1 : P_ - 2; }
  // The neighbours of pose n, at rest beyond an entry or a stop.
  int before(int n) const { return std::max(n - 1, 0); }
  int after(int n) const { return std::min(n + 1, P_ - 1); }
  // Third differences c_{n+2} - 3 c_{n+1} + 3 c_n - c_{n-1}, n from first_jerk_point()
  // to last_jerk_point(); an entry starts from rest (c_k = c_0 for k < 0) and a stop ends
  // at rest (c_k = c_{P-1} for k >= P), so those starts and ends count too.
  int first_jerk_point() const { return K_ > 0 ? -1 : 1; }
  int last_jerk_point() const { return S_ > 0 ? P_ - 1 : P_ - 3; }
  int jerk_points() const { return std::max(1, last_jerk_point() - first_jerk_point() + 1); }
  // Weights (pose, w) on poses k clamped into 0..P-1 (at rest beyond the ends), the
  // weights of poses that clamp to the same one summed.
  std::vector<std::pair<int, double>> clamped_stencil(std::initializer_list<std::pair<int, double>> terms) const {
    std::vector<std::pair<int, double>> w;
    for (const auto& [pose, c] : terms) {
      const int k = std::clamp(pose, 0, P_ - 1);
      const auto same = std::find_if(w.begin(), w.end(), [k](const auto& e) { return e.first == k; });
      if (same != w.end())
        same->second += c;
      else
        w.emplace_back(k, c);
    }
    return w;
  }
  std::vector<std::pair<int, double>> jerk_stencil(int n) const {
    return clamped_stencil({{n + 2, 1.0}, {n + 1, -3.0}, {n, 3.0}, {n - 1, -1.0}});
  }

  // V_e at the state's shift; false where no launch reaches the target.
  bool set_velocity(LineState& st) const {
    const std::optional<Vec3> V = velocity_(st.delta);
    if (!V || !V->allFinite()) return false;
    st.V = *V;
    return true;
  }
  // dV_e / d delta by central differences (1 mm), zero where a side has no launch.
  Eigen::Matrix3d velocity_gradient(const LineState& st) const {
    constexpr double h = 1e-3;
    Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const std::optional<Vec3> plus = velocity_(st.delta + h * Vec3::Unit(k));
      const std::optional<Vec3> minus = velocity_(st.delta - h * Vec3::Unit(k));
      if (plus && minus) G.col(k) = (*plus - *minus) / (2 * h);
    }
    return G;
  }

  // Gauss-Newton (minimum norm) onto each point; false if a point cannot be reached.
  bool project(LineState& st) {
    P_ = static_cast<int>(st.q.size());
    for (std::size_t n = 0; n < st.q.size(); ++n) {
      VecX& q = st.q[n];
      if (!on_line(static_cast<int>(n))) {
        if (!q.allFinite() || !model_.within_limits(q, 1e-9)) return false;
        continue;
      }
      bool reached = false;
      for (int it = 0; it < 30; ++it) {
        update_kinematics(model_, q, data_);
        const Vec3 e = target(st, static_cast<int>(n)) - chain_point(chain_, data_);
        if (e.norm() <= o_.tolerance) {
          reached = true;
          break;
        }
        const Mat3X J = point_jacobian(model_, chain_, data_);
        const Eigen::JacobiSVD<MatX> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
        if (svd.singularValues().size() < 3 || svd.singularValues()[2] < 1e-4) return false;
        set_chain_values(q, chain_.q_indices, chain_values(q, chain_.q_indices) + svd.solve(e));
      }
      if (!reached || !q.allFinite() || !model_.within_limits(q, 1e-9)) return false;
    }
    return true;
  }

  // The servo's cubic reference has, at pose n, the central difference as its velocity and
  // two one-sided accelerations (throw_feasibility.cpp): side 0 the end of the period
  // before, (-c_{n-2} + 4 c_{n-1} - 5 c_n + 2 c_{n+1}) / T_r^2, side 1 the start of the one
  // after, (2 c_{n-1} - 5 c_n + 4 c_{n+1} - c_{n+2}) / T_r^2; neighbours at rest beyond
  // an entry or a stop.
  std::vector<std::pair<int, double>> acceleration_stencil(int n, int side) const {
    const int s = side == 0 ? 1 : -1;  // mirror images of each other
    return clamped_stencil({{n - 2 * s, -1.0}, {n - s, 4.0}, {n, -5.0}, {n + s, 2.0}});
  }

  // A side is judged where its stencil stays on known poses: beyond an entry's first pose
  // and a stop's last one the arm is at rest; without them the neighbours are unknown.
  bool side_known(int n, int side) const { return side == 0 ? (K_ > 0 || n >= 2) : (S_ > 0 || n + 2 <= P_ - 1); }

  VecX torque(const LineState& st, std::size_t n, int side) {
    const VecX& q = st.q[n];
    const VecX& q_b = st.q[uz(before(static_cast<int>(n)))];
    const VecX& q_a = st.q[uz(after(static_cast<int>(n)))];
    const VecX qd = (q_a - q_b) / (2 * T_r_);
    VecX qdd = VecX::Zero(q.size());
    for (const auto& [k, w] : acceleration_stencil(static_cast<int>(n), side)) qdd += w * st.q[uz(k)];
    qdd /= T_r_ * T_r_;
    const bool held = static_cast<int>(n) <= dyn_.release_point;
    const VecX tau = inverse_dynamics(model_, q, qd, qdd, held ? dyn_.with_ball : without_ball_, data_);
    VecX tc = chain_values(tau, chain_.q_indices);
    tc += dyn_.armature.cwiseProduct(chain_values(qdd, chain_.q_indices));
    return tc;
  }

  void evaluate(LineState& st) {
    P_ = static_cast<int>(st.q.size());
    st.velocity_ratio = st.torque_ratio = 0;
    const VecX scale = T_r_ * dyn_.v_max;
    for (std::size_t n = 1; n < st.q.size(); ++n) {
      const VecX dq = chain_values(st.q[n], chain_.q_indices) - chain_values(st.q[n - 1], chain_.q_indices);
      st.velocity_ratio = std::max(st.velocity_ratio, dq.cwiseQuotient(scale).cwiseAbs().maxCoeff());
    }
    double torque_share_ratio = 0;
    for (std::size_t n = uz(first_torque_point()); static_cast<int>(n) <= last_torque_point(); ++n) {
      double r = 0;
      for (int side = 0; side < 2; ++side)
        if (side_known(static_cast<int>(n), side))
          r = std::max(r, torque(st, n, side).cwiseQuotient(dyn_.tau_max).cwiseAbs().maxCoeff());
      st.torque_ratio = std::max(st.torque_ratio, r);
      torque_share_ratio = std::max(torque_share_ratio, r / torque_share(static_cast<int>(n)));
    }
    st.ratio = std::max(st.velocity_ratio / o_.speed_share, torque_share_ratio);
    // The paper's entry condition, u . (p_n - p_{n-1}) <= |V_e| T_r up to L_d(0).
    st.slow = true;
    if (K_ > 0) {
      const Vec3 u = st.V.normalized();
      Vec3 prev = Vec3::Zero();
      for (int n = 0; n <= K_ && n < static_cast<int>(st.q.size()); ++n) {
        update_kinematics(model_, st.q[uz(n)], data_);
        const Vec3 p = chain_point(chain_, data_);
        if (n > 0 && u.dot(p - prev) > st.V.norm() * T_r_ * (1 + 1e-6)) st.slow = false;
        prev = p;
      }
    }
    st.jerk = 0;
    const int P = static_cast<int>(st.q.size());
    if (o_.jerk_weight > 0 && P > 3) {
      if (jerk_scale_.size() == 0) jerk_scale_ = inertia_scale(st);
      for (int n = first_jerk_point(); n <= last_jerk_point(); ++n) {
        VecX j3 = VecX::Zero(nc_);
        for (const auto& [k, w] : jerk_stencil(n)) j3 += w * chain_values(st.q[uz(k)], chain_.q_indices);
        st.jerk += j3.cwiseProduct(jerk_scale_).cwiseAbs().sum();
      }
      st.jerk /= jerk_points();
    }
    st.merit = st.ratio + o_.jerk_weight * st.jerk;
  }

  // Per joint, its own inertia (M + J_a)_ii averaged over the poses, over T_r^2 tau_max:
  // fixed for a run so that the LP and the merit measure jerk alike.
  VecX inertia_scale(const LineState& st) {
    VecX sum = VecX::Zero(nc_);
    DynamicsOptions inertia_only = dyn_.with_ball;
    inertia_only.gravity = 0.0;
    const VecX zero = VecX::Zero(model_.nq());
    for (const VecX& q : st.q)
      for (Eigen::Index i = 0; i < nc_; ++i) {
        VecX e = zero;
        e[chain_.q_indices[uz(i)]] = 1.0;
        sum[i] += inverse_dynamics(model_, q, zero, e, inertia_only, data_)[chain_.q_indices[uz(i)]];
      }
    const VecX I = sum / static_cast<double>(st.q.size()) + dyn_.armature;
    return I.cwiseQuotient(dyn_.tau_max) / (T_r_ * T_r_);
  }

  // One LP about st within trust radius r: the new (unprojected) state, or false.
  bool step(const LineState& st, double r, LineState& next) {
    const int P = static_cast<int>(st.q.size());
    const int nc = static_cast<int>(nc_);
    // Columns: d (P nc), delta (3), t, then one jerk bound per interior triple and joint.
    const int n_d = P * nc, col_delta = n_d + 1, col_t = n_d + 4;
    const int n_jerk_points = std::max(0, last_jerk_point() - first_jerk_point() + 1);
    const int n_jerk = o_.jerk_weight > 0 ? n_jerk_points * nc : 0, col_jerk = n_d + 5;
    const int n_cols = n_d + 4 + n_jerk;
    auto col = [&](int n, int i) { return 1 + n * nc + i; };
    glp_prob* lp = lp_for(n_cols);
    std::vector<VecX> c(uz(P));
    for (int n = 0; n < P; ++n) c[uz(n)] = chain_values(st.q[uz(n)], chain_.q_indices);
    // Joint steps: the trust region intersected with the joint range (less the margin),
    // never excluding d = 0 (a start inside the margin may stay where it is).
    for (int n = 0; n < P; ++n)
      for (int i = 0; i < nc; ++i) {
        double lo = -r, hi = r;
        if (std::isfinite(lower_[i])) lo = std::max(lo, std::min(0.0, lower_[i] + o_.limit_margin - c[uz(n)][i]));
        if (std::isfinite(upper_[i])) hi = std::min(hi, std::max(0.0, upper_[i] - o_.limit_margin - c[uz(n)][i]));
        glp_set_col_bnds(lp, col(n, i), lo < hi ? GLP_DB : GLP_FX, lo, hi);
      }
    for (int k = 0; k < 3; ++k) {
      const double rp = o_.shift_per_radian * r;
      const double lo = std::min(0.0, std::max(-rp, -o_.max_shift - st.delta[k]));
      const double hi = std::max(0.0, std::min(rp, o_.max_shift - st.delta[k]));
      glp_set_col_bnds(lp, col_delta + k, lo < hi ? GLP_DB : GLP_FX, lo, hi);
    }
    glp_set_col_bnds(lp, col_t, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(lp, col_t, 1.0);
    for (int k = 0; k < n_jerk; ++k) {
      glp_set_col_bnds(lp, col_jerk + k, GLP_LO, 0.0, 0.0);
      glp_set_obj_coef(lp, col_jerk + k, o_.jerk_weight / jerk_points());
    }

    // Rows in the same order every step: the first step adds them, later steps rewrite
    // their coefficients and bounds, and the simplex warm-starts from the last basis.
    int row = 0;
    auto add_row = [&](int type, double bound, const std::vector<std::pair<int, double>>& terms) {
      ++row;
      if (row > glp_get_num_rows(lp)) glp_add_rows(lp, 1);
      glp_set_row_bnds(lp, row, type, bound, bound);
      ind_.assign(1, 0);
      val_.assign(1, 0.0);
      for (const auto& [cl, v] : terms) {
        ind_.push_back(cl);
        val_.push_back(v);
      }
      glp_set_mat_row(lp, row, static_cast<int>(terms.size()), ind_.data(), val_.data());
    };
    std::vector<std::pair<int, double>> terms;
    // On the line: target_n(delta) = p_0 + delta + n T_r V_e(delta), linearised:
    // J_n d_n - (I + n T_r G) d_delta = target_n - p(c_n), G = dV_e / d delta.
    const Eigen::Matrix3d G = velocity_gradient(st);
    std::vector<Mat3X> J_of(uz(P));
    std::vector<Vec3> p_of(uz(P));
    for (int n = 0; n < P; ++n) {
      update_kinematics(model_, st.q[uz(n)], data_);
      p_of[uz(n)] = chain_point(chain_, data_);
      J_of[uz(n)] = point_jacobian(model_, chain_, data_);
    }
    for (int n = K_; n < P - S_; ++n) {
      const Eigen::Matrix3d B = Eigen::Matrix3d::Identity() + static_cast<double>(n - K_) * T_r_ * G;
      const Vec3 e = target(st, n) - p_of[uz(n)];
      const Mat3X& J = J_of[uz(n)];
      for (int k = 0; k < 3; ++k) {
        terms.clear();
        for (int i = 0; i < nc; ++i) terms.emplace_back(col(n, i), J(k, i));
        for (int m = 0; m < 3; ++m)
          if (B(k, m) != 0.0) terms.emplace_back(col_delta + m, -B(k, m));
        add_row(GLP_FX, e[k], terms);
      }
    }
    // Speed, scaled by the bound: +-(c_n - c_{n-1} + d_n - d_{n-1}) / (a_v T_r v) <= t.
    for (int n = 1; n < P; ++n)
      for (int i = 0; i < nc; ++i) {
        const double sc = 1.0 / (o_.speed_share * T_r_ * dyn_.v_max[i]);
        const double dc = (c[uz(n)][i] - c[uz(n - 1)][i]) * sc;
        for (const double sign : {1.0, -1.0})
          add_row(GLP_UP, -sign * dc, {{col(n, i), sign * sc}, {col(n - 1, i), -sign * sc}, {col_t, -1.0}});
      }
    // Torque on both sides of each pose, scaled:
    // +-(tau_n + A_n (stencil of d) / T_r^2) / (a_tau tau_max) <= t, A_n = M(q_n) + J_a on
    // the chain, M by unit accelerations without gravity.
    DynamicsOptions inertia_only = dyn_.with_ball;
    inertia_only.gravity = 0.0;
    for (int n = first_torque_point(); n <= last_torque_point(); ++n) {
      MatX A(nc, nc);
      const VecX zero = VecX::Zero(model_.nq());
      for (int j = 0; j < nc; ++j) {
        VecX e = zero;
        e[chain_.q_indices[uz(j)]] = 1.0;
        if (n > dyn_.release_point) inertia_only.payload = PointMass{};
        A.col(j) = chain_values(inverse_dynamics(model_, st.q[uz(n)], zero, e, inertia_only, data_), chain_.q_indices);
      }
      A.diagonal() += dyn_.armature;
      const double k2 = 1.0 / (T_r_ * T_r_);
      for (int side = 0; side < 2; ++side) {
        if (!side_known(n, side)) continue;
        const VecX tau = torque(st, uz(n), side);
        const auto stencil = acceleration_stencil(n, side);
        for (int i = 0; i < nc; ++i) {
          const double sc = 1.0 / (torque_share(n) * dyn_.tau_max[i]);
          for (const double sign : {1.0, -1.0}) {
            terms.clear();
            for (int j = 0; j < nc; ++j) {
              const double a = sign * sc * A(i, j) * k2;
              for (const auto& [k, w] : stencil) terms.emplace_back(col(k, j), a * w);
            }
            terms.emplace_back(col_t, -1.0);
            add_row(GLP_UP, -sign * sc * tau[i], terms);
          }
        }
      }
    }
    // Jerk, as the change of each joint's own inertial torque from point n to n + 1 in
    // units of its peak torque: s >= +-(c + d)'''_n jerk_scale_i, penalised in the
    // objective. A position servo lags a changing acceleration, and the lag comes back as
    // extra torque; an LP optimum alone sits on vertices whose accelerations zig-zag.
    for (int n = first_jerk_point(); n_jerk > 0 && n <= last_jerk_point(); ++n) {
      const auto stencil = jerk_stencil(n);
      for (int i = 0; i < nc; ++i) {
        const double sc = jerk_scale_[i];
        double j3 = 0;
        for (const auto& [k, w] : stencil) j3 += w * c[uz(k)][i] * sc;
        const int cj = col_jerk + (n - first_jerk_point()) * nc + i;
        for (const double sign : {1.0, -1.0}) {
          terms.clear();
          for (const auto& [k, w] : stencil) terms.emplace_back(col(k, i), sign * w * sc);
          terms.emplace_back(cj, -1.0);
          add_row(GLP_UP, -sign * j3, terms);
        }
      }
    }
    // The entry's hand speed along V_e, linearised: u . (p_n - p_{n-1} + J_n d_n -
    // J_{n-1} d_{n-1}) <= |V_e| T_r for n = 1..K; free rows while the state breaks it
    // (a start that is not slow may still be improved, and is judged by the caller).
    const Vec3 u = st.V.normalized();
    for (int n = 1; n <= K_ && n < P; ++n) {
      terms.clear();
      for (int i = 0; i < nc; ++i) {
        terms.emplace_back(col(n, i), u.dot(J_of[uz(n)].col(i)));
        terms.emplace_back(col(n - 1, i), -u.dot(J_of[uz(n - 1)].col(i)));
      }
      add_row(st.slow ? GLP_UP : GLP_FR, st.V.norm() * T_r_ - u.dot(p_of[uz(n)] - p_of[uz(n - 1)]), terms);
    }
    // Clearance (TrajOpt's signed-distance constraint, linearised): for the nearest pairs
    // of each pose, n . (J_a(p_a) - J_b(p_b)) d_n >= min(dist, clearance) - dist, so a
    // step keeps every near pair at least as clear as now or at the clearance. A fixed
    // number of slots per pose (free rows when unused) keeps the LP's shape for the warm start.
    for (int n = 0; n < P; ++n) {
      std::vector<PairProximity> near;
      if (proximity_) near = proximity_(st.q[uz(n)]);
      update_kinematics(model_, st.q[uz(n)], data_);
      int used = 0;
      for (int slot = 0; slot < o_.proximity_slots; ++slot) {
        terms.clear();
        while (used < static_cast<int>(near.size()) && near[uz(used)].n_W.squaredNorm() == 0.0) ++used;
        if (used >= static_cast<int>(near.size())) {
          add_row(GLP_FR, 0.0, terms);
          continue;
        }
        const PairProximity& pp = near[uz(used++)];
        const Eigen::RowVectorXd g =
            pp.n_W.transpose() * (link_point_jacobian(pp.link_a, pp.p_WA) - link_point_jacobian(pp.link_b, pp.p_WB));
        for (int i = 0; i < nc; ++i)
          if (g[i] != 0.0) terms.emplace_back(col(n, i), g[i]);
        add_row(GLP_LO, std::min(pp.distance, o_.clearance) - pp.distance, terms);
      }
    }
    TM_ASSERT(row == glp_get_num_rows(lp));
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF;
    parm.meth = GLP_DUALP;
    glp_scale_prob(lp, GLP_SF_AUTO);
    int rc = glp_simplex(lp, &parm);
    if (rc == GLP_EBADB || rc == GLP_ESING || rc == GLP_ECOND) {
      glp_adv_basis(lp, 0);  // the warm basis no longer factorises: start afresh
      rc = glp_simplex(lp, &parm);
    }
    const bool ok = rc == 0 && glp_get_status(lp) == GLP_OPT;
    if (ok) {
      next = st;
      for (int n = 0; n < P; ++n) {
        VecX d(nc);
        for (int i = 0; i < nc; ++i) d[i] = glp_get_col_prim(lp, col(n, i));
        set_chain_values(next.q[uz(n)], chain_.q_indices, c[uz(n)] + d);
      }
      for (int k = 0; k < 3; ++k) next.delta[k] += glp_get_col_prim(lp, col_delta + k);
    }
    return ok && set_velocity(next);
  }

  ~Problem() {
    if (lp_ != nullptr) glp_delete_prob(lp_);
  }
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;

 private:
  const Model& model_;
  const Chain& chain_;
  Vec3 p_0_;
  const LineVelocity& velocity_;
  double T_r_;
  const LineDynamics& dyn_;
  const LineOptimizerOptions& o_;
  KinematicsData& data_;
  Eigen::Index nc_;
  VecX lower_, upper_;
  VecX jerk_scale_;  // set by the first evaluate() (see inertia_scale)
  int K_ = 0;        // entry poses before L_d(0)
  int S_ = 0;        // stop poses after L_d(N)
  int P_ = 0;        // all poses (set by the first project())
  const LineProximity& proximity_;
  std::vector<std::vector<char>> affects_;  // [link][chain joint]: the joint moves the link
  DynamicsOptions without_ball_;
  glp_prob* lp_ = nullptr;  // created, used and freed on this thread (GLPK's environment is thread-local)
  std::vector<int> ind_;
  std::vector<double> val_;

  glp_prob* lp_for(int n_cols) {
    if (lp_ == nullptr) {
      glp_term_out(GLP_OFF);
      lp_ = glp_create_prob();
      glp_set_obj_dir(lp_, GLP_MIN);
      glp_add_cols(lp_, n_cols);
    }
    TM_ASSERT(glp_get_num_cols(lp_) == n_cols);
    return lp_;
  }
};

}  // namespace

LineOptimizerResult optimize_line(const Model& model, const Chain& chain, const std::vector<VecX>& q_init,
                                  const Vec3& p_0, const LineVelocity& velocity, double T_r, const LineDynamics& dyn,
                                  const LineOptimizerOptions& o, KinematicsData& data, const LinePoseTest& pose_ok,
                                  const LineProximity& proximity) {
  const auto nc = static_cast<Eigen::Index>(chain.q_indices.size());
  if (q_init.size() < 2) throw InputError("line", "needs at least 2 poses");
  for (const VecX& q : q_init)
    if (q.size() != model.nq() || !q.allFinite()) throw InputError("line", "poses must be finite model configurations");
  if (nc < 3) throw InputError("chain", "needs at least 3 joints for a point line");
  if (!(T_r > 0)) throw InputError("T_r", "must be > 0");
  auto positive = [&](const VecX& v, const char* field, bool zero_ok) {
    if (v.size() != nc || !v.allFinite() || (zero_ok ? (v.array() < 0).any() : (v.array() <= 0).any()))
      throw InputError(field, std::string("needs one ") + (zero_ok ? "non-negative" : "positive") + " value per chain joint");
  };
  positive(dyn.v_max, "v_max", false);
  positive(dyn.tau_max, "tau_max", false);
  positive(dyn.armature, "armature", true);
  if (!(o.speed_share > 0) || !(o.torque_share > 0) || !(o.entry_torque_share > 0))
    throw InputError("share", "must be > 0");
  if (o.entry_points < 0 || o.stop_points < 0 || o.entry_points + o.stop_points + 2 > static_cast<int>(q_init.size()))
    throw InputError("entry_points", "entry and stop must leave at least 2 line poses");
  if (!(o.stop_torque_share > 0)) throw InputError("share", "must be > 0");

  if (!velocity) throw InputError("velocity", "must be callable");
  Problem problem(model, chain, p_0, velocity, T_r, dyn, o, data, proximity);
  LineOptimizerResult R;
  LineState st;
  st.q = q_init;
  if (!problem.set_velocity(st) || !problem.project(st)) {
    R.status = LineOptimizerStatus::kSingular;
    R.q = q_init;
    return R;
  }
  auto all_ok = [&](const LineState& x) {
    if (!pose_ok) return true;
    for (const VecX& q : x.q)
      if (!pose_ok(q)) return false;
    return true;
  };
  if (!all_ok(st)) {
    R.status = LineOptimizerStatus::kRejectedStart;
    R.q = std::move(st.q);
    return R;
  }
  problem.evaluate(st);
  R.initial_ratio = st.ratio;
  double radius = o.trust_radius;
  const bool smoothing = o.jerk_weight > 0;
  for (int it = 0; it < o.max_iterations && radius >= o.min_trust_radius && (smoothing || st.ratio > o.stop_ratio);
       ++it) {
    if (o.deadline && std::chrono::steady_clock::now() > *o.deadline) break;
    R.iterations = it + 1;
    LineState next;
    if (!problem.step(st, radius, next)) {
      ++R.lp_failures;
      radius *= 0.5;
      continue;
    }
    if (problem.project(next)) {
      problem.evaluate(next);
      if (next.merit < st.merit - 1e-6 && (next.slow || !st.slow) && all_ok(next)) {
        st = std::move(next);
        radius = std::min(o.trust_radius, 1.5 * radius);
        continue;
      }
    }
    radius *= 0.5;
  }
  R.q = std::move(st.q);
  R.delta = st.delta;
  R.V = st.V;
  R.ratio = st.ratio;
  R.velocity_ratio = st.velocity_ratio;
  R.torque_ratio = st.torque_ratio;
  R.jerk = st.jerk;
  return R;
}

}  // namespace throwmap
