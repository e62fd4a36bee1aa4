// Throw simulation speed (issue #5): one throw (real-time factor) and 100 Monte Carlo
// runs, on a synthetic right-arm underhand throw of the Hubo (0.93 s simulated).
#include <benchmark/benchmark.h>

#include <algorithm>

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

}  // namespace

BENCHMARK_MAIN();
