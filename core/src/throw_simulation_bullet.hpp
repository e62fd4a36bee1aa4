// Internal: the Bullet side of the throw simulation. A btMultiBodyDynamicsWorld with the
// robot as a fixed-base btMultiBody (no link colliders: self-collision is the planner's
// business), a static ground plane, and the ball: first a fixed child link of the grasp
// link (its mass rides with the hand), then, from the release, a free btRigidBody that
// collides with the ground only. Bullet headers stay in the .cpp (pimpl).
#pragma once

#include <memory>

#include "throwmap/model.hpp"

namespace throwmap::sim {

struct BallParameters {
  double radius = 0.0285;
  double mass = 0.0427;
  double drag_coefficient = 0.0;
  double air_density = 1.225;
};

// Bullet's link frame is the link's principal inertial frame (origin at the COM, axes
// the eigenvectors of I_Com): X_LI per model link.
Iso3 principal_frame(const Inertial& inertial, Vec3* principal_moments);

// Masses below this get kTinyMass and kTinyInertia on every principal axis: Bullet's
// articulated-body recursion needs positive inertia, the model has massless frames.
inline constexpr double kTinyMass = 1e-6;      // [kg]
inline constexpr double kTinyInertia = 1e-10;  // [kg m^2]

class BulletWorld {
 public:
  // model == nullptr: ground and ball only. grasp_link: model link the held ball hangs
  // from (its origin = the ball centre); -1: no held ball.
  BulletWorld(const Model* model, int grasp_link, const BallParameters& ball, double gravity, double floor_z);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  // Robot state in q order.
  void set_state(const VecX& q, const VecX& qd);
  void get_state(VecX& q, VecX& qd) const;
  // Joint torques for the next step (q order; the previous ones are cleared).
  void set_torques(const VecX& tau);
  // Pose of a model link as Bullet sees it (for the model cross-check).
  Iso3 link_pose_W(int model_link) const;

  // Removes the held ball's mass from the hand and starts the free ball there.
  void release_ball(const Vec3& p_WBall, const Vec3& v_WBall);
  bool ball_free() const;
  // Ball centre and velocity at the current time (free ball only).
  Vec3 ball_position() const;
  Vec3 ball_velocity() const;

  // One step of h seconds (robot and free ball).
  void step(double h);
  // True when Bullet reports a ball-ground contact point at or below zero distance.
  bool ball_touches_ground() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace throwmap::sim
