// Offscreen rendering (issue 8): a 1280x720 frame of the Hubo shells (~271k triangles)
// with a 100k-point right-arm SRM and the ground, through EGL (llvmpipe on CPU
// machines): the frame (draw + glFinish + readback, on the render thread), the PNG
// encode, both, and building the scene from the model. Real time: the work runs on
// the renderer's thread.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/render/render_request.hpp"

namespace {

using namespace throwmap;
using namespace throwmap::render;

const Model& hubo() {
  static const Model m = load_model(std::string(THROWMAP_ASSETS_DIR) + "/hubo_khr4/hubo_khr4.urdf");
  return m;
}

const RobotGeometry& geometry() {
  static const RobotGeometry g(hubo());
  return g;
}

// Exactly 100k kept samples of the right arm (sampled a little beyond, then cut).
const SparseReachableMap& srm_100k() {
  static const SparseReachableMap map = [] {
    std::string why;
    const auto acm = try_load_default_acm(hubo(), why);
    CollisionWorld world(hubo(), CollisionOptions{}, acm ? *acm : adjacent_acm(hubo()));
    SrmRequest req;
    req.chain_base = "Torso";
    req.chain_tip = "rightHandGrasp";
    req.samples = 130000;
    req.seed = 1;
    SparseReachableMap m = build_srm(world, req);
    if (m.size() < 100000) std::fprintf(stderr, "bench_render: only %zu SRM points\n", m.size());
    m.p_BE.resize(std::min<std::size_t>(m.p_BE.size(), 300000));
    m.q_active.resize(m.size() * m.header.dof());
    return m;
  }();
  return map;
}

Renderer& renderer() {
  static Renderer r;
  if (!r.status().available) std::fprintf(stderr, "bench_render: %s\n", r.status().reason.c_str());
  return r;
}

SceneSources sources() {
  SceneSources s;
  s.model = &hubo();
  s.geometry = &geometry();
  s.srm = &srm_100k();
  return s;
}

RenderRequest frame_request() {
  RenderRequest r;
  r.width = 1280;
  r.height = 720;
  r.preset = CameraPreset::kOblique;
  r.show = parse_show("shells,srm,ground");
  return r;
}

const Scene& frame_scene() {
  static const Scene s = build_scene(frame_request(), sources());
  return s;
}

bool ready(benchmark::State& state) {
  if (renderer().status().available) return true;
  state.SkipWithError(renderer().status().reason.c_str());
  return false;
}

void BM_RenderFrame(benchmark::State& state) {
  if (!ready(state)) return;
  const Scene& scene = frame_scene();
  renderer().render(scene);  // uploads the meshes once
  for (auto _ : state) benchmark::DoNotOptimize(renderer().render(scene));
  state.counters["triangles"] = static_cast<double>(geometry().triangle_count(RobotView::kShells));
  state.counters["points"] = static_cast<double>(scene.points.empty() ? 0 : scene.points[0].p_W.size());
  state.SetLabel(renderer().status().platform + " / " + renderer().status().renderer);
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  if (!ready(state)) return;
  const Image img = renderer().render(frame_scene());
  PngOptions o;
  o.compression_level = static_cast<int>(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) bytes = encode_png(img, o).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodePng)->Arg(1)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderAndEncode(benchmark::State& state) {
  if (!ready(state)) return;
  const Scene& scene = frame_scene();
  renderer().render(scene);
  for (auto _ : state) benchmark::DoNotOptimize(encode_png(renderer().render(scene)));
}
BENCHMARK(BM_RenderAndEncode)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BuildScene(benchmark::State& state) {
  const SceneSources s = sources();
  const RenderRequest r = frame_request();
  for (auto _ : state) benchmark::DoNotOptimize(build_scene(r, s));
}
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
