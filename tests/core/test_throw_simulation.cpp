// The Bullet throw simulation: the multibody against the Model's kinematics, the free
// ball against analytic ballistics, energy, a synthetic right-arm throw (landing vs the
// achieved / planned release), torque events, step size, non-finite input, Monte Carlo
// determinism, JSON, and the paper preset planned by the throw planner.
#include <gtest/gtest.h>

#include <cmath>

#include "srm_test_arm.hpp"
#include "test_support.hpp"
#include "throw_simulation_bullet.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/random.hpp"
#include "throwmap/throw_planner.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {
namespace {

constexpr double kFloor = -1.074453;

// A smooth (minimum-jerk) RSP swing from q0 to q1 in T seconds after 0.2 s at rest,
// 0.3 s at rest after; release at the fastest point (mid-swing). Planned release state:
// FK and the analytic joint speed at that tick.
CommandTrajectory rsp_swing(const Model& m, double q0, double q1, double T) {
  CommandTrajectory tr;
  tr.T_r = 0.01;
  const int qi = *m.find_q("RSP");
  const int pre = 20, n = static_cast<int>(std::lround(T / tr.T_r)), post = 30;
  for (int k = 0; k <= pre + n + post; ++k) {
    const double s = std::clamp((k - pre) * tr.T_r / T, 0.0, 1.0);
    VecX q = m.zero_configuration();
    q[qi] = q0 + (q1 - q0) * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
    tr.q.push_back(q);
  }
  tr.release_index = pre + n / 2;
  KinematicsData d(m);
  forward_kinematics(m, tr.q[static_cast<std::size_t>(tr.release_index)], d);
  const Chain c = make_chain(m, "Torso", "rightHandGrasp");
  VecX qd = VecX::Zero(c.dof());
  for (int j = 0; j < c.dof(); ++j)
    if (c.q_indices[static_cast<std::size_t>(j)] == qi) qd[j] = (q1 - q0) * 1.875 / T;
  tr.planned_release_p_W = chain_point(c, d);
  tr.planned_release_v_W = point_jacobian(m, c, d) * qd;
  tr.target_W = Vec3(2.2, -0.2, kFloor);
  return tr;
}

double horizontal(const Vec3& a, const Vec3& b) { return (a - b).head<2>().norm(); }

TEST(ThrowSimulation, BulletMultibodyMatchesTheModelKinematics) {
  const Model& m = test::hubo();
  sim::BulletWorld world(&m, *m.find_link("rightHandGrasp"), sim::BallParameters{}, 9.81, kFloor);
  KinematicsData d(m);
  for (int trial = 0; trial < 5; ++trial) {
    SampleRng rng(7, static_cast<std::uint64_t>(trial));
    VecX q(m.nq());
    for (int i = 0; i < m.nq(); ++i) q[i] = rng.uniform(-1.5, 1.5);
    world.set_state(q, VecX::Zero(m.nq()));
    forward_kinematics(m, q, d);
    for (std::size_t l = 0; l < m.links.size(); ++l) {
      const Iso3 X = world.link_pose_W(static_cast<int>(l));
      // Bullet is single precision: micrometres.
      EXPECT_LT((X.translation() - d.X_WL[l].translation()).norm(), 1e-5) << m.links[l].name;
      EXPECT_LT((X.linear() - d.X_WL[l].linear()).norm(), 1e-5) << m.links[l].name;
    }
    VecX q_back, qd_back;
    world.get_state(q_back, qd_back);
    EXPECT_LT((q_back - q).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(ThrowSimulation, PrincipalFrameDiagonalisesTheInertia) {
  Inertial in;
  in.mass = 1.0;
  in.p_LCom = Vec3(0.1, -0.2, 0.3);
  in.I_Com << 0.02, 0.003, -0.001, 0.003, 0.01, 0.002, -0.001, 0.002, 0.015;
  Vec3 moments;
  const Iso3 X_LI = sim::principal_frame(in, &moments);
  EXPECT_NEAR(X_LI.linear().determinant(), 1.0, 1e-12);
  const Mat3 I_I = X_LI.linear().transpose() * in.I_Com * X_LI.linear();
  EXPECT_LT((I_I - Mat3(moments.asDiagonal())).norm(), 1e-12);
  EXPECT_TRUE(X_LI.translation().isApprox(in.p_LCom));
}

// Issue #5: a free ball matches analytic ballistics (no drag) within 1 mm at landing.
// Measured: 0.002 mm at dt = 1 ms (velocity-Verlet correction; plain semi-implicit Euler
// lands about 3 mm short).
TEST(ThrowSimulation, FreeBallMatchesAnalyticBallistics) {
  SimulationOptions o;
  const std::vector<std::pair<Vec3, Vec3>> launches = {{Vec3(0, -0.2, -0.27), Vec3(3.46, 0.23, 3.46)},
                                                       {Vec3(0.3, -0.4, 0.04), Vec3(3.4, 0.24, 3.41)},
                                                       {Vec3(0, 0, 0.5), Vec3(-1, 2, 0)}};
  for (const auto& [p0, v0] : launches) {
    const SimulationResult r = simulate_ball_flight(p0, v0, o);
    ASSERT_EQ(r.status, SimulationStatus::kLanded);
    const double zc = kFloor + o.ball_radius;
    const double t = (v0.z() + std::sqrt(v0.z() * v0.z() + 2 * 9.81 * (p0.z() - zc))) / 9.81;
    const Vec3 exact(p0.x() + v0.x() * t, p0.y() + v0.y() * t, zc);
    EXPECT_LT((r.landing_p_W - exact).norm(), 1e-3);
    EXPECT_NEAR(r.t_landing, t, 1e-4);
    EXPECT_LT(horizontal(r.landing_p_W, r.ballistic_landing_achieved_W), 1e-3);
  }
  // Quadratic drag shortens the throw (racquetball C_d 0.5: a few centimetres at 5 m/s).
  o.drag_coefficient = 0.5;
  const SimulationResult dragged = simulate_ball_flight(launches[0].first, launches[0].second, o);
  ASSERT_EQ(dragged.status, SimulationStatus::kLanded);
  const double shortfall = dragged.ballistic_landing_achieved_W.x() - dragged.landing_p_W.x();
  EXPECT_GT(shortfall, 0.02);
  EXPECT_LT(shortfall, 0.5);
}

TEST(ThrowSimulation, PassiveRobotConservesEnergy) {
  const Model& m = test::hubo();
  CommandTrajectory tr = rsp_swing(m, -1.0, -1.0, 0.3);  // arm raised, then let go
  tr.release_index = -1;
  SimulationOptions o;
  o.ideal = true;
  o.kp = VecX::Zero(m.nq());
  o.kd = VecX::Zero(m.nq());
  o.time_cap = 0.8;
  const SimulationResult r = simulate_throw(m, ActuatorLimits{}, tr, o);
  ASSERT_EQ(r.status, SimulationStatus::kTimeCap);
  double drift = 0, swing = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    drift = std::max(drift, std::abs(r.energy[i] - r.energy[0]));
    swing = std::max(swing, std::abs(r.joints[static_cast<std::size_t>(*m.find_q("RSP"))].q[i] + 1.0));
  }
  EXPECT_GT(swing, 0.5);   // the arm really fell
  // Semi-implicit Euler in single precision: measured 0.036 J against the ~8 J the
  // falling arm trades between potential and kinetic energy.
  EXPECT_LT(drift, 0.08);
}

TEST(ThrowSimulation, SyntheticThrowLandsWhereItsReleaseSendsIt) {
  const Model& m = test::hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = rsp_swing(m, 0.3, -1.2, 0.3);
  // Work-energy under the servo: E(t) - E(0) = actuator work while the ball is held.
  SimulationOptions o;
  o.ideal = true;
  const SimulationResult pd = simulate_throw(m, limits, tr, o);
  ASSERT_EQ(pd.status, SimulationStatus::kLanded);
  EXPECT_TRUE(pd.released);
  EXPECT_NEAR(pd.t_release, tr.release_index * tr.T_r, 1e-9);
  EXPECT_LT(horizontal(pd.landing_p_W, pd.ballistic_landing_achieved_W), 0.01);
  double dev = 0, work = 0;
  for (std::size_t i = 0; i < pd.t.size() && pd.t[i] < pd.t_release; ++i) {
    dev = std::max(dev, std::abs(pd.energy[i] - pd.energy[0] - pd.actuator_work[i]));
    work = std::max(work, std::abs(pd.actuator_work[i]));
  }
  EXPECT_GT(work, 1.0);
  EXPECT_LT(dev, 0.02 * work);
  EXPECT_TRUE(pd.torque_events.empty());
  EXPECT_TRUE(pd.velocity_events.empty());

  // Ideal actuators with inverse-dynamics feedforward track the command: the release
  // velocity within 5 cm/s of the planned one, the landing within 4 cm of the landing
  // the planned release gives (measured 2.3 cm: the linear interpolation's chord speed
  // at the release tick is 0.3 % below the swing's analytic peak).
  o.feedforward = Feedforward::kInverseDynamics;
  const SimulationResult ff = simulate_throw(m, limits, tr, o);
  ASSERT_EQ(ff.status, SimulationStatus::kLanded);
  EXPECT_LT(horizontal(ff.landing_p_W, ff.ballistic_landing_achieved_W), 0.01);
  EXPECT_LT(ff.release_v_error.norm(), 0.05);
  EXPECT_LT(ff.release_p_error.norm(), 0.005);
  EXPECT_LT(horizontal(ff.landing_p_W, ff.ballistic_landing_planned_W), 0.04);

  // Time series: one row per step, every joint of the command recorded.
  ASSERT_EQ(ff.joints.size(), static_cast<std::size_t>(m.nq()));
  for (const JointSeries& s : ff.joints) ASSERT_EQ(s.q.size(), ff.t.size());
  EXPECT_EQ(ff.com_W.size(), ff.t.size());
  EXPECT_GT(ff.ball_p_W.size(), 100u);
  // Standing still the base carries the robot's weight.
  EXPECT_NEAR(ff.base_force_W[10].z(), (ff.robot_mass + 0.0427) * 9.81, 0.5);
  EXPECT_GT(ff.peak_horizontal_force, 10.0);
  EXPECT_TRUE(ff.support_known);
}

// An aggressive profile in the style of the paper's step entry: RSP ramps at 6 rad/s
// (within its 6.48 rad/s) and reverses within one command period (1200 rad/s^2).
CommandTrajectory rsp_reversal(const Model& m) {
  CommandTrajectory tr;
  tr.T_r = 0.01;
  const int qi = *m.find_q("RSP");
  for (int k = 0; k <= 70; ++k) {
    VecX q = m.zero_configuration();
    const int j = std::clamp(k - 10, 0, 30);
    q[qi] = 0.3 - 0.06 * (j <= 15 ? j : 30 - j);
    tr.q.push_back(q);
  }
  tr.release_index = 60;
  return tr;
}

TEST(ThrowSimulation, TorqueEventsWithHuboLimitsNotWhenIdeal) {
  const Model& m = test::hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = rsp_reversal(m);
  SimulationOptions o;
  const SimulationResult hubo = simulate_throw(m, limits, tr, o);
  ASSERT_NE(hubo.status, SimulationStatus::kNonFiniteState);
  // Velocity steps at ticks 10 (start), 25 (reversal) and 40 (stop); nothing at rest.
  bool reversal = false;
  for (const LimitEvent& e : hubo.torque_events) {
    EXPECT_GT(std::abs(e.peak_demand), e.limit);
    EXPECT_LE(e.t_start, e.t_end);
    EXPECT_GE(e.tick, 9) << e.joint;
    if (e.joint == "RSP" && e.tick >= 24 && e.tick <= 28) reversal = true;
  }
  EXPECT_TRUE(reversal);
  // Applied torque never above the limit.
  const JointSeries& s = hubo.joints[static_cast<std::size_t>(*m.find_q("RSP"))];
  for (const double tau : s.tau) EXPECT_LE(std::abs(tau), 35.0 + 1e-9);
  o.ideal = true;
  const SimulationResult ideal = simulate_throw(m, limits, tr, o);
  EXPECT_TRUE(ideal.torque_events.empty());
  EXPECT_TRUE(ideal.velocity_events.empty());
}

// Halving dt (1 ms -> 0.5 ms) moves the landing by less than 1 cm (measured 2.3 mm).
TEST(ThrowSimulation, HalvingTheStepBarelyMovesTheLanding) {
  const Model& m = test::hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = rsp_swing(m, 0.3, -1.2, 0.3);
  SimulationOptions o;
  o.record_every = 0;
  const SimulationResult a = simulate_throw(m, limits, tr, o);
  o.dt = 0.5e-3;
  const SimulationResult b = simulate_throw(m, limits, tr, o);
  ASSERT_EQ(a.status, SimulationStatus::kLanded);
  ASSERT_EQ(b.status, SimulationStatus::kLanded);
  EXPECT_LT(horizontal(a.landing_p_W, b.landing_p_W), 0.01);
}

TEST(ThrowSimulation, NonFiniteCommandsEndWithAStatus) {
  const Model& m = test::hubo();
  CommandTrajectory tr = rsp_swing(m, 0.3, -1.2, 0.3);
  tr.q[30][*m.find_q("REP")] = std::numeric_limits<double>::quiet_NaN();
  const SimulationResult r = simulate_throw(m, default_actuator_limits(m), tr, SimulationOptions{});
  EXPECT_EQ(r.status, SimulationStatus::kNonFiniteState);
  EXPECT_NE(r.message.find("REP"), std::string::npos) << r.message;
  EXPECT_LT(r.t_end, 0.31);
  EXPECT_GT(r.t_end, 0.28);
  // Absurd gains: the explicit servo diverges, reported, no crash.
  SimulationOptions o;
  o.ideal = true;
  o.kp = VecX::Constant(m.nq(), 1e7);
  o.kd = VecX::Constant(m.nq(), 1e5);
  const SimulationResult d = simulate_throw(m, ActuatorLimits{}, rsp_swing(m, 0.3, -1.2, 0.3), o);
  EXPECT_TRUE(d.status == SimulationStatus::kDiverged || d.status == SimulationStatus::kNonFiniteState);
}

TEST(ThrowSimulation, MonteCarloIsDeterministicAndThreadIndependent) {
  const Model& m = test::hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = rsp_swing(m, 0.3, -1.2, 0.3);
  MonteCarloOptions mc;
  mc.runs = 8;
  mc.seed = 42;
  mc.threads = 1;
  const MonteCarloResult a = simulate_monte_carlo(m, limits, tr, SimulationOptions{}, mc);
  mc.threads = 3;
  const MonteCarloResult b = simulate_monte_carlo(m, limits, tr, SimulationOptions{}, mc);
  ASSERT_EQ(a.runs.size(), 8u);
  EXPECT_EQ(a.landed, 8);
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].landing_p_W, b.runs[i].landing_p_W);
    EXPECT_EQ(a.runs[i].release_delay, b.runs[i].release_delay);
  }
  EXPECT_EQ(a.std_x, b.std_x);
  EXPECT_GT(a.std_x + a.std_y, 1e-3);  // the noise scatters the landing
  mc.seed = 43;
  const MonteCarloResult c = simulate_monte_carlo(m, limits, tr, SimulationOptions{}, mc);
  EXPECT_NE(a.runs[0].landing_p_W, c.runs[0].landing_p_W);
}

