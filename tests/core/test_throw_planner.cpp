// The throw planner on the Hubo right arm: the paper's preset, every command re-checked
// (limits, self-collision), the line's end-effector velocity, violation prediction, the
// moving entry, determinism and input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/model_reroot.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_planner.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {
namespace {

struct HuboPlanning {
  Model model = load_model(test::hubo_urdf());
  CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
  SparseReachableMap map;
  std::unique_ptr<SrmIndex> index;
  HuboPlanning() {
    map = test::hubo_right_arm_srm(world, 60000);
    index = std::make_unique<SrmIndex>(map, SrmIndexKind::kVoxelHash);
  }
};

const HuboPlanning* hubo() {
  if (!std::filesystem::exists(test::hubo_urdf())) return nullptr;
  static const HuboPlanning h;
  return &h;
}

#define NEED_HUBO()                                      \
  const HuboPlanning* H = hubo();                        \
  ASSERT_NE(H, nullptr) << "the committed Hubo URDF is missing"; \
  ThrowPlanner planner(H->world, H->map, *H->index, default_actuator_limits(H->model))

void expect_valid_commands(const HuboPlanning& H, const ThrowPlanner& planner, const ThrowPlan& p) {
  ASSERT_EQ(p.status, PlanStatus::kOk);
  ASSERT_EQ(p.q.size(), p.t.size());
  ASSERT_EQ(p.q.size(), p.phase.size());
  CollisionScratch scratch(H.world);
  for (std::size_t k = 0; k < p.q.size(); ++k) {
    EXPECT_TRUE(H.model.within_limits(p.q[k], 1e-9)) << "step " << k;
    EXPECT_TRUE(H.world.is_free(p.q[k], scratch)) << "step " << k;
    EXPECT_NEAR(p.t[k], static_cast<double>(k) * p.request.T_r, 1e-12);
    if (k > 0) {
      EXPECT_LE(static_cast<int>(p.phase[k - 1]), static_cast<int>(p.phase[k]));
    }
  }
  EXPECT_TRUE(p.q.front().isApprox(p.request.q_initial, 1e-12));
  // The velocity phase is the line, L_d(0) at line_start_step, release on the line.
  const int N = static_cast<int>(std::lround(p.request.t_e / p.request.T_r));
  ASSERT_EQ(static_cast<int>(p.line_q.size()), N + 1);
  for (int n = 0; n <= N; ++n) EXPECT_EQ(p.q[static_cast<std::size_t>(p.line_start_step + n)], p.line_q[static_cast<std::size_t>(n)]);
  EXPECT_EQ(p.release_step, p.line_start_step + p.request.release_index);
  // End-effector velocity over the line equals V_e: each point within the IK tolerance,
  // so each step's velocity within 2 tol / T_r (0.02 m/s at the defaults).
  KinematicsData d(H.model);
  const double tol = 2 * p.request.ik.tolerance / p.request.T_r + 1e-9;
  for (int n = 0; n < N; ++n) {
    forward_kinematics(H.model, p.line_q[static_cast<std::size_t>(n)], d);
    const Vec3 a = chain_point(planner.chain(), d);
    forward_kinematics(H.model, p.line_q[static_cast<std::size_t>(n) + 1], d);
    const Vec3 b = chain_point(planner.chain(), d);
    EXPECT_LE(((b - a) / p.request.T_r - p.release.V_W).norm(), tol) << "segment " << n;
  }
  // Ends at rest.
  const std::size_t M = p.q.size();
  EXPECT_TRUE(p.q[M - 1].isApprox(p.q[M - 2], 1e-12));
}

TEST(ThrowPlanner, PaperPresetMatchesThePaperAndChecksEveryCommand) {
  NEED_HUBO();
  const ThrowRequest r = paper_preset_request();
  const ThrowPlan p = planner.plan(r);
  // Paper III: 4.9 m/s at yaw 3.8 deg (tolerance 5 %, 1 deg); V_e from the preset release.
  EXPECT_NEAR(p.release.speed, 4.9, 0.05 * 4.9);
  EXPECT_NEAR(p.release.yaw * 180 / M_PI, 3.8, 1.0);
  EXPECT_NEAR(p.release.pitch * 180 / M_PI, 45.0, 1e-9);
  expect_valid_commands(*H, planner, p);
  EXPECT_EQ(p.model_hash, H->model.hash());
  EXPECT_EQ(p.request.seed, r.seed);
  // The paper's step entry needs joint torques far beyond the actuators: the report must
  // say so (the robot shut RSP down for over-torque in ~10 % of trials), and the step's
  // accelerations are far past even the software caps the paper's TMP used.
  EXPECT_FALSE(p.feasible);
  EXPECT_GT(p.limit_ratio, 1.0);
  bool torque_violation = false, far_past_caps = false;
  for (const JointFeasibility& f : p.feasibility) {
    torque_violation = torque_violation || !f.torque_ok;
    far_past_caps = far_past_caps || (f.caps_acceleration > 0 && f.peak_acceleration > 10 * f.caps_acceleration);
  }
  EXPECT_TRUE(torque_violation);
  EXPECT_TRUE(far_past_caps);
}

TEST(ThrowPlanner, RetargetingLandsOnTheTarget) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  const ThrowPlan paper = planner.plan(r);
  r.retarget = true;
  const ThrowPlan p = planner.plan(r);
  expect_valid_commands(*H, planner, p);
  EXPECT_LT(p.landing_miss, 0.01);
  EXPECT_GE(paper.landing_miss, p.landing_miss);
  const Vec3 hit = ballistic_position(p.p_WR_actual, p.release.V_W, p.release.flight_time, r.gravity);
  EXPECT_LT((hit - r.p_WT).norm(), 0.01);
}

