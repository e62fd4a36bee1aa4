#include "throwmap/chain.hpp"

#include <algorithm>

#include "throwmap/error.hpp"

namespace throwmap {

Chain make_chain(const Model& model, const std::string& base, const std::string& tip, const Vec3& p_TP) {
  const auto b = model.find_link(base);
  if (!b) throw InputError("base_link", "unknown link '" + base + "'");
  const auto t = model.find_link(tip);
  if (!t) throw InputError("tip_link", "unknown link '" + tip + "'");
  if (!p_TP.allFinite()) throw InputError("point", "must be finite");
  Chain chain;
  chain.base_link = *b;
  chain.tip_link = *t;
  chain.p_TP = p_TP;
  for (int l = *t; l != *b; l = model.links[static_cast<std::size_t>(l)].parent_link) {
    if (l < 0) throw InputError("base_link", "'" + base + "' is not an ancestor of '" + tip + "'");
    const int j = model.links[static_cast<std::size_t>(l)].parent_joint;
    if (model.joints[static_cast<std::size_t>(j)].movable()) chain.joints.push_back(j);
  }
  std::reverse(chain.joints.begin(), chain.joints.end());
  for (int j : chain.joints) chain.q_indices.push_back(model.joints[static_cast<std::size_t>(j)].q_index);
  return chain;
}

Vec3 chain_point(const Chain& chain, const KinematicsData& data) {
  return data.X_WL[static_cast<std::size_t>(chain.tip_link)] * chain.p_TP;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> geometric_jacobian(const Model& model, const Chain& chain,
                                                            const KinematicsData& data) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, chain.dof());
  const Vec3 p_WP = chain_point(chain, data);
  for (int c = 0; c < chain.dof(); ++c) {
    const Joint& joint = model.joints[static_cast<std::size_t>(chain.joints[static_cast<std::size_t>(c)])];
    // The joint frame coincides with the child link frame at q's motion origin.
    const Iso3& X_WC = data.X_WL[static_cast<std::size_t>(joint.child_link)];
    const Vec3 a_W = X_WC.linear() * joint.axis;
    if (joint.type == JointType::kPrismatic) {
      J.col(c) << a_W, Vec3::Zero();
    } else {
      // v_P = w x (p_WP - p_WJ), w = a_W
      J.col(c) << a_W.cross(p_WP - X_WC.translation()), a_W;
    }
  }
  return J;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> point_jacobian(const Model& model, const Chain& chain,
                                                        const KinematicsData& data) {
  return geometric_jacobian(model, chain, data).topRows<3>();
}

}  // namespace throwmap
