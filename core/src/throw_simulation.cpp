// The throw simulation loop: command interpolation, the PD servo with the actuator
// limits, the release, the ball's flight to the ground, and the records (joint series,
// limit events, centre of mass, base reaction, energy). Bullet lives behind
// throw_simulation_bullet.hpp; the kinematic quantities reported here are recomputed in
// double from Bullet's joint state with the Model's own kinematics.
#include "throwmap/throw_simulation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "throw_simulation_bullet.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/random.hpp"

namespace throwmap {

const char* to_string(Interpolation v) { return v == Interpolation::kLinear ? "linear" : "zoh"; }

Interpolation interpolation_from_string(const std::string& s) {
  if (s == "linear") return Interpolation::kLinear;
  if (s == "zoh") return Interpolation::kZeroOrderHold;
  throw InputError("interpolation", "'" + s + "' is not one of zoh, linear");
}

const char* to_string(Feedforward v) {
  switch (v) {
    case Feedforward::kNone: return "none";
    case Feedforward::kGravity: return "gravity";
    case Feedforward::kInverseDynamics: return "inverse_dynamics";
  }
  return "?";
}

Feedforward feedforward_from_string(const std::string& s) {
  if (s == "none") return Feedforward::kNone;
  if (s == "gravity") return Feedforward::kGravity;
  if (s == "inverse_dynamics") return Feedforward::kInverseDynamics;
  throw InputError("feedforward", "'" + s + "' is not one of none, gravity, inverse_dynamics");
}

const char* to_string(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kLanded: return "landed";
    case SimulationStatus::kTimeCap: return "time_cap";
    case SimulationStatus::kNonFiniteState: return "non_finite_state";
    case SimulationStatus::kDiverged: return "diverged";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A release closer than this to a step boundary happens at the boundary (Bullet treats
// steps below float epsilon as no step).
constexpr double kMinSplit = 1e-6;
// No actuator of a humanoid turns this fast: a joint beyond it means the explicit servo
// went unstable (gains too high for dt); the run stops before Bullet overflows.
constexpr double kDivergedSpeed = 500.0;  // [rad/s]

std::size_t uz(int i) { return static_cast<std::size_t>(i); }

// The trajectory resolved against the model: full-model commands per tick.
struct Commands {
  double T_r = 0.0;
  std::vector<VecX> Q;
  std::vector<int> columns;  // q index of every commanded joint
  int grasp_link = -1;
  int release_index = -1;
};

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
}

sim::BallParameters ball_parameters(const SimulationOptions& o) {
  sim::BallParameters b;
  b.radius = o.ball_radius;
  b.mass = o.ball_mass;
  b.drag_coefficient = o.drag_coefficient;
  b.air_density = o.air_density;
  return b;
}

// Per-link velocities and the whole-body quantities of the robot (+ held ball), in double.
struct Mechanics {
  const Model& model;
  int grasp = -1;
  double m_ball = 0.0, I_ball = 0.0;
  Vec3 g_W;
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

  Mechanics(const Model& m, int grasp_link, const SimulationOptions& o)
      : model(m), grasp(grasp_link), m_ball(o.ball_mass),
        I_ball(2.0 / 3.0 * o.ball_mass * o.ball_radius * o.ball_radius), g_W(0, 0, -o.gravity), kin(m),
        w_WL(m.links.size()), v_WLo(m.links.size()) {}

  void update(const VecX& q, const VecX& qd) {
    forward_kinematics(model, q, kin);
    const std::size_t n = model.links.size();
    w_WL[0].setZero();
    v_WLo[0].setZero();
    m_robot = 0.0;
    Vec3 mc = Vec3::Zero();
    P_robot.setZero();
    L_robot.setZero();
    G_robot.setZero();
    E_robot = 0.0;
    for (std::size_t l = 0; l < n; ++l) {
      const Link& link = model.links[l];
      const Iso3& X_WL = kin.X_WL[l];
      if (l > 0) {
        const Joint& J = model.joints[uz(link.parent_joint)];
        const std::size_t p = uz(J.parent_link);
        const Vec3 r = X_WL.translation() - kin.X_WL[p].translation();
        w_WL[l] = w_WL[p];
        v_WLo[l] = v_WLo[p] + w_WL[p].cross(r);
        if (J.q_index >= 0) {
          const Vec3 a_W = X_WL.linear() * J.axis.normalized();
          if (J.type == JointType::kPrismatic)
            v_WLo[l] += a_W * qd[J.q_index];
          else
            w_WL[l] += a_W * qd[J.q_index];
        }
      }
      const double m = link.inertial.mass;
      if (m <= 0.0) continue;
      const Vec3 c = X_WL * link.inertial.p_LCom;
      const Vec3 v_c = v_WLo[l] + w_WL[l].cross(c - X_WL.translation());
      const Mat3 I_W = X_WL.linear() * link.inertial.I_Com * X_WL.linear().transpose();
      m_robot += m;
      mc += m * c;
      P_robot += m * v_c;
      L_robot += m * c.cross(v_c) + I_W * w_WL[l];
      G_robot += c.cross(m * g_W);
      E_robot += 0.5 * m * v_c.squaredNorm() + 0.5 * w_WL[l].dot(I_W * w_WL[l]) - m * g_W.dot(c);
    }
    p_WCom_robot = mc / m_robot;
    const std::size_t g = uz(grasp);
    p_WBall = kin.X_WL[g].translation();
    v_WBall = v_WLo[g];
    P_ball = m_ball * v_WBall;
    L_ball = m_ball * p_WBall.cross(v_WBall) + I_ball * w_WL[g];
    G_ball = p_WBall.cross(m_ball * g_W);
    E_ball = 0.5 * m_ball * v_WBall.squaredNorm() + 0.5 * I_ball * w_WL[g].squaredNorm() - m_ball * g_W.dot(p_WBall);
  }
};

// Joint-space mass matrix at q with the ball in the hand (columns of the inverse
// dynamics without gravity).
Eigen::MatrixXd mass_matrix(const Model& model, const VecX& q, int grasp, double m_ball) {
  DynamicsOptions dyn;
  dyn.gravity = 0.0;
  dyn.payload = PointMass{grasp, Vec3::Zero(), m_ball};
  KinematicsData kin(model);
  const int n = model.nq();
  Eigen::MatrixXd M(n, n);
  const VecX zero = VecX::Zero(n);
  for (int j = 0; j < n; ++j) {
    VecX e = zero;
    e[j] = 1.0;
    M.col(j) = inverse_dynamics(model, q, zero, e, dyn, kin);
  }
  return 0.5 * (M + M.transpose());
}

struct Gains {
  VecX kp, kd;
};

void check_gains(const Model& model, const SimulationOptions& o) {
  const int nq = model.nq();
  const bool given_kp = o.kp.size() != 0, given_kd = o.kd.size() != 0;
  if ((given_kp && o.kp.size() != nq) || (given_kd && o.kd.size() != nq))
    throw InputError("kp/kd", "must have " + std::to_string(nq) + " entries (the model's q) or none");
  if ((given_kp && (!o.kp.allFinite() || (o.kp.array() < 0).any())) ||
      (given_kd && (!o.kd.allFinite() || (o.kd.array() < 0).any())))
    throw InputError("kp/kd", "gains must be finite and >= 0");
  if (!given_kp || !given_kd) {
    if (!(o.bandwidth_hz > 0.0) || !std::isfinite(o.bandwidth_hz)) throw InputError("bandwidth_hz", "must be positive");
    if (!(o.damping_ratio >= 0.0) || !std::isfinite(o.damping_ratio))
      throw InputError("damping_ratio", "must be >= 0");
  }
}

Gains make_gains(const Model& model, const Commands& c, const SimulationOptions& o) {
  check_gains(model, o);
  const int nq = model.nq();
  const bool given_kp = o.kp.size() != 0, given_kd = o.kd.size() != 0;
  Gains g;
  // The inertia each joint moves when all the others are free, 1 / (M^-1)_jj (the
  // smallest it can see), minimised over up to kGainPoses commands spread over the
  // trajectory. Scaling kp and kd with it keeps every coupled closed-loop mode near the
  // bandwidth at every pose; with the diagonal M_jj (all others rigid), or with one pose
  // only, the Hubo's elbow and leg modes reach 4-6x the bandwidth and the explicit
  // damping term blows up at 1 kHz.
  VecX I;
  if (!given_kp || !given_kd) {
    constexpr int kGainPoses = 16;
    const int K = static_cast<int>(c.Q.size());
    const int S = std::min(K, kGainPoses);
    I = VecX::Constant(nq, kInf);
    for (int i = 0; i < S; ++i) {
      const int k = S == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (K - 1) / (S - 1)));
      if (!c.Q[uz(k)].allFinite()) continue;
      const Eigen::MatrixXd M = mass_matrix(model, c.Q[uz(k)], c.grasp_link, o.ball_mass);
      I = I.cwiseMin(VecX(M.ldlt().solve(Eigen::MatrixXd::Identity(nq, nq)).diagonal().cwiseInverse()));
    }
    if (!I.allFinite()) {
      const Eigen::MatrixXd M = mass_matrix(model, model.zero_configuration(), c.grasp_link, o.ball_mass);
      I = M.ldlt().solve(Eigen::MatrixXd::Identity(nq, nq)).diagonal().cwiseInverse();
    }
    I = I.cwiseMax(sim::kTinyInertia);
  }
  const double w = 2.0 * M_PI * o.bandwidth_hz;
  g.kp = given_kp ? o.kp : VecX(I * w * w);
  g.kd = given_kd ? o.kd : VecX(I * (2.0 * o.damping_ratio * w));
  return g;
}