TEST(ThrowPlanner, MovingEntryHasNoVelocityStep) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  r.retarget = true;
  r.entry = EntryMode::kMoving;
  r.acceleration_scale = 10;
  r.style = ThrowStyle::kFree;  // the entry is under test, not the style's swing
  const ThrowPlan p = planner.plan(r);
  expect_valid_commands(*H, planner, p);
  // Up to and including the first line step the commanded accelerations stay within the
  // (scaled) TMP limits: no step in joint velocity at L_d(0).
  const ActuatorLimits& L = planner.limits();
  for (int k = 1; k <= p.line_start_step + 0; ++k) {
    for (int qi : p.chain_q) {
      const double acc = (p.q[static_cast<std::size_t>(k) + 1][qi] - 2 * p.q[static_cast<std::size_t>(k)][qi] +
                          p.q[static_cast<std::size_t>(k) - 1][qi]) / (r.T_r * r.T_r);
      EXPECT_LE(std::abs(acc), L.caps.max_acceleration[qi] * r.acceleration_scale * (1 + 1e-6) + 1e-6) << "step " << k;
    }
  }
}

TEST(ThrowPlanner, DeterministicForASeed) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  r.seed = 42;
  const ThrowPlan a = planner.plan(r), b = planner.plan(r);
  EXPECT_EQ(a.candidate, b.candidate);
  EXPECT_EQ(a.srm_sample, b.srm_sample);
  ASSERT_EQ(a.q.size(), b.q.size());
  for (std::size_t k = 0; k < a.q.size(); ++k) EXPECT_EQ(a.q[k], b.q[k]);
  int total = 0;
  for (int n : a.rejected) total += n;
  EXPECT_EQ(total + a.solutions_found, a.candidates_tried);
}

TEST(ThrowPlanner, ImpossibleRequestsAndInputErrors) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  r.pitch = -40 * M_PI / 180;  // below the line to a target 0.8 m down and 3 m away
  EXPECT_EQ(planner.plan(r).status, PlanStatus::kReleaseImpossible);
  r = paper_preset_request();
  r.t_e = 0.105;
  EXPECT_THROW(planner.plan(r), InputError);
  r = paper_preset_request();
  r.d = 0;
  EXPECT_THROW(planner.plan(r), InputError);
  r = paper_preset_request();
  r.q_initial = VecX::Zero(3);
  EXPECT_THROW(planner.plan(r), InputError);
  r = paper_preset_request();
  r.release_index = 11;
  EXPECT_THROW(planner.plan(r), InputError);
  EXPECT_THROW(throw_style_from_string("lob"), InputError);
  EXPECT_THROW(entry_mode_from_string("jump"), InputError);
}


// The executable method on a throw the search finds quickly (1 m ahead on the floor):
// deterministic without a clock (budget 0), every command valid, and the report
// re-derived here from the commands alone against the physical model.
ThrowRequest short_executable_request() {
  ThrowRequest r = paper_executable_preset_request();
  r.p_WT = Vec3(1.0, 0.0, -1.074453 + 0.0285);
  r.budget_ms = 0.0;
  return r;
}

