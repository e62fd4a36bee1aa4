// Internal: the actuator side of the throw simulation that Bullet does not have.
//
// Reflected rotor inertia (armature). A geared motor adds J_a = J_rotor N^2 to the
// diagonal of the joint-space mass matrix; btMultiBody has no such term. Per step, with
// the motor torque tau_m, the true joint acceleration is
//   qdd* = (M(q) + A)^-1 (tau_m - h(q, qd)),  A = diag(J_a),
// where h is the bias (Coriolis, centrifugal, gravity: inverse dynamics with qdd = 0).
// Part A qdd* of the motor torque accelerates the rotors, the rest reaches the links:
// handing Bullet tau_link = tau_m - A qdd* makes Bullet's acceleration
// M^-1 (tau_link - h) = qdd* (since M qdd* = tau_m - h - A qdd*), the implicit armature.
// M is that of the model with the ball in the hand while it is held (the bodies Bullet
// integrates).
//
// The drive's velocity loop. The servo is cascaded: a position loop sampled at the step
// (v = qd_ref + (kp/kd) e, limited to the no-load speed) feeding the drive's velocity
// loop tau = kd (v - qd) + tau_ff, limited to the peak torque. Motor drives close that
// loop far faster than 1 kHz, so it acts on the velocity the joint reaches over the
// step: tau = kd (v - qd - dt qdd) (linearly implicit, as in "stable PD", Tan, Liu & Turk
// 2011). Solved with the dynamics above:
//   (M + A + dt Kd_F) qdd = [kd (v - qd) + tau_ff]_F + [+-tau_max]_C - h
// with F the joints in their linear range, C those at their torque limit (an active set,
// a few passes) and the switched-off joints at zero torque. An explicit loop (the torque
// from the state at the step start) is only stable while dt kd / I < 2 for the smallest
// inertia I of every coupled mode, and near the shoulder's gimbal pose (RSP and RSY
// axes aligned) the mode RSP = -RSY moves almost nothing: the explicit loop went
// unstable there (the +-30,000 rad/s^2 bursts of issue #12, and --ideal diverging).
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::sim {

// The reflected rotor inertia J_rotor N^2 a run uses: ActuatorLimits::armature() where
// the limits are for this model and options.armature is set (0 = unknown = none).
VecX run_armature(const Model& model, const ActuatorLimits& limits, const SimulationOptions& o);

// Joint-space mass matrix at q, the ball (mass m_ball at the grasp link origin, isotropic
// rotational inertia I_ball, as Bullet's held-ball link) in the hand when grasp >= 0
// (composite rigid bodies; with I_ball = 0 equal to the columns of the inverse dynamics
// without gravity, which a test checks). `kin` is scratch.
Eigen::MatrixXd mass_matrix(const Model& model, const VecX& q, int grasp, double m_ball, double I_ball = 0.0);
Eigen::MatrixXd mass_matrix(const Model& model, const VecX& q, int grasp, double m_ball, double I_ball,
                            KinematicsData& kin);

// One step's servo inputs per joint (q order).
struct DriveInput {
  VecX kd;       // velocity-loop gain [N m s/rad]
  VecX v;        // velocity reference after the no-load-speed limit [rad/s]
  VecX tau_ff;   // feedforward [N m]
  VecX tau_max;  // peak torque (inf: none) [N m]
  std::vector<char> off;  // switched off by the over-torque rule: zero motor torque
};

struct DriveOutput {
  VecX tau_m;     // motor torque (after the limit) [N m]
  VecX demand;    // what the velocity loop asks for at the step's end velocity, before the limit
  VecX qdd;       // (M + A)^-1 (tau_m - h)
  VecX tau_link;  // the torque to hand Bullet
};

class ActuatorDynamics {
 public:
  // I_ball: the held ball's isotropic rotational inertia (its gyroscopic term is zero,
  // so the bias needs only the point mass).
  ActuatorDynamics(const Model& model, const VecX& armature, int grasp, double m_ball, double I_ball, double gravity);
  bool armature_active() const { return active_; }
  const VecX& armature() const { return A_; }
  // M(q) (+ the ball when held), kept until the next refresh.
  void refresh(const VecX& q, bool held);
  bool fresh() const { return have_M_; }
  // The implicit velocity loop over a step of h at (q, qd) (refresh() first).
  void solve_implicit(const VecX& q, const VecX& qd, double h, bool held, const DriveInput& in, DriveOutput& out);
  // tau_link for a given motor torque (the explicit servo): tau_m where no armature.
  VecX link_torque(const VecX& q, const VecX& qd, const VecX& tau_m, bool held);

 private:
  VecX bias(const VecX& q, const VecX& qd, bool held);

  const Model& model_;
  VecX A_;
  bool active_ = false;
  int grasp_ = -1;
  double m_ball_ = 0.0, I_ball_ = 0.0;
  DynamicsOptions dyn_;
  KinematicsData kin_;
  Eigen::MatrixXd M_;
  bool have_M_ = false;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace throwmap::sim