TEST(ThrowSimulation, JsonRoundTripAndInputErrors) {
  const Model& m = test::hubo();
  CommandTrajectory tr = rsp_swing(m, 0.3, -1.2, 0.3);
  tr.joint_names = {};
  const CommandTrajectory back = command_trajectory_from_json(to_json(tr));
  EXPECT_EQ(back.T_r, tr.T_r);
  EXPECT_EQ(back.release_index, tr.release_index);
  ASSERT_EQ(back.q.size(), tr.q.size());
  EXPECT_LT((back.q[35] - tr.q[35]).norm(), 1e-12);
  EXPECT_LT((back.planned_release_v_W - tr.planned_release_v_W).norm(), 1e-12);
  // A subset of joints, nested under "plan", the rest held at q_rest.
  const CommandTrajectory sub = command_trajectory_from_json(
      R"({"plan": {"T_r": 0.01, "joints": ["RSP", "REP"], "q": [[0, 0], [-0.1, -0.2], [-0.2, -0.3]],
          "release_index": 2, "release": {"p": [0, 0, 0], "v": [1, 0, 1]}, "target": [1, 0, -1.074453]}})");
  EXPECT_EQ(sub.joint_names.size(), 2u);
  SimulationOptions o;
  o.time_cap = 1.0;
  const SimulationResult r = simulate_throw(m, default_actuator_limits(m), sub, o);
  EXPECT_EQ(r.joints.size(), 2u);
  EXPECT_FALSE(to_json(r, true).empty());
  EXPECT_NE(time_series_csv(r).find("RSP.q_cmd"), std::string::npos);

  EXPECT_THROW(command_trajectory_from_json("{"), InputError);
  EXPECT_THROW(command_trajectory_from_json(R"({"q": [[0]]})"), InputError);
  CommandTrajectory bad = sub;
  bad.joint_names = {"RSP", "NOPE"};
  EXPECT_THROW(simulate_throw(m, default_actuator_limits(m), bad, o), InputError);
  bad = sub;
  bad.release_index = 9;
  EXPECT_THROW(simulate_throw(m, default_actuator_limits(m), bad, o), InputError);
  bad = sub;
  o.dt = 0.003;  // 10 ms is not a multiple of 3 ms
  EXPECT_THROW(simulate_throw(m, default_actuator_limits(m), bad, o), InputError);
}