TEST(ThrowPlanner, ExecutableMethodIsWithinThePhysicalLimits) {
  NEED_HUBO();
  const ThrowRequest r = short_executable_request();
  const ThrowPlan p = planner.plan(r);
  ASSERT_EQ(p.status, PlanStatus::kOk) << p.why;
  expect_valid_commands(*H, planner, p);
  EXPECT_TRUE(p.feasible);
  EXPECT_TRUE(p.why.empty());
  EXPECT_EQ(p.stopped_by, "solutions");
  // Independent re-derivation: backward-difference speeds and inverse dynamics + J_a qdd
  // on the reference the servo follows (the Catmull-Rom cubic through the commands, rest
  // at both ends): at each command, the central-difference velocity and the second
  // derivative of the Hermite segments on either side, the ball held to release_step.
  const ActuatorLimits& L = planner.limits();
  const VecX Ja = L.armature();
  KinematicsData kin(H->model);
  const auto M = static_cast<int>(p.q.size());
  auto at = [&](int k) { return p.q[static_cast<std::size_t>(std::clamp(k, 0, M - 1))]; };
  double worst = 0;
  auto hermite_acc = [&](int k, double s) {
    const VecX m0 = 0.5 * (at(k + 1) - at(k - 1)), m1 = 0.5 * (at(k + 2) - at(k));
    return VecX(((12 * s - 6) * at(k) + (6 * s - 4) * m0 + (6 - 12 * s) * at(k + 1) + (6 * s - 2) * m1) /
                (r.T_r * r.T_r));
  };
  for (int k = 0; k < M; ++k) {
    const VecX qd = (at(k + 1) - at(k - 1)) / (2 * r.T_r);
    DynamicsOptions dyn;
    if (k <= p.release_step) dyn.payload = {planner.chain().tip_link, planner.chain().p_TP, r.ball_mass};
    for (const VecX& qdd : {hermite_acc(k - 1, 1.0), hermite_acc(k, 0.0)}) {
      const VecX tau = inverse_dynamics(H->model, at(k), qd, qdd, dyn, kin) + Ja.cwiseProduct(qdd);
      for (int qi : p.chain_q) worst = std::max(worst, std::abs(tau[qi]) / L.max_torque[qi]);
    }
    for (int qi : p.chain_q) worst = std::max(worst, std::abs(at(k)[qi] - at(k - 1)[qi]) / r.T_r / L.max_velocity[qi]);
  }
  EXPECT_NEAR(worst, p.limit_ratio, 1e-9);
  EXPECT_LE(worst, 1.0);
  // The same seed and no clock: the same plan.
  const ThrowPlan again = planner.plan(r);
  EXPECT_EQ(again.srm_sample, p.srm_sample);
  EXPECT_EQ(again.q, p.q);
}

// End to end: the executable plan, simulated with the physical actuator model (peak
// torques, no-load speeds, rotor inertia, the shutdown rule), lands where it aimed.
TEST(ThrowPlanner, ExecutablePlanLandsInSimulation) {
  NEED_HUBO();
  const ThrowRequest r = short_executable_request();
  const ThrowPlan p = planner.plan(r);
  ASSERT_EQ(p.status, PlanStatus::kOk) << p.why;
  SimulationOptions o;
  o.record_every = 0;
  const SimulationResult s = simulate_throw(H->model, planner.limits(), command_trajectory(p), o);
  ASSERT_EQ(s.status, SimulationStatus::kLanded);
  EXPECT_TRUE(s.shutdowns.empty());
  // 5 cm on the floor (the issue's bound) and 3 % of the planned release speed, and the
  // servo never asks more than the peak torques.
  EXPECT_LT(s.landing_error, 0.05);
  EXPECT_NEAR(s.release_v_W.norm(), p.release.speed, 0.03 * p.release.speed);
  EXPECT_TRUE(s.torque_events.empty()) << s.torque_events.size() << " torque events";
}

