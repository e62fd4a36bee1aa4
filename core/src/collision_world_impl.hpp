// Private: the Bullet side of CollisionWorld, shared by collision_world.cpp,
// acm_sampler.cpp, proxy_coverage.cpp, the tests and the benchmark.
#pragma once

#include <btBulletCollisionCommon.h>
#include <BulletCollision/Gimpact/btGImpactQuantizedBvh.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "collision_narrow.hpp"
#include "throwmap/collision_world.hpp"

namespace throwmap {

// One convex proxy on Bullet: shape, pose in the link frame, bounding sphere.
struct BulletPrim {
  std::unique_ptr<btConvexShape> shape;
  btTransform X_LG;
  btVector3 p_LS;  // bounding sphere centre, link frame
  btScalar radius = 0;
  // Bounding capsule (segment a-b, link frame, and radius): far tighter than the sphere
  // around long cylinders and boxes, and its test costs a fraction of a GJK query.
  btVector3 cap_a_L, cap_b_L;
  btScalar cap_radius = 0;
  PrimCore core;  // the yes/no narrow phase's view of `shape`
  int link = -1;
};

// Triangles of a link's shells in the link frame, for btGImpactQuantizedBvh.
class LinkTriangles final : public btPrimitiveManagerBase {
 public:
  std::vector<btVector3> vertices;
  std::vector<Eigen::Vector3i> triangles;
  bool is_trimesh() const override { return true; }
  int get_primitive_count() const override { return static_cast<int>(triangles.size()); }
  void get_primitive_box(int prim_index, btAABB& primbox) const override;
  void get_primitive_triangle(int prim_index, btPrimitiveTriangle& triangle) const override;
};

struct LinkGeometry {
  std::vector<Shape> shapes;  // link_shapes(): inflated proxies or the shells
  int prim_begin = 0;         // proxy mode: range in Impl::prims
  int prim_end = 0;
  btVector3 p_LS{0, 0, 0};    // bounding sphere of the whole link geometry, link frame
  btScalar radius = 0;
  bool has_geometry = false;
  // Mesh mode: conservative hull of all shells, then the triangles.
  std::unique_ptr<btConvexHullShape> hull;
  PrimCore hull_core;  // the hull for the yes/no test, rounded by hull_tolerance / 2
  std::unique_ptr<LinkTriangles> tris;
  std::unique_ptr<btGImpactQuantizedBvh> bvh;
};

struct ReferenceWorld;

struct CollisionWorld::Impl {
  const Model* model = nullptr;
  CollisionOptions options;
  AllowedCollisionMatrix acm;
  std::vector<LinkGeometry> links;
  std::vector<BulletPrim> prims;
  std::vector<std::pair<int, int>> pairs;  // checked link pairs, a < b
  std::vector<char> pair_checked;          // n x n, symmetric
  std::vector<std::vector<int>> link_pairs;  // per link: its checked pairs, likely hits first
  std::vector<int> pairs_by_rank;            // checked pairs, most often colliding first
  // Hull-vs-hull distance below which the triangles are tested (float GJK noise).
  btScalar hull_tolerance = btScalar(1e-4);

  mutable std::mutex reference_mutex;
  mutable std::unique_ptr<ReferenceWorld> reference;

  Impl();
  ~Impl();
  int num_links() const { return static_cast<int>(links.size()); }
};

// Per-thread state. Versions: a link's version grows whenever the link moves; a pair's
// cached result is valid while both versions equal the ones it was computed with.
struct CollisionScratch::Impl {
  explicit Impl(const CollisionWorld::Impl& w);
  const CollisionWorld::Impl* world;
  KinematicsData kinematics;
  std::vector<std::uint64_t> version;
  bool posed = false;  // false until the first prepare poses every link
  std::vector<btTransform> X_WL;    // links
  std::vector<btVector3> p_WS;      // link bounding-sphere centres, world
  std::vector<btTransform> X_WG;    // prims: posed on first use (prim_pose), most are culled before
  std::vector<std::uint64_t> X_WG_version;  // link version X_WG was computed at
  // Prim bounds, also posed on first use (prim_sphere, prim_capsule): a right-arm query
  // reaches few prims past the links' spheres, and posing every prim of every moved link
  // cost a tenth of SRM sampling.
  std::vector<btVector3> p_WSp;     // prim bounding-sphere centres, world
  std::vector<std::uint64_t> p_WSp_version;
  std::vector<btVector3> cap_a_W, cap_b_W;  // prim bounding-capsule segments, world
  std::vector<std::uint64_t> cap_version;

