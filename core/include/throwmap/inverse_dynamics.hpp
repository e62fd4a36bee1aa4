// Rigid-body inverse dynamics of the model: recursive Newton-Euler (Luh, Walker & Paul
// 1980) on the fixed-base kinematic tree, gravity along -z of the world (= root) frame.
// Optional point-mass payload fixed to one link (the ball in the hand). Friction, rotor
// inertia and the gear reduction are not modelled: the torques are at the joint output.
#pragma once

#include "throwmap/kinematics.hpp"

namespace throwmap {

struct PointMass {
  int link = -1;             // carrying link; -1: no payload
  Vec3 p_L = Vec3::Zero();   // position in that link's frame [m]
  double mass = 0.0;         // [kg]
};

struct DynamicsOptions {
  double gravity = 9.81;  // [m/s^2], acting along -z of the world frame
  PointMass payload;
};

// Joint torques (forces for prismatic joints) in q order for (q, qd, qdd), each of size
// model.nq() and finite (InputError otherwise). `data` is scratch; it holds FK of q after.
VecX inverse_dynamics(const Model& model, const VecX& q, const VecX& qd, const VecX& qdd,
                      const DynamicsOptions& options, KinematicsData& data);

// Gravity torques alone: inverse_dynamics(q, 0, 0).
VecX gravity_torques(const Model& model, const VecX& q, const DynamicsOptions& options, KinematicsData& data);

// Energies of the tree (+ payload) at (q, qd): for the Lagrangian cross-check and the
// simulator. Potential energy is m g z summed, zero at z = 0 of the world frame.
double kinetic_energy(const Model& model, const VecX& q, const VecX& qd, const DynamicsOptions& options,
                      KinematicsData& data);
double potential_energy(const Model& model, const VecX& q, const DynamicsOptions& options, KinematicsData& data);

}  // namespace throwmap