// Farther out the greedy line asks too much and the line optimiser (with its entry, stop
// and the body's clearance) makes the throw: the issue's acceptance, end to end, 1.75 m
// ahead in the paper's direction (BENCHMARKS.md "Throws that land").
TEST(ThrowPlanner, OptimisedThrowLandsWithoutTorqueEvents) {
  NEED_HUBO();
  ThrowRequest r = short_executable_request();
  r.p_WT = Vec3(1.75, 0.0, -1.074453 + 0.0285);
  const ThrowPlan p = planner.plan(r);
  ASSERT_EQ(p.status, PlanStatus::kOk) << p.why;
  EXPECT_TRUE(p.feasible);
  EXPECT_GE(p.lines_optimised, 1);
  SimulationOptions o;
  o.record_every = 0;
  const SimulationResult s = simulate_throw(H->model, planner.limits(), command_trajectory(p), o);
  ASSERT_EQ(s.status, SimulationStatus::kLanded);
  EXPECT_TRUE(s.shutdowns.empty());
  EXPECT_TRUE(s.torque_events.empty()) << s.torque_events.size() << " torque events";
  EXPECT_LT(s.landing_error, 0.05);
  EXPECT_NEAR(s.release_v_W.norm(), p.release.speed, 0.03 * p.release.speed);
}

// The torso yaw in the chain: the Hubo held at the hip (reroot), the map over TY and the
// seven arm joints, the executable plan simulated on the same model. The throw must land
// as the arm-only one does, and the planner must be free to turn the torso.
TEST(ThrowPlanner, TorsoYawInTheChainLands) {
  ASSERT_TRUE(std::filesystem::exists(test::hubo_urdf())) << "the committed Hubo URDF is missing";
  const Model model = reroot(load_model(test::hubo_urdf()), "Hip");
  const CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};  // the shipped ACM holds
  SrmRequest sr;
  sr.chain_base = "Hip";
  sr.chain_tip = "rightHandGrasp";
  sr.active_joints = {"TY", "RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
  sr.samples = 60000;
  sr.seed = 1;
  SrmBuildOptions bo;
  bo.threads = 2;
  const SparseReachableMap map = build_srm(world, sr, bo);
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  const ActuatorLimits limits = default_actuator_limits(model);
  ThrowPlanner planner(world, map, index, limits);
  ThrowRequest r = short_executable_request();
  r.p_WT = Vec3(1.5, 0.0, -1.074453 + 0.0285);
  const ThrowPlan p = planner.plan(r);
  ASSERT_EQ(p.status, PlanStatus::kOk) << p.why;
  EXPECT_TRUE(p.feasible);
  const int ty = *model.find_q("TY");
  EXPECT_NE(std::find(p.chain_q.begin(), p.chain_q.end(), ty), p.chain_q.end());
  SimulationOptions o;
  o.record_every = 0;
  const SimulationResult s = simulate_throw(model, limits, command_trajectory(p), o);
  ASSERT_EQ(s.status, SimulationStatus::kLanded);
  EXPECT_TRUE(s.shutdowns.empty());
  EXPECT_TRUE(s.torque_events.empty()) << s.torque_events.size() << " torque events";
  EXPECT_LT(s.landing_error, 0.05);
  EXPECT_NEAR(s.release_v_W.norm(), p.release.speed, 0.03 * p.release.speed);
}

TEST(ThrowPlanner, NothingFoundSaysWhetherTheSpeedLimitsAloneRuleTheTargetOut) {
  NEED_HUBO();
  // The paper's 3 m target: the arm's lines cannot hold its 4.85 m/s (line_reach_bound);
  // 1.5 m ahead needs about 2.6 m/s, which a line can even within the executable lines'
  // share of the speeds, so there the search decides.
  ThrowRequest far = paper_executable_preset_request();
  far.budget_ms = 0.0;
  far.max_candidates = 20;
  const ThrowPlan p = planner.plan(far);
  ASSERT_EQ(p.status, PlanStatus::kNoCandidate);
  EXPECT_NE(p.why.find("passes a release point of the underhand style that reaches it"), std::string::npos) << p.why;
  EXPECT_NE(p.why.find("out of reach"), std::string::npos) << p.why;
  ThrowRequest near = far;
  near.p_WT = Vec3(1.5, 0.0, -1.074453 + 0.0285);
  near.max_candidates = 1;  // its one candidate (seed 1) fails: the search, not the speeds
  const ThrowPlan q = planner.plan(near);
  ASSERT_EQ(q.status, PlanStatus::kNoCandidate);
  EXPECT_NE(q.why.find("within the joint speed limits alone a line of"), std::string::npos) << q.why;
  EXPECT_NE(q.why.find("and within the 85 % of them this method's lines use one of"), std::string::npos) << q.why;
  // 2.7 m ahead (about 4.05 m/s from the best release points): a line within the full
  // speeds passes one, none within the share the executable lines keep to.
  ThrowRequest mid = near;
  mid.p_WT = Vec3(2.7, 0.0, -1.074453 + 0.0285);
  const ThrowPlan m = planner.plan(mid);
  ASSERT_EQ(m.status, PlanStatus::kNoCandidate);
  EXPECT_NE(m.why.find("within the joint speed limits alone a line of"), std::string::npos) << m.why;
  EXPECT_NE(m.why.find("but not within the 85 % of them"), std::string::npos) << m.why;
  // With a clock too short for the bound, a hint instead of a second of work.
  far.budget_ms = 50.0;
  far.max_candidates = 2000;
  const ThrowPlan c = planner.plan(far);
  ASSERT_EQ(c.status, PlanStatus::kNoCandidate);
  EXPECT_NE(c.why.find("budget_ms 0 adds"), std::string::npos) << c.why;
}

