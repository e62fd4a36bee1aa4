// The command trajectory resolved against the model, the input checks of a run, and the
// reference the servo tracks between the 100 Hz ticks.
#include "throw_simulation_commands.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "throwmap/error.hpp"

namespace throwmap::sim {

namespace {
std::size_t uz(int i) { return static_cast<std::size_t>(i); }
}  // namespace

Commands resolve(const Model& model, const CommandTrajectory& tr, const SimulationOptions& o) {
  Commands c;
  if (!(tr.T_r > 0.0) || !std::isfinite(tr.T_r)) throw InputError("T_r", "must be a positive number of seconds");
  if (!(o.dt > 0.0) || !std::isfinite(o.dt)) throw InputError("dt", "must be a positive number of seconds");
  const double ratio = tr.T_r / o.dt;
  if (std::abs(ratio - std::round(ratio)) > 1e-6 * ratio || std::round(ratio) < 1)
    throw InputError("dt", "T_r (" + std::to_string(tr.T_r) + " s) must be a whole multiple of dt");
  if (tr.q.empty()) throw InputError("q", "no commands");
  c.T_r = tr.T_r;
  const int nq = model.nq();
  if (tr.joint_names.empty()) {
    for (int i = 0; i < nq; ++i) c.columns.push_back(i);
  } else {
    for (const std::string& name : tr.joint_names) {
      const auto qi = model.find_q(name);
      if (!qi) throw InputError("joints", "'" + name + "' is not a movable joint of the model");
      if (std::find(c.columns.begin(), c.columns.end(), *qi) != c.columns.end())
        throw InputError("joints", "'" + name + "' is listed twice");
      c.columns.push_back(*qi);
    }
  }
  VecX rest = VecX::Zero(nq);
  if (tr.q_rest.size() != 0) {
    if (tr.q_rest.size() != nq) throw InputError("q_rest", "must have " + std::to_string(nq) + " entries (the model's q)");
    rest = tr.q_rest;
  }
  c.Q.reserve(tr.q.size());
  for (std::size_t k = 0; k < tr.q.size(); ++k) {
    if (tr.q[k].size() != static_cast<Eigen::Index>(c.columns.size()))
      throw InputError("q", "row " + std::to_string(k) + " has " + std::to_string(tr.q[k].size()) + " entries, expected " +
                                std::to_string(c.columns.size()));
    VecX full = rest;
    for (std::size_t j = 0; j < c.columns.size(); ++j) full[c.columns[j]] = tr.q[k][static_cast<Eigen::Index>(j)];
    if (k < o.command_noise.size()) {
      if (o.command_noise[k].size() != nq) throw InputError("command_noise", "rows must have model.nq() entries");
      full += o.command_noise[k];
    }
    c.Q.push_back(std::move(full));
  }
  const int K = static_cast<int>(c.Q.size());
  if (tr.release_index < -1 || tr.release_index >= K)
    throw InputError("release_index", "must be -1 (never) or a tick in [0, " + std::to_string(K - 1) + "]");
  c.release_index = tr.release_index;
  const auto g = model.find_link(tr.grasp_link);
  if (!g) throw InputError("grasp_link", "'" + tr.grasp_link + "' is not a link of the model");
  if (*g == 0) throw InputError("grasp_link", "the root link cannot hold the ball");
  c.grasp_link = *g;
  return c;
}

void check_ball(const SimulationOptions& o) {
  if (!(o.ball_radius > 0.0) || !std::isfinite(o.ball_radius)) throw InputError("ball_radius", "must be positive");
  if (!(o.ball_mass > 0.0) || !std::isfinite(o.ball_mass)) throw InputError("ball_mass", "must be positive");
  if (!(o.drag_coefficient >= 0.0) || !std::isfinite(o.drag_coefficient))
    throw InputError("drag_coefficient", "must be >= 0");
  if (!(o.air_density >= 0.0) || !std::isfinite(o.air_density)) throw InputError("air_density", "must be >= 0");
  if (!(o.gravity > 0.0) || !std::isfinite(o.gravity)) throw InputError("gravity", "must be positive");
  if (!std::isfinite(o.floor_z)) throw InputError("floor_z", "must be finite");
  if (!(o.time_cap >= 0.0) || !std::isfinite(o.time_cap)) throw InputError("time_cap", "must be >= 0");
  if (o.record_every < 0) throw InputError("record_every", "must be >= 0");
  if (!std::isfinite(o.release_delay)) throw InputError("release_delay", "must be finite");
  if (o.mass_matrix_every < 0) throw InputError("mass_matrix_every", "must be >= 0");
}

BallParameters ball_parameters(const SimulationOptions& o) {
  BallParameters b;
  b.radius = o.ball_radius;
  b.mass = o.ball_mass;
  b.drag_coefficient = o.drag_coefficient;
  b.air_density = o.air_density;
  return b;
}

void reference(const Commands& c, Interpolation interpolation, double t, double h, Reference& r) {
  const int K = static_cast<int>(c.Q.size());
  const double T_r = c.T_r;
  const int k = std::min(static_cast<int>(std::floor(t / T_r + 1e-9)), K - 1);
  const double frac = k >= K - 1 ? 0.0 : std::clamp(t / T_r - k, 0.0, 1.0);
  const VecX& Qk = c.Q[uz(k)];
  const VecX& Qn = c.Q[uz(std::min(k + 1, K - 1))];
  const int kr = std::clamp(static_cast<int>(std::lround(t / T_r)), 0, K - 1);
  const VecX& Qr = c.Q[uz(kr)];
  const VecX& Qr_prev = c.Q[uz(std::max(kr - 1, 0))];
  const VecX& Qr_next = c.Q[uz(std::min(kr + 1, K - 1))];
  r.tick = k;
  r.qd_cmd = (Qn - Qk) / T_r;
  r.qdd_cmd = (Qr_next - 2.0 * Qr + Qr_prev) / (T_r * T_r);
  if (interpolation == Interpolation::kLinear) {
    r.q_c = Qk + frac * (Qn - Qk);
    r.qd_ref = r.qd_cmd;
  } else if (interpolation == Interpolation::kCubic) {
    // Catmull-Rom: the cubic Hermite segment from q_k to q_{k+1} with the central
    // differences as the tick velocities (commands held before the first and after the
    // last tick), C1 through every command; after the last tick it settles in one period.
    const int kk = std::min(static_cast<int>(std::floor(t / T_r + 1e-9)), K);
    const double s = kk >= K ? 0.0 : std::clamp(t / T_r - kk, 0.0, 1.0);
    auto Q = [&](int i) -> const VecX& { return c.Q[uz(std::clamp(i, 0, K - 1))]; };
    const VecX m0 = 0.5 * (Q(kk + 1) - Q(kk - 1)), m1 = 0.5 * (Q(kk + 2) - Q(kk));
    const VecX& p0 = Q(kk);
    const VecX& p1 = Q(kk + 1);
    const double s2 = s * s, s3 = s2 * s;
    r.q_c = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
    r.qd_ref = ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1) / T_r;
    r.qdd_ff = ((12 * s - 6) * p0 + (6 * s - 4) * m0 + (-12 * s + 6) * p1 + (6 * s - 2) * m1) / (T_r * T_r);
    return;
  } else {
    r.q_c = Qk;
    r.qd_ref.setZero(Qk.size());
  }
  // The linear reference's velocity steps at every tick: its acceleration is an impulse
  // there, (v_k - v_{k-1}) over the step that starts on the tick. Any spread-out version
  // (the second difference over a period) accelerates the joint half a period before
  // the velocity loop's reference moves and keeps pushing after the loop has caught up:
  // the feedforward and the loop add up and the joint overshoots the command.
  r.qdd_ff.setZero(Qk.size());
  const double kt = t / T_r;
  const int kn = static_cast<int>(std::lround(kt));
  if (interpolation == Interpolation::kLinear && h > 0 && std::abs(kt - kn) < 1e-9 * std::max(1.0, kt) && kn < K) {
    auto v = [&](int i) -> VecX {
      if (i < 0 || i >= K - 1) return VecX::Zero(Qk.size());
      return (c.Q[uz(i + 1)] - c.Q[uz(i)]) / T_r;
    };
    r.qdd_ff = (v(kn) - v(kn - 1)) / h;
  }
}

}  // namespace throwmap::sim
