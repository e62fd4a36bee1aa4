// Throw styles defined by the hand's motion relative to the shoulder and the torso axes,
// for any robot (no robot-specific metres). With r = p_hand - p_shoulder in torso axes
// (x forward, y left, z up), L the arm's reach and v the hand velocity at release, the
// swing axis is w = r x v / |r|^2 (the arm's rotation about the shoulder that carries the
// hand along v):
//   underhand: the hand below the shoulder, moving forward and not down, swinging
//              about -y (a forward swing from below; 45 deg off at most);
//   overhand:  above the shoulder, moving forward, swinging about +y (over the top);
//   sidearm:   within 0.35 L of shoulder height, at least 0.4 L out to the arm's side,
//              moving forward, swinging about the vertical (the hand moves across);
//   free:      anything.
// A lateral abduction with the hand low (the arm swung up sideways) has its swing axis
// along x, so it is none of the three.
#pragma once

#include <string>

#include "throwmap/chain.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

enum class ThrowStyle {
  kUnderhand,  // pitch preset 45 deg (the paper's throw)
  kOverhand,   // 30 deg
  kSidearm,    // 15 deg
  kFree,       // 45 deg
};
const char* to_string(ThrowStyle style);
ThrowStyle throw_style_from_string(const std::string& s);  // underhand | overhand | sidearm | free; InputError
double style_pitch(ThrowStyle style);                      // [rad]

// The arm's shoulder and the torso axes, in W, at the chain's static configuration.
struct ArmFrame {
  Vec3 p_WS = Vec3::Zero();      // shoulder: the first chain joint's origin
  Mat3 R_WT = Mat3::Identity();  // torso axes: the chain base link's frame
  double reach = 0.0;            // L: sum of the chain's link offsets to the hand point [m]
  double side = -1.0;            // +1 a left arm (shoulder at +y of the torso), -1 a right arm
};
ArmFrame arm_frame(const Model& model, const Chain& chain, const VecX& q_static);

// Whether a release at p_W moving with v_W is a throw of this style.
bool matches_style(ThrowStyle style, const ArmFrame& arm, const Vec3& p_W, const Vec3& v_W);

}  // namespace throwmap
