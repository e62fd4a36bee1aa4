#include "throwmap/throw_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "throw_planner_detail.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/random.hpp"
#include "throwmap/trapezoidal_profile.hpp"

namespace throwmap {

const char* to_string(PlanMethod method) { return method == PlanMethod::kPaper ? "paper" : "executable"; }

PlanMethod plan_method_from_string(const std::string& s) {
  if (s == "paper") return PlanMethod::kPaper;
  if (s == "executable") return PlanMethod::kExecutable;
  throw InputError("method", "'" + s + "' is not one of paper, executable");
}

const char* to_string(EntryMode mode) { return mode == EntryMode::kStep ? "step" : "moving"; }

EntryMode entry_mode_from_string(const std::string& s) {
  if (s == "step") return EntryMode::kStep;
  if (s == "moving") return EntryMode::kMoving;
  throw InputError("entry", "'" + s + "' is not one of step, moving");
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kReleaseImpossible: return "release_impossible";
    case PlanStatus::kNoCandidate: return "no_candidate";
  }
  return "?";
}

const char* to_string(RejectReason reason) {
  switch (reason) {
    case RejectReason::kStyleRegion: return "style_region";
    case RejectReason::kNotWithinD: return "not_within_d";
    case RejectReason::kIkFailed: return "ik_failed";
    case RejectReason::kJointLimit: return "joint_limit";
    case RejectReason::kCollision: return "collision";
    case RejectReason::kSetupNotArrived: return "setup_not_arrived";
    case RejectReason::kSetupJointLimit: return "setup_joint_limit";
    case RejectReason::kSetupCollision: return "setup_collision";
    case RejectReason::kStopJointLimit: return "stop_joint_limit";
    case RejectReason::kStopCollision: return "stop_collision";
    case RejectReason::kCapability: return "capability";
    case RejectReason::kLineSpeed: return "line_speed";
    case RejectReason::kEntryTorque: return "entry_torque";
    case RejectReason::kStopTorque: return "stop_torque";
    case RejectReason::kSetupTorque: return "setup_torque";
    case RejectReason::kLineTorque: return "line_torque";
    case RejectReason::kCount: break;
  }
  return "?";
}

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::kSetup: return "setup";
    case Phase::kVelocity: return "velocity";
    case Phase::kStop: return "stop";
  }
  return "?";
}

ThrowRequest paper_preset_request() {
  ThrowRequest r;
  // The ball (57 mm) touches the floor at the target, so its centre lands one radius up.
  r.p_WT = Vec3(3.0, 0.0, -1.074453 + 0.0285);
  // The paper's "SRM mean, 0.8 m above the floor", in its Fig. 2 slice through the right
  // shoulder (y = -0.2145). A full 7-joint SRM of this model has its mean near shoulder
  // height and further out (about (0.005, -0.41, 0.006)), which would give yaw 7.9 deg.
  r.p_WR = Vec3(0.0, -0.2145, -1.074453 + 0.8);
  r.launch = LaunchMode::kPitch;
  r.pitch = 45.0 * M_PI / 180.0;
  r.t_e = 0.1;
  r.T_r = 0.01;
  r.style = ThrowStyle::kUnderhand;
  r.entry = EntryMode::kStep;
  r.retarget = false;
  r.method = PlanMethod::kPaper;
  return r;
}

ThrowRequest paper_executable_preset_request() {
  ThrowRequest r = paper_preset_request();
  r.method = PlanMethod::kExecutable;
  r.entry = EntryMode::kMoving;
  r.retarget = true;
  r.release_index = -1;  // searched within the window
  return r;
}

std::vector<std::string> preset_names() { return {"paper", "paper-executable"}; }

ThrowRequest preset_request(const std::string& name, const std::string& field) {
  if (name == "paper") return paper_preset_request();
  if (name == "paper-executable") return paper_executable_preset_request();
  throw InputError(field, "'" + name + "' is not one of paper, paper-executable");
}

