#include "throwmap/collision_proximity.hpp"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <algorithm>

#include "collision_world_impl.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

namespace {

bool spheres_apart(const btVector3& ca, btScalar ra, const btVector3& cb, btScalar rb, btScalar extra) {
  const btScalar r = ra + rb + extra;
  return ca.distance2(cb) > r * r;
}

// Closest points of two posed convex primitives, margins included (Bullet's GJK works
// on the shapes without their margins: the distance and witnesses are moved out by them).
bool closest(const BulletPrim& A, const btTransform& X_WA, const BulletPrim& B, const btTransform& X_WB,
             PairProximity& out) {
  btGjkEpaSolver2::sResults r;
  const btVector3 guess = X_WB.getOrigin() - X_WA.getOrigin();
  const btScalar ma = A.shape->getMargin(), mb = B.shape->getMargin();
  if (!btGjkEpaSolver2::Distance(A.shape.get(), X_WA, B.shape.get(), X_WB, guess, r) ||
      r.distance <= ma + mb) {
    out.distance = 0.0;  // touching or overlapping
    out.n_W.setZero();
    out.p_WA = out.p_WB = to_eigen(X_WA.getOrigin());
    return false;
  }
  // Bullet's r.normal points from the second witness to the first (b to a).
  const Vec3 n = to_eigen(r.normal).normalized();
  out.distance = static_cast<double>(r.distance - ma - mb);
  out.n_W = n;
  out.p_WA = to_eigen(r.witnesses[0]) - static_cast<double>(ma) * n;
  out.p_WB = to_eigen(r.witnesses[1]) + static_cast<double>(mb) * n;
  return true;
}

}  // namespace

std::vector<PairProximity> near_pairs(const CollisionWorld& world, const VecX& q, double max_distance,
                                      const std::vector<char>& moving, CollisionScratch& scratch) {
  const CollisionWorld::Impl& w = world.impl();
  if (w.options.mode != CollisionMode::kProxy)
    throw InputError("mode", "closest points need the proxy collision mode");
  if (static_cast<int>(moving.size()) != w.num_links())
    throw InputError("moving", "needs one entry per link of the model");
  if (!(max_distance >= 0)) throw InputError("max_distance", "must be >= 0");
  CollisionScratch::Impl& s = scratch.impl();
  collision_prepare(w, q, s);
  const auto cut = static_cast<btScalar>(max_distance);
  std::vector<PairProximity> out;
  for (const auto& [a0, b0] : w.pairs) {
    int a = a0, b = b0;
    if (!moving[static_cast<std::size_t>(a)]) std::swap(a, b);
    if (!moving[static_cast<std::size_t>(a)]) continue;
    const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
    const LinkGeometry& ga = w.links[ia];
    const LinkGeometry& gb = w.links[ib];
    if (spheres_apart(s.p_WS[ia], ga.radius, s.p_WS[ib], gb.radius, cut)) continue;
    PairProximity best;
    best.distance = max_distance;
    bool found = false;
    for (int i = ga.prim_begin; i < ga.prim_end; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      for (int j = gb.prim_begin; j < gb.prim_end; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        if (spheres_apart(prim_sphere(w, s, ii), w.prims[ii].radius, prim_sphere(w, s, jj), w.prims[jj].radius, cut)) continue;
        PairProximity p;
        closest(w.prims[ii], prim_pose(w, s, ii), w.prims[jj], prim_pose(w, s, jj), p);
        if (p.distance < best.distance) {
          best = p;
          found = true;
        }
      }
    }
    if (!found) continue;
    best.link_a = a;
    best.link_b = b;
    out.push_back(best);
  }
  std::sort(out.begin(), out.end(), [](const PairProximity& x, const PairProximity& y) {
    return x.distance < y.distance || (x.distance == y.distance && (x.link_a < y.link_a || (x.link_a == y.link_a && x.link_b < y.link_b)));
  });
  return out;
}

}  // namespace throwmap
