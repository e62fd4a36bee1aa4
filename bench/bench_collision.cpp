// Self-collision query cost on the Hubo: proxy and mesh mode, full-body and right-arm
// random poses, and FCL 0.7 on the same inflated primitives, pairs and poses.
// Per-pose times are collected with std::chrono; counters report median and p99 [us].
// BM_Peers runs throwmap and three peers interleaved on the same poses (see there).
#include <benchmark/benchmark.h>
#include <fcl/fcl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "collision_world_impl.hpp"
#include "fcl_scene.hpp"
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


// ---- peers, interleaved ---------------------------------------------------------------

// FCL as MoveIt's CollisionEnvFCL uses it for self-collision: one CollisionObject per
// proxy in a DynamicAABBTreeCollisionManager; per pose every link transform is set
// (full FK), the tree updated, and collide() runs with a callback that filters by the
// ACM and stops at the first contact.
class MoveItStyleFcl {
 public:
  explicit MoveItStyleFcl(const CollisionWorld& w) : w_(w.impl()), kin_(w.model()) {
    const Model& m = w.model();
    for (int l = 0; l < static_cast<int>(m.links.size()); ++l) {
      if (!w.link_has_geometry(l)) continue;
      for (const Shape& s : w.link_shapes(l)) {
        objects_.push_back(std::make_unique<fcl::CollisionObjectd>(bench::FclScene::geometry(s)));
        link_.push_back(l);
        X_LG_.push_back(s.type == ShapeType::kMesh ? Iso3::Identity() : s.X_LG);
      }
    }
    for (std::size_t i = 0; i < objects_.size(); ++i) objects_[i]->setUserData(&link_[i]);
    std::vector<fcl::CollisionObjectd*> raw;
    for (auto& o : objects_) raw.push_back(o.get());
    manager_.registerObjects(raw);
    manager_.setup();
  }
  bool is_free(const VecX& q) {
    forward_kinematics(*w_.model, q, kin_);
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      objects_[i]->setTransform(kin_.X_WL[static_cast<std::size_t>(link_[i])] * X_LG_[i]);
      objects_[i]->computeAABB();
    }
    manager_.update();
    Data data{&w_, false};
    manager_.collide(&data, &MoveItStyleFcl::callback);
    return !data.hit;
  }

 private:
  struct Data {
    const CollisionWorld::Impl* w;
    bool hit;
  };
  static bool callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
    auto& data = *static_cast<Data*>(cdata);
    if (data.hit) return true;
    const int a = *static_cast<const int*>(o1->getUserData()), b = *static_cast<const int*>(o2->getUserData());
    if (a == b || !data.w->pair_checked[static_cast<std::size_t>(a * data.w->num_links() + b)]) return false;
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    if (fcl::collide(o1, o2, request, result) > 0) data.hit = true;
    return data.hit;
  }
  const CollisionWorld::Impl& w_;
  KinematicsData kin_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  std::vector<int> link_;
  std::vector<Iso3> X_LG_;
  fcl::DynamicAABBTreeCollisionManagerd manager_;
};