ThrowPlanner::Impl::Impl(const CollisionWorld& w, const SparseReachableMap& m, const SrmIndex& i, ActuatorLimits l)
    : world(w), model(w.model()), map(m), index(i), limits(std::move(l)), binding(bind_srm(model, m.header)),
      kin(model), scratch(w) {
  if (limits.size() != model.nq()) throw InputError("actuator_limits", "one entry per movable joint required");
  if (map.size() == 0) throw InputError("srm", "the map has no samples");
  if (index.size() != map.size()) throw InputError("srm_index", "does not index this map");
  forward_kinematics(model, binding.q_template, kin);
  X_WB = kin.X_WL[static_cast<std::size_t>(binding.chain.base_link)];
  for (std::size_t s = 0; s < map.size(); ++s) mean_B += map.point(s).cast<double>();
  mean_B /= static_cast<double>(map.size());
  chain_q = binding.chain.q_indices;
  arm = arm_frame(model, binding.chain, binding.q_template);
  model_hash = model.hash();
  srm_key = map.header.request_key();
}

VecX ThrowPlanner::Impl::chain_part(const VecX& q) const {
  VecX c(static_cast<Eigen::Index>(chain_q.size()));
  for (std::size_t k = 0; k < chain_q.size(); ++k) c[static_cast<Eigen::Index>(k)] = q[chain_q[k]];
  return c;
}

VecX ThrowPlanner::Impl::with_chain(VecX q, const VecX& c) const {
  for (std::size_t k = 0; k < chain_q.size(); ++k) q[chain_q[k]] = c[static_cast<Eigen::Index>(k)];
  return q;
}

namespace detail {

void adopt_candidate(ThrowPlan& out, ThrowPlan&& cand) {
  out.status = PlanStatus::kOk;
  out.candidate = cand.candidate;
  out.srm_sample = cand.srm_sample;
  out.release = cand.release;
  out.ik_iterations = cand.ik_iterations;
  out.line_W = std::move(cand.line_W);
  out.line_q = std::move(cand.line_q);
  out.line_residual = std::move(cand.line_residual);
  out.p_WR_actual = cand.p_WR_actual;
  out.t = std::move(cand.t);
  out.q = std::move(cand.q);
  out.phase = std::move(cand.phase);
  out.line_start_step = cand.line_start_step;
  out.release_step = cand.release_step;
  out.feasibility = std::move(cand.feasibility);
  out.limit_ratio = cand.limit_ratio;
}

}  // namespace detail

ThrowPlanner::ThrowPlanner(const CollisionWorld& world, const SparseReachableMap& map, const SrmIndex& index,
                           ActuatorLimits limits)
    : impl_(std::make_unique<Impl>(world, map, index, std::move(limits))) {}
ThrowPlanner::~ThrowPlanner() = default;
const Chain& ThrowPlanner::chain() const { return impl_->binding.chain; }
Vec3 ThrowPlanner::srm_mean_W() const { return impl_->X_WB * impl_->mean_B; }
const ActuatorLimits& ThrowPlanner::limits() const { return impl_->limits; }
ThrowPlan ThrowPlanner::plan(const ThrowRequest& request) { return impl_->plan(request); }