// Limit events per joint. A joint back over its limit within merge_gap of its last
// event continues that event (a servo chattering at the limit is one event).
struct EventTracker {
  enum State : char { kIdle, kActive, kPending };
  std::vector<LimitEvent> open;
  std::vector<State> state;
  std::vector<LimitEvent>* out = nullptr;
  double merge_gap = 0.0;

  void init(const Model& model, std::vector<LimitEvent>* sink, double gap) {
    open.assign(uz(model.nq()), LimitEvent{});
    state.assign(uz(model.nq()), kIdle);
    out = sink;
    merge_gap = gap;
    for (int i = 0; i < model.nq(); ++i) {
      open[uz(i)].joint = model.q_joint(i).name;
      open[uz(i)].q_index = i;
    }
  }
  void update(int i, bool over, double t, double demand, double limit, double T_r) {
    LimitEvent& e = open[uz(i)];
    State& st = state[uz(i)];
    if (st == kPending && t - e.t_end > merge_gap + 1e-12) {
      out->push_back(e);
      st = kIdle;
    }
    if (!over) {
      if (st == kActive) st = kPending;
      return;
    }
    if (st == kIdle) {
      e.t_start = t;
      e.peak_demand = 0.0;
    }
    st = kActive;
    e.t_end = t;
    e.limit = limit;
    if (std::abs(demand) > std::abs(e.peak_demand)) {
      e.peak_demand = demand;
      e.t_peak = t;
      e.tick = static_cast<int>(std::floor(t / T_r + 1e-9));
    }
  }
  void close() {
    for (std::size_t i = 0; i < open.size(); ++i)
      if (state[i] != kIdle) {
        out->push_back(open[i]);
        state[i] = kIdle;
      }
    std::sort(out->begin(), out->end(), [](const LimitEvent& a, const LimitEvent& b) {
      return a.t_start < b.t_start || (a.t_start == b.t_start && a.q_index < b.q_index);
    });
  }
};

