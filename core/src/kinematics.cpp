#include "throwmap/kinematics.hpp"

#include <cmath>
#include <limits>

#include "throwmap/error.hpp"

namespace throwmap {

KinematicsData::KinematicsData(const Model& model)
    : X_WL(model.links.size(), Iso3::Identity()),
      moved(model.links.size(), 1),
      q_last(VecX::Constant(model.nq(), std::numeric_limits<double>::quiet_NaN())) {}

Iso3 joint_motion(const Joint& joint, double q) {
  Iso3 X = Iso3::Identity();
  switch (joint.type) {
    case JointType::kRevolute:
    case JointType::kContinuous: X.linear() = Eigen::AngleAxisd(q, joint.axis).toRotationMatrix(); break;
    case JointType::kPrismatic: X.translation() = q * joint.axis; break;
    case JointType::kFixed: break;
  }
  return X;
}

namespace {

// X <- X * R(axis, q) in place. For a coordinate axis (as most URDF joints have) the
// rotation mixes two columns of X's rotation: col_a' = c col_a + s col_b,
// col_b' = -s col_a + c col_b, with (a, b) the axes after k cyclically; a quarter of
// FK's cost in SRM sampling went to AngleAxis and the general 3x3 product.
void rotate_about_axis(Iso3& X, const Vec3& axis, double q) {
  int k = -1;
  for (int i = 0; i < 3; ++i) {
    if (axis[(i + 1) % 3] == 0.0 && axis[(i + 2) % 3] == 0.0 && std::abs(axis[i]) == 1.0) k = i;
  }
  if (k < 0) {
    X.linear() = X.linear() * Eigen::AngleAxisd(q, axis).toRotationMatrix();
    return;
  }
  const double angle = axis[k] > 0 ? q : -q;
  const double c = std::cos(angle), s = std::sin(angle);
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const Vec3 col_a = X.linear().col(a);
  const Vec3 col_b = X.linear().col(b);
  X.linear().col(a) = c * col_a + s * col_b;
  X.linear().col(b) = c * col_b - s * col_a;
}

void update(const Model& model, const VecX& q, KinematicsData& data, bool force) {
  TM_ASSERT(q.size() == model.nq());
  TM_ASSERT(data.X_WL.size() == model.links.size());
  const std::size_t n = model.links.size();
  data.moved[0] = force ? 1 : 0;  // the root is the world frame
  if (force) data.X_WL[0] = Iso3::Identity();
  for (std::size_t i = 1; i < n; ++i) {
    const Link& link = model.links[i];
    const Joint& joint = model.joints[static_cast<std::size_t>(link.parent_joint)];
    const auto parent = static_cast<std::size_t>(link.parent_link);
    // NaN != NaN, so the first call after construction recomputes everything.
    const bool own = joint.q_index >= 0 && !(q[joint.q_index] == data.q_last[joint.q_index]);
    const bool moved = force || own || data.moved[parent];
    data.moved[i] = moved ? 1 : 0;
    if (!moved) continue;
    // X_WC = X_WP * X_PJ * X_JC(q); links are topologically ordered so X_WP is current.
    const double qi = joint.q_index >= 0 ? q[joint.q_index] : 0.0;
    Iso3& X_WC = data.X_WL[i];
    X_WC = data.X_WL[parent] * joint.X_PJ;
    switch (joint.type) {
      case JointType::kRevolute:
      case JointType::kContinuous: rotate_about_axis(X_WC, joint.axis, qi); break;
      case JointType::kPrismatic: X_WC.translation() += X_WC.linear() * (qi * joint.axis); break;
      case JointType::kFixed: break;
    }
  }
  data.q_last = q;
}

}  // namespace

void update_kinematics(const Model& model, const VecX& q, KinematicsData& data) { update(model, q, data, false); }

void forward_kinematics(const Model& model, const VecX& q, KinematicsData& data) { update(model, q, data, true); }

}  // namespace throwmap
