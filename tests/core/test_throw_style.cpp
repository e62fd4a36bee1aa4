// Throw styles by motion, on a synthetic right arm (shoulder at y = -0.2, reach 0.5 m,
// torso axes = world): the three swings of a forward throw, and what none of them is.
#include <gtest/gtest.h>

#include "throwmap/error.hpp"
#include "throwmap/throw_style.hpp"

namespace throwmap {
namespace {

ArmFrame right_arm() {
  ArmFrame a;
  a.p_WS = Vec3(0, -0.2, 0);
  a.reach = 0.5;
  a.side = -1;
  return a;
}

TEST(ThrowStyle, ForwardSwingsFromBelowAboveAndBeside) {
  const ArmFrame A = right_arm();
  const Vec3 fwd_up(std::cos(0.7), 0, std::sin(0.7));
  // Hand below the shoulder, in front, moving forward and up: underhand only.
  const Vec3 low = A.p_WS + Vec3(0.15, 0, -0.35);
  EXPECT_TRUE(matches_style(ThrowStyle::kUnderhand, A, low, fwd_up));
  EXPECT_FALSE(matches_style(ThrowStyle::kOverhand, A, low, fwd_up));
  EXPECT_FALSE(matches_style(ThrowStyle::kSidearm, A, low, fwd_up));
  // Hand above the shoulder moving forward: overhand.
  const Vec3 high = A.p_WS + Vec3(-0.05, 0, 0.4);
  EXPECT_TRUE(matches_style(ThrowStyle::kOverhand, A, high, Vec3(1, 0, -0.2)));
  EXPECT_FALSE(matches_style(ThrowStyle::kUnderhand, A, high, Vec3(1, 0, -0.2)));
  // Hand out to the right at shoulder height moving forward: sidearm.
  const Vec3 side = A.p_WS + Vec3(0.0, -0.45, 0.02);
  EXPECT_TRUE(matches_style(ThrowStyle::kSidearm, A, side, Vec3(1, 0.1, 0.1)));
  EXPECT_FALSE(matches_style(ThrowStyle::kUnderhand, A, side, Vec3(1, 0.1, 0.1)));
  // Free takes anything.
  EXPECT_TRUE(matches_style(ThrowStyle::kFree, A, side, Vec3(-1, 0, 0)));
}

TEST(ThrowStyle, LateralAbductionAndBackwardThrowsAreNoStyle) {
  const ArmFrame A = right_arm();
  // Arm low and out to the side, the hand carried up and out: the swing axis is along x.
  const Vec3 p = A.p_WS + Vec3(0.05, -0.3, -0.35);
  const Vec3 v(0.2, -0.7, 0.7);
  EXPECT_FALSE(matches_style(ThrowStyle::kUnderhand, A, p, v));
  EXPECT_FALSE(matches_style(ThrowStyle::kSidearm, A, p, v));
  // Moving backward is never a forward throw.
  EXPECT_FALSE(matches_style(ThrowStyle::kUnderhand, A, A.p_WS + Vec3(0.1, 0, -0.3), Vec3(-1, 0, 1)));
}

TEST(ThrowStyle, PresetsAndNames) {
  EXPECT_NEAR(style_pitch(ThrowStyle::kUnderhand), M_PI / 4, 1e-12);
  EXPECT_EQ(throw_style_from_string(to_string(ThrowStyle::kSidearm)), ThrowStyle::kSidearm);
  EXPECT_THROW(throw_style_from_string("lob"), InputError);
}

}  // namespace
}  // namespace throwmap