// The fair FCL loops, with fcl::collide (exact shapes, no margin) as the narrow phase on
// throwmap's own bounds:
// - kAllTricks: throwmap's whole traversal (incremental FK, per-pair cache keyed by link
//   versions, only the pairs a move made stale, the same hit-rank order, link and primitive
//   bounding spheres tested in a pass of their own, the bounding-capsule pre-test, every
//   pose and bound computed on first use), so the ratio isolates the narrow phase;
// - kIssueHarness: the loop issue 15 measured against (the same pose and per-pair cache,
//   bounding-sphere culling and the capsule pre-test, every checked pair visited in pair
//   order, the moved links' bounds posed eagerly), i.e. without the traversal work issue
//   15 added (stale-pair walk, hit-rank order, lazy bounds).
class FairFclLoop {
 public:
  enum class Variant { kAllTricks, kIssueHarness };
  explicit FairFclLoop(const CollisionWorld& w, Variant variant = Variant::kAllTricks)
      : w_(w.impl()), s_(w.impl()), variant_(variant) {
    for (int l = 0; l < w_.num_links(); ++l)
      for (const Shape& shape : w.link_shapes(l)) geometry_.push_back(bench::FclScene::geometry(shape));
    X_WG_.resize(geometry_.size());
    X_WG_version_.assign(geometry_.size(), ~std::uint64_t{0});
  }
  bool is_free(const VecX& q) {
    collision_prepare(w_, q, s_);  // re-poses moved links (same cost as ours)
    if (variant_ == Variant::kIssueHarness) {
      for (int l = 0; l < w_.num_links(); ++l) {
        const auto li = static_cast<std::size_t>(l);
        if (!s_.kinematics.moved[li] && posed_) continue;
        const LinkGeometry& g = w_.links[li];
        for (int p = g.prim_begin; p < g.prim_end; ++p) {
          const auto pi = static_cast<std::size_t>(p);
          prim_sphere(w_, s_, pi);
          prim_capsule(w_, s_, pi);
          fcl_pose(pi);
        }
      }
      posed_ = true;
    }
    auto test = [&](int pi) {
      const auto [a, b] = w_.pairs[static_cast<std::size_t>(pi)];
      return pair(a, b);
    };
    if (variant_ == Variant::kAllTricks) return first_hit_walk(w_, s_, test);
    // The issue's harness: a cached hit whose links stayed put answers at once, else every
    // checked pair in pair order, each decided from the cache or by the narrow phase.
    auto& hits = s_.colliding_cached;
    hits.erase(std::remove_if(hits.begin(), hits.end(), [&](int pi) { return !pair_cache_valid(w_, s_, pi); }), hits.end());
    if (!hits.empty()) return false;
    const int np = static_cast<int>(w_.pairs.size());
    for (int pi = 0; pi < np; ++pi) {
      if (pair_cache_valid(w_, s_, pi)) continue;  // only "free" stays cached here
      const bool hit = test(pi);
      pair_cache_store(w_, s_, pi, hit, false, 0.0);
      if (hit) {
        hits.push_back(pi);
        return false;
      }
    }
    return true;
  }

 private:
  static bool apart(const btVector3& ca, btScalar ra, const btVector3& cb, btScalar rb) {
    return ca.distance2(cb) > (ra + rb) * (ra + rb);
  }
  const fcl::Transform3d& fcl_pose(std::size_t p) {
    const auto l = static_cast<std::size_t>(w_.prims[p].link);
    if (X_WG_version_[p] != s_.version[l]) {
      const LinkGeometry& g = w_.links[l];
      X_WG_[p] = fcl::Transform3d(s_.kinematics.X_WL[l] *
                                  g.shapes[p - static_cast<std::size_t>(g.prim_begin)].X_LG);
      X_WG_version_[p] = s_.version[l];
    }
    return X_WG_[p];
  }
  bool pair(int a, int b) {
    const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
    const LinkGeometry& ga = w_.links[ia];
    const LinkGeometry& gb = w_.links[ib];
    if (apart(s_.p_WS[ia], ga.radius, s_.p_WS[ib], gb.radius)) return false;
    for (int i = ga.prim_begin; i < ga.prim_end; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const BulletPrim& pa = w_.prims[ii];
      if (apart(prim_sphere(w_, s_, ii), pa.radius, s_.p_WS[ib], gb.radius)) continue;
      for (int j = gb.prim_begin; j < gb.prim_end; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const BulletPrim& pb = w_.prims[jj];
        if (apart(s_.p_WSp[ii], pa.radius, prim_sphere(w_, s_, jj), pb.radius)) continue;
        prim_capsule(w_, s_, ii);
        prim_capsule(w_, s_, jj);
        btScalar u = 0, v = 0;
        const btScalar r = pa.cap_radius + pb.cap_radius + btScalar(1e-5);
        if (segment_closest(s_.cap_a_W[ii], s_.cap_b_W[ii], s_.cap_a_W[jj], s_.cap_b_W[jj], u, v) > r * r) continue;
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        if (fcl::collide(geometry_[ii].get(), fcl_pose(ii), geometry_[jj].get(), fcl_pose(jj), request, result) > 0)
          return true;
      }
    }
    return false;
  }
  // Deepest FCL penetration over all checked primitive pairs at the last pose is_free saw
  // (for the poses where FCL and throwmap disagree).
 public:
  double max_depth() {
    auto pose = [&](std::size_t p) { return fcl_pose(p); };
    double deepest = 0;
    for (const auto& [a, b] : w_.pairs) {
      const LinkGeometry& ga = w_.links[static_cast<std::size_t>(a)];
      const LinkGeometry& gb = w_.links[static_cast<std::size_t>(b)];
      for (int i = ga.prim_begin; i < ga.prim_end; ++i)
        for (int j = gb.prim_begin; j < gb.prim_end; ++j) {
          const auto ii = static_cast<std::size_t>(i), jj = static_cast<std::size_t>(j);
          fcl::CollisionRequestd request(1, true);
          fcl::CollisionResultd result;
          if (fcl::collide(geometry_[ii].get(), pose(ii), geometry_[jj].get(), pose(jj), request, result) > 0)
            deepest = std::max(deepest, result.getContact(0).penetration_depth);
        }
    }
    return deepest;
  }

