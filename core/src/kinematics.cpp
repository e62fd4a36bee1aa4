#include "throwmap/kinematics.hpp"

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
    data.X_WL[i] = data.X_WL[parent] * joint.X_PJ * joint_motion(joint, qi);
  }
  data.q_last = q;
}

}  // namespace

void update_kinematics(const Model& model, const VecX& q, KinematicsData& data) { update(model, q, data, false); }

void forward_kinematics(const Model& model, const VecX& q, KinematicsData& data) { update(model, q, data, true); }

}  // namespace throwmap