// The paper preset planned by the throw planner (60k-sample SRM as in its tests).
struct PresetPlan {
  bool ok = false;
  std::string why;
  ThrowPlan plan;
  CommandTrajectory trajectory;
};

PresetPlan plan_preset(int release_index, bool retarget) {
  PresetPlan out;
  const Model& model = test::hubo();
  try {
    CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
    const SparseReachableMap map = test::hubo_right_arm_srm(world, 60000);
    const SrmIndex index(map, SrmIndexKind::kVoxelHash);
    ThrowPlanner planner(world, map, index, default_actuator_limits(model));
    ThrowRequest req = paper_preset_request();
    // Start from the home pose with the right arm further out, clear of the hip proxies.
    req.q_initial = model.home_configuration();
    req.q_initial[*model.find_q("RSR")] = -0.3;
    req.release_index = release_index;
    req.retarget = retarget;
    out.plan = planner.plan(req);
  } catch (const std::exception& e) {
    out.why = e.what();
    return out;
  }
  if (out.plan.status != PlanStatus::kOk) {
    out.why = to_string(out.plan.status);
    return out;
  }
  CommandTrajectory& tr = out.trajectory;
  tr.T_r = out.plan.request.T_r;
  tr.q = out.plan.q;
  tr.release_index = out.plan.release_step;
  tr.planned_release_p_W = out.plan.p_WR_actual;
  tr.planned_release_v_W = out.plan.release.V_W;
  tr.target_W = out.plan.request.p_WT;
  out.ok = true;
  return out;
}