 private:
  const CollisionWorld::Impl& w_;
  CollisionScratch::Impl s_;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometry_;
  std::vector<fcl::Transform3d> X_WG_;
  std::vector<std::uint64_t> X_WG_version_;
  Variant variant_;
  bool posed_ = false;
};

// The previous narrow phase (Bullet's float btGjkEpaSolver2::Distance minus the margins,
// per primitive pair), as a verdict reference.
bool distance_verdict_free(const CollisionWorld& w, const VecX& q, CollisionScratch& scratch) {
  collision_prepare(w.impl(), q, scratch.impl());
  for (int pi = 0; pi < static_cast<int>(w.checked_pairs().size()); ++pi)
    if (collision_pair_distance(w.impl(), pi, 1e-9, scratch.impl()) < 0) return false;
  return true;
}

// The exact verdict of throwmap's shape model (cores rounded by the margin): for every
// checked pair, primitive pairs whose bounding spheres overlap are judged by FCL in double
// precision (collide on the cores, else distance minus both margins).
class ExactReference {
 public:
  explicit ExactReference(const CollisionWorld& w) : w_(w.impl()), s_(w.impl()) {
    for (int l = 0; l < w_.num_links(); ++l) {
      const LinkGeometry& g = w_.links[static_cast<std::size_t>(l)];
      for (int p = g.prim_begin; p < g.prim_end; ++p) {
        const PrimCore& c = w_.prims[static_cast<std::size_t>(p)].core;
        const Shape& shape = g.shapes[static_cast<std::size_t>(p - g.prim_begin)];
        double margin = static_cast<double>(c.margin);
        std::shared_ptr<fcl::CollisionGeometryd> geom;
        switch (c.kind) {
          case PrimKind::kSphere:
            margin = 0;
            geom = std::make_shared<fcl::Sphered>(static_cast<double>(c.margin));
            break;
          case PrimKind::kBox: geom = std::make_shared<fcl::Boxd>(2.0 * to_eigen(c.half)); break;
          case PrimKind::kCylinder:
            geom = std::make_shared<fcl::Cylinderd>(static_cast<double>(c.half.x()), 2.0 * static_cast<double>(c.half.z()));
            break;
          case PrimKind::kHull: geom = bench::FclScene::geometry(shape); break;  // the hull's own vertices
        }
        cores_.push_back(geom);
        margins_.push_back(margin);
      }
    }
  }
  // Smallest |distance - margins| over the primitive pairs the last is_free judged by
  // distance (how close to the boundary a pose is).
  double closest_to_boundary() const { return closest_; }
  // kFree, kCollides, or kUndecided where FCL's two GJK solvers (libccd's and its own)
  // disagree on a pair and no other pair collides (they were seen 0.2 mm apart on a
  // cylinder pair).
  int is_free(const VecX& q, bool first_hit = true) {
    collision_prepare(w_, q, s_);
    closest_ = std::numeric_limits<double>::infinity();
    bool free = true, undecided = false;
    for (const auto& [a, b] : w_.pairs) {
      const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
      if (apart(s_.p_WS[ia], s_.p_WS[ib])) continue;
      const LinkGeometry& ga = w_.links[ia];
      const LinkGeometry& gb = w_.links[ib];
      for (int i = ga.prim_begin; i < ga.prim_end; ++i)
        for (int j = gb.prim_begin; j < gb.prim_end; ++j) {
          const auto ii = static_cast<std::size_t>(i), jj = static_cast<std::size_t>(j);
          if (apart(s_.p_WSp[ii], s_.p_WSp[jj])) continue;
          const fcl::Transform3d X_A = pose(prim_pose(w_, s_, ii)), X_B = pose(prim_pose(w_, s_, jj));
          fcl::CollisionRequestd creq;
          fcl::CollisionResultd cres;
          if (fcl::collide(cores_[ii].get(), X_A, cores_[jj].get(), X_B, creq, cres) > 0) {
            free = false;
            if (first_hit) return kCollides;
            continue;
          }
          double gap[2];
          int k = 0;
          for (const auto solver : {fcl::GST_LIBCCD, fcl::GST_INDEP}) {
            fcl::DistanceRequestd dreq;
            dreq.gjk_solver_type = solver;
            fcl::DistanceResultd dres;
            gap[k++] = fcl::distance(cores_[ii].get(), X_A, cores_[jj].get(), X_B, dreq, dres) - margins_[ii] - margins_[jj];
          }
          closest_ = std::min(closest_, std::min(std::abs(gap[0]), std::abs(gap[1])));
          if ((gap[0] < 0) != (gap[1] < 0)) {
            undecided = true;  // FCL's two GJK solvers disagree on this pair
          } else if (gap[0] < 0) {
            free = false;
            if (first_hit) return kCollides;
          }
        }
    }
    return !free ? kCollides : undecided ? kUndecided : kFree;
  }
  static constexpr int kFree = 1, kCollides = 0, kUndecided = -1;

