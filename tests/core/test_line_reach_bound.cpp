#include "throwmap/line_reach_bound.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "srm_test_arm.hpp"
#include "test_support.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/error.hpp"
#include "throwmap/velocity_capability.hpp"

namespace throwmap {
namespace {

// Points on a regular grid of spacing h filling [0, size.x] x [0, size.y] x [0, size.z].
std::vector<Vec3> grid_points(const Vec3& size, double h) {
  std::vector<Vec3> p;
  for (double x = 0; x <= size.x() + 1e-12; x += h)
    for (double y = 0; y <= size.y() + 1e-12; y += h)
      for (double z = 0; z <= size.z() + 1e-12; z += h) p.emplace_back(x, y, z);
  return p;
}

// The cover lengthens a segment by at most its dilation at either end ((cover + 1) cells
// in every axis: up to sqrt(3) times that along a diagonal) and loses at most the
// stepping and one cell to quantisation: the bound on L_true / t_e is within
// [(L_true - 2 cell) / t_e, (L_true + 2 sqrt(3) (cover + 1) cell) / t_e].
void expect_speed_for_length(const LineReachBound& b, double L_true, const LineReachOptions& o) {
  EXPECT_GE(b.line_speed, (L_true - 2 * o.cell) / o.line_time - o.tolerance);
  EXPECT_LE(b.line_speed, (L_true + 2 * std::sqrt(3.0) * (o.cover_cells + 1) * o.cell) / o.line_time + o.tolerance);
}

// A cover of `cells` cells of side `cell`.
LineReachOptions cover_of(double cell, int cells) {
  LineReachOptions o;
  o.cell = cell;
  o.cover_cells = cells;
  return o;
}

TEST(LineReachBound, AFastSlabHoldsALineAsLongAsItIsAlongTheDirection) {
  // Capability 50 m/s everywhere: the speed limit never binds, the slab's extent does.
  const std::vector<Vec3> p = grid_points(Vec3(1.0, 0.1, 0.1), 0.01);
  const std::vector<float> c(p.size(), 50.0f);
  const LineReachOptions o = cover_of(0.02, 1);
  const LineReachBound along = line_reach_bound(p, c, Vec3::UnitX(), o);
  EXPECT_DOUBLE_EQ(along.pointwise_speed, 50.0);
  expect_speed_for_length(along, 1.0, o);  // about 10 m/s: a 1 m line for 0.1 s
  const LineReachBound across = line_reach_bound(p, c, Vec3::UnitY(), o);
  expect_speed_for_length(across, 0.1, o);  // about 1 m/s
  EXPECT_EQ(across.samples_at_line_speed, p.size());
  // Along the diagonal of the 1 m x 0.1 m face: sqrt(1.01) m.
  expect_speed_for_length(line_reach_bound(p, c, Vec3(1.0, 0.1, 0.0), o), std::sqrt(1.01), o);
}

TEST(LineReachBound, ASlowSlabIsBoundByItsCapability) {
  const std::vector<Vec3> p = grid_points(Vec3(1.0, 0.1, 0.1), 0.01);
  const std::vector<float> c(p.size(), 3.0f);
  const LineReachBound b = line_reach_bound(p, c, Vec3::UnitX());
  EXPECT_DOUBLE_EQ(b.line_speed, 3.0);  // a 0.3 m line fits: the pointwise speed decides
  EXPECT_GE(b.line_length, 1.0);
}

TEST(LineReachBound, ACapabilityFallingAlongTheLineMeetsTheAnalyticOptimum) {
  // c(x) = 10 (1 - x) on [0, 1]: a line [x0, x0 + v t_e] needs c >= v at its far end,
  // 10 (1 - x0 - v t_e) >= v, best at x0 = 0: v = 10 / (1 + 10 t_e) = 5 m/s for t_e = 0.1.
  std::vector<Vec3> p = grid_points(Vec3(1.0, 0.06, 0.06), 0.005);
  std::vector<float> c;
  for (const Vec3& x : p) c.push_back(static_cast<float>(10.0 * (1.0 - x.x())));
  LineReachOptions o = cover_of(0.01, 1);
  o.tolerance = 1e-3;
  const LineReachBound b = line_reach_bound(p, c, Vec3::UnitX(), o);
  // The cover lends each point the best capability within (cover + 1) cells ahead: the
  // far end may gain that much, 10 (cover + 1) cell m/s, and the segment as much length.
  const double slack = 10.0 * (o.cover_cells + 1) * o.cell;
  EXPECT_GE(b.line_speed, 5.0 - 10.0 * o.cell - o.tolerance);
  EXPECT_LE(b.line_speed, 5.0 + 2 * slack + o.tolerance);
  EXPECT_NEAR(b.pointwise_speed, 10.0, 1e-6);
}

TEST(LineReachBound, TheCoverFractionCountsProbesNearFastSamplesOnly) {
  const std::vector<Vec3> p = grid_points(Vec3(0.5, 0.5, 0.5), 0.01);
  const std::vector<float> c(p.size(), 4.0f);
  const LineReachOptions o = cover_of(0.02, 1);
  // Probes between the samples are covered; probes 0.5 m beyond the region are not;
  // probes slower than v do not count.
  std::vector<Vec3> probe;
  std::vector<float> probe_c;
  for (int k = 0; k < 10; ++k) {
    probe.emplace_back(0.005 + 0.05 * k, 0.25, 0.25);
    probe_c.push_back(5.0f);
    probe.emplace_back(1.0 + 0.05 * k, 0.25, 0.25);
    probe_c.push_back(k < 5 ? 5.0f : 1.0f);
  }
  EXPECT_DOUBLE_EQ(cover_fraction(p, c, probe, probe_c, 3.0, o), 10.0 / 15.0);
  // At a speed above the map's own, nothing is covered; with no probe that fast, 1.
  EXPECT_DOUBLE_EQ(cover_fraction(p, c, probe, probe_c, 4.5, o), 0.0);
  EXPECT_DOUBLE_EQ(cover_fraction(p, c, probe, probe_c, 6.0, o), 1.0);
}

TEST(LineReachBound, ATargetIsReachedFromTheLinesBestReleasePoint) {
  // A fast slab 1 m long along x; the target needs 8 - 4 x m/s from x: a line along the
  // whole slab passes x = 1 (4 m/s needed, and 0.4 m of line suffice), so the least
  // speed is 4 m/s up to the cover's reach past x = 1 (-4 m/s per m).
  const std::vector<Vec3> p = grid_points(Vec3(1.0, 0.1, 0.1), 0.01);
  const std::vector<float> c(p.size(), 50.0f);
  const LineReachOptions o = cover_of(0.02, 1);
  const LineReachBound b = line_reach_bound(p, c, Vec3::UnitX(), o, [](const Vec3& x) { return 8.0 - 4.0 * x.x(); });
  ASSERT_TRUE(b.target_speed.has_value());
  EXPECT_GE(*b.target_speed, 4.0 - 4.0 * (o.cover_cells + 1) * o.cell - o.tolerance);
  EXPECT_LE(*b.target_speed, 4.0 + o.tolerance);
  // Needing more than any held line gives: out of reach.
  const LineReachBound none = line_reach_bound(p, c, Vec3::UnitX(), o, [](const Vec3&) { return 20.0; });
  EXPECT_FALSE(none.target_speed.has_value());
  EXPECT_GT(none.line_speed, 9.0);
}

TEST(LineReachBound, NoSamplesOrNoSpeedGiveZero) {
  EXPECT_EQ(line_reach_bound({}, {}, Vec3::UnitX()).line_speed, 0.0);
  const std::vector<Vec3> p = grid_points(Vec3(0.1, 0.1, 0.1), 0.02);
  EXPECT_EQ(line_reach_bound(p, std::vector<float>(p.size(), 0.0f), Vec3::UnitX()).line_speed, 0.0);
}

TEST(LineReachBound, BadInputNamesTheField) {
  const std::vector<Vec3> p = grid_points(Vec3(0.1, 0.1, 0.1), 0.02);
  const std::vector<float> c(p.size(), 1.0f);
  auto field = [&](const std::vector<Vec3>& pts, const std::vector<float>& cap, const Vec3& d, LineReachOptions o) {
    try {
      line_reach_bound(pts, cap, d, o);
    } catch (const InputError& e) {
      return std::string(e.field());
    }
    return std::string("none");
  };
  EXPECT_EQ(field(p, {1.0f}, Vec3::UnitX(), {}), "capability");
  EXPECT_EQ(field(p, c, Vec3::Zero(), {}), "direction");
  std::vector<Vec3> bad = p;
  bad[0].x() = std::nan("");
  EXPECT_EQ(field(bad, c, Vec3::UnitX(), {}), "points");
  LineReachOptions o;
  o.cell = 0;
  EXPECT_EQ(field(p, c, Vec3::UnitX(), o), "cell");
  o = {};
  o.cell = 1e-5;  // 10^10 cells over 0.1 m: refused, not allocated
  EXPECT_EQ(field(p, c, Vec3::UnitX(), o), "cell");
  o = {};
  o.cover_cells = -1;
  EXPECT_EQ(field(p, c, Vec3::UnitX(), o), "cover_cells");
  o = {};
  o.line_time = -0.1;
  EXPECT_EQ(field(p, c, Vec3::UnitX(), o), "line_time");
  o = {};
  o.tolerance = 0;
  EXPECT_EQ(field(p, c, Vec3::UnitX(), o), "tolerance");
}

TEST(LineReachBound, TheReleaseSpeedNeededIsTheBallisticOneWhereTheStyleAllowsIt) {
  const Model& model = test::hubo();
  ReleaseRequest to_target;
  to_target.p_WT = Vec3(3.0, 0.0, -1.045953);
  // Free style: exactly solve_release_velocity's speed from that point.
  const ReleaseSpeedNeeded free_need = release_speed_needed(to_target);
  ReleaseRequest from = to_target;
  from.p_WR = Vec3(0.2, -0.2, -0.3);
  EXPECT_DOUBLE_EQ(free_need(from.p_WR), solve_release_velocity(from).speed);
  // Straight below the target no launch at 45 deg reaches it.
  EXPECT_TRUE(std::isinf(free_need(Vec3(3.0, 0.0, -2.0))));
  // Underhand: the hand below the shoulder; above it, no release counts.
  const ArmFrame arm = arm_frame(model, make_chain(model, "Torso", "rightHandGrasp"), model.home_configuration());
  const ReleaseSpeedNeeded under = release_speed_needed(to_target, ThrowStyle::kUnderhand, &arm);
  EXPECT_DOUBLE_EQ(under(from.p_WR), free_need(from.p_WR));
  EXPECT_TRUE(std::isinf(under(arm.p_WS + Vec3(0.2, 0.0, 0.3))));
}

TEST(LineReachBound, TheHuboArmCannotHoldThePapersReleaseSpeed) {
  // The shipped Hubo (a missing asset fails here), its right-arm map, the paper's release
  // direction (pitch 45 deg, yaw 4 deg) within the no-load speeds: pointwise the arm
  // reaches far more than 4.85 m/s, but no 0.1 s line in the map holds it. The bound
  // must not fall below a line the planner executes (3.18 m/s toward 1.9 m, BENCHMARKS.md).
  const Model& model = test::hubo();
  const CollisionWorld world(model, CollisionOptions{}, load_default_acm(model));
  const SparseReachableMap map = test::hubo_right_arm_srm(world, 100000);
  const Vec3 d(std::cos(M_PI / 4) * std::cos(4 * M_PI / 180), std::cos(M_PI / 4) * std::sin(4 * M_PI / 180),
               std::sin(M_PI / 4));
  const std::vector<float> c = srm_velocity_capability(model, map, d, default_actuator_limits(model), 2);
  const std::vector<Vec3> p = srm_hand_points_W(model, map);
  ASSERT_EQ(p.size(), map.size());
  EXPECT_LT((p[0] - map.point(0).cast<double>()).norm(), 1e-12);  // Torso, the map's base, is the world
  const LineReachBound b = line_reach_bound(p, c, d);
  EXPECT_GT(b.pointwise_speed, 4.85 / 0.85);
  EXPECT_LT(b.line_speed, 4.85);
  EXPECT_GE(b.line_speed, 3.18);
}

TEST(LineReachBound, AFinerCoverIsTighterAndItsPremiseHoldsOnTheHuboArm) {
  // The default cover lends a sample's capability to cells up to 6 cm away, which
  // lengthens a held line by that much at either end (1.2 m/s at t_e = 0.1 s); 1 cm cells
  // and 3 of them lend at most 4 cm. The finer cover is a bound only where it still
  // contains the fast region: every sample of another map (seed 2) at its line speed lies
  // inside it (cover_fraction 1), and it stays above the fastest line the planner holds
  // within the limits' 85 % in the paper's direction (3.30 m/s toward 2.0 m, BENCHMARKS.md).
  const Model& model = test::hubo();
  const CollisionWorld world(model, CollisionOptions{}, load_default_acm(model));
  const SparseReachableMap map = test::hubo_right_arm_srm(world, 100000);
  const SparseReachableMap probe = test::hubo_right_arm_srm(world, 100000, 2);
  const Vec3 d(std::cos(M_PI / 4) * std::cos(4 * M_PI / 180), std::cos(M_PI / 4) * std::sin(4 * M_PI / 180),
               std::sin(M_PI / 4));
  const ActuatorLimits limits = default_actuator_limits(model);
  const std::vector<float> c = srm_velocity_capability(model, map, d, limits, 2);
  const std::vector<float> probe_c = srm_velocity_capability(model, probe, d, limits, 2);
  const std::vector<Vec3> p = srm_hand_points_W(model, map), probe_p = srm_hand_points_W(model, probe);
  const LineReachBound coarse = line_reach_bound(p, c, d);
  const LineReachOptions fine_options = cover_of(0.01, 3);
  const LineReachBound fine = line_reach_bound(p, c, d, fine_options);
  EXPECT_LT(fine.line_speed, coarse.line_speed);
  EXPECT_EQ(cover_fraction(p, c, probe_p, probe_c, fine.line_speed, fine_options), 1.0);
  EXPECT_GE(0.85 * fine.line_speed, 3.30);
}

}  // namespace
}  // namespace throwmap