// Issue #5: with the Hubo limits, the preset's torque events are where the planner
// predicted them (its step entry at the line start).
TEST(ThrowSimulation, InputCheckWithoutRunningMatchesTheRun) {
  const Model& m = test::hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = rsp_swing(m, 0.3, -1.2, 0.3);
  EXPECT_NO_THROW(check_simulation_input(m, limits, tr, SimulationOptions{}));
  const auto field = [&](const CommandTrajectory& t, const SimulationOptions& o) {
    std::string check, run;
    try {
      check_simulation_input(m, limits, t, o);
    } catch (const InputError& e) {
      check = e.field();
    }
    try {
      simulate_throw(m, limits, t, o);
    } catch (const InputError& e) {
      run = e.field();
    }
    EXPECT_EQ(check, run);
    return check;
  };
  SimulationOptions o;
  o.dt = 0.003;  // T_r = 0.01 is not a multiple
  EXPECT_EQ(field(tr, o), "dt");
  o = SimulationOptions{};
  o.ball_radius = 0;
  EXPECT_EQ(field(tr, o), "ball_radius");
  o = SimulationOptions{};
  o.kp = VecX::Ones(3);
  EXPECT_EQ(field(tr, o), "kp/kd");
  CommandTrajectory bad = tr;
  bad.grasp_link = "nowhere";
  EXPECT_EQ(field(bad, SimulationOptions{}), "grasp_link");
}

