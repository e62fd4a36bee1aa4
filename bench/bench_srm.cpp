// Sparse reachable map: sampling rate (throwmap checker vs FCL on the same proxies and
// pairs), time to a 1,000,000-sample map, bytes per sample, and nearest / batch
// "within d" queries (kd-tree vs voxel hash). Hubo right arm: RSP RSR RSY REP RWY RWR
// RWP active, everything else static at zero, proxy mode, 5% inflation, 2 threads.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "fcl_scene.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/random.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/srm_file.hpp"
#include "throwmap/srm_index.hpp"

namespace throwmap {
namespace {

constexpr int kThreads = 2;

struct Hubo {
  Model model = load_model(hubo_urdf_path());
  CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
};

const Hubo& hubo() {
  static const Hubo h;
  return h;
}

SrmRequest right_arm(std::uint64_t samples, std::uint64_t seed = 1) {
  SrmRequest r;
  r.chain_base = "Torso";
  r.chain_tip = "rightHandGrasp";
  r.active_joints = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
  r.samples = samples;
  r.seed = seed;
  return r;
}

SrmBuildOptions threads(int n) {
  SrmBuildOptions o;
  o.threads = n;
  return o;
}

const SparseReachableMap& map_1m() {
  static const SparseReachableMap map = build_srm(hubo().world, right_arm(1'000'000), threads(kThreads));
  return map;
}

void report_build(benchmark::State& state, const SrmStats& total, double seconds) {
  state.counters["kept_per_s"] = benchmark::Counter(static_cast<double>(total.kept) / seconds);
  state.counters["tried_per_s"] = benchmark::Counter(static_cast<double>(total.tried) / seconds);
  state.counters["acceptance"] = static_cast<double>(total.kept) / static_cast<double>(total.tried);
  state.counters["threads"] = total.threads;
}

// Valid samples per second, throwmap checker (Bullet shapes, own narrow phase, pair cache).
void BM_SrmBuildThrowmap(benchmark::State& state) {
  const auto samples = static_cast<std::uint64_t>(state.range(0));
  SrmStats total;
  double seconds = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    SrmStats s;
    benchmark::DoNotOptimize(build_srm(hubo().world, right_arm(samples, seed++), threads(kThreads), &s));
    total.kept += s.kept;
    total.tried += s.tried;
    total.threads = s.threads;
    seconds += s.seconds;
  }
  report_build(state, total, seconds);
}
BENCHMARK(BM_SrmBuildThrowmap)->Arg(200'000)->Unit(benchmark::kMillisecond)->UseRealTime();

// Time to a 1,000,000-sample map (samples drawn), and bytes per sample.
void BM_SrmBuild1M(benchmark::State& state) {
  SrmStats s;
  std::size_t kept = 0;
  (void)hubo();  // load the model and world outside the timed loop
  for (auto _ : state) {
    const SparseReachableMap map = build_srm(hubo().world, right_arm(1'000'000, 7), threads(kThreads), &s);
    kept = map.size();
    state.PauseTiming();
    const auto path = std::filesystem::temp_directory_path() / "bench_srm_1m.srm";
    save_srm(map, path);
    const auto disk = std::filesystem::file_size(path);
    std::filesystem::remove(path);
    state.counters["mem_B_per_sample"] = static_cast<double>(map.memory_bytes()) / static_cast<double>(kept);
    state.counters["disk_B_per_sample"] = static_cast<double>(disk) / static_cast<double>(kept);
    state.ResumeTiming();
  }
  state.counters["kept"] = static_cast<double>(kept);
  state.counters["kept_per_s"] = s.kept_per_second();
}
BENCHMARK(BM_SrmBuild1M)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

// Peer: the same sampler, threads, poses and pairs, with FCL 0.7 as the checker.
class FclChecker final : public SrmChecker {
 public:
  explicit FclChecker(const bench::FclScene& scene) : scratch_(scene) {}
  bool is_free(const VecX& q) override { return scratch_.is_free(q); }
  const KinematicsData* kinematics() const override { return &scratch_.kinematics(); }

 private:
  bench::FclScratch scratch_;
};

void BM_SrmBuildFcl(benchmark::State& state) {
  static const bench::FclScene scene(hubo().world);
  const auto samples = static_cast<std::uint64_t>(state.range(0));
  const SrmHeader header = make_srm_header(hubo().world, right_arm(samples));
  SrmStats total;
  double seconds = 0;
  std::size_t kept_fcl = 0;
  for (auto _ : state) {
    SrmStats s;
    const SparseReachableMap map = build_srm(
        hubo().model, header, [] { return std::make_unique<FclChecker>(scene); }, threads(kThreads), &s);
    kept_fcl = map.size();
    total.kept += s.kept;
    total.tried += s.tried;
    total.threads = s.threads;
    seconds += s.seconds;
  }
  report_build(state, total, seconds);
  // How far FCL's verdicts differ from throwmap's (margin, hull handling).
  const SparseReachableMap ours = build_srm(hubo().world, right_arm(samples), threads(kThreads));
  state.counters["kept_vs_throwmap"] = static_cast<double>(kept_fcl) / static_cast<double>(ours.size());
  state.counters["shapes"] = static_cast<double>(scene.shape_count());
  state.counters["pairs"] = static_cast<double>(scene.pairs().size());
}
BENCHMARK(BM_SrmBuildFcl)->Arg(100'000)->Unit(benchmark::kMillisecond)->UseRealTime();

// ---- queries -----------------------------------------------------------------------------

// Set 0: uniform in the map's bounding box (many far from any sample); set 1: a map
// point plus N(0, 2 cm) per axis (what a planner asks: points near the reachable set).
std::vector<Vec3> query_points(std::size_t n, int set = 0) {
  const auto& map = map_1m();
  if (set == 1) {
    std::vector<Vec3> q;
    for (std::size_t i = 0; i < n; ++i) {
      SampleRng rng(98, i);
      const Vec3 p = map.point(rng.next_u64() % map.size()).cast<double>();
      q.push_back(p + 0.02 * Vec3(rng.normal(), rng.normal(), rng.normal()));
    }
    return q;
  }
  Eigen::Vector3f lo = map.point(0), hi = map.point(0);
  for (std::size_t i = 0; i < map.size(); ++i) {
    lo = lo.cwiseMin(map.point(i));
    hi = hi.cwiseMax(map.point(i));
  }
  std::vector<Vec3> q;
  for (std::size_t i = 0; i < n; ++i) {
    SampleRng rng(99, i);
    q.emplace_back(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
  }
  return q;
}

// Throwing-line-like lists: 20 points 1 cm apart, from a map point in a random direction.
std::vector<std::vector<Vec3>> query_lines(std::size_t n) {
  const auto& map = map_1m();
  std::vector<std::vector<Vec3>> lines;
  for (std::size_t i = 0; i < n; ++i) {
    SampleRng rng(77, i);
    const Vec3 start = map.point(rng.next_u64() % map.size()).cast<double>();
    const Vec3 dir = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    std::vector<Vec3> line;
    for (int k = 0; k < 20; ++k) line.push_back(start + 0.01 * k * dir);
    lines.push_back(std::move(line));
  }
  return lines;
}

const SrmIndex& index_of(SrmIndexKind kind) {
  static const SrmIndex kd(map_1m(), SrmIndexKind::kKdTree);
  static const SrmIndex vox(map_1m(), SrmIndexKind::kVoxelHash);
  return kind == SrmIndexKind::kKdTree ? kd : vox;
}

void BM_IndexBuild(benchmark::State& state) {
  const auto kind = static_cast<SrmIndexKind>(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) {
    SrmIndex index(map_1m(), kind);
    bytes = index.memory_bytes();
    benchmark::DoNotOptimize(index);
  }
  state.SetLabel(to_string(kind));
  state.counters["index_B_per_sample"] = static_cast<double>(bytes) / static_cast<double>(map_1m().size());
}
BENCHMARK(BM_IndexBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Nearest(benchmark::State& state) {
  const auto kind = static_cast<SrmIndexKind>(state.range(0));
  const SrmIndex& index = index_of(kind);
  const auto queries = query_points(4096, static_cast<int>(state.range(1)));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(index.nearest(queries[i++ & 4095]));
  }
  state.SetLabel(std::string(to_string(kind)) + (state.range(1) ? " near-map" : " bbox-uniform"));
}
BENCHMARK(BM_Nearest)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kNanosecond);

void BM_AnyWithin(benchmark::State& state) {
  const auto kind = static_cast<SrmIndexKind>(state.range(0));
  const double d = static_cast<double>(state.range(1)) * 1e-3;
  const SrmIndex& index = index_of(kind);
  const auto queries = query_points(4096, 1);
  std::size_t i = 0;
  std::size_t hits = 0;
  for (auto _ : state) {
    hits += index.any_within(queries[i++ & 4095], d) ? 1 : 0;
  }
  state.SetLabel(to_string(kind));
  state.counters["hit_rate"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_AnyWithin)->ArgsProduct({{0, 1}, {10, 20}})->Unit(benchmark::kNanosecond);

// The paper's L_d test: is every point of a 20-point line within d of some sample.
void BM_AllWithinLine(benchmark::State& state) {
  const auto kind = static_cast<SrmIndexKind>(state.range(0));
  const double d = static_cast<double>(state.range(1)) * 1e-3;
  const SrmIndex& index = index_of(kind);
  const auto lines = query_lines(1024);
  std::size_t i = 0;
  std::size_t ok = 0;
  for (auto _ : state) {
    ok += index.all_within(lines[i++ & 1023], d) ? 1 : 0;
  }
  state.SetLabel(to_string(kind));
  state.counters["lines_inside"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_AllWithinLine)->ArgsProduct({{0, 1}, {10, 20}})->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace throwmap

BENCHMARK_MAIN();