// Drag-free landing from (p, v) at the height z_land (the later root).
Vec3 ballistic_landing(const Vec3& p, const Vec3& v, double g, double z_land) {
  if (!p.allFinite() || !v.allFinite()) return Vec3::Constant(kNaN);
  const double disc = v.z() * v.z() + 2.0 * g * (p.z() - z_land);
  if (disc < 0) return Vec3::Constant(kNaN);
  const double t = (v.z() + std::sqrt(disc)) / g;
  return Vec3(p.x() + v.x() * t, p.y() + v.y() * t, z_land);
}

// Time in [0, h] at which z0 + vz t + az t^2 / 2 first reaches z_c; h when it does not.
double crossing_time(double z0, double vz, double az, double z_c, double h) {
  const double c = z0 - z_c;
  if (c <= 0) return 0.0;
  if (std::abs(az) < 1e-12) return vz < 0 ? std::min(h, -c / vz) : h;
  const double disc = vz * vz - 2.0 * az * c;
  if (disc < 0) return h;
  const double s = std::sqrt(disc);
  double best = h;
  for (const double t : {(-vz - s) / az, (-vz + s) / az})
    if (t >= 0 && t < best) best = t;
  return best;
}

// xy box of the collision geometry within 1 cm of the floor at pose q.
bool support_box(const Model& model, const VecX& q, double floor_z, Vec3* lo, Vec3* hi) {
  KinematicsData kin(model);
  forward_kinematics(model, q.allFinite() ? q : model.zero_configuration(), kin);
  bool any = false;
  *lo = Vec3::Constant(kInf);
  *hi = Vec3::Constant(-kInf);
  auto add = [&](const Vec3& p_W) {
    if (p_W.z() > floor_z + 0.01) return;
    any = true;
    *lo = lo->cwiseMin(p_W);
    *hi = hi->cwiseMax(p_W);
  };
  for (std::size_t l = 0; l < model.links.size(); ++l)
    for (const Shape& s : model.links[l].collisions) {
      const Iso3 X_WG = kin.X_WL[l] * s.X_LG;
      switch (s.type) {
        case ShapeType::kBox:
          for (int k = 0; k < 8; ++k)
            add(X_WG * Vec3((k & 1 ? 1 : -1) * s.half_extents.x(), (k & 2 ? 1 : -1) * s.half_extents.y(),
                            (k & 4 ? 1 : -1) * s.half_extents.z()));
          break;
        case ShapeType::kCylinder:
          for (int k = 0; k < 32; ++k) {
            const double a = 2.0 * M_PI * (k % 16) / 16.0;
            add(X_WG * Vec3(s.radius * std::cos(a), s.radius * std::sin(a), (k < 16 ? -0.5 : 0.5) * s.length));
          }
          break;
        case ShapeType::kSphere:
          add(X_WG.translation() - Vec3(0, 0, s.radius));
          break;
        case ShapeType::kMesh:
          if (s.mesh)
            for (const Eigen::Vector3f& v : s.mesh->vertices) add(X_WG * v.cast<double>());
          break;
      }
    }
  lo->z() = hi->z() = floor_z;
  return any;
}