TEST(ThrowSimulation, PresetTorqueEventsWhereThePlannerPredictedThem) {
  const PresetPlan p = plan_preset(-1, false);
  ASSERT_TRUE(p.ok) << "planner failed: " << p.why;
  const Model& m = test::hubo();
  const SimulationResult r = simulate_throw(m, default_actuator_limits(m), p.trajectory, SimulationOptions{});
  ASSERT_EQ(r.status, SimulationStatus::kLanded) << r.message;
  ASSERT_FALSE(r.torque_events.empty());
  bool matched = false;
  for (const JointFeasibility& f : p.plan.feasibility) {
    if (f.torque_ok) continue;
    for (const LimitEvent& e : r.torque_events)
      if (e.joint == f.name && std::abs(e.tick - f.peak_torque_step) <= 2) matched = true;
  }
  EXPECT_TRUE(matched);
  SimulationOptions ideal;
  ideal.ideal = true;
  EXPECT_TRUE(simulate_throw(m, default_actuator_limits(m), p.trajectory, ideal).torque_events.empty());
}

// Issue #5: with ideal, unlimited actuators (and inverse-dynamics feedforward) the
// executed plan lands within a few centimetres of the target: measured 3.9 cm for the
// retargeted preset released at line point 6 (1.7 cm of it because the planner aims
// the ball centre at the floor, while the ball touches down with its centre 28.5 mm up).
TEST(ThrowSimulation, IdealActuatorsLandThePlanNearTheTarget) {
  const PresetPlan p = plan_preset(6, true);
  ASSERT_TRUE(p.ok) << "planner failed: " << p.why;
  const Model& m = test::hubo();
  SimulationOptions o;
  o.ideal = true;
  o.feedforward = Feedforward::kInverseDynamics;
  const SimulationResult r = simulate_throw(m, default_actuator_limits(m), p.trajectory, o);
  ASSERT_EQ(r.status, SimulationStatus::kLanded) << r.message;
  EXPECT_LT(r.landing_error, 0.06);
  EXPECT_LT(r.release_v_error.norm(), 0.05);
}

}  // namespace
}  // namespace throwmap