TEST(ThrowPlanner, NothingFoundListsWhatRefusedTheOptimisedLines) {
  NEED_HUBO();
  // Near the arm's reach (about 2 m ahead, a few hundred draws) lines come within their
  // shares and are then refused; `why` names what refused them, counts that add up to the
  // plan's lines_optimised and that the plan's own rejection counts contain.
  bool seen = false;
  for (const Vec3& p_WT : {Vec3(1.9, -0.3, -1.045953), Vec3(2.0, 0.0, -1.045953)}) {
    ThrowRequest r;
    r.p_WT = p_WT;
    r.budget_ms = 0.0;
    r.max_candidates = 400;
    r.explain_bound = false;
    const ThrowPlan p = planner.plan(r);
    if (p.status != PlanStatus::kNoCandidate || p.lines_optimised == 0) continue;
    seen = true;
    const std::string key = p.lines_optimised == 1 ? "then was refused:" : "then were refused:";
    const std::size_t at = p.why.find(key);
    ASSERT_NE(at, std::string::npos) << p.why;
    // "name (count), name (count)..." up to the next "; " or the end.
    const std::string list = p.why.substr(at + key.size(), p.why.find("; ", at) - at - key.size());
    int total = 0;
    std::size_t pos = 0;
    while ((pos = list.find('(', pos)) != std::string::npos) {
      const std::size_t name_end = pos - 1, name_start = list.rfind(' ', name_end - 1) + 1;
      const std::string name = list.substr(name_start, name_end - name_start);
      const int count = std::stoi(list.substr(pos + 1));
      int rejected = -1;
      for (int k = 0; k < static_cast<int>(RejectReason::kCount); ++k)
        if (name == to_string(static_cast<RejectReason>(k))) rejected = p.rejected[static_cast<std::size_t>(k)];
      EXPECT_GE(rejected, count) << name << " in " << p.why;
      total += count;
      ++pos;
    }
    EXPECT_EQ(total, p.lines_optimised) << p.why;
  }
  EXPECT_TRUE(seen) << "no target left optimised lines refused: pick targets nearer the reach";
}

TEST(ThrowPlanner, ExecutableMethodStatusesAndInputErrors) {
  NEED_HUBO();
  ThrowRequest r = short_executable_request();
  r.budget_ms = 1e-6;  // the clock runs out before the first candidate: a status, not an error
  const ThrowPlan p = planner.plan(r);
  EXPECT_EQ(p.status, PlanStatus::kNoCandidate);
  EXPECT_EQ(p.stopped_by, "budget");
  EXPECT_FALSE(p.why.empty());
  r = short_executable_request();
  r.budget_ms = -1;
  EXPECT_THROW(planner.plan(r), InputError);
  r = short_executable_request();
  r.pitch_band = std::array<double, 2>{-0.1, 0.5};
  EXPECT_THROW(planner.plan(r), InputError);
  r.pitch_band = std::array<double, 2>{0.2, 1.6};
  EXPECT_THROW(planner.plan(r), InputError);
  r = short_executable_request();
  r.release_window = std::array<int, 2>{3, 11};
  EXPECT_THROW(planner.plan(r), InputError);
  // Over JSON the error names the field.
  try {
    throw_request_from_json(nlohmann::json::parse(R"({"pitch_band_deg": [10, 95]})"), H->model);
    FAIL() << "accepted a pitch band past 90 deg";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pitch_band_deg");
  }
  try {
    throw_request_from_json(nlohmann::json::parse(R"({"budget_ms": -5})"), H->model);
    FAIL() << "accepted a negative budget";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "budget_ms");
  }
  EXPECT_THROW(preset_request("paper-fast"), InputError);
  EXPECT_THROW(plan_method_from_string("fast"), InputError);
}

}  // namespace
}  // namespace throwmap
