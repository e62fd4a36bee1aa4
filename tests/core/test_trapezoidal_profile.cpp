// On-line trapezoidal motion profile: the critical velocity, no overshoot on hard
// cases, limits, arrival, analytic durations, synchronisation and final velocities.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "throwmap/error.hpp"
#include "throwmap/trapezoidal_profile.hpp"

namespace throwmap {
namespace {

VecX v1(double x) { return VecX::Constant(1, x); }

// Checks limits on the velocity state and on the commanded positions' finite differences.
void expect_within_limits(const TmpTrajectory& t, const VecX& v_max, const VecX& a_max, const VecX& v0) {
  const double tau = t.period;
  const double eps = 1e-9;
  for (Eigen::Index j = 0; j < v_max.size(); ++j) {
    const bool start_fast = std::abs(v0[j]) > v_max[j];
    for (std::size_t k = 1; k < t.q.size(); ++k) {
      const double dv = t.v[k][j] - t.v[k - 1][j];
      EXPECT_LE(std::abs(dv), a_max[j] * tau * (1 + eps) + eps) << "joint " << j << " step " << k;
      if (!start_fast) {
        EXPECT_LE(std::abs(t.v[k][j]), v_max[j] * (1 + eps) + eps) << "joint " << j << " step " << k;
        EXPECT_LE(std::abs(t.q[k][j] - t.q[k - 1][j]) / tau, v_max[j] * (1 + eps) + eps);
      }
      if (k >= 2) {
        const double acc = (t.q[k][j] - 2 * t.q[k - 1][j] + t.q[k - 2][j]) / (tau * tau);
        EXPECT_LE(std::abs(acc), a_max[j] * (1 + eps) + eps) << "joint " << j << " step " << k;
      }
    }
  }
}

TEST(TrapezoidalProfile, PaperEquation23SolvesEquation22) {
  for (double xg : {-1.0, -0.01, 0.003, 0.5}) {
    for (double v0 : {-2.0, 0.0, 0.3}) {
      const double a = 3.0, tau = 0.01;
      const double vc = paper_critical_velocity(xg, v0, a, tau);
      const double u = xg >= 0 ? 1 : -1;
      // Eq (22) in the goal direction: |v_c|^2 = 2 a (|x_g| - x_err), x_err = (v0 + v_c) tau / 2 (eq 20).
      const double x_err = u * (v0 + vc) * tau / 2;
      EXPECT_NEAR(vc * vc, 2 * a * (std::abs(xg) - x_err), 1e-12) << xg << " " << v0;
    }
  }
}

TEST(TrapezoidalProfile, CriticalVelocityBrakesExactlyOntoTheGoal) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const double a = std::exp(3 * U(rng)), tau = 0.01, xg = U(rng), v0 = U(rng) * 0.2;
    const double vc = critical_velocity(xg, v0, a, tau);
    if (vc == 0) continue;
    // Step at (v0 + vc) / 2, then brake by a tau per step.
    double x = (v0 + vc) * tau / 2, v = vc;
    while (v != 0) {
      const double next = std::abs(v) <= a * tau ? 0.0 : v - std::copysign(a * tau, v);
      x += (v + next) * tau / 2;
      v = next;
    }
    EXPECT_NEAR(x, xg, 1e-9 * (1 + std::abs(xg))) << trial;
  }
}

TEST(TrapezoidalProfile, NoOvershootOnHardCases) {
  struct Case {
    double q0, v0, goal, v_max, a_max;
  };
  const Case cases[] = {
      {0, 0, 1, 1, 2},           // trapezoid
      {0, 0, 0.05, 1, 2},        // short move: triangle
      {0, 0, 1e-7, 1, 2},        // tiny distance
      {0, 0, 1e-12, 1, 2},       // below one step of anything
      {0, -1, 0.5, 1, 2},        // against the current velocity
      {0, -0.9, 0.01, 1, 5},     // against, tiny distance
      {0, 0.5, 0.2, 1, 2},       // towards, can just stop (v^2 / 2a = 0.0625)
      {0, 0, 0.3, 1e6, 1e6},     // huge limits
      {0, 0, 2, 1e6, 0.5},       // huge velocity limit, low acceleration
      {0, 0, -3, 0.2, 1e6},      // huge acceleration
      {1, 0, 1, 1, 1},           // already there
      {0, 0.999, 0.3, 1, 2},     // fast towards the goal, room to stop
  };
  TmpOptions o;
  for (const Case& c : cases) {
    const TmpTrajectory t = plan_tmp(v1(c.q0), v1(c.v0), v1(c.goal), v1(c.v_max), v1(c.a_max), o);
    ASSERT_EQ(t.status, TmpStatus::kArrived) << c.goal;
    const double dir = c.goal - c.q0;
    for (std::size_t k = 0; k < t.q.size(); ++k) {
      const double e = c.goal - t.q[k][0];
      EXPECT_GE(dir >= 0 ? e : -e, -1e-9) << "goal " << c.goal << " step " << k;
    }
    EXPECT_NEAR(t.q.back()[0], c.goal, 1e-9);
    EXPECT_EQ(t.v.back()[0], 0.0);
    expect_within_limits(t, v1(c.v_max), v1(c.a_max), v1(c.v0));
  }
}