 private:
  static bool apart(const btVector3& ca, const btVector3& cb) {
    const btScalar r = ca.w() + cb.w();
    return ca.distance2(cb) > r * r;
  }
  static fcl::Transform3d pose(const btTransform& X) {
    fcl::Transform3d T = fcl::Transform3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = static_cast<double>(X.getBasis()[r][c]);
      T.translation()[r] = static_cast<double>(X.getOrigin()[r]);
    }
    return T;
  }
  const CollisionWorld::Impl& w_;
  CollisionScratch::Impl s_;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> cores_;
  std::vector<double> margins_;
  double closest_ = 0;
};

// Every contestant in turn on the same poses (blocks, the order rotating), each with its
// own state; same world, pairs and poses. Counters per contestant: median and p99
// [us], free fraction, verdict agreement with throwmap's is_free; ratios peer / ours.
void BM_Peers(benchmark::State& state, bool right_arm) {
  const CollisionWorld& w = world(CollisionMode::kProxy);
  const auto qs = poses(right_arm, 10000);
  CollisionScratch ours(w), bullet(w), reference(w);
  MoveItStyleFcl moveit(w);
  FairFclLoop fair(w);
  FairFclLoop harness(w, FairFclLoop::Variant::kIssueHarness);
  const char* names[] = {"throwmap", "fcl_moveit", "fcl_fair_loop", "bullet_world", "fcl_issue_harness"};
  constexpr int kN = 5;
  std::vector<double> us[kN];
  std::vector<char> verdict[kN];
  for (auto& v : verdict) v.assign(qs.size(), 0);
  std::vector<char> distance_free, exact_free;
  ExactReference exact(w);
  double fcl_disagree_depth = 0, exact_disagree_gap = 0;
  // Blocks of kBlock consecutive poses per contestant, the order rotating per block: each
  // runs with warm caches as in its own loop (pose by pose interleaving measured every
  // library with the others' data in its caches), and all share the machine's state.
  constexpr std::size_t kBlock = 250;
  for (auto _ : state) {
    for (std::size_t b = 0; b < qs.size(); b += kBlock) {
      for (int k = 0; k < kN; ++k) {
        const int c = static_cast<int>((static_cast<std::size_t>(k) + b / kBlock) % kN);
        for (std::size_t i = b; i < std::min(qs.size(), b + kBlock); ++i) {
          const VecX& q = qs[i];
          const auto t0 = std::chrono::steady_clock::now();
          bool free = true;
          switch (c) {
            case 0: free = w.is_free(q, ours); break;
            case 1: free = moveit.is_free(q); break;
            case 2: free = fair.is_free(q); break;
            case 3: free = w.check_reference(q, bullet).free; break;
            case 4: free = harness.is_free(q); break;
          }
          const auto t1 = std::chrono::steady_clock::now();
          benchmark::DoNotOptimize(free);
          us[c].push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
          verdict[c][i] = free ? 1 : 0;
        }
      }
    }
    for (const VecX& q : qs) distance_free.push_back(distance_verdict_free(w, q, reference) ? 1 : 0);
    for (const VecX& q : qs) exact_free.push_back(static_cast<char>(exact.is_free(q)));
    for (std::size_t i = 0; i < qs.size(); ++i) {
      if (exact_free[i] == verdict[0][i] || exact_free[i] == ExactReference::kUndecided) continue;
      exact.is_free(qs[i], false);
      exact_disagree_gap = std::max(exact_disagree_gap, exact.closest_to_boundary());
    }
    // Where FCL (exact shapes, no margin) and throwmap disagree: how deep FCL's contact is.
    FairFclLoop probe(w);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      if (verdict[2][i] == verdict[0][i]) continue;
      probe.is_free(qs[i]);
      fcl_disagree_depth = std::max(fcl_disagree_depth, probe.max_depth());
    }
  }
  std::vector<double> median(kN);
  for (int c = 0; c < kN; ++c) {
    std::sort(us[c].begin(), us[c].end());
    const auto at = [&](double f) { return us[c][static_cast<std::size_t>(f * static_cast<double>(us[c].size() - 1))]; };
    median[static_cast<std::size_t>(c)] = at(0.5);
    std::size_t agree = 0, free_count = 0;
    for (std::size_t i = 0; i < verdict[c].size(); ++i) {
      agree += verdict[c][i] == verdict[0][i] ? 1 : 0;
      free_count += verdict[c][i] ? 1 : 0;
    }
    const std::string n = names[c];
    state.counters[n + "_median_us"] = at(0.5);
    state.counters[n + "_p99_us"] = at(0.99);
    state.counters[n + "_free_frac"] = static_cast<double>(free_count) / static_cast<double>(verdict[c].size());
    if (c > 0) {
      state.counters[n + "_agree"] = static_cast<double>(agree) / static_cast<double>(verdict[c].size());
      state.counters[n + "_over_ours"] = at(0.5) / median[0];
    }
  }
  std::size_t agree = 0;
  for (std::size_t i = 0; i < distance_free.size(); ++i) agree += distance_free[i] == verdict[0][i] ? 1 : 0;
  std::size_t exact_agree = 0, undecided = 0;
  for (std::size_t i = 0; i < exact_free.size(); ++i) {
    undecided += exact_free[i] == ExactReference::kUndecided ? 1 : 0;
    exact_agree += exact_free[i] == verdict[0][i] ? 1 : 0;
  }
  state.counters["exact_undecided"] = static_cast<double>(undecided);
  state.counters["fcl_disagree_max_depth_mm"] = 1e3 * fcl_disagree_depth;
  state.counters["exact_disagree_boundary_um"] = 1e6 * exact_disagree_gap;  // 0 when none disagree
  state.counters["exact_agree"] = static_cast<double>(exact_agree) / static_cast<double>(exact_free.size() - undecided);
  state.counters["bullet_distance_agree"] = static_cast<double>(agree) / static_cast<double>(distance_free.size());
  state.counters["poses"] = static_cast<double>(qs.size());
}