// The servo's static equilibrium near q0 (pure PD sags by the gravity torque / kp):
// starting there, the run begins at rest instead of with a gravity transient.
VecX servo_equilibrium(const Model& model, const VecX& q0, const Gains& g, Feedforward ff, int grasp,
                       const SimulationOptions& o) {
  if (ff != Feedforward::kNone || !q0.allFinite()) return q0;
  DynamicsOptions dyn;
  dyn.gravity = o.gravity;
  dyn.payload = PointMass{grasp, Vec3::Zero(), o.ball_mass};
  KinematicsData kin(model);
  VecX q = q0;
  for (int it = 0; it < 20; ++it) {
    const VecX tau_g = gravity_torques(model, q, dyn, kin);
    VecX next = q0;
    for (Eigen::Index i = 0; i < q.size(); ++i)
      if (g.kp[i] > 0) next[i] = q0[i] - tau_g[i] / g.kp[i];
    const double change = (next - q).cwiseAbs().maxCoeff();
    q = next;
    if (change < 1e-12) break;
  }
  return q;
}

std::string joint_list(const Model& model, const VecX& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) s += (s.empty() ? "" : ",") + model.q_joint(static_cast<int>(i)).name;
  return s;
}

}  // namespace

void check_simulation_input(const Model& model, const ActuatorLimits& limits, const CommandTrajectory& trajectory,
                            const SimulationOptions& options) {
  check_ball(options);
  resolve(model, trajectory, options);
  check_gains(model, options);
  if (!options.ideal && limits.size() != model.nq())
    throw InputError("limits", "actuator limits are for a model with a different q size");
}