  struct PairCache {
    std::uint64_t version_a = ~std::uint64_t{0};
    std::uint64_t version_b = ~std::uint64_t{0};
    bool colliding = false;
    bool has_depth = false;  // depth below is the full (max over primitives) depth
    float depth = 0;
  };
  std::vector<PairCache> cache;       // per checked pair
  std::vector<int> colliding_cached;  // pair indices whose cached verdict was "colliding"
  // What is_free must look at: the pairs of the links moved since its last walk (each link
  // once) and the pairs a first hit left untested (`stale`, each once). Every other pair
  // has a valid cached "free".
  std::vector<int> dirty_links;
  std::vector<char> link_dirty;  // per link: in `dirty_links`
  std::vector<int> stale;
  std::vector<char> queued;  // per pair: in `stale` or `near`
  std::vector<int> near;     // the walk's pairs whose links' bounding spheres overlap
  std::uint64_t cached_total = 0;

  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btPairSet triangle_pairs;
};

// Pose of prim p at the prepared pose (computed on first use after its link moved).
inline const btTransform& prim_pose(const CollisionWorld::Impl& w, CollisionScratch::Impl& s, std::size_t p) {
  const auto l = static_cast<std::size_t>(w.prims[p].link);
  if (s.X_WG_version[p] != s.version[l]) {
    s.X_WG[p] = s.X_WL[l] * w.prims[p].X_LG;
    s.X_WG_version[p] = s.version[l];
  }
  return s.X_WG[p];
}

// Bounding sphere of prim p (centre, radius in w) at the prepared pose.
inline const btVector3& prim_sphere(const CollisionWorld::Impl& w, CollisionScratch::Impl& s, std::size_t p) {
  const auto l = static_cast<std::size_t>(w.prims[p].link);
  if (s.p_WSp_version[p] != s.version[l]) {
    s.p_WSp[p] = s.X_WL[l](w.prims[p].p_LS);
    s.p_WSp[p].setW(w.prims[p].radius);
    s.p_WSp_version[p] = s.version[l];
  }
  return s.p_WSp[p];
}

// Bounding-capsule segment of prim p at the prepared pose (ends in cap_a_W, cap_b_W).
inline void prim_capsule(const CollisionWorld::Impl& w, CollisionScratch::Impl& s, std::size_t p) {
  const auto l = static_cast<std::size_t>(w.prims[p].link);
  if (s.cap_version[p] != s.version[l]) {
    s.cap_a_W[p] = s.X_WL[l](w.prims[p].cap_a_L);
    s.cap_b_W[p] = s.X_WL[l](w.prims[p].cap_b_L);
    s.cap_version[p] = s.version[l];
  }
}

// ---- is_free's traversal (also the benchmarks' fair FCL loop, with FCL deciding pairs) ----

inline bool pair_cache_valid(const CollisionWorld::Impl& w, const CollisionScratch::Impl& s, int pi) {
  const auto [a, b] = w.pairs[static_cast<std::size_t>(pi)];
  const auto& c = s.cache[static_cast<std::size_t>(pi)];
  return c.version_a == s.version[static_cast<std::size_t>(a)] && c.version_b == s.version[static_cast<std::size_t>(b)];
}

inline void pair_cache_store(const CollisionWorld::Impl& w, CollisionScratch::Impl& s, int pi, bool colliding,
                             bool has_depth, double depth) {
  const auto [a, b] = w.pairs[static_cast<std::size_t>(pi)];
  auto& c = s.cache[static_cast<std::size_t>(pi)];
  c.version_a = s.version[static_cast<std::size_t>(a)];
  c.version_b = s.version[static_cast<std::size_t>(b)];
  c.colliding = colliding;
  c.has_depth = has_depth;
  c.depth = static_cast<float>(depth);
}

// Cached hits first (a colliding pair whose links stayed put answers at once); then the
// pairs of the moved links and those a first hit left untested. Whole-body moves (most of
// them collide, a likely hit comes within the first few pairs) go in hit-rank order; the
// others in two passes: the links' bounding spheres in a tight loop without calls (most
// pairs end there; apart is free and not cached, as a pair leaves the walk only for its
// links to move again), then the survivors in order until the first hit, which leaves
// the rest for the next walk. `pair_hits(pi)` decides a pair at the prepared pose.
template <class PairHits>
bool first_hit_walk(const CollisionWorld::Impl& w, CollisionScratch::Impl& s, PairHits&& pair_hits) {
  auto& hits = s.colliding_cached;
  hits.erase(std::remove_if(hits.begin(), hits.end(),
                            [&](int pi) { return !pair_cache_valid(w, s, pi) || !s.cache[static_cast<std::size_t>(pi)].colliding; }),
             hits.end());
  if (!hits.empty()) {
    ++s.cached_total;
    return false;
  }
  auto decide = [&](int pi) {
    s.queued[static_cast<std::size_t>(pi)] = 0;
    if (pair_cache_valid(w, s, pi)) {  // check() computed it since
      ++s.cached_total;
      return s.cache[static_cast<std::size_t>(pi)].colliding;
    }
    const bool hit = pair_hits(pi);
    pair_cache_store(w, s, pi, hit, !hit, 0.0);
    if (hit) hits.push_back(pi);
    return hit;
  };
  std::size_t candidates = s.stale.size();  // pairs of two moved links count twice
  for (const int l : s.dirty_links) candidates += w.link_pairs[static_cast<std::size_t>(l)].size();
  s.cached_total += w.pairs.size() - std::min(candidates, w.pairs.size());
  std::size_t k = 0;
  bool free = true;
  if (4 * candidates > 3 * w.pairs.size()) {
    for (const int l : s.dirty_links) {
      s.link_dirty[static_cast<std::size_t>(l)] = 0;
      for (const int pi : w.link_pairs[static_cast<std::size_t>(l)]) s.queued[static_cast<std::size_t>(pi)] = 1;
    }
    s.dirty_links.clear();
    s.stale.clear();
    for (const int pi : w.pairs_by_rank)
      if (s.queued[static_cast<std::size_t>(pi)]) s.stale.push_back(pi);
    while (k < s.stale.size() && free) free = !decide(s.stale[k++]);
    s.stale.erase(s.stale.begin(), s.stale.begin() + static_cast<std::ptrdiff_t>(k));
    return free;
  }
  auto& near = s.near;
  near.clear();
  auto cull = [&](int pi) {
    const auto [a, b] = w.pairs[static_cast<std::size_t>(pi)];
    const btVector3& ca = s.p_WS[static_cast<std::size_t>(a)];
    const btVector3& cb = s.p_WS[static_cast<std::size_t>(b)];
    const btScalar r = ca.w() + cb.w();
    const bool apart = ca.distance2(cb) > r * r;
    s.queued[static_cast<std::size_t>(pi)] = apart ? 0 : 1;
    if (!apart) near.push_back(pi);
  };
  for (const int pi : s.stale) cull(pi);
  for (const int l : s.dirty_links) {
    s.link_dirty[static_cast<std::size_t>(l)] = 0;
    for (const int pi : w.link_pairs[static_cast<std::size_t>(l)])
      if (!s.queued[static_cast<std::size_t>(pi)]) cull(pi);  // (an apart pair of two moved links is culled twice)
  }
  s.dirty_links.clear();
  while (k < near.size() && free) free = !decide(near[k++]);
  s.stale.assign(near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
  return free;
}

// Internal queries (shared with the ACM sampler).
// Validates q, updates kinematics and re-poses moved links.
void collision_prepare(const CollisionWorld::Impl& w, const VecX& q, CollisionScratch::Impl& s);
// Pair `pi` at the prepared pose: returns true when colliding; `depth` gets the largest
// primitive penetration when want_depth (else the first hit's).
bool collision_pair(const CollisionWorld::Impl& w, int pi, bool want_depth, CollisionScratch::Impl& s,
                    double& depth);
// Lower bound on the pair's distance at the prepared pose, exact below `cutoff` in proxy
// mode (negative = penetration); mesh mode: hull distance, or 0 / -depth when they overlap.
double collision_pair_distance(const CollisionWorld::Impl& w, int pi, double cutoff, CollisionScratch::Impl& s);

// Bullet shape of one proxy (not inflated again) with the margin applied.
// The frame (in the link's) a shape's Bullet shape is built in: the shape's own; a hull's at
// its centroid, so the shape's origin (libccd MPR's interior point) lies inside the hull
// even for a convex part far from the link origin.
Iso3 bullet_frame(const Shape& shape);
// The Bullet shape of a proxy, in bullet_frame(shape).
std::unique_ptr<btConvexShape> make_bullet_shape(const Shape& shape, double margin);

inline btTransform to_bt(const Iso3& X) {
  const Mat3& R = X.linear();
  btMatrix3x3 basis(static_cast<btScalar>(R(0, 0)), static_cast<btScalar>(R(0, 1)), static_cast<btScalar>(R(0, 2)),
                    static_cast<btScalar>(R(1, 0)), static_cast<btScalar>(R(1, 1)), static_cast<btScalar>(R(1, 2)),
                    static_cast<btScalar>(R(2, 0)), static_cast<btScalar>(R(2, 1)), static_cast<btScalar>(R(2, 2)));
  const Vec3& p = X.translation();
  return btTransform(basis, btVector3(static_cast<btScalar>(p.x()), static_cast<btScalar>(p.y()),
                                      static_cast<btScalar>(p.z())));
}
inline btVector3 to_bt(const Vec3& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z()));
}
inline Vec3 to_eigen(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

}  // namespace throwmap
