// Self-collision query cost on the Hubo: proxy and mesh mode, full-body and right-arm
// random poses, and FCL 0.7 on the same inflated primitives, pairs and poses.
// Per-pose times are collected with std::chrono; counters report median and p99 [us].
#include <benchmark/benchmark.h>
#include <fcl/fcl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "throwmap/acm_sampler.hpp"
#include "throwmap/error.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/model_loader.hpp"

namespace {

using namespace throwmap;

const Model& hubo() {
  static const Model model = load_model(hubo_urdf_path());
  return model;
}

// The shipped ACM of each mode: the shells touch where the proxies do not (and the
// other way round), so each mode has its own sampled matrix.
const AllowedCollisionMatrix& acm(CollisionMode mode = CollisionMode::kProxy) {
  static const AllowedCollisionMatrix proxy = load_default_acm(hubo(), CollisionMode::kProxy);
  static const AllowedCollisionMatrix mesh = load_default_acm(hubo(), CollisionMode::kMesh);
  return mode == CollisionMode::kProxy ? proxy : mesh;
}

const CollisionWorld& world(CollisionMode mode) {
  static const CollisionWorld proxy(hubo(), CollisionOptions{}, acm());
  static const CollisionWorld mesh(hubo(), CollisionOptions{CollisionMode::kMesh, 0.0, 0.001, MeshProxyFit::kConvexHull},
                                   acm(CollisionMode::kMesh));
  return mode == CollisionMode::kProxy ? proxy : mesh;
}

std::vector<VecX> poses(bool right_arm_only, int n) {
  const Model& m = hubo();
  std::vector<int> arm;
  for (const char* j : {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"}) arm.push_back(*m.find_q(j));
  std::vector<VecX> out;
  for (int i = 0; i < n; ++i) {
    const VecX r = sample_configuration(m, 1234, static_cast<std::uint64_t>(i));
    VecX q = right_arm_only ? m.zero_configuration() : r;
    // At the exact zero pose the inflated left wrist proxies overlap the left thigh (a
    // static hit would answer every query at once); abduct the left arm 0.15 rad.
    if (right_arm_only) q[*m.find_q("LSR")] = 0.15;
    if (right_arm_only)
      for (int k : arm) q[k] = r[k];
    out.push_back(q);
  }
  return out;
}

void report(benchmark::State& state, std::vector<double>& us, int free_count) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double f) { return us[static_cast<std::size_t>(f * static_cast<double>(us.size() - 1))]; };
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["free_frac"] = static_cast<double>(free_count) / static_cast<double>(us.size());
}

// mode, right_arm_only, first_hit (is_free) or all pairs (check).
void BM_Throwmap(benchmark::State& state, CollisionMode mode, bool right_arm, bool first_hit) {
  const CollisionWorld& w = world(mode);
  const auto qs = poses(right_arm, mode == CollisionMode::kProxy ? 4000 : 200);
  CollisionScratch scratch(w);
  std::vector<double> us;
  int free_count = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const VecX& q = qs[i++ % qs.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const bool free = first_hit ? w.is_free(q, scratch) : w.check(q, scratch).free;
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(free);
    free_count += free ? 1 : 0;
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report(state, us, free_count);
}

// FCL: one CollisionObject per inflated primitive (hulls as fcl::Convexd), a plain loop
// over the same checked link pairs, AABB test then fcl::collide, first hit ends the pose.
struct FclWorld {
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>> geoms;  // per link
  std::vector<std::vector<Iso3>> X_LG;
  std::vector<std::pair<int, int>> pairs;

  explicit FclWorld(const CollisionWorld& w) {
    const Model& m = w.model();
    geoms.resize(m.links.size());
    X_LG.resize(m.links.size());
    for (int l = 0; l < static_cast<int>(m.links.size()); ++l) {
      for (const Shape& s : w.link_shapes(l)) {
        std::shared_ptr<fcl::CollisionGeometryd> g;
        Iso3 X = s.X_LG;
        switch (s.type) {
          case ShapeType::kBox: g = std::make_shared<fcl::Boxd>(2 * s.half_extents); break;
          case ShapeType::kCylinder: g = std::make_shared<fcl::Cylinderd>(s.radius, s.length); break;
          case ShapeType::kSphere: g = std::make_shared<fcl::Sphered>(s.radius); break;
          case ShapeType::kMesh: {
            auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
            for (const auto& v : s.mesh->vertices) verts->push_back(v.cast<double>());
            auto faces = std::make_shared<std::vector<int>>();
            for (const auto& t : s.mesh->triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
            g = std::make_shared<fcl::Convexd>(verts, static_cast<int>(s.mesh->triangles.size()), faces);
            X = Iso3::Identity();
            break;
          }
        }
        g->computeLocalAABB();
        geoms[static_cast<std::size_t>(l)].push_back(g);
        X_LG[static_cast<std::size_t>(l)].push_back(X);
      }
    }
    pairs = w.checked_pairs();
  }
};

void BM_Fcl(benchmark::State& state, bool right_arm) {
  const CollisionWorld& w = world(CollisionMode::kProxy);
  static const FclWorld fw(w);
  const Model& m = hubo();
  const auto qs = poses(right_arm, 4000);
  KinematicsData kin(m);
  std::vector<std::vector<fcl::CollisionObjectd>> objects(m.links.size());
  for (std::size_t l = 0; l < m.links.size(); ++l)
    for (const auto& g : fw.geoms[l]) objects[l].emplace_back(g);
  fcl::CollisionRequestd request;
  std::vector<double> us;
  int free_count = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const VecX& q = qs[i++ % qs.size()];
    const auto t0 = std::chrono::steady_clock::now();
    forward_kinematics(m, q, kin);  // FCL has no incremental re-posing: all links
    for (std::size_t l = 0; l < objects.size(); ++l)
      for (std::size_t k = 0; k < objects[l].size(); ++k) {
        objects[l][k].setTransform(kin.X_WL[l] * fw.X_LG[l][k]);
        objects[l][k].computeAABB();
      }
    bool free = true;
    for (const auto& [a, b] : fw.pairs) {
      for (auto& oa : objects[static_cast<std::size_t>(a)]) {
        for (auto& ob : objects[static_cast<std::size_t>(b)]) {
          if (!oa.getAABB().overlap(ob.getAABB())) continue;
          fcl::CollisionResultd result;
          if (fcl::collide(&oa, &ob, request, result) > 0) {
            free = false;
            break;
          }
        }
        if (!free) break;
      }
      if (!free) break;
    }
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(free);
    free_count += free ? 1 : 0;
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report(state, us, free_count);
}

BENCHMARK_CAPTURE(BM_Throwmap, proxy_right_arm_is_free, CollisionMode::kProxy, true, true)->Iterations(20000);
BENCHMARK_CAPTURE(BM_Throwmap, proxy_right_arm_check, CollisionMode::kProxy, true, false)->Iterations(20000);
BENCHMARK_CAPTURE(BM_Throwmap, proxy_full_body_is_free, CollisionMode::kProxy, false, true)->Iterations(20000);
BENCHMARK_CAPTURE(BM_Throwmap, proxy_full_body_check, CollisionMode::kProxy, false, false)->Iterations(20000);
BENCHMARK_CAPTURE(BM_Fcl, fcl_right_arm_is_free, true)->Iterations(20000);
BENCHMARK_CAPTURE(BM_Fcl, fcl_full_body_is_free, false)->Iterations(20000);
BENCHMARK_CAPTURE(BM_Throwmap, mesh_right_arm_is_free, CollisionMode::kMesh, true, true)->Iterations(400);
BENCHMARK_CAPTURE(BM_Throwmap, mesh_full_body_is_free, CollisionMode::kMesh, false, true)->Iterations(400);
BENCHMARK_CAPTURE(BM_Throwmap, mesh_full_body_check, CollisionMode::kMesh, false, false)->Iterations(200);

}  // namespace

BENCHMARK_MAIN();