SimulationResult simulate_throw(const Model& model, const ActuatorLimits& limits, const CommandTrajectory& trajectory,
                                const SimulationOptions& options) {
  const auto wall_start = Clock::now();
  check_ball(options);
  const Commands cmd = resolve(model, trajectory, options);
  const Gains gains = make_gains(model, cmd, options);
  const int nq = model.nq();
  const auto nqi = static_cast<Eigen::Index>(nq);
  const int K = static_cast<int>(cmd.Q.size());
  const double dt = options.dt;
  const double T_r = cmd.T_r;

  VecX v_max = VecX::Constant(nqi, kInf), tau_max = VecX::Constant(nqi, kInf);
  if (!options.ideal) {
    if (limits.size() != nq) throw InputError("limits", "actuator limits are for a model with a different q size");
    for (Eigen::Index i = 0; i < nqi; ++i) {
      if (limits.max_velocity[i] > 0) v_max[i] = limits.max_velocity[i];
      if (limits.max_torque[i] > 0) tau_max[i] = limits.max_torque[i];
    }
  }

  SimulationResult R;
  R.dt = dt;
  R.kp = gains.kp;
  R.kd = gains.kd;
  R.target_W = trajectory.target_W;
  R.planned_release_p_W = trajectory.planned_release_p_W;
  R.planned_release_v_W = trajectory.planned_release_v_W;
  const double z_land = options.floor_z + options.ball_radius;
  R.ballistic_landing_planned_W =
      ballistic_landing(trajectory.planned_release_p_W, trajectory.planned_release_v_W, options.gravity, z_land);
  R.support_known = support_box(model, cmd.Q.front(), options.floor_z, &R.support_min_W, &R.support_max_W);
  const double t_cap = options.time_cap > 0 ? options.time_cap : (K - 1) * T_r + 3.0;
  const bool will_release = cmd.release_index >= 0;
  const double t_release = will_release ? std::max(0.0, cmd.release_index * T_r + options.release_delay) : kInf;

  std::vector<int> recorded = cmd.columns;
  for (const int qi : recorded) {
    JointSeries s;
    s.name = model.q_joint(qi).name;
    s.q_index = qi;
    R.joints.push_back(std::move(s));
  }
  EventTracker torque_ev, vel_ev;
  torque_ev.init(model, &R.torque_events, T_r);
  vel_ev.init(model, &R.velocity_events, T_r);

  sim::BulletWorld world(&model, cmd.grasp_link, ball_parameters(options), options.gravity, options.floor_z);
  Mechanics mech(model, cmd.grasp_link, options);
  R.robot_mass = model.total_mass();
  const Vec3 g_W(0, 0, -options.gravity);

  const VecX q_start = servo_equilibrium(model, cmd.Q.front(), gains, options.feedforward, cmd.grasp_link, options);
  world.set_state(q_start.allFinite() ? q_start : model.zero_configuration(), VecX::Zero(nqi));

  DynamicsOptions dyn;
  dyn.gravity = options.gravity;
  KinematicsData id_kin(model);

  VecX q, qd, q_prev, qd_prev, tau = VecX::Zero(nqi), demand = VecX::Zero(nqi);
  VecX q_c(nqi), qd_ref(nqi), qd_cmd(nqi), qdd_cmd(nqi);
  Vec3 P_prev_r = Vec3::Zero(), L_prev_r = Vec3::Zero(), P_prev_b = Vec3::Zero(), L_prev_b = Vec3::Zero();
  Vec3 G_prev_r = Vec3::Zero(), G_prev_b = Vec3::Zero();
  double h_prev = dt, work = 0.0;
  bool have_prev = false, held = true;
  long k_grid = 0;
  double t = 0.0;
  Vec3 cop_static = Vec3::Constant(kNaN);
  Vec3 ball_p_step = Vec3::Zero(), ball_v_step = Vec3::Zero();

  auto stop_non_finite = [&](const std::string& what) {
    R.status = SimulationStatus::kNonFiniteState;
    R.message = what + " at t = " + std::to_string(t) + " s";
  };

  const bool track = options.record_every > 0;
  bool done = false;
  while (!done) {
    world.get_state(q, qd);
    if (!q.allFinite() || !qd.allFinite()) {
      stop_non_finite("non-finite joint state (" + joint_list(model, q.allFinite() ? qd : q) + ")");
      break;
    }
    if (qd.cwiseAbs().maxCoeff() > kDivergedSpeed) {
      Eigen::Index worst = 0;
      qd.cwiseAbs().maxCoeff(&worst);
      R.status = SimulationStatus::kDiverged;
      R.message = "joint " + model.q_joint(static_cast<int>(worst)).name + " faster than " +
                  std::to_string(static_cast<int>(kDivergedSpeed)) + " rad/s at t = " + std::to_string(t) +
                  " s: the servo is unstable at this dt (lower the gains or dt)";
      break;
    }
    if (have_prev) work += tau.dot(q - q_prev);
    // Whole-body quantities every step when recording (the reaction differences
    // consecutive steps); otherwise (Monte Carlo) only for the release.
    const bool release_now = held && will_release && t >= t_release - kMinSplit;
    if (track || release_now) mech.update(q, qd);

    // Base reaction over the step that just ended (momentum balance; the ball counts
    // while it was held during that step).
    Vec3 F_W = Vec3::Constant(kNaN), M_W = Vec3::Constant(kNaN), cop = Vec3::Constant(kNaN);
    if (track && have_prev) {
      const double hb = held ? 1.0 : 0.0;
      const double m_tot = mech.m_robot + hb * options.ball_mass;
      F_W = (mech.P_robot - P_prev_r + hb * (mech.P_ball - P_prev_b)) / h_prev - m_tot * g_W;
      M_W = (mech.L_robot - L_prev_r + hb * (mech.L_ball - L_prev_b)) / h_prev -
            0.5 * (mech.G_robot + G_prev_r + hb * (mech.G_ball + G_prev_b));
      if (F_W.z() > 1e-9) {
        const double zf = options.floor_z;
        cop = Vec3((zf * F_W.x() - M_W.y()) / F_W.z(), (M_W.x() + zf * F_W.y()) / F_W.z(), zf);
      }
    }

    // Release at the step boundary the loop placed on t_release.
    if (release_now) {
      held = false;
      R.released = true;
      R.t_release = t;
      R.release_p_W = mech.p_WBall;
      R.release_v_W = mech.v_WBall;
      R.release_p_error = R.release_p_W - R.planned_release_p_W;
      R.release_v_error = R.release_v_W - R.planned_release_v_W;
      R.ballistic_landing_achieved_W = ballistic_landing(R.release_p_W, R.release_v_W, options.gravity, z_land);
      world.release_ball(mech.p_WBall, mech.v_WBall);
      R.ball_t.push_back(t);
      R.ball_p_W.push_back(mech.p_WBall);
      if (mech.p_WBall.z() <= z_land) {
        R.status = SimulationStatus::kLanded;
        R.landed = true;
        R.t_landing = t;
        R.landing_p_W = mech.p_WBall;
        done = true;
      }
    }
    const Vec3 ball_now = held ? mech.p_WBall : world.ball_position();

    // Command at t.
    const int k = std::min(static_cast<int>(std::floor(t / T_r + 1e-9)), K - 1);
    const double frac = k >= K - 1 ? 0.0 : std::clamp(t / T_r - k, 0.0, 1.0);
    const VecX& Qk = cmd.Q[uz(k)];
    const VecX& Qn = cmd.Q[uz(std::min(k + 1, K - 1))];
    const int kr = std::clamp(static_cast<int>(std::lround(t / T_r)), 0, K - 1);
    const VecX& Qr = cmd.Q[uz(kr)];
    const VecX& Qr_prev = cmd.Q[uz(std::max(kr - 1, 0))];
    const VecX& Qr_next = cmd.Q[uz(std::min(kr + 1, K - 1))];
    qd_cmd = (Qn - Qk) / T_r;
    qdd_cmd = (Qr_next - 2.0 * Qr + Qr_prev) / (T_r * T_r);
    if (options.interpolation == Interpolation::kLinear) {
      q_c = Qk + frac * (Qn - Qk);
      qd_ref = qd_cmd;
    } else {
      q_c = Qk;
      qd_ref.setZero();
    }
    if (!q_c.allFinite() || !qd_cmd.allFinite() || !qdd_cmd.allFinite()) {
      stop_non_finite("non-finite command (" + joint_list(model, q_c.allFinite() ? VecX(qd_cmd + qdd_cmd) : q_c) + ")");
      break;
    }

    // Servo: a P position loop feeding a velocity loop (tau = kp e + kd (qd_ref - qd)
    // when unsaturated); the velocity reference is clamped to the actuator's speed, then
    // the torque to its limit.
    VecX tau_ff = VecX::Zero(nqi);
    if (options.feedforward != Feedforward::kNone) {
      dyn.payload = held ? PointMass{cmd.grasp_link, Vec3::Zero(), options.ball_mass} : PointMass{};
      tau_ff = options.feedforward == Feedforward::kGravity
                   ? gravity_torques(model, q_c, dyn, id_kin)
                   : inverse_dynamics(model, q_c, options.interpolation == Interpolation::kLinear ? qd_cmd : VecX::Zero(nqi),
                                      options.interpolation == Interpolation::kLinear ? qdd_cmd : VecX::Zero(nqi), dyn, id_kin);
    }
    for (Eigen::Index i = 0; i < nqi; ++i) {
      const double kp = gains.kp[i], kd = gains.kd[i];
      const double e = q_c[i] - q[i];
      double tau_pd = kp * e + kd * (qd_ref[i] - qd[i]);
      bool v_sat = false;
      double v_demand = 0.0;
      if (std::isfinite(v_max[i])) {
        if (kd > 0) {
          v_demand = qd_ref[i] + kp / kd * e;
          if (std::abs(v_demand) > v_max[i]) {
            v_sat = true;
            tau_pd = kd * (std::copysign(v_max[i], v_demand) - qd[i]);
          }
        } else if (std::abs(qd[i]) > v_max[i] && tau_pd * qd[i] > 0) {
          v_sat = true;
          v_demand = qd[i];
          tau_pd = 0.0;
        }
      }
      demand[i] = tau_pd + tau_ff[i];
      tau[i] = std::clamp(demand[i], -tau_max[i], tau_max[i]);
      torque_ev.update(static_cast<int>(i), std::abs(demand[i]) > tau_max[i], t, demand[i], tau_max[i], T_r);
      vel_ev.update(static_cast<int>(i), v_sat, t, v_demand, v_max[i], T_r);
    }
    if (!tau.allFinite()) {
      stop_non_finite("non-finite torque (" + joint_list(model, tau) + ")");
      break;
    }

    // Record.
    if (options.record_every > 0 && (k_grid % options.record_every == 0 || done)) {
      R.t.push_back(t);
      for (JointSeries& s : R.joints) {
        const auto i = static_cast<Eigen::Index>(s.q_index);
        s.q_cmd.push_back(q_c[i]);
        s.qd_cmd.push_back(qd_cmd[i]);
        s.qdd_cmd.push_back(qdd_cmd[i]);
        s.q.push_back(q[i]);
        s.qd.push_back(qd[i]);
        s.qdd.push_back(have_prev ? (qd[i] - qd_prev[i]) / h_prev : 0.0);
        s.tau.push_back(tau[i]);
        s.tau_demand.push_back(demand[i]);
      }
      const double hb = held ? 1.0 : 0.0;
      R.com_W.push_back((mech.m_robot * mech.p_WCom_robot + hb * options.ball_mass * mech.p_WBall) /
                        (mech.m_robot + hb * options.ball_mass));
      R.base_force_W.push_back(F_W);
      R.base_moment_W.push_back(M_W);
      R.cop_W.push_back(cop);
      R.ball_W.push_back(ball_now);
      R.energy.push_back(mech.E_robot + hb * mech.E_ball);
      R.actuator_work.push_back(work);
      if (!held && !done && t > R.t_release) {
        R.ball_t.push_back(t);
        R.ball_p_W.push_back(ball_now);
      }
    }
    if (F_W.allFinite()) {
      R.peak_horizontal_force = std::max(R.peak_horizontal_force, F_W.head<2>().norm());
      R.peak_moment = std::max(R.peak_moment, M_W.norm());
    }
    if (cop.allFinite()) {
      if (!cop_static.allFinite()) cop_static = Vec3(mech.p_WCom_robot.x(), mech.p_WCom_robot.y(), options.floor_z);
      R.peak_cop_offset = std::max(R.peak_cop_offset, (cop - cop_static).head<2>().norm());
      if (R.support_known && ((cop.head<2>().array() < R.support_min_W.head<2>().array()).any() ||
                              (cop.head<2>().array() > R.support_max_W.head<2>().array()).any()))
        R.cop_left_support = true;
    }
    if (done) break;
    if (t >= t_cap - 1e-12) {
      R.status = SimulationStatus::kTimeCap;
      break;
    }

    // Step to the next grid point, or to the release when it falls inside this step.
    const double t_grid = static_cast<double>(k_grid + 1) * dt;
    double t_next = t_grid;
    if (held && will_release && t_release > t + kMinSplit && t_release < t_next - kMinSplit) t_next = t_release;
    const double h = t_next - t;
    if (!held) {
      ball_p_step = world.ball_position();
      ball_v_step = world.ball_velocity();
    }
    P_prev_r = mech.P_robot;
    L_prev_r = mech.L_robot;
    G_prev_r = mech.G_robot;
    P_prev_b = mech.P_ball;
    L_prev_b = mech.L_ball;
    G_prev_b = mech.G_ball;
    q_prev = q;
    qd_prev = qd;
    world.set_torques(tau);
    world.step(h);
    ++R.steps;
    h_prev = h;
    have_prev = true;
    if (t_next == t_grid) ++k_grid;
    const double t0 = t;
    t = t_next;

    if (!held) {
      const Vec3 p = world.ball_position();
      if (!p.allFinite()) {
        stop_non_finite("non-finite ball state");
        break;
      }
      if (p.z() <= z_land || world.ball_touches_ground()) {
        // First contact inside the step, on the step's constant-acceleration arc.
        const Vec3 a = (world.ball_velocity() - ball_v_step) / h;
        const double tau_c = crossing_time(ball_p_step.z(), ball_v_step.z(), a.z(), z_land, h);
        R.status = SimulationStatus::kLanded;
        R.landed = true;
        R.t_landing = t0 + tau_c;
        R.landing_p_W = ball_p_step + ball_v_step * tau_c + 0.5 * a * tau_c * tau_c;
        R.landing_p_W.z() = std::max(R.landing_p_W.z(), z_land);
        R.ball_t.push_back(R.t_landing);
        R.ball_p_W.push_back(R.landing_p_W);
        done = true;
      }
    }
  }
  torque_ev.close();
  vel_ev.close();
  R.t_end = t;
  if (R.landed && R.target_W.allFinite()) R.landing_error = (R.landing_p_W - R.target_W).head<2>().norm();
  R.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  R.real_time_factor = R.wall_seconds > 0 ? R.t_end / R.wall_seconds : 0.0;
  return R;
}

