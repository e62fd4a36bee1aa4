// Velocity capability (issue 12): the largest hand speed reachable exactly along the
// paper's release direction (pitch 45 deg, yaw 4 deg: d = (cos45 cos4, cos45 sin4, sin45)
// in the Torso = world frame) from each pose of the 1,000,000-sample Hubo right-arm map
// (Torso -> rightHandGrasp, RSP..RWP, seed 1, as bench_srm), within the facts' no-load
// speeds (assets/hubo_khr4/actuators.json). Counters: the map-wide maximum, the fraction
// of kept samples reaching 4.85 m/s (the paper's release speed), both without and with
// the torso yaw TY as an extra joint; the LP alone per solve (warm and cold start) and
// the bound. 2 threads for the map.
//   build/bench/bench_capability --benchmark_filter=Srm   prints the figures
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include "throwmap/actuator_limits.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/line_reach_bound.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/velocity_capability.hpp"

namespace throwmap {
namespace {

constexpr int kThreads = 2;
constexpr double kPaperSpeed = 4.85;  // [m/s], the paper's commanded release speed

struct Hubo {
  Model model = load_model(hubo_urdf_path());
  CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
  ActuatorLimits limits = default_actuator_limits(model);
};

const Hubo& hubo() {
  static const Hubo h;
  return h;
}

const SparseReachableMap& map_1m() {
  static const SparseReachableMap map = [] {
    SrmRequest r;
    r.chain_base = "Torso";
    r.chain_tip = "rightHandGrasp";
    r.active_joints = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
    r.samples = 1'000'000;
    r.seed = 1;
    SrmBuildOptions o;
    o.threads = kThreads;
    return build_srm(hubo().world, r, o);
  }();
  return map;
}

Vec3 release_direction() {
  const double pitch = 45.0 * M_PI / 180.0;
  const double yaw = 4.0 * M_PI / 180.0;
  return {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The whole map: FK + Jacobian + LP per kept sample. Arg: 0 arm only, 1 with TY.
void BM_SrmCapability(benchmark::State& state) {
  const auto& map = map_1m();
  const std::vector<std::string> extra = state.range(0) ? std::vector<std::string>{"TY"} : std::vector<std::string>{};
  std::vector<float> values;
  double seconds = 0;
  double cpu = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_seconds();
    values = srm_velocity_capability(hubo().model, map, release_direction(), hubo().limits, kThreads, extra);
    cpu += process_cpu_seconds() - c0;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(values.data());
  }
  const double max = values.empty() ? 0.0 : static_cast<double>(*std::max_element(values.begin(), values.end()));
  const auto reach = std::count_if(values.begin(), values.end(), [](float v) { return v >= kPaperSpeed; });
  state.SetLabel(state.range(0) ? "arm + TY" : "arm");
  state.counters["kept"] = static_cast<double>(map.size());
  state.counters["max_m_s"] = max;
  state.counters["frac_ge_4.85"] = static_cast<double>(reach) / static_cast<double>(map.size());
  // Wall time per kept sample with kThreads threads (FK + Jacobian + LP).
  const double samples = static_cast<double>(map.size()) * static_cast<double>(state.iterations());
  state.counters["us_per_sample"] = seconds * 1e6 / samples;
  // CPU of all threads per sample: what the machine's load does not change.
  state.counters["cpu_us_per_sample"] = cpu * 1e6 / samples;
}
BENCHMARK(BM_SrmCapability)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Jacobians (7 arm columns) of 4096 map samples, computed once.
const std::vector<Jacobian3X>& jacobians() {
  static const std::vector<Jacobian3X> js = [] {
    const SrmBinding b = bind_srm(hubo().model, map_1m().header);
    KinematicsData data(hubo().model);
    std::vector<Jacobian3X> out;
    for (std::size_t i = 0; i < 4096; ++i) {
      update_kinematics(hubo().model, srm_configuration(b, map_1m().joints(i * 199)), data);
      out.push_back(point_jacobian(hubo().model, b.chain, data));
    }
    return out;
  }();
  return js;
}

VecX arm_limits() {
  const SrmBinding b = bind_srm(hubo().model, map_1m().header);
  VecX v(static_cast<Eigen::Index>(b.active_q.size()));
  for (std::size_t k = 0; k < b.active_q.size(); ++k)
    v[static_cast<Eigen::Index>(k)] = hubo().limits.max_velocity[b.active_q[k]];
  return v;
}

// One LP solve. Arg: 1 warm start from the previous sample's basis, 0 cold (standard basis).
void BM_CapabilityLp(benchmark::State& state) {
  const auto& js = jacobians();
  const VecX v = arm_limits();
  const Vec3 d = release_direction();
  const bool warm = state.range(0) != 0;
  VelocityCapability lp(7);
  std::size_t i = 0;
  for (auto _ : state) {
    if (!warm) lp.reset();
    benchmark::DoNotOptimize(lp.solve(js[i++ & 4095], v, d).speed);
  }
  state.SetLabel(warm ? "warm start" : "cold start");
}
BENCHMARK(BM_CapabilityLp)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_CapabilityUpperBound(benchmark::State& state) {
  const auto& js = jacobians();
  const VecX v = arm_limits();
  const Vec3 d = release_direction();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(capability_upper_bound(js[i++ & 4095], v, d));
}
BENCHMARK(BM_CapabilityUpperBound)->Unit(benchmark::kNanosecond);

// How much the bound prunes: the fraction of kept samples whose bound reaches 4.85 m/s
// (only those need the LP), and how often the LP then confirms it. Arm only, 1 thread.
void BM_SrmBoundPruning(benchmark::State& state) {
  const auto& map = map_1m();
  const CapabilityColumns cols = capability_columns(hubo().model, map, hubo().limits);
  const Vec3 d = release_direction();
  std::size_t pass = 0;
  for (auto _ : state) {
    pass = 0;
    KinematicsData data(hubo().model);
    for (std::size_t i = 0; i < map.size(); ++i) {
      const Jacobian3X J = capability_jacobian(hubo().model, cols, srm_configuration(cols.binding, map.joints(i)), data);
      pass += capability_upper_bound(J, cols.v_max, d) >= kPaperSpeed ? 1 : 0;
    }
  }
  state.counters["frac_bound_ge_4.85"] = static_cast<double>(pass) / static_cast<double>(map.size());
}
BENCHMARK(BM_SrmBoundPruning)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The line's reach bound (line_reach_bound.hpp) over the 1M map toward the paper's
// release direction, from the arm's capabilities (computed once, outside the timing).
// Arg: cover cell side in mm (2 cells of cover). Counters: the bound and its length.
void BM_LineReachBound(benchmark::State& state) {
  const auto& map = map_1m();
  static const std::vector<float> capability =
      srm_velocity_capability(hubo().model, map, release_direction(), hubo().limits, kThreads);
  static const std::vector<Vec3> p_W = srm_hand_points_W(hubo().model, map);
  LineReachOptions o;
  o.cell = 1e-3 * static_cast<double>(state.range(0));
  LineReachBound b;
  for (auto _ : state) {
    b = line_reach_bound(p_W, capability, release_direction(), o);
    benchmark::DoNotOptimize(b.line_speed);
  }
  state.counters["line_m_s"] = b.line_speed;
  state.counters["line_m"] = b.line_length;
}
BENCHMARK(BM_LineReachBound)->Arg(20)->Arg(10)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace throwmap

BENCHMARK_MAIN();
