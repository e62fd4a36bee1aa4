#include "throwmap/throw_style.hpp"

#include <algorithm>
#include <cmath>

#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"

namespace throwmap {

const char* to_string(ThrowStyle style) {
  switch (style) {
    case ThrowStyle::kUnderhand: return "underhand";
    case ThrowStyle::kOverhand: return "overhand";
    case ThrowStyle::kSidearm: return "sidearm";
    case ThrowStyle::kFree: return "free";
  }
  return "?";
}

ThrowStyle throw_style_from_string(const std::string& s) {
  if (s == "underhand") return ThrowStyle::kUnderhand;
  if (s == "overhand") return ThrowStyle::kOverhand;
  if (s == "sidearm") return ThrowStyle::kSidearm;
  if (s == "free") return ThrowStyle::kFree;
  throw InputError("style", "'" + s + "' is not one of underhand, overhand, sidearm, free");
}

double style_pitch(ThrowStyle s) {
  switch (s) {
    case ThrowStyle::kOverhand: return 30.0 * M_PI / 180.0;
    case ThrowStyle::kSidearm: return 15.0 * M_PI / 180.0;
    default: return 45.0 * M_PI / 180.0;
  }
}

std::size_t shoulder_joint(const Model& model, const Chain& chain) {
  // Movable joints in the subtree below link l.
  auto movable_below = [&](auto&& self, int l) -> int {
    int n = 0;
    for (int j : model.links[static_cast<std::size_t>(l)].child_joints) {
      const Joint& J = model.joints[static_cast<std::size_t>(j)];
      n += (J.movable() ? 1 : 0) + self(self, J.child_link);
    }
    return n;
  };
  std::size_t shoulder = 0;
  for (std::size_t k = 0; k < chain.joints.size(); ++k) {
    const Joint& J = model.joints[static_cast<std::size_t>(chain.joints[k])];
    if (J.parent_link == chain.tip_link) break;
    // Does another limb (a branch off the chain with at least two joints) leave the parent?
    for (int other : model.links[static_cast<std::size_t>(J.parent_link)].child_joints) {
      if (other == chain.joints[k]) continue;
      const Joint& O = model.joints[static_cast<std::size_t>(other)];
      if (std::find(chain.joints.begin(), chain.joints.end(), other) != chain.joints.end()) continue;
      if ((O.movable() ? 1 : 0) + movable_below(movable_below, O.child_link) >= 2) {
        shoulder = k;
        break;
      }
    }
  }
  return shoulder;
}

ArmFrame arm_frame(const Model& model, const Chain& chain, const VecX& q_static) {
  if (chain.joints.empty()) throw InputError("chain", "has no movable joint");
  KinematicsData kin(model);
  forward_kinematics(model, q_static, kin);
  ArmFrame a;
  const std::size_t s = shoulder_joint(model, chain);
  const Joint& first = model.joints[static_cast<std::size_t>(chain.joints[s])];
  a.p_WS = kin.X_WL[static_cast<std::size_t>(first.child_link)].translation();
  // Torso axes: the frame of the link the arm hangs from.
  a.R_WT = kin.X_WL[static_cast<std::size_t>(first.parent_link)].linear();
  // Reach: the polyline through the arm's joint origins to the hand point.
  Vec3 prev = a.p_WS;
  for (std::size_t k = s + 1; k < chain.joints.size(); ++k) {
    const Vec3 p = kin.X_WL[static_cast<std::size_t>(model.joints[static_cast<std::size_t>(chain.joints[k])].child_link)].translation();
    a.reach += (p - prev).norm();
    prev = p;
  }
  const Vec3 tip = kin.X_WL[static_cast<std::size_t>(chain.tip_link)] * chain.p_TP;
  a.reach += (tip - prev).norm();
  const Vec3 p_WP = kin.X_WL[static_cast<std::size_t>(first.parent_link)].translation();
  const double y_T = (a.R_WT.transpose() * (a.p_WS - p_WP)).y();
  a.side = y_T >= 0 ? 1.0 : -1.0;
  a.shoulder_link = first.child_link;
  a.torso_link = first.parent_link;
  a.moves_with_chain = s > 0;
  return a;
}

ArmFrame posed(const ArmFrame& arm, const std::vector<Iso3>& X_WL) {
  ArmFrame a = arm;
  if (arm.shoulder_link < 0 || arm.torso_link < 0) return a;
  a.p_WS = X_WL[static_cast<std::size_t>(arm.shoulder_link)].translation();
  a.R_WT = X_WL[static_cast<std::size_t>(arm.torso_link)].linear();
  return a;
}

bool matches_style(ThrowStyle style, const ArmFrame& arm, const Vec3& p_W, const Vec3& v_W) {
  if (style == ThrowStyle::kFree) return true;
  const Vec3 r = arm.R_WT.transpose() * (p_W - arm.p_WS);
  const Vec3 v = arm.R_WT.transpose() * v_W;
  const double L = arm.reach > 0 ? arm.reach : 1.0;
  if (!(v.x() > 0) || r.squaredNorm() < 1e-12) return false;
  const Vec3 w = r.cross(v) / r.squaredNorm();
  if (w.norm() < 1e-12) return false;
  const Vec3 axis = w.normalized();
  const double c45 = std::sqrt(0.5);
  switch (style) {
    case ThrowStyle::kUnderhand: return r.z() < 0 && v.z() >= 0 && -axis.y() >= c45;
    case ThrowStyle::kOverhand: return r.z() > 0 && axis.y() >= c45;
    case ThrowStyle::kSidearm:
      return std::abs(r.z()) <= 0.35 * L && arm.side * r.y() >= 0.4 * L && std::abs(axis.z()) >= c45;
    case ThrowStyle::kFree: return true;
  }
  return true;
}

}  // namespace throwmap
