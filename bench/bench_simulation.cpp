// Throw simulation speed (issue #5): one throw (real-time factor) and 100 Monte Carlo
// runs, on a synthetic right-arm underhand throw of the Hubo (0.93 s simulated); and
// (issue #12) how well the default servo tracks a smooth, feasible swing per bandwidth.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "throwmap/chain.hpp"
#include "throwmap/kinematics.hpp"

#include "throwmap/model_loader.hpp"
#include "throwmap/throw_simulation.hpp"

namespace {

using namespace throwmap;

const Model& hubo() {
  static const Model m = load_model(std::string(THROWMAP_ASSETS_DIR) + "/hubo_khr4/hubo_khr4.urdf");
  return m;
}

// A minimum-jerk RSP swing 0.3 -> -1.2 rad in 0.3 s, released mid-swing (as in the tests).
CommandTrajectory swing() {
  const Model& m = hubo();
  CommandTrajectory tr;
  tr.T_r = 0.01;
  const int qi = *m.find_q("RSP");
  for (int k = 0; k <= 80; ++k) {
    const double s = std::clamp((k - 20) / 30.0, 0.0, 1.0);
    VecX q = m.zero_configuration();
    q[qi] = 0.3 - 1.5 * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
    tr.q.push_back(q);
  }
  tr.release_index = 35;
  tr.target_W = Vec3(2.2, -0.2, -1.074453);
  return tr;
}

void BM_SimulateThrow(benchmark::State& state) {
  const Model& m = hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = swing();
  SimulationOptions o;
  o.record_every = static_cast<int>(state.range(0));
  double simulated = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate_throw(m, limits, tr, o);
    simulated += r.t_end;
    benchmark::DoNotOptimize(r.landing_p_W);
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateThrow)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MonteCarlo100(benchmark::State& state) {
  const Model& m = hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = swing();
  MonteCarloOptions mc;
  mc.runs = 100;
  mc.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const MonteCarloResult r = simulate_monte_carlo(m, limits, tr, SimulationOptions{}, mc);
    benchmark::DoNotOptimize(r.std_x);
  }
}
BENCHMARK(BM_MonteCarlo100)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);


// A smooth swing within the Hubo's limits: minimum-jerk RSP 0.3 -> -1.2 rad in 0.5 s
// (peak 5.6 rad/s of its 6.48, peak 35 rad/s^2), REP 0 -> -0.5 rad with it; released at
// mid-swing, the fastest point. The planned release velocity is the analytic one.
CommandTrajectory smooth_swing() {
  const Model& m = hubo();
  CommandTrajectory tr;
  tr.T_r = 0.01;
  const int rsp = *m.find_q("RSP"), rep = *m.find_q("REP");
  const double T = 0.5;
  const int pre = 20, n = 50, post = 30;
  auto mj = [](double s) { return 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s; };
  for (int k = 0; k <= pre + n + post; ++k) {
    const double s = std::clamp((k - pre) * tr.T_r / T, 0.0, 1.0);
    VecX q = m.zero_configuration();
    q[rsp] = 0.3 - 1.5 * mj(s);
    q[rep] = -0.5 * mj(s);
    tr.q.push_back(q);
  }
  tr.release_index = pre + n / 2;
  KinematicsData d(m);
  forward_kinematics(m, tr.q[static_cast<std::size_t>(tr.release_index)], d);
  const Chain c = make_chain(m, "Torso", "rightHandGrasp");
  VecX qd = VecX::Zero(c.dof());
  for (int j = 0; j < c.dof(); ++j) {
    const int qi = c.q_indices[static_cast<std::size_t>(j)];
    if (qi == rsp) qd[j] = -1.5 * 1.875 / T;
    if (qi == rep) qd[j] = -0.5 * 1.875 / T;
  }
  tr.planned_release_p_W = chain_point(c, d);
  tr.planned_release_v_W = point_jacobian(m, c, d) * qd;
  tr.target_W = Vec3(2.0, -0.2, -1.074453);
  return tr;
}

// Counters: release speed error [%] and release velocity error [m/s] against the plan,
// the largest joint tracking error [rad], torque events; per servo bandwidth [Hz], pure
// position servo (no feedforward), Hubo limits, implicit velocity loop.
void BM_TrackingVsBandwidth(benchmark::State& state) {
  const Model& m = hubo();
  const ActuatorLimits limits = default_actuator_limits(m);
  const CommandTrajectory tr = smooth_swing();
  SimulationOptions o;
  o.bandwidth_hz = static_cast<double>(state.range(0));
  SimulationResult r;
  for (auto _ : state) {
    r = simulate_throw(m, limits, tr, o);
    benchmark::DoNotOptimize(r.landing_p_W);
  }
  const double planned = tr.planned_release_v_W.norm();
  state.counters["speed_err_pct"] = 100.0 * (r.release_v_W.norm() - planned) / planned;
  state.counters["v_err_m_s"] = r.release_v_error.norm();
  double e = 0;
  for (const JointSeries& s : r.joints)
    for (std::size_t k = 0; k < s.q.size(); ++k) e = std::max(e, std::abs(s.q[k] - s.q_cmd[k]));
  state.counters["max_track_err_rad"] = e;
  state.counters["torque_events"] = static_cast<double>(r.torque_events.size());
  state.counters["diverged"] = r.status == SimulationStatus::kDiverged ? 1 : 0;
}
BENCHMARK(BM_TrackingVsBandwidth)
    ->Arg(10)->Arg(20)->Arg(30)->Arg(40)->Arg(60)->Arg(80)->Arg(120)->Arg(200)
    ->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
