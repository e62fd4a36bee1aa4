// Throw planner timings on the Hubo right arm with a prebuilt 100k-sample SRM:
// the paper preset (step and moving entry), IK per line point (JT vs DLS on the same
// lines), success over 100 random floor targets, and the throw styles.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>

#include "throwmap/model_loader.hpp"
#include "throwmap/random.hpp"
#include "throwmap/throw_planner.hpp"

namespace throwmap {
namespace {

struct Setup {
  Model model = load_model(hubo_urdf_path());
  CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
  SparseReachableMap map;
  std::unique_ptr<SrmIndex> index;
  std::unique_ptr<ThrowPlanner> planner;
  Setup() {
    SrmRequest r;
    r.chain_base = "Torso";
    r.chain_tip = "rightHandGrasp";
    r.active_joints = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
    r.samples = 100000;
    r.seed = 1;
    map = build_srm(world, r);
    index = std::make_unique<SrmIndex>(map, SrmIndexKind::kVoxelHash);
    planner = std::make_unique<ThrowPlanner>(world, map, *index, default_actuator_limits(model));
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

void BM_PlanPaperPreset(benchmark::State& state) {
  Setup& s = setup();
  ThrowRequest r = paper_preset_request();
  r.entry = state.range(0) ? EntryMode::kMoving : EntryMode::kStep;
  if (state.range(0)) r.acceleration_scale = 10;
  r.retarget = state.range(0) != 0;
  ThrowPlan p;
  std::uint64_t seed = 0;
  double torque_rsp = 0, worst_ratio = 0;
  int ok = 0, n = 0;
  for (auto _ : state) {
    r.seed = ++seed;
    p = s.planner->plan(r);
    ++n;
    if (p.status == PlanStatus::kOk) {
      ++ok;
      torque_rsp += p.feasibility[0].peak_torque;
      worst_ratio += p.limit_ratio;
    }
  }
  state.counters["success"] = static_cast<double>(ok) / n;
  state.counters["RSP_peak_torque_Nm"] = ok ? torque_rsp / ok : 0;
  state.counters["limit_ratio"] = ok ? worst_ratio / ok : 0;
  state.SetLabel(r.entry == EntryMode::kStep ? "paper step entry" : "moving entry, a x10");
}
BENCHMARK(BM_PlanPaperPreset)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->ComputeStatistics("median", [](const std::vector<double>& v) {
  std::vector<double> c = v;
  std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(c.size() / 2), c.end());
  return c[c.size() / 2];
})->Repetitions(5)->ReportAggregatesOnly(true);

// IK per point, JT vs DLS, on the same 20 lines (from preset plans, seeds 1..20).
void BM_IkPerPoint(benchmark::State& state) {
  Setup& s = setup();
  static std::vector<ThrowPlan> lines;
  if (lines.empty()) {
    ThrowRequest r = paper_preset_request();
    r.ik.method = IkMethod::kDampedLeastSquares;
    for (std::uint64_t seed = 1; lines.size() < 20 && seed < 200; ++seed) {
      r.seed = seed;
      ThrowPlan p = s.planner->plan(r);
      if (p.status == PlanStatus::kOk) lines.push_back(std::move(p));
    }
  }
  IkOptions o;
  o.method = state.range(0) ? IkMethod::kDampedLeastSquares : IkMethod::kJacobianTranspose;
  KinematicsData d(s.model);
  std::int64_t points = 0, converged = 0, iterations = 0;
  double residual = 0;
  for (auto _ : state) {
    for (const ThrowPlan& p : lines) {
      VecX q = p.line_q[0];
      for (std::size_t n = 1; n < p.line_W.size(); ++n) {
        const IkResult ik = solve_ik(s.model, s.planner->chain(), p.line_W[n], q, o, d);
        ++points;
        converged += ik.converged();
        iterations += ik.iterations;
        residual += ik.residual;
        q = ik.q;
      }
    }
  }
  state.SetItemsProcessed(points);
  state.counters["us_per_point"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["success"] = static_cast<double>(converged) / static_cast<double>(points);
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(points);
  state.counters["residual_m"] = residual / static_cast<double>(points);
  state.SetLabel(to_string(o.method));
}
BENCHMARK(BM_IkPerPoint)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Success rate over 100 random floor targets 1.5-4 m ahead, +-1.5 m sideways.
void BM_RandomTargets(benchmark::State& state) {
  Setup& s = setup();
  int ok = 0, feasible = 0, n = 0;
  for (auto _ : state) {
    ok = feasible = n = 0;
    for (std::uint64_t i = 0; i < 100; ++i) {
      SampleRng rng(99, i);
      ThrowRequest r = paper_preset_request();
      r.p_WT = Vec3(rng.uniform(1.5, 4.0), rng.uniform(-1.5, 1.5), -1.074453);
      r.retarget = true;
      r.style = ThrowStyle::kFree;
      r.max_candidates = 500;
      const ThrowPlan p = s.planner->plan(r);
      ++n;
      ok += p.status == PlanStatus::kOk;
      feasible += p.feasible;
    }
  }
  state.counters["success"] = static_cast<double>(ok) / n;
  state.counters["feasible"] = static_cast<double>(feasible) / n;
}
BENCHMARK(BM_RandomTargets)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_Styles(benchmark::State& state) {
  Setup& s = setup();
  const auto style = static_cast<ThrowStyle>(state.range(0));
  int ok = 0, n = 0;
  double ratio = 0;
  for (auto _ : state) {
    ThrowRequest r = paper_preset_request();
    r.style = style;
    r.pitch.reset();
    r.retarget = true;
    r.seed = static_cast<std::uint64_t>(n + 1);
    const ThrowPlan p = s.planner->plan(r);
    ++n;
    if (p.status == PlanStatus::kOk) ++ok, ratio += p.limit_ratio;
  }
  state.counters["success"] = static_cast<double>(ok) / n;
  state.counters["limit_ratio"] = ok ? ratio / ok : 0;
  state.SetLabel(to_string(style));
}
BENCHMARK(BM_Styles)->DenseRange(0, 3)->Iterations(10)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace throwmap

BENCHMARK_MAIN();
