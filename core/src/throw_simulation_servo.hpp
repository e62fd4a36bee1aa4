// Internal: the joint position servo of the throw simulation: the default gains and the
// cascaded P -> velocity law with the actuator's no-load speed and peak torque.
#pragma once

#include "throw_simulation_commands.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::sim {

struct Gains {
  VecX kp, kd;
};

void check_gains(const Model& model, const SimulationOptions& o);
// Options' kp / kd where given, else the bandwidth rule (SimulationOptions::bandwidth_hz)
// on the inertia each joint moves, armature included.
Gains make_gains(const Model& model, const Commands& c, const SimulationOptions& o, const VecX& armature);

// The servo's static equilibrium near q0 (pure PD sags by the gravity torque / kp):
// starting there, the run begins at rest instead of with a gravity transient.
VecX servo_equilibrium(const Model& model, const VecX& q0, const Gains& g, Feedforward ff, int grasp,
                       const SimulationOptions& o);

// One joint, one step: a P position loop feeding a velocity loop. The velocity the
// position loop asks for, v = qd_ref + (kp / kd) e, is limited to the no-load speed,
// then tau = kd (v - qd) + tau_ff; unsaturated this is the PD kp e + kd (qd_ref - qd).
struct ServoStep {
  double demand = 0.0;    // torque asked for, before the peak-torque limit [N m]
  double v_demand = 0.0;  // the velocity loop's reference before its limit [rad/s]
  bool v_saturated = false;
};
ServoStep servo_step(double kp, double kd, double q_c, double qd_ref, double q, double qd, double v_max,
                     double tau_ff);

}  // namespace throwmap::sim
