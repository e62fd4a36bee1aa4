// The line's reach bound (issue 12): how fast a straight velocity line can be held, as
// far as a sparse reachable map shows, within the joint speed limits.
//
// Every pose of a line that moves the hand at speed v along d for t_e must itself reach
// v along d within the speed limits (its velocity capability c(q) >= v, velocity_capability
// .hpp), so the line's hand points all lie in W_v = { p(q) : c(q) >= v }, a straight
// segment of length v t_e along d. The map samples W_v: with the hand points p_k of the
// kept samples whose capability is at least v, a point x counts as in W_v when a sample
// lies within `cover_cells` cells (cubes of side `cell`) of x's cell in every axis. The
// bound is the largest v for which some segment along d of length v t_e lies in that
// cover (searched on parallel lines spaced cell / 2 apart, stepped cell / 4):
//
//   line_speed = max { v : exists x, [x, x + v t_e d] within cover(W_v) }.
//
// A necessary condition, so no faster line exists anywhere in the sampled region:
// the pointwise capability alone (max_k c_k) ignores that the speed must be held.
// It is a bound as good as the map's density: a covering radius of cover_cells cells
// must leave no gap in W_v (BENCHMARKS.md checks it by comparing map sizes). It ignores
// torques, collisions and the entry, so a line at this speed need not be executable.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "throwmap/model.hpp"
#include "throwmap/release_velocity.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/throw_style.hpp"

namespace throwmap {

struct LineReachOptions {
  double cell = 0.02;      // side of the cover's cubes [m], > 0
  int cover_cells = 2;     // a sample covers the cells within this many of its own, >= 0
  double line_time = 0.1;  // t_e [s], > 0
  double tolerance = 0.01; // the bisection on v stops at this width [m/s], > 0
};

// The speed a release at a point needs to reach the target [m/s] (infinite where none does).
using ReleaseSpeedNeeded = std::function<double(const Vec3& p_WR)>;

struct LineReachBound {
  double pointwise_speed = 0.0;  // max_k c_k [m/s]
  double line_speed = 0.0;       // the bound above [m/s]; 0 when no sample moves the hand
  double line_length = 0.0;      // longest covered segment at line_speed [m]
  std::size_t samples_at_line_speed = 0;  // samples with c_k >= line_speed
  // With a target (speed_needed given): the least speed v on a grid of `tolerance` steps
  // for which a covered line of length v t_e at speed v passes a point p (the release may
  // lie anywhere on it) with speed_needed(p) <= v; empty when there is none, which
  // proves the target out of reach of every line the map holds toward it.
  std::optional<double> target_speed;
};

// p_W: the kept samples' hand points, capability: their c_k along d (same size); d_W
// need not be unit length. InputError for sizes that differ, non-finite points, a
// degenerate direction or options out of range.
LineReachBound line_reach_bound(const std::vector<Vec3>& p_W, const std::vector<float>& capability,
                                const Vec3& d_W, const LineReachOptions& options = {},
                                const ReleaseSpeedNeeded& speed_needed = {});

// The speed a release at p needs to reach to_target's target (its release point replaced
// by p; launch mode, pitch and gravity as given), infinite where no launch reaches it or,
// with an arm frame, where a release at p moving that way is not of `style`.
ReleaseSpeedNeeded release_speed_needed(const ReleaseRequest& to_target, ThrowStyle style = ThrowStyle::kFree,
                                        const ArmFrame* arm = nullptr);

// The kept samples' hand points in the world frame (the model root's): the chain's base
// pose does not depend on the chain's own joints, so one FK of the map's static pose.
// InputError when the map was not built for this model.
std::vector<Vec3> srm_hand_points_W(const Model& model, const SparseReachableMap& map);

// The bound's premise, measured: of the probe samples (another map's, drawn with another
// seed) whose capability is at least v, the fraction whose hand point the cover of
// (p_W, capability) at v contains. 1 when none reach v. Same input checks.
double cover_fraction(const std::vector<Vec3>& p_W, const std::vector<float>& capability,
                      const std::vector<Vec3>& probe_p_W, const std::vector<float>& probe_capability, double v,
                      const LineReachOptions& options = {});

}  // namespace throwmap
