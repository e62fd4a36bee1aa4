// A serial chain between two links and the Jacobians of a point on it.
#pragma once

#include <string>
#include <vector>

#include "throwmap/kinematics.hpp"

namespace throwmap {

struct Chain {
  int base_link = -1;
  int tip_link = -1;
  Vec3 p_TP = Vec3::Zero();   // the end-effector point P in the tip link frame
  std::vector<int> joints;    // movable joints from base to tip (indices into Model::joints)
  std::vector<int> q_indices; // their indices into q, same order

  int dof() const { return static_cast<int>(joints.size()); }
};

// Throws InputError when a link is unknown or `base` is not an ancestor of `tip`.
Chain make_chain(const Model& model, const std::string& base, const std::string& tip,
                 const Vec3& p_TP = Vec3::Zero());

// Point P of the chain in the world frame, from data updated at the current q.
Vec3 chain_point(const Chain& chain, const KinematicsData& data);

// 3 x dof positional Jacobian dp_WP/dq_chain, world frame, from updated data.
Eigen::Matrix<double, 3, Eigen::Dynamic> point_jacobian(const Model& model, const Chain& chain,
                                                        const KinematicsData& data);

// 6 x dof geometric Jacobian of P: rows 0-2 linear velocity of P, rows 3-5 angular
// velocity of the tip link, both in the world frame (Pinocchio's LOCAL_WORLD_ALIGNED).
Eigen::Matrix<double, 6, Eigen::Dynamic> geometric_jacobian(const Model& model, const Chain& chain,
                                                            const KinematicsData& data);

}  // namespace throwmap
