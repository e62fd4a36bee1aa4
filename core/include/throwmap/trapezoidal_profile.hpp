// The on-line trapezoidal motion profile (TMP) of paper section II-E, eqs (18)-(23):
// every control period tau the joint computes the critical velocity v_c (the speed from
// which braking at a_max ends exactly on the goal), tracks it within the acceleration
// limit and clips it at the velocity limit. No profile is stored: the trapezoid or
// triangle emerges from the per-step rule, and a static goal is reached without overshoot
// whenever the start state can stop in time.
//
// Discrete time. State (q_k, v_k); positions integrate trapezoidally as eq (20) assumes:
// q_{k+1} = q_k + (v_k + v_{k+1}) tau / 2, and |v_{k+1} - v_k| <= a_max tau. The commanded
// positions then have finite-difference velocity <= v_max and acceleration <= a_max.
//
// Eq (23) uses the continuous stopping distance v^2 / (2 a). A discrete profile that
// brakes by a_max tau per step travels farther, by a tau^2 f (1 - f) / 2 with f the
// fractional part of v / (a tau), so following eq (23) literally ends with a residual
// and a velocity sign flip in the last steps. critical_velocity() solves the same
// equation (22) with the exact discrete stopping distance instead, which keeps the
// invariant "v_k below critical" step to step and lands exactly on the goal.
#pragma once

#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

// Eq (23) as printed: distance_to_goal = x_g (signed), v0 the current velocity.
// The square root's argument is clamped at 0 (it goes negative when the joint already
// moves towards the goal faster than it can stop). Kept for reference and tests.
double paper_critical_velocity(double distance_to_goal, double v0, double a_max, double tau);

// The exact discrete critical velocity, signed like distance_to_goal: the velocity v
// to command now such that moving at (v0 + v) / 2 for one step and then braking at
// a_max tau per step (last step partial) stops exactly on the goal. 0 when even
// stopping now overshoots. Not clipped at any velocity limit.
double critical_velocity(double distance_to_goal, double v0, double a_max, double tau);

struct TmpJointState {
  double q = 0.0;
  double v = 0.0;
};

// One TMP step of one joint towards a static goal. Velocity limits may be asymmetric
// (v_lo < 0 < v_hi, as in a moving frame); a start velocity outside them is braked at
// a_max (acceleration wins over velocity: the actuator cannot jump).
TmpJointState tmp_step(const TmpJointState& s, double goal, double v_lo, double v_hi, double a_max, double tau);

enum class TmpStatus {
  kArrived,   // every joint at its goal state within tolerance
  kMaxSteps,  // not arrived within max_steps
};
const char* to_string(TmpStatus status);

struct TmpOptions {
  double period = 0.01;          // tau [s] > 0 (the paper's T_r)
  bool synchronize = false;      // static goals: scale each joint's limits (v by s, a by s^2) so all arrive together
  int max_steps = 100000;
  double tolerance = 1e-9;       // arrival: |q - goal| <= tolerance and |v - v_goal| <= tolerance
};

// One row per control step k = 0..steps (k = 0 is the start state).
struct TmpTrajectory {
  TmpStatus status = TmpStatus::kMaxSteps;
  double period = 0.0;
  std::vector<VecX> q;   // positions
  std::vector<VecX> v;   // velocity state (v_k)
  std::vector<int> arrival_step;  // per joint: first step at the goal state (-1 if never)
  int steps() const { return q.empty() ? 0 : static_cast<int>(q.size()) - 1; }
  double duration() const { return steps() * period; }
};

// All joints from (q0, v0) to rest at `goal`. Vectors of equal size; v_max, a_max > 0
// and finite (else InputError). Stops when every joint has arrived; with synchronize,
// each joint's limits are scaled down (bisection) so it arrives on the slowest joint's
// step (within one step: a scaled discrete profile can only land on whole steps).
TmpTrajectory plan_tmp(const VecX& q0, const VecX& v0, const VecX& goal, const VecX& v_max, const VecX& a_max,
                       const TmpOptions& options);

// The variant with a final velocity: all joints reach `goal` with velocity `v_goal` on
// the same step K (the last row): the smallest K found by doubling and bisection. Each joint runs the
// TMP in the frame of a reference moving at v_goal that passes `goal` at step K (static
// goal there, velocity limits shifted to [-v_max - v_goal, v_max - v_goal]). Joints
// that could arrive earlier get a lower acceleration (bisection) so that they arrive
// near step K rather than ride the reference far back along v_goal; all reach K
// moving at v_goal.
// |v_goal| < v_max required (InputError).
TmpTrajectory plan_tmp_to_velocity(const VecX& q0, const VecX& v0, const VecX& goal, const VecX& v_goal,
                                   const VecX& v_max, const VecX& a_max, const TmpOptions& options);

// Continuous-time duration of a rest-to-rest trapezoid (or triangle) over |distance|.
double trapezoid_duration(double distance, double v_max, double a_max);

}  // namespace throwmap