void ThrowPlanner::Impl::prepare(ThrowRequest& r, ThrowPlan& out, int& N) {
  if (!r.p_WT.allFinite()) throw InputError("target", "must be three finite numbers");
  if (r.p_WT.cwiseAbs().maxCoeff() > 1e6) throw InputError("target", "must be within 1000 km of the robot");
  if (r.p_WR && !r.p_WR->allFinite()) throw InputError("release_point", "must be three finite numbers");
  if (r.p_WR && r.p_WR->cwiseAbs().maxCoeff() > 1e6) throw InputError("release_point", "must be within 1000 km");
  if (!(std::isfinite(r.T_r) && r.T_r > 0)) throw InputError("T_r", "must be finite and > 0");
  if (!(std::isfinite(r.t_e) && r.t_e > 0)) throw InputError("t_e", "must be finite and > 0");
  const double steps = r.t_e / r.T_r;
  N = static_cast<int>(std::lround(steps));
  if (std::abs(steps - N) > 1e-6 || N < 1) throw InputError("t_e", "must be a whole multiple (>= 1) of T_r");
  if (!(std::isfinite(r.d) && r.d > 0)) throw InputError("d", "must be finite and > 0");
  if (r.max_candidates < 1) throw InputError("max_candidates", "must be >= 1");
  if (r.solutions < 1) throw InputError("solutions", "must be >= 1");
  if (r.release_index < -1 || r.release_index > N) throw InputError("release_index", "must be -1 or 0..t_e/T_r");
  if (!(std::isfinite(r.budget_ms) && r.budget_ms >= 0)) throw InputError("budget_ms", "must be finite and >= 0");
  if (r.pitch_band) {
    const auto& b = *r.pitch_band;
    if (!(std::isfinite(b[0]) && std::isfinite(b[1]) && b[0] >= 0 && b[1] < M_PI / 2 && b[0] <= b[1]))
      throw InputError("pitch_band_deg", "must be [lo, hi] with 0 <= lo <= hi < 90");
  }
  if (r.release_window) {
    const auto& w = *r.release_window;
    if (!(w[0] >= 0 && w[1] <= N && w[0] <= w[1]))
      throw InputError("release_window", "must be [lo, hi] with 0 <= lo <= hi <= t_e/T_r (" + std::to_string(N) + ")");
  }
  if (!(std::isfinite(r.ball_mass) && r.ball_mass >= 0)) throw InputError("ball_mass", "must be finite and >= 0");
  if (!(std::isfinite(r.velocity_scale) && r.velocity_scale > 0)) throw InputError("velocity_scale", "must be finite and > 0");
  if (!(std::isfinite(r.acceleration_scale) && r.acceleration_scale > 0))
    throw InputError("acceleration_scale", "must be finite and > 0");
  if (r.pitch && !std::isfinite(*r.pitch)) throw InputError("pitch", "must be finite");
  if (!r.pitch) r.pitch = r.pitch_band ? 0.5 * ((*r.pitch_band)[0] + (*r.pitch_band)[1]) : style_pitch(r.style);
  if (r.pitch_band && (*r.pitch < (*r.pitch_band)[0] - 1e-12 || *r.pitch > (*r.pitch_band)[1] + 1e-12))
    throw InputError("pitch_deg", "must lie within pitch_band_deg");
  if (!r.p_WR) r.p_WR = X_WB * mean_B;
  if (r.q_initial.size() == 0) r.q_initial = model.home_configuration();
  if (r.q_initial.size() != model.nq() || !r.q_initial.allFinite())
    throw InputError("q_initial", "must be finite with one value per movable joint");
  if (!model.within_limits(r.q_initial)) throw InputError("q_initial", "outside the joint limits");
  for (int i = 0; i < model.nq(); ++i) {
    if (std::find(chain_q.begin(), chain_q.end(), i) != chain_q.end()) continue;
    if (std::abs(r.q_initial[i] - binding.q_template[i]) > 1e-9)
      throw InputError("q_initial", "joint '" + model.q_joint(i).name + "' is not on the chain and must hold the map's value " +
                                        std::to_string(binding.q_template[i]));
  }
  for (int qi : chain_q) {
    if (!(limits.max_velocity[qi] > 0))
      throw InputError("actuator_limits", "joint '" + model.q_joint(qi).name + "' needs a speed limit (no-load speed)");
    if (r.method == PlanMethod::kPaper && !(limits.caps.max_acceleration[qi] > 0))
      throw InputError("actuator_limits", "the paper method's TMP needs an acceleration cap for joint '" +
                                              model.q_joint(qi).name + "' (the caps profile)");
    if (r.method == PlanMethod::kExecutable && !(limits.max_torque[qi] > 0))
      throw InputError("actuator_limits", "the executable method needs a peak torque for joint '" + model.q_joint(qi).name + "'");
  }
  if (!world.is_free(r.q_initial, scratch)) throw InputError("q_initial", "in self-collision");
  out.model_hash = model_hash;
  out.srm_key = srm_key;
  out.srm_samples = map.size();
  for (int qi : chain_q) out.joint_names.push_back(model.q_joint(qi).name);
  out.chain_q = chain_q;
  out.grasp_link = model.links[static_cast<std::size_t>(binding.chain.tip_link)].name;
  out.p_TP = binding.chain.p_TP;
}