SimulationResult simulate_ball_flight(const Vec3& p_W0, const Vec3& v_W0, const SimulationOptions& options) {
  const auto wall_start = Clock::now();
  check_ball(options);
  if (!(options.dt > 0.0) || !std::isfinite(options.dt)) throw InputError("dt", "must be a positive number of seconds");
  if (!p_W0.allFinite() || !v_W0.allFinite()) throw InputError("ball state", "must be finite");
  SimulationResult R;
  R.dt = options.dt;
  const double z_land = options.floor_z + options.ball_radius;
  const double t_cap = options.time_cap > 0 ? options.time_cap : 10.0;
  sim::BulletWorld world(nullptr, -1, ball_parameters(options), options.gravity, options.floor_z);
  world.release_ball(p_W0, v_W0);
  R.released = true;
  R.release_p_W = p_W0;
  R.release_v_W = v_W0;
  R.ballistic_landing_achieved_W = ballistic_landing(p_W0, v_W0, options.gravity, z_land);
  R.ball_t.push_back(0.0);
  R.ball_p_W.push_back(p_W0);
  long k = 0;
  double t = 0.0;
  if (p_W0.z() <= z_land) {
    R.status = SimulationStatus::kLanded;
    R.landed = true;
    R.landing_p_W = p_W0;
  }
  while (!R.landed && t < t_cap - 1e-12) {
    const Vec3 p0 = world.ball_position(), v0 = world.ball_velocity();
    const double h = options.dt;
    world.step(h);
    ++k;
    ++R.steps;
    t = static_cast<double>(k) * h;
    const Vec3 p = world.ball_position();
    if (!p.allFinite()) {
      R.status = SimulationStatus::kNonFiniteState;
      R.message = "non-finite ball state at t = " + std::to_string(t) + " s";
      break;
    }
    if (p.z() <= z_land || world.ball_touches_ground()) {
      const Vec3 a = (world.ball_velocity() - v0) / h;
      const double tc = crossing_time(p0.z(), v0.z(), a.z(), z_land, h);
      R.status = SimulationStatus::kLanded;
      R.landed = true;
      R.t_landing = t - h + tc;
      R.landing_p_W = p0 + v0 * tc + 0.5 * a * tc * tc;
      R.landing_p_W.z() = std::max(R.landing_p_W.z(), z_land);
      R.ball_t.push_back(R.t_landing);
      R.ball_p_W.push_back(R.landing_p_W);
      break;
    }
    if (options.record_every > 0 && k % options.record_every == 0) {
      R.ball_t.push_back(t);
      R.ball_p_W.push_back(p);
    }
  }
  if (!R.landed && R.status != SimulationStatus::kNonFiniteState) R.status = SimulationStatus::kTimeCap;
  R.t_end = R.landed ? R.t_landing : t;
  R.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  R.real_time_factor = R.wall_seconds > 0 ? R.t_end / R.wall_seconds : 0.0;
  return R;
}

