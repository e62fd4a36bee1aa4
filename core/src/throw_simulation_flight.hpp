// Internal: the ball's flight after the release: drag-free ballistics, the crossing of a
// height inside one step, and the landing on the target's own plane.
#pragma once

#include "throwmap/throw_simulation.hpp"

namespace throwmap::sim {

// Drag-free landing from (p, v) at the height z_land (the later root); NaN when the arc
// never reaches it.
Vec3 ballistic_landing(const Vec3& p, const Vec3& v, double g, double z_land);

// Time in [0, h] at which z0 + vz t + az t^2 / 2 first reaches z_c from above; h when it
// does not within h.
double crossing_time(double z0, double vz, double az, double z_c, double h);

// Watches the free ball for its crossing of the target's height on the way down (the
// target's own plane): from the step arcs while it flies, or, when the floor stops the
// flight first (a target below the ball centre's touch-down height, e.g. on the floor),
// by continuing the last step's constant-acceleration arc from the contact state.
struct TargetPlaneWatch {
  double z = 0.0;
  bool armed = false;  // a finite target was given
  bool crossed = false, extrapolated = false;
  double t = 0.0;
  Vec3 p_W = Vec3::Zero();

  void init(const Vec3& target_W);
  // One flight step from (p0, v0) at t0 over h with constant acceleration a.
  void step(double t0, const Vec3& p0, const Vec3& v0, const Vec3& a, double h);
  // The flight ended at contact (t_c, p_c, v_c) with acceleration a.
  void finish(double t_c, const Vec3& p_c, const Vec3& v_c, const Vec3& a);
};

}  // namespace throwmap::sim