ThrowPlan ThrowPlanner::Impl::plan(const ThrowRequest& in) {
  const auto t0 = std::chrono::steady_clock::now();
  ThrowPlan out;
  out.request = in;
  int N = 0;
  prepare(out.request, out, N);
  if (out.request.method == PlanMethod::kPaper)
    plan_paper(out, N);
  else
    plan_executable(out, N, t0);
  if (out.status == PlanStatus::kOk) finish(out);
  out.plan_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

ReleaseRequest ThrowPlanner::Impl::nominal_release(const ThrowRequest& r) {
  ReleaseRequest rr;
  rr.p_WT = r.p_WT;
  rr.p_WR = *r.p_WR;
  rr.mode = r.launch;
  rr.pitch = *r.pitch;
  rr.gravity = r.gravity;
  return rr;
}

void ThrowPlanner::Impl::finish(ThrowPlan& out) const {
  const ThrowRequest& r = out.request;
  // Where the ball lands at the target's height, from the actual release.
  const ReleaseVelocity& V = out.release;
  const double range = ballistic_range(V.speed, V.pitch, r.p_WT.z() - out.p_WR_actual.z(), r.gravity);
  out.p_W_landing = out.p_WR_actual + range * Vec3(std::cos(V.yaw), std::sin(V.yaw), 0.0);
  out.p_W_landing.z() = r.p_WT.z();
  out.landing_miss = (out.p_W_landing - r.p_WT).norm();
  out.limit_ratio = limit_ratio(out.feasibility);
  out.feasible = within_limits(out.feasibility);
  out.setup_seconds = out.release_step >= 0 && out.line_start_step >= 0
                          ? (out.line_start_step + static_cast<int>(out.line_W.size()) - 1) * r.T_r
                          : 0.0;
}

// The published method (sections II-C to II-E): the first valid line from random SRM
// samples, IK by the Jacobian transpose, the TMP under the software caps profile.
void ThrowPlanner::Impl::plan_paper(ThrowPlan& out, int N) {
  ThrowRequest& r = out.request;
  const int rel = r.release_index < 0 ? N : r.release_index;
  r.release_index = rel;
  const ReleaseRequest rr = nominal_release(r);
  out.release = solve_release_velocity(rr);
  if (!out.release.ok()) {
    out.status = PlanStatus::kReleaseImpossible;
    return;
  }

  const auto nc = static_cast<Eigen::Index>(chain_q.size());
  VecX v_max(nc), a_max(nc);
  for (Eigen::Index k = 0; k < nc; ++k) {
    const int qi = chain_q[static_cast<std::size_t>(k)];
    const double v_cap = limits.caps.max_velocity[qi] > 0 ? limits.caps.max_velocity[qi] : limits.max_velocity[qi];
    v_max[k] = v_cap * r.velocity_scale;
    a_max[k] = limits.caps.max_acceleration[qi] * r.acceleration_scale;
  }
  TmpOptions tmp;
  tmp.period = r.T_r;
  tmp.synchronize = true;
  tmp.max_steps = 20000;

  std::vector<Vec3> line_W(static_cast<std::size_t>(N) + 1), line_B(line_W.size());
  std::vector<VecX> line_q(line_W.size());
  std::vector<double> residual(line_W.size(), 0.0);
  const Iso3 X_BW = X_WB.inverse(Eigen::Isometry);
  auto reject = [&](RejectReason why) { ++out.rejected[static_cast<std::size_t>(why)]; };
  auto in_style = [&](const Vec3& p_W, const Vec3& v_W) { return matches_style(r.style, arm, p_W, v_W); };

  // The style is a property of the release point and V_e: draw only from the SRM samples
  // whose nominal line satisfies it (re-checked below when retargeting moves the line).
  std::vector<std::uint32_t> pool;
  {
    const Vec3 shift_W = rel * r.T_r * out.release.V_W;
    for (std::size_t k = 0; k < map.size(); ++k) {
      const Vec3 p_W = X_WB * map.point(k).cast<double>();
      if (in_style(p_W + shift_W, out.release.V_W)) pool.push_back(static_cast<std::uint32_t>(k));
    }
  }
  out.style_pool = pool.size();
  for (int i = 0; i < r.max_candidates && !pool.empty(); ++i) {
    out.candidates_tried = i + 1;
    SampleRng rng(r.seed, static_cast<std::uint64_t>(i));
    const std::uint32_t s = pool[std::min<std::size_t>(
        pool.size() - 1, static_cast<std::size_t>(rng.uniform01() * static_cast<double>(pool.size())))];
    const Vec3 p0_W = X_WB * map.point(s).cast<double>();  // eq (9): L_d(0) in the SRM
    ReleaseVelocity V = out.release;
    if (r.retarget) {
      for (int pass = 0; pass < 3; ++pass) {
        ReleaseRequest again = rr;
        again.p_WR = p0_W + rel * r.T_r * V.V_W;
        const ReleaseVelocity next = solve_release_velocity(again);
        if (!next.ok()) break;
        V = next;
      }
    }
    for (int n = 0; n <= N; ++n) {
      line_W[static_cast<std::size_t>(n)] = p0_W + n * r.T_r * V.V_W;  // eq (7)
      line_B[static_cast<std::size_t>(n)] = X_BW * line_W[static_cast<std::size_t>(n)];
    }
    if (!in_style(line_W[static_cast<std::size_t>(rel)], V.V_W)) {
      reject(RejectReason::kStyleRegion);
      continue;
    }
    if (index.first_outside(line_B, r.d)) {  // eq (9): every point within d of the SRM
      reject(RejectReason::kNotWithinD);
      continue;
    }
    // Eqs (14)-(17): from the SRM joints of L_d(0), each point from the previous pose.
    line_q[0] = srm_configuration(binding, map.joints(s));
    bool good = pose_ok(line_q[0]);
    if (!good) reject(RejectReason::kCollision);
    int ik_iterations = 0;
    for (int n = 1; n <= N && good; ++n) {
      const IkResult ik = solve_ik(model, binding.chain, line_W[static_cast<std::size_t>(n)],
                                   line_q[static_cast<std::size_t>(n) - 1], r.ik, kin);
      ik_iterations += ik.iterations;
      residual[static_cast<std::size_t>(n)] = ik.residual;
      if (!ik.converged()) {
        reject(ik.hit_limit ? RejectReason::kJointLimit : RejectReason::kIkFailed);
        good = false;
      } else if (!model.within_limits(ik.q, 1e-9)) {
        reject(RejectReason::kJointLimit);
        good = false;
      } else if (!world.is_free(ik.q, scratch)) {
        reject(RejectReason::kCollision);
        good = false;
      }
      line_q[static_cast<std::size_t>(n)] = ik.q;
    }
    if (!good) continue;
    forward_kinematics(model, line_q[0], kin);
    residual[0] = (chain_point(binding.chain, kin) - line_W[0]).norm();

    // Setup phase (II-E): TMP from the initial pose to L_d(0).
    const VecX c0 = chain_part(r.q_initial), c_line0 = chain_part(line_q[0]);
    TmpTrajectory setup;
    if (r.entry == EntryMode::kStep) {
      setup = plan_tmp(c0, VecX::Zero(nc), c_line0, v_max, a_max, tmp);
    } else {
      // A line faster than a joint's velocity limit lets that joint's setup reach the
      // line's speed (the report flags it): the line itself needs it anyway.
      const VecX v_entry = (chain_part(line_q[1]) - c_line0) / r.T_r;
      const VecX v_cap = v_max.cwiseMax(1.01 * v_entry.cwiseAbs());
      setup = plan_tmp_to_velocity(c0, VecX::Zero(nc), c_line0, v_entry, v_cap, a_max, tmp);
    }
    if (setup.status != TmpStatus::kArrived) {
      reject(RejectReason::kSetupNotArrived);
      continue;
    }
    std::vector<VecX> setup_q;
    setup_q.reserve(setup.q.size());
    for (std::size_t k = 0; k + 1 < setup.q.size() && good; ++k) {  // the last row is L_d(0) itself
      setup_q.push_back(with_chain(line_q[0], setup.q[k]));
      if (k == 0) continue;
      if (!model.within_limits(setup_q.back(), 1e-9)) {
        reject(RejectReason::kSetupJointLimit);
        good = false;
      } else if (!world.is_free(setup_q.back(), scratch)) {
        reject(RejectReason::kSetupCollision);
        good = false;
      }
    }
    if (!good) continue;
    // Stop phase: every joint brakes from the line's last command velocity at its
    // acceleration limit, or harder where that would run past its joint limit (braking
    // at a covers at most v^2 / (2 a) + |v| T_r / 2 in discrete time); the feasibility
    // report then flags the acceleration. Trapezoidal integration as in the TMP.
    std::vector<VecX> stop_q;
    {
      VecX c = chain_part(line_q[static_cast<std::size_t>(N)]);
      VecX v = (c - chain_part(line_q[static_cast<std::size_t>(N) - 1])) / r.T_r;
      VecX a_stop = a_max;
      for (Eigen::Index j = 0; j < nc && good; ++j) {
        const Joint& joint = model.q_joint(chain_q[static_cast<std::size_t>(j)]);
        const double room = (v[j] > 0 ? joint.upper - c[j] : c[j] - joint.lower) - std::abs(v[j]) * r.T_r / 2;
        if (v[j] == 0) continue;
        if (!(room > 0)) {
          reject(RejectReason::kStopJointLimit);
          good = false;
        } else {
          a_stop[j] = std::max(a_max[j], v[j] * v[j] / (2 * room));
        }
      }
      for (int k = 0; k < tmp.max_steps && v.cwiseAbs().maxCoeff() > 0 && good; ++k) {
        VecX v_next(nc);
        for (Eigen::Index j = 0; j < nc; ++j)
          v_next[j] = v[j] - std::copysign(std::min(a_stop[j] * r.T_r, std::abs(v[j])), v[j]);
        c += (v + v_next) * r.T_r / 2;
        v = v_next;
        stop_q.push_back(with_chain(line_q[0], c));
        if (!model.within_limits(stop_q.back(), 1e-9)) {
          reject(RejectReason::kStopJointLimit);
          good = false;
        } else if (!world.is_free(stop_q.back(), scratch)) {
          reject(RejectReason::kStopCollision);
          good = false;
        }
      }
    }
    if (!good) continue;
    if (!stop_q.empty()) stop_q.push_back(stop_q.back());  // one hold command: at rest

    // A valid line: assemble its commands and report, keep the best of r.solutions.
    ThrowPlan cand;
    cand.candidate = i;
    cand.srm_sample = s;
    cand.release = V;
    cand.ik_iterations = ik_iterations;
    cand.line_W = line_W;
    cand.line_q = line_q;
    cand.line_residual = residual;
    cand.p_WR_actual = line_W[static_cast<std::size_t>(rel)];
    auto push = [&](const VecX& q, Phase ph) {
      cand.t.push_back(static_cast<double>(cand.q.size()) * r.T_r);
      cand.q.push_back(q);
      cand.phase.push_back(ph);
    };
    for (const VecX& q : setup_q) push(q, Phase::kSetup);
    cand.line_start_step = static_cast<int>(cand.q.size());
    for (const VecX& q : line_q) push(q, Phase::kVelocity);
    cand.release_step = cand.line_start_step + rel;
    for (const VecX& q : stop_q) push(q, Phase::kStop);
    cand.feasibility = trajectory_feasibility(model, binding.chain, cand.q, r.T_r, cand.release_step, r.ball_mass,
                                              r.gravity, limits);
    cand.limit_ratio = limit_ratio(cand.feasibility);
    ++out.solutions_found;
    if (out.status != PlanStatus::kOk || cand.limit_ratio < out.limit_ratio) {
      detail::adopt_candidate(out, std::move(cand));
    }
    if (out.solutions_found >= r.solutions) break;
  }
}

}  // namespace throwmap
