// A simulated throw as the figures need it: commanded and measured joint series, the
// ball's flight, release and landing. From a core SimulationResult or from its JSON
// (to_json(result, with_series = true), as `throwmap simulate --series` writes).
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "throwmap/model.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::render {

struct SimulationTrack {
  struct Joint {
    std::string name;
    std::vector<double> q_cmd, q, qd_cmd, qd, qdd_cmd, qdd;
  };
  std::vector<double> t;
  std::vector<Joint> joints;
  std::vector<double> ball_t;
  std::vector<Vec3> ball_p_W;
  bool released = false;
  double t_release = 0.0;
  bool landed = false;
  Vec3 landing_p_W = Vec3::Zero();
  Vec3 target_W = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  // Values of the joints the series leave out (the server's result.json has them).
  std::map<std::string, double> q_rest;

  const Joint* find(const std::string& name) const;
  bool has_series() const { return !t.empty() && !joints.empty(); }
  // Sample index at time t (clamped; t is ascending).
  std::size_t index_at(double t_s) const;
  // Measured configuration at time t: `base`, then q_rest, then the recorded joints.
  VecX configuration_at(double t_s, const Model& model, const VecX& base) const;
};

SimulationTrack simulation_track_from_result(const SimulationResult& result);
// InputError naming the field for JSON that is not a simulation result.
SimulationTrack simulation_track_from_json(const std::string& text);

}  // namespace throwmap::render
