#include "throwmap/trapezoidal_profile.hpp"

#include <algorithm>
#include <cmath>

#include "throwmap/error.hpp"

namespace throwmap {

namespace {

double sign_of(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

struct JointLimits {
  double v_lo = 0.0;
  double v_hi = 0.0;
  double a = 0.0;
};

struct SimOutcome {
  int arrival = -1;        // first step at rest on the goal, -1 when not within max_steps
  bool overshoot = false;  // the error changed sign (passed the goal)
};

bool at_goal(const TmpJointState& s, double goal, double tol) { return std::abs(goal - s.q) <= tol && std::abs(s.v) <= tol; }

// Steps one joint to a static goal (with snapping on arrival); records when asked.
SimOutcome simulate(TmpJointState s, double goal, const JointLimits& lim, double tau, int max_steps, double tol,
                    std::vector<TmpJointState>* rows) {
  SimOutcome out;
  if (rows) rows->push_back(s);
  const double e0 = sign_of(goal - s.q);
  for (int k = 0; k <= max_steps; ++k) {
    if (at_goal(s, goal, tol)) {
      s = {goal, 0.0};
      if (rows) rows->back() = s;
      out.arrival = k;
      return out;
    }
    if (k == max_steps) break;
    s = tmp_step(s, goal, lim.v_lo, lim.v_hi, lim.a, tau);
    if (e0 != 0 && sign_of(goal - s.q) == -e0 && std::abs(goal - s.q) > tol) out.overshoot = true;
    if (rows) rows->push_back(s);
  }
  return out;
}

void check_vectors(const VecX& q0, const VecX& v0, const VecX& goal, const VecX& v_max, const VecX& a_max,
                   const TmpOptions& o) {
  const Eigen::Index n = q0.size();
  if (v0.size() != n || goal.size() != n || v_max.size() != n || a_max.size() != n)
    throw InputError("tmp", "q0, v0, goal, v_max and a_max must have the same size");
  if (!q0.allFinite() || !v0.allFinite() || !goal.allFinite()) throw InputError("tmp", "states and goals must be finite");
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(std::isfinite(v_max[i]) && v_max[i] > 0)) throw InputError("v_max", "must be finite and > 0");
    if (!(std::isfinite(a_max[i]) && a_max[i] > 0)) throw InputError("a_max", "must be finite and > 0");
  }
  if (!(std::isfinite(o.period) && o.period > 0)) throw InputError("period", "must be finite and > 0");
  if (o.max_steps < 0) throw InputError("max_steps", "must be >= 0");
  if (!(o.tolerance >= 0)) throw InputError("tolerance", "must be >= 0");
}

}  // namespace

double paper_critical_velocity(double distance_to_goal, double v0, double a_max, double tau) {
  const double u = distance_to_goal >= 0 ? 1.0 : -1.0;  // eq (21)
  const double arg = (a_max * tau * tau - u * 4.0 * v0 * tau + 8.0 * std::abs(distance_to_goal)) / (4.0 * a_max);
  return u * a_max * (std::sqrt(std::max(0.0, arg)) - tau / 2.0);  // eq (23)
}

double critical_velocity(double distance_to_goal, double v0, double a_max, double tau) {
  // Goal direction; at the goal with motion left, brake (eq 21 extended to x_g = 0).
  const double u = distance_to_goal != 0 ? sign_of(distance_to_goal) : sign_of(v0);
  if (u == 0) return 0.0;
  // Eq (22) with the discrete stopping distance: for v = (m + f) a tau (m whole,
  // 0 <= f < 1) braking by a tau per step covers a tau^2 (m^2/2 + m f + f/2). With the
  // first step's (v0 + v) tau / 2 (eq 20) the condition is linear in f for each m:
  // m (m + 1) / 2 + f (m + 1) = K, K = (|x_g| - u v0 tau / 2) / (a tau^2).
  const double K = (std::abs(distance_to_goal) - u * v0 * tau / 2.0) / (a_max * tau * tau);
  if (!(K > 0)) return 0.0;
  double m = std::floor((std::sqrt(8.0 * K + 1.0) - 1.0) / 2.0);
  while ((m + 1) * (m + 2) / 2 <= K) m += 1;
  while (m > 0 && m * (m + 1) / 2 > K) m -= 1;
  const double f = std::clamp((K - m * (m + 1) / 2) / (m + 1), 0.0, 1.0);
  return u * (m + f) * a_max * tau;
}

