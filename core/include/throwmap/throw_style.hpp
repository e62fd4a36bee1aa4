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
#include <vector>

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
  Vec3 p_WS = Vec3::Zero();      // shoulder: the shoulder joint's origin (shoulder_joint())
  Mat3 R_WT = Mat3::Identity();  // torso axes: the frame of the link the shoulder joint hangs from
  double reach = 0.0;            // L: sum of the chain's link offsets to the hand point [m]
  double side = -1.0;            // +1 a left arm (shoulder at +y of the torso), -1 a right arm
  // Where the shoulder and the torso axes come from: the shoulder joint's child and parent
  // links. When chain joints lie above the shoulder (a torso yaw), they move with the
  // chain's configuration: posed() reads them at a pose.
  int shoulder_link = -1, torso_link = -1;
  bool moves_with_chain = false;
};
ArmFrame arm_frame(const Model& model, const Chain& chain, const VecX& q_static);
// Index into chain.joints of the arm's first joint: the last chain joint whose parent link
// has another limb leaving it (a branch with at least two movable joints: the other arm,
// the head, the legs), else the first. A chain that starts below the torso (the Hubo held
// at the hip, the torso yaw in the chain) still swings about the shoulder.
std::size_t shoulder_joint(const Model& model, const Chain& chain);
// The frame with the shoulder and torso axes read from kinematics at another pose.
ArmFrame posed(const ArmFrame& arm, const std::vector<Iso3>& X_WL);

// Whether a release at p_W moving with v_W is a throw of this style.
bool matches_style(ThrowStyle style, const ArmFrame& arm, const Vec3& p_W, const Vec3& v_W);

}  // namespace throwmap
