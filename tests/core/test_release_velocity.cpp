// Release velocity: the ballistic oracle, the paper's preset, statuses and the analytic
// landing sensitivities against finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "throwmap/error.hpp"
#include "throwmap/release_velocity.hpp"

namespace throwmap {
namespace {

constexpr double kFloorZ = -1.074453;  // Hubo root frame: floor height
constexpr double kDeg = M_PI / 180.0;

ReleaseRequest preset() {
  ReleaseRequest r;
  r.p_WT = Vec3(3.0, 0.0, kFloorZ);
  r.p_WR = Vec3(0.0, -0.2, kFloorZ + 0.8);  // SRM mean of the right arm, 0.8 m above the floor
  r.pitch = 45 * kDeg;
  return r;
}

TEST(ReleaseVelocity, PaperPresetNearPublishedValues) {
  // Paper III: 4.9 m/s at pitch 45 deg, yaw 3.8 deg. Tolerances: 5 % speed, 1 deg yaw
  // (the paper's release x is not published; x = 0 gives 4.83 m/s).
  for (double x : {-0.1, 0.0, 0.1}) {
    ReleaseRequest r = preset();
    r.p_WR.x() = x;
    const ReleaseVelocity v = solve_release_velocity(r);
    ASSERT_TRUE(v.ok());
    EXPECT_NEAR(v.speed, 4.9, 0.05 * 4.9) << "x " << x;
    EXPECT_NEAR(v.yaw / kDeg, 3.8, 1.0);
    EXPECT_NEAR(v.pitch / kDeg, 45.0, 1e-12);
    EXPECT_NEAR(v.V_W.norm(), v.speed, 1e-12);
  }
}

TEST(ReleaseVelocity, TrajectoryHitsTheTarget) {
  for (double pitch_deg : {-20.0, 0.0, 10.0, 45.0, 70.0}) {
    for (const Vec3& t : {Vec3(3.0, 0.0, kFloorZ), Vec3(1.0, 2.0, 0.5), Vec3(-2.0, -1.0, -3.0)}) {
      ReleaseRequest r;
      r.p_WT = t;
      r.p_WR = Vec3(0.1, -0.2, -0.27);
      r.pitch = pitch_deg * kDeg;
      const ReleaseVelocity v = solve_release_velocity(r);
      if (!v.ok()) {
        EXPECT_EQ(v.status, ReleaseStatus::kPitchTooLow);
        const double D = std::hypot(t.x() - r.p_WR.x(), t.y() - r.p_WR.y());
        EXPECT_LE(D * std::tan(r.pitch), t.z() - r.p_WR.z());
        continue;
      }
      const Vec3 p = ballistic_position(r.p_WR, v.V_W, v.flight_time, r.gravity);
      EXPECT_NEAR((p - t).norm(), 0.0, 1e-9) << pitch_deg;
    }
  }
}

TEST(ReleaseVelocity, MinimumSpeedIsTheLeastOverPitches) {
  ReleaseRequest r = preset();
  r.mode = LaunchMode::kMinimumSpeed;
  const ReleaseVelocity best = solve_release_velocity(r);
  ASSERT_TRUE(best.ok());
  EXPECT_NEAR((ballistic_position(r.p_WR, best.V_W, best.flight_time, r.gravity) - r.p_WT).norm(), 0, 1e-9);
  r.mode = LaunchMode::kPitch;
  for (double p = -30; p < 89; p += 0.5) {
    r.pitch = p * kDeg;
    const ReleaseVelocity v = solve_release_velocity(r);
    if (v.ok()) {
      EXPECT_GE(v.speed, best.speed - 1e-12) << p;
    }
  }
  // Level ground: 45 deg and v^2 = g D.
  ReleaseRequest flat;
  flat.p_WT = Vec3(4, 0, 0);
  flat.mode = LaunchMode::kMinimumSpeed;
  const ReleaseVelocity f = solve_release_velocity(flat);
  EXPECT_NEAR(f.pitch, M_PI / 4, 1e-12);
  EXPECT_NEAR(f.speed * f.speed, 9.81 * 4, 1e-9);
}

TEST(ReleaseVelocity, StatusesAndInputErrors) {
  ReleaseRequest r;
  r.p_WT = Vec3(1, 0, 1);  // 45 deg above
  r.pitch = 44 * kDeg;
  EXPECT_EQ(solve_release_velocity(r).status, ReleaseStatus::kPitchTooLow);
  r.pitch = 46 * kDeg;
  EXPECT_TRUE(solve_release_velocity(r).ok());
  r.p_WT = Vec3(0, 0, -1);
  EXPECT_EQ(solve_release_velocity(r).status, ReleaseStatus::kNoHorizontalReach);
  r.p_WT = Vec3(NAN, 0, 0);
  EXPECT_THROW(solve_release_velocity(r), InputError);
  r = preset();
  r.gravity = 0;
  EXPECT_THROW(solve_release_velocity(r), InputError);
  r = preset();
  r.pitch = M_PI / 2;
  EXPECT_THROW(solve_release_velocity(r), InputError);
  r.pitch = NAN;
  EXPECT_THROW(solve_release_velocity(r), InputError);
  EXPECT_THROW(launch_mode_from_string("fast"), InputError);
}

// Range after a release error, from the original release point along the throw direction.
double range_after(const ReleaseRequest& r, const ReleaseVelocity& v, double speed_scale, double dpitch, double dt) {
  const double speed = v.speed * speed_scale;
  const double pitch = v.pitch + dpitch;
  // Late by dt: the hand moved V_e dt on (horizontal h, vertical up) before letting go.
  const double h = v.speed * std::cos(v.pitch) * dt;
  const double up = v.speed * std::sin(v.pitch) * dt;
  return h + ballistic_range(speed, pitch, v.height_difference - up, r.gravity);
}

TEST(ReleaseVelocity, SensitivitiesMatchFiniteDifferences) {
  for (double pitch_deg : {0.0, 20.0, 45.0, 60.0}) {
    ReleaseRequest r = preset();
    r.pitch = pitch_deg * kDeg;
    const ReleaseVelocity v = solve_release_velocity(r);
    ASSERT_TRUE(v.ok());
    EXPECT_NEAR(range_after(r, v, 1, 0, 0), v.horizontal_distance, 1e-9);
    const double e = 1e-6;
    const double fd_speed = (range_after(r, v, 1 + e, 0, 0) - range_after(r, v, 1 - e, 0, 0)) / (2 * e) * 0.01;
    const double fd_pitch = (range_after(r, v, 1, e, 0) - range_after(r, v, 1, -e, 0)) / (2 * e) * kDeg;
    const double fd_time = (range_after(r, v, 1, 0, e) - range_after(r, v, 1, 0, -e)) / (2 * e) * 1e-3;
    EXPECT_NEAR(v.sensitivity.per_percent_speed, fd_speed, 1e-6 * std::abs(fd_speed) + 1e-9) << pitch_deg;
    EXPECT_NEAR(v.sensitivity.per_deg_pitch, fd_pitch, 1e-6 * std::abs(fd_pitch) + 1e-9) << pitch_deg;
    EXPECT_NEAR(v.sensitivity.per_ms_timing, fd_time, 1e-6 * std::abs(fd_time) + 1e-9) << pitch_deg;
    EXPECT_GT(v.sensitivity.per_percent_speed, 0);
    EXPECT_GT(v.sensitivity.per_ms_timing, 0);
  }
}

}  // namespace
}  // namespace throwmap