TmpJointState tmp_step(const TmpJointState& s, double goal, double v_lo, double v_hi, double a_max, double tau) {
  const double v_c = std::clamp(critical_velocity(goal - s.q, s.v, a_max, tau), v_lo, v_hi);
  // Track v_c within the acceleration limit; the velocity clip came first, so a start
  // above the velocity limit brakes at a_max.
  const double v = std::clamp(v_c, s.v - a_max * tau, s.v + a_max * tau);
  return {s.q + (s.v + v) * tau / 2.0, v};  // eq (20)'s trapezoidal integration
}

const char* to_string(TmpStatus status) {
  switch (status) {
    case TmpStatus::kArrived: return "arrived";
    case TmpStatus::kMaxSteps: return "max_steps";
  }
  return "?";
}

double trapezoid_duration(double distance, double v_max, double a_max) {
  const double D = std::abs(distance);
  if (D >= v_max * v_max / a_max) return D / v_max + v_max / a_max;  // cruise reached
  return 2.0 * std::sqrt(D / a_max);                                 // triangle
}

TmpTrajectory plan_tmp(const VecX& q0, const VecX& v0, const VecX& goal, const VecX& v_max, const VecX& a_max,
                       const TmpOptions& o) {
  check_vectors(q0, v0, goal, v_max, a_max, o);
  const auto n = static_cast<std::size_t>(q0.size());
  const double tau = o.period;
  std::vector<JointLimits> lim(n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    lim[j] = {-v_max[i], v_max[i], a_max[i]};
  }
  if (o.synchronize) {
    std::vector<SimOutcome> own(n);
    int slowest = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      own[j] = simulate({q0[i], v0[i]}, goal[i], lim[j], tau, o.max_steps, o.tolerance, nullptr);
      slowest = std::max(slowest, own[j].arrival < 0 ? o.max_steps : own[j].arrival);
    }
    for (std::size_t j = 0; j < n; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      if (own[j].arrival < 0 || own[j].arrival >= slowest) continue;
      // Smallest time scale s (v * s, a * s^2) that still arrives by the slowest step
      // without an overshoot the unscaled profile did not have.
      auto ok = [&](double s) {
        const JointLimits l{lim[j].v_lo * s, lim[j].v_hi * s, lim[j].a * s * s};
        const SimOutcome r = simulate({q0[i], v0[i]}, goal[i], l, tau, slowest, o.tolerance, nullptr);
        return r.arrival >= 0 && r.arrival <= slowest && (own[j].overshoot || !r.overshoot);
      };
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (ok(mid) ? hi : lo) = mid;
      }
      if (ok(hi)) lim[j] = {lim[j].v_lo * hi, lim[j].v_hi * hi, lim[j].a * hi * hi};
    }
  }
  TmpTrajectory out;
  out.period = tau;
  out.arrival_step.assign(n, -1);
  std::vector<std::vector<TmpJointState>> rows(n);
  int steps = 0;
  bool all = true;
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const SimOutcome r = simulate({q0[i], v0[i]}, goal[i], lim[j], tau, o.max_steps, o.tolerance, &rows[j]);
    out.arrival_step[j] = r.arrival;
    all = all && r.arrival >= 0;
    steps = std::max(steps, static_cast<int>(rows[j].size()) - 1);
  }
  out.status = all ? TmpStatus::kArrived : TmpStatus::kMaxSteps;
  out.q.assign(static_cast<std::size_t>(steps) + 1, VecX(q0.size()));
  out.v.assign(static_cast<std::size_t>(steps) + 1, VecX(q0.size()));
  for (std::size_t k = 0; k <= static_cast<std::size_t>(steps); ++k) {
    for (std::size_t j = 0; j < n; ++j) {
      const TmpJointState& s = rows[j][std::min(k, rows[j].size() - 1)];  // arrived joints hold
      out.q[k][static_cast<Eigen::Index>(j)] = s.q;
      out.v[k][static_cast<Eigen::Index>(j)] = s.v;
    }
  }
  return out;
}