MonteCarloResult simulate_monte_carlo(const Model& model, const ActuatorLimits& limits,
                                      const CommandTrajectory& trajectory, const SimulationOptions& options,
                                      const MonteCarloOptions& mc) {
  const auto wall_start = Clock::now();
  if (mc.runs < 1 || mc.runs > 1000000) throw InputError("runs", "must be in [1, 1000000]");
  if (!(mc.release_jitter_s >= 0) || !std::isfinite(mc.release_jitter_s))
    throw InputError("release_jitter_s", "must be >= 0");
  if (!(mc.tracking_noise_rad >= 0) || !std::isfinite(mc.tracking_noise_rad))
    throw InputError("tracking_noise_rad", "must be >= 0");
  check_ball(options);
  const Commands cmd = resolve(model, trajectory, options);
  // The nominal gains for every run: the noise must not move the gains.
  SimulationOptions base = options;
  const Gains gains = make_gains(model, cmd, options);
  base.kp = gains.kp;
  base.kd = gains.kd;
  base.record_every = 0;
  base.command_noise.clear();

  MonteCarloResult out;
  out.runs.resize(uz(mc.runs));
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int i = next++; i < mc.runs; i = next++) {
      SampleRng rng(mc.seed, static_cast<std::uint64_t>(i));
      SimulationOptions o = base;
      o.release_delay = options.release_delay + mc.release_jitter_s * rng.normal();
      if (mc.tracking_noise_rad > 0) {
        o.command_noise.assign(cmd.Q.size(), VecX::Zero(model.nq()));
        for (VecX& row : o.command_noise)
          for (const int c : cmd.columns) row[c] = mc.tracking_noise_rad * rng.normal();
      }
      const SimulationResult r = simulate_throw(model, limits, trajectory, o);
      MonteCarloRun& run = out.runs[uz(i)];
      run.status = r.status;
      run.release_delay = o.release_delay;
      run.landing_p_W = r.landing_p_W;
      run.landing_error = r.landing_error;
      run.torque_events = static_cast<int>(r.torque_events.size());
    }
  };
  int threads = mc.threads > 0 ? mc.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, mc.runs);
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();

  // Statistics in run order (independent of the thread count).
  std::vector<double> errors, spread;
  Vec3 sum = Vec3::Zero();
  for (const MonteCarloRun& r : out.runs) {
    if (r.torque_events > 0) ++out.runs_with_torque_events;
    if (r.status != SimulationStatus::kLanded) continue;
    ++out.landed;
    sum += r.landing_p_W;
  }
  if (out.landed > 0) {
    out.mean_landing_W = sum / out.landed;
    double sx = 0, sy = 0, se = 0, se2 = 0;
    for (const MonteCarloRun& r : out.runs) {
      if (r.status != SimulationStatus::kLanded) continue;
      const Vec3 d = r.landing_p_W - out.mean_landing_W;
      sx += d.x() * d.x();
      sy += d.y() * d.y();
      spread.push_back(d.head<2>().norm());
      if (trajectory.target_W.allFinite()) {
        se += r.landing_error;
        se2 += r.landing_error * r.landing_error;
        errors.push_back(r.landing_error);
        out.max_error = std::max(out.max_error, r.landing_error);
      }
    }
    const double n = out.landed;
    out.std_x = out.landed > 1 ? std::sqrt(sx / (n - 1)) : 0.0;
    out.std_y = out.landed > 1 ? std::sqrt(sy / (n - 1)) : 0.0;
    auto median = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      const std::size_t m = v.size() / 2;
      return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
    };
    out.cep50 = median(spread);
    if (!errors.empty()) {
      out.mean_error = se / n;
      out.rms_error = std::sqrt(se2 / n);
      out.median_error = median(errors);
    }
  }
  out.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return out;
}

}  // namespace throwmap