TEST(TrapezoidalProfile, RandomCasesStayWithinLimitsAndArrive) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  TmpOptions o;
  for (int trial = 0; trial < 300; ++trial) {
    const double vm = std::exp(2 * U(rng)), am = std::exp(3 * U(rng));
    const double goal = 3 * U(rng), v0 = vm * U(rng);
    const TmpTrajectory t = plan_tmp(v1(0), v1(v0), v1(goal), v1(vm), v1(am), o);
    ASSERT_EQ(t.status, TmpStatus::kArrived) << trial;
    EXPECT_NEAR(t.q.back()[0], goal, 1e-9);
    expect_within_limits(t, v1(vm), v1(am), v1(v0));
    // No overshoot when the start can stop in time (continuous bound + one step margin).
    if (goal * v0 <= 0 || v0 * v0 / (2 * am) + std::abs(v0) * o.period < std::abs(goal)) {
      for (const VecX& q : t.q) EXPECT_GE((goal - q[0]) * (goal > 0 ? 1 : -1), -1e-9) << trial;
    }
  }
}

TEST(TrapezoidalProfile, DurationMatchesTheAnalyticTrapezoidAndTriangle) {
  TmpOptions o;
  o.period = 0.001;
  for (const auto& [D, vm, am] : {std::tuple{1.0, 1.0, 2.0}, std::tuple{0.1, 10.0, 2.0}, std::tuple{2.5, 3.0, 9.0}}) {
    const TmpTrajectory t = plan_tmp(v1(0), v1(0), v1(D), v1(vm), v1(am), o);
    ASSERT_EQ(t.status, TmpStatus::kArrived);
    // Discrete profile: within two control periods of the continuous duration.
    EXPECT_NEAR(t.duration(), trapezoid_duration(D, vm, am), 2 * o.period) << D;
  }
  EXPECT_NEAR(trapezoid_duration(1.0, 1.0, 2.0), 1.5, 1e-12);
  EXPECT_NEAR(trapezoid_duration(0.1, 10.0, 2.0), 2 * std::sqrt(0.05), 1e-12);
}

TEST(TrapezoidalProfile, SynchronisedJointsArriveTogether) {
  VecX q0(3), goal(3), vm(3), am(3);
  q0 << 0, 0.5, -1;
  goal << 1.2, 0.4, 0.3;
  vm << 1, 2, 1.5;
  am << 2, 4, 3;
  TmpOptions o;
  o.synchronize = true;
  const TmpTrajectory t = plan_tmp(q0, VecX::Zero(3), goal, vm, am, o);
  ASSERT_EQ(t.status, TmpStatus::kArrived);
  const int last = *std::max_element(t.arrival_step.begin(), t.arrival_step.end());
  for (int a : t.arrival_step) EXPECT_GE(a, last - 1);
  EXPECT_TRUE(t.q.back().isApprox(goal, 1e-9));
  expect_within_limits(t, vm, am, VecX::Zero(3));
  o.synchronize = false;
  const TmpTrajectory u = plan_tmp(q0, VecX::Zero(3), goal, vm, am, o);
  EXPECT_EQ(u.steps(), t.steps());  // the slowest joint sets the time either way
  EXPECT_LT(*std::min_element(u.arrival_step.begin(), u.arrival_step.end()), last - 1);
}

TEST(TrapezoidalProfile, FinalVelocityReachedOnTheLastStep) {
  VecX q0(3), v0(3), goal(3), vg(3), vm(3), am(3);
  q0 << 0, 0.5, -1;
  v0 << 0, 0.3, 0;
  goal << 1.2, 0.4, -1;
  vg << 0.8, -1.0, 0.5;
  vm << 1, 2, 1.5;
  am << 2, 4, 3;
  TmpOptions o;
  const TmpTrajectory t = plan_tmp_to_velocity(q0, v0, goal, vg, vm, am, o);
  ASSERT_EQ(t.status, TmpStatus::kArrived);
  EXPECT_TRUE(t.q.back().isApprox(goal, 1e-12));
  EXPECT_TRUE(t.v.back().isApprox(vg, 1e-12));
  expect_within_limits(t, vm, am, v0);
  // Continuing at v_goal after the last row keeps the acceleration limit.
  const std::size_t K = t.q.size() - 1;
  for (Eigen::Index j = 0; j < 3; ++j) {
    const double q_next = goal[j] + vg[j] * o.period;
    const double acc = (q_next - 2 * t.q[K][j] + t.q[K - 1][j]) / (o.period * o.period);
    EXPECT_LE(std::abs(acc), am[j] * (1 + 1e-9) + 1e-9);
  }
  // Zero final velocity: same as a rest-to-rest move (within a step of the plain TMP).
  const TmpTrajectory s = plan_tmp_to_velocity(q0, VecX::Zero(3), goal, VecX::Zero(3), vm, am, o);
  const TmpTrajectory p = plan_tmp(q0, VecX::Zero(3), goal, vm, am, o);
  EXPECT_NEAR(s.steps(), p.steps(), 1);
}

TEST(TrapezoidalProfile, InputErrors) {
  TmpOptions o;
  EXPECT_THROW(plan_tmp(v1(0), v1(0), v1(1), v1(0), v1(1), o), InputError);
  EXPECT_THROW(plan_tmp(v1(0), v1(0), v1(1), v1(1), v1(-1), o), InputError);
  EXPECT_THROW(plan_tmp(v1(NAN), v1(0), v1(1), v1(1), v1(1), o), InputError);
  EXPECT_THROW(plan_tmp(VecX::Zero(2), v1(0), v1(1), v1(1), v1(1), o), InputError);
  EXPECT_THROW(plan_tmp_to_velocity(v1(0), v1(0), v1(1), v1(2), v1(1), v1(1), o), InputError);
  o.period = 0;
  EXPECT_THROW(plan_tmp(v1(0), v1(0), v1(1), v1(1), v1(1), o), InputError);
  o = TmpOptions{};
  o.max_steps = 3;
  EXPECT_EQ(plan_tmp(v1(0), v1(0), v1(10), v1(1), v1(1), o).status, TmpStatus::kMaxSteps);
}

}  // namespace
}  // namespace throwmap