TmpTrajectory plan_tmp_to_velocity(const VecX& q0, const VecX& v0, const VecX& goal, const VecX& v_goal,
                                   const VecX& v_max, const VecX& a_max, const TmpOptions& o) {
  check_vectors(q0, v0, goal, v_max, a_max, o);
  if (v_goal.size() != q0.size() || !v_goal.allFinite()) throw InputError("v_goal", "must be finite, one per joint");
  for (Eigen::Index i = 0; i < q0.size(); ++i)
    if (!(std::abs(v_goal[i]) < v_max[i])) throw InputError("v_goal", "must be below the velocity limit");
  const auto n = static_cast<std::size_t>(q0.size());
  const double tau = o.period;
  std::vector<JointLimits> lim(n);
  int K = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    // Relative velocity u = v - v_goal within the shifted limits keeps |v| <= v_max.
    lim[j] = {-v_max[i] - v_goal[i], v_max[i] - v_goal[i], a_max[i]};
    // Lower bounds on K: the velocity change needs |dv| / (a tau) steps.
    K = std::max(K, static_cast<int>(std::floor(std::abs(v_goal[i] - v0[i]) / (a_max[i] * tau))));
  }
  // The reference r_k = goal + v_goal (k - K) tau passes the goal at step K; relative
  // state y = q - r, u = v - v_goal, static goal y = 0 (the TMP is Galilean invariant:
  // both frames integrate the same trapezoid rule).
  auto relative_start = [&](std::size_t j, int k_arrive) {
    const auto i = static_cast<Eigen::Index>(j);
    return TmpJointState{q0[i] - (goal[i] - v_goal[i] * k_arrive * tau), v0[i] - v_goal[i]};
  };
  auto feasible = [&](int k_arrive) {
    for (std::size_t j = 0; j < n; ++j)
      if (simulate(relative_start(j, k_arrive), 0.0, lim[j], tau, k_arrive, o.tolerance, nullptr).arrival < 0) return false;
    return true;
  };
  // Doubling, then bisection: the smallest feasible K when feasibility is monotone in K
  // (it is for the cases tested); a feasible K in any case.
  if (!feasible(K)) {
    int lo = K, hi = std::max(1, 2 * K);
    while (hi <= o.max_steps && !feasible(hi)) lo = hi, hi *= 2;
    if (hi > o.max_steps) {
      hi = o.max_steps;
      if (!feasible(hi)) {
        TmpTrajectory fail;
        fail.period = tau;
        fail.status = TmpStatus::kMaxSteps;
        fail.arrival_step.assign(n, -1);
        fail.q = {q0};
        fail.v = {v0};
        return fail;
      }
    }
    while (hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      (feasible(mid) ? hi : lo) = mid;
    }
    K = hi;
  }
  // A joint that would arrive early would ride the reference for the rest of the time,
  // i.e. far back along the entry velocity: lower its acceleration (bisection) so it
  // arrives on step K instead.
  for (std::size_t j = 0; j < n; ++j) {
    auto ok = [&](double scale) {
      JointLimits l = lim[j];
      l.a *= scale;
      const SimOutcome r = simulate(relative_start(j, K), 0.0, l, tau, K, o.tolerance, nullptr);
      return r.arrival >= 0 && !r.overshoot;
    };
    if (!ok(1.0)) continue;
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ok(mid) ? hi : lo) = mid;
    }
    lim[j].a *= hi;
  }
  TmpTrajectory out;
  out.period = tau;
  out.status = TmpStatus::kArrived;
  out.arrival_step.assign(n, K);
  out.q.assign(static_cast<std::size_t>(K) + 1, VecX(q0.size()));
  out.v.assign(static_cast<std::size_t>(K) + 1, VecX(q0.size()));
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    std::vector<TmpJointState> rows;
    simulate(relative_start(j, K), 0.0, lim[j], tau, K, o.tolerance, &rows);
    for (std::size_t k = 0; k <= static_cast<std::size_t>(K); ++k) {
      // Past relative arrival the joint rides the reference (y = 0, u = 0).
      const TmpJointState& s = k < rows.size() ? rows[k] : TmpJointState{0.0, 0.0};
      const double r_k = goal[i] + v_goal[i] * (static_cast<double>(k) - K) * tau;
      out.q[k][i] = r_k + s.q;
      out.v[k][i] = v_goal[i] + s.v;
    }
    out.q[static_cast<std::size_t>(K)][i] = goal[i];
    out.v[static_cast<std::size_t>(K)][i] = v_goal[i];
  }
  return out;
}

}  // namespace throwmap