// Profiling aid: throwmap's is_free alone on the same poses, many rounds.
void BM_ThrowmapLoop(benchmark::State& state, bool right_arm) {
  const CollisionWorld& w = world(CollisionMode::kProxy);
  const auto qs = poses(right_arm, 10000);
  CollisionScratch scratch(w);
  std::size_t i = 0, free_count = 0;
  for (auto _ : state) free_count += w.is_free(qs[i++ % qs.size()], scratch) ? 1 : 0;
  state.counters["free_frac"] = static_cast<double>(free_count) / static_cast<double>(i);
}

BENCHMARK_CAPTURE(BM_Peers, right_arm, true)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Peers, full_body, false)->Iterations(1)->Unit(benchmark::kMillisecond);
// Profiling aid for the bound on the fair loop: the same loop with FCL as narrow phase
// (perf's share of fcl:: and libccd in it is the narrow phase's share p; no narrow phase of
// ours can be more than 1 / (1 - p) times faster than it).
void BM_FairFclLoop(benchmark::State& state, bool right_arm) {
  const CollisionWorld& w = world(CollisionMode::kProxy);
  const auto qs = poses(right_arm, 10000);
  FairFclLoop fair(w);
  std::size_t i = 0, free_count = 0;
  for (auto _ : state) free_count += fair.is_free(qs[i++ % qs.size()]) ? 1 : 0;
  state.counters["free_frac"] = static_cast<double>(free_count) / static_cast<double>(i);
}
BENCHMARK_CAPTURE(BM_FairFclLoop, right_arm, true);
BENCHMARK_CAPTURE(BM_FairFclLoop, full_body, false);
BENCHMARK_CAPTURE(BM_ThrowmapLoop, right_arm, true);
BENCHMARK_CAPTURE(BM_ThrowmapLoop, full_body, false);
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
