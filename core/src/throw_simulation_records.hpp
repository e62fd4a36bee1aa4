// Internal: what the throw simulation records beside the joint series: whole-body
// mechanics of the robot (+ held ball) in double from Bullet's joint state, limit events
// per joint, and the feet's support rectangle.
#pragma once

#include <vector>

#include "throwmap/kinematics.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::sim {

// Per-link velocities and the whole-body quantities of the robot (+ held ball).
struct Mechanics {
  const Model& model;
  int grasp = -1;
  double m_ball = 0.0, I_ball = 0.0;
  Vec3 g_W;
  VecX armature;  // reflected rotor inertia per joint (its kinetic energy counts in E_robot)
  KinematicsData kin;
  std::vector<Vec3> w_WL, v_WLo;  // angular velocity, velocity of the link origin

  // Outputs of update(); "ball" = the ball as if attached to the grasp link.
  double m_robot = 0.0;
  Vec3 p_WCom_robot = Vec3::Zero();
  Vec3 P_robot = Vec3::Zero(), L_robot = Vec3::Zero(), G_robot = Vec3::Zero();  // momenta; sum p x m g
  double E_robot = 0.0;
  Vec3 p_WBall = Vec3::Zero(), v_WBall = Vec3::Zero();
  Vec3 P_ball = Vec3::Zero(), L_ball = Vec3::Zero(), G_ball = Vec3::Zero();
  double E_ball = 0.0;

  Mechanics(const Model& m, int grasp_link, const SimulationOptions& o, const VecX& armature_);
  void update(const VecX& q, const VecX& qd);
};

// Limit events per joint. A joint back over its limit within merge_gap of its last
// event continues that event (a servo chattering at the limit is one event).
struct EventTracker {
  enum State : char { kIdle, kActive, kPending };
  std::vector<LimitEvent> open;
  std::vector<State> state;
  std::vector<LimitEvent>* out = nullptr;
  double merge_gap = 0.0;

  void init(const Model& model, std::vector<LimitEvent>* sink, double gap);
  void update(int i, bool over, double t, double demand, double limit, double T_r);
  void close();
};

// xy box of the collision geometry within 1 cm of the floor at pose q.
bool support_box(const Model& model, const VecX& q, double floor_z, Vec3* lo, Vec3* hi);

}  // namespace throwmap::sim
