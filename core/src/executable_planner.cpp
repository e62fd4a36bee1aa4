// The executable method (beyond the paper): a search within a time budget for the throw
// whose commanded trajectory has the lowest peak/limit ratio on the physical actuator
// model. A candidate is an SRM sample, a release index r in the window and a pitch in the
// band; the line runs through the sample at its point m (drawn in 0..N):
// L_d(n) = p_s + (n - m) T_r V_e. It is pruned by the sample's velocity capability along V_e (an LP), its
// line solved with the arm's redundancy keeping joint speeds low (line_tracking.hpp) and,
// where that greedy solve still asks too much, optimised as a whole, sliding within
// 15 cm, with V_e following its release point (line_optimizer.hpp); every pose checked
// for self-collision, then entered by a torque-limited ramp, stopped
// by another, and reached from the initial pose by a TMP whose accelerations come from
// the torque limits.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "throw_planner_detail.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/joint_ramp.hpp"
#include "throwmap/line_optimizer.hpp"
#include "throwmap/line_reach_bound.hpp"
#include "throwmap/line_tracking.hpp"
#include "throwmap/random.hpp"
#include "throwmap/trapezoidal_profile.hpp"
#include "throwmap/velocity_capability.hpp"

namespace throwmap {

namespace {

using Clock = std::chrono::steady_clock;
// The line keeps 15 % of every no-load speed for the servo (throw_planner.hpp).
constexpr double kLineSpeedShare = kExecutableLineSpeedShare;
// The line's own pose moves the hand at |V_e| within kLineSpeedShare of the no-load
// speeds only if its capability is at least |V_e| / kLineSpeedShare: exact as a necessary
// condition at the sample (which lies on the line), so nothing executable is pruned.
constexpr double kCapabilityMargin = 1.0 / kLineSpeedShare;
constexpr int kMaxRampSteps = 40;
// How far inside the joint limits an entry guess is clamped [rad]: the line optimiser's
// default margin (LineOptimizerOptions::limit_margin).
constexpr double kLimitInset = 0.01;
// The line optimiser near the body (BENCHMARKS.md "Throws that land", 2 m ahead): pairs
// nearer than 10 cm get a clearance row, kept 2 cm apart, joint steps of at most 0.1 rad
// per iteration. A joint step of 0.1 rad moves the hand up to ~5 cm and the first-order
// distance is off by a few mm per such step, so a 5 mm clearance or 0.2 rad steps
// let most steps touch the body (refused: the optimiser stalls at ratios of 1-3).
constexpr double kProximityDistance = 0.10;
constexpr double kLineClearance = 0.02;
constexpr double kLineTrustRadius = 0.1;
// The line optimiser's jerk weight (line_optimizer.hpp): among lines near the least
// ratio, the smoothest. Measured on the 1.75 m throw (BENCHMARKS.md "Throws that land"):
// without it the line's accelerations zig-zag (an LP's vertices) and the simulated servo
// saturates 4 times (1.7x the limit); 0.05 and 0.2 both give none and land within 7 mm.
constexpr double kLineJerkWeight = 0.1;
// Headroom the phases around the line leave to the position servo, which must correct
// its own tracking error on top of the planned motion (a PD without feedforward lags
// any acceleration, and the arm's coupling torques act on every joint): entry and stop
// ramps are sized for 85 % of the peak torques (the line itself may use all of them),
// the setup move for a third of the torque headroom over gravity and 70 % of the
// no-load speeds. The setup is not time-critical. Ramps at half the peak torques (until
// 2026-12-22) are too long to fit between the line and the joint limits; at 85 %, 100
// random targets gave 17 executable throws against 9, all simulated within 1.6 cm of
// their targets with no torque event (BENCHMARKS.md, "ramps at 85 %").
constexpr double kRampTorqueShare = 0.85;
constexpr double kSetupTorqueShare = 0.33;
constexpr double kSetupSpeedShare = 0.7;
std::size_t uz(int i) { return static_cast<std::size_t>(i); }

// The release window of the request (see ThrowRequest::release_window).
std::array<int, 2> release_window(const ThrowRequest& r, int N) {
  if (r.release_index >= 0) return {r.release_index, r.release_index};
  if (r.release_window) return *r.release_window;
  if (N == 1) return {1, 1};
  return {(N + 1) / 2, N - 1};
}

// The line optimiser (line_optimizer.hpp) on a tracked line; V_e follows the line's
// release point L_d(rel) as the line slides (fixed-point passes, as for the sample's own
// line). On success line, line_W and V describe the optimised line; false when it still
// asks more than the limits' shares.
// entry, stop: first guesses of the entry and stop poses (none: the line alone),
// replaced by the optimised ones.
bool refine_line(const Model& model, const Chain& chain, const ReleaseRequest& release, int rel, double T_r,
                 LineDynamics dynamics, const LinePoseTest& collision_free, const LineProximity& proximity,
                 LineTrackingResult& line,
                 std::vector<Vec3>& line_W, ReleaseVelocity& V, std::vector<VecX>& entry, std::vector<VecX>& stop,
                 double& ratio, std::optional<Clock::time_point> deadline, KinematicsData& kin) {
  const Vec3 p_0 = line_W.front();
  const Vec3 V_0 = V.V_W;
  auto release_at = [&](const Vec3& delta) {
    ReleaseRequest here = release;
    ReleaseVelocity v;
    v.V_W = V_0;
    for (int pass = 0; pass < 3; ++pass) {
      here.p_WR = p_0 + delta + rel * T_r * v.V_W;
      v = solve_release_velocity(here);
      if (!v.ok()) break;
    }
    return v;
  };
  const LineVelocity velocity = [&](const Vec3& delta) -> std::optional<Vec3> {
    const ReleaseVelocity v = release_at(delta);
    if (!v.ok()) return std::nullopt;
    return v.V_W;
  };
  LineOptimizerOptions o;
  o.speed_share = kLineSpeedShare;
  o.jerk_weight = kLineJerkWeight;
  o.entry_points = static_cast<int>(entry.size());
  o.stop_points = static_cast<int>(stop.size());
  o.stop_torque_share = kRampTorqueShare;
  o.deadline = deadline;
  o.entry_torque_share = kRampTorqueShare;
  o.clearance = kLineClearance;
  o.trust_radius = kLineTrustRadius;
  std::vector<VecX> q_init = entry;
  q_init.insert(q_init.end(), line.q.begin(), line.q.end());
  q_init.insert(q_init.end(), stop.begin(), stop.end());
  dynamics.release_point = o.entry_points + rel;
  const LineOptimizerResult opt = optimize_line(model, chain, q_init, p_0, velocity, T_r, dynamics, o, kin, collision_free, proximity);
  if (!opt.ok()) return false;
  ratio = opt.ratio;
  if (opt.ratio > 1.0) return false;
  V = release_at(opt.delta);
  if (!V.ok()) return false;
  for (std::size_t n = 0; n < line_W.size(); ++n) line_W[n] = p_0 + opt.delta + static_cast<double>(n) * T_r * V.V_W;
  entry.assign(opt.q.begin(), opt.q.begin() + o.entry_points);
  line.q.assign(opt.q.begin() + o.entry_points, opt.q.end() - o.stop_points);
  stop.assign(opt.q.end() - o.stop_points, opt.q.end());
  line.max_velocity_ratio = opt.velocity_ratio;
  return true;
}

// "N optimised lines came within their shares, then were refused: entry ... (k), ...",
// the reasons most frequent first.
std::string refused_statement(int lines, const std::array<int, static_cast<std::size_t>(RejectReason::kCount)>& refused) {
  std::vector<std::pair<int, std::size_t>> counts;
  for (std::size_t k = 0; k < refused.size(); ++k)
    if (refused[k] > 0) counts.emplace_back(-refused[k], k);
  std::sort(counts.begin(), counts.end());
  std::string s = std::to_string(lines) + (lines == 1 ? " optimised line came" : " optimised lines came") +
                  " within the limits' shares, then " + (lines == 1 ? "was" : "were") + " refused:";
  for (std::size_t n = 0; n < counts.size(); ++n)
    s += std::string(n ? ", " : " ") + to_string(static_cast<RejectReason>(counts[n].second)) + " (" +
         std::to_string(-counts[n].first) + ")";
  return s;
}

struct Candidate {
  ThrowPlan plan;  // status kOk, commands and report filled
  double score = 0.0;
};

}  // namespace

void ThrowPlanner::Impl::plan_executable(ThrowPlan& out, int N, Clock::time_point t0) {
  ThrowRequest& r = out.request;
  const auto window = release_window(r, N);
  const auto nc = static_cast<Eigen::Index>(chain_q.size());
  const Chain& chain = binding.chain;
  VecX v_max(nc), tau_max(nc), armature_c(nc);
  const VecX armature = limits.armature();
  for (Eigen::Index k = 0; k < nc; ++k) {
    const int qi = chain_q[uz(static_cast<int>(k))];
    v_max[k] = limits.max_velocity[qi];
    tau_max[k] = limits.max_torque[qi];
    armature_c[k] = armature[qi];
  }
  const PointMass ball{chain.tip_link, chain.p_TP, r.ball_mass};
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(r.budget_ms));
  const bool clocked = r.budget_ms > 0;

  // The nominal release (for the style pool and the report when nothing is found).
  const ReleaseRequest rr = nominal_release(r);
  out.release = solve_release_velocity(rr);
  if (!out.release.ok()) {
    out.status = PlanStatus::kReleaseImpossible;
    out.why = "no launch at this pitch reaches the target from the release point";
    return;
  }
  // The arm's frame at a pose: fixed, unless chain joints above the shoulder (a torso
  // yaw) turn it.
  auto arm_at = [&](const VecX& q) {
    if (!arm.moves_with_chain) return arm;
    update_kinematics(model, q, kin);
    return posed(arm, kin.X_WL);
  };
  std::vector<std::uint32_t> pool;
  for (std::size_t k = 0; k < map.size(); ++k) {
    const ArmFrame a = arm.moves_with_chain ? arm_at(srm_configuration(binding, map.joints(k))) : arm;
    if (matches_style(r.style, a, X_WB * map.point(k).cast<double>(), out.release.V_W))
      pool.push_back(static_cast<std::uint32_t>(k));
  }
  out.style_pool = pool.size();

  VelocityCapability capability(static_cast<int>(nc));
  LineTrackingOptions line_options;
  LineDynamics dynamics;
  dynamics.v_max = v_max;
  dynamics.tau_max = tau_max;
  dynamics.armature = armature_c;
  dynamics.with_ball.gravity = r.gravity;
  dynamics.with_ball.payload = ball;
  const LinePoseTest collision_free = [&](const VecX& q) { return world.is_free(q, scratch); };
  // Near pairs of the links the chain moves, for the line optimiser's clearance rows
  // (closest points exist in the proxy mode only; the mesh mode optimises without them).
  std::vector<char> moving(model.links.size(), 0);
  for (std::size_t l = 0; l < model.links.size(); ++l)
    for (int up = static_cast<int>(l); up >= 0 && !moving[l]; up = model.links[static_cast<std::size_t>(up)].parent_link)
      for (int j : chain.joints)
        if (model.joints[static_cast<std::size_t>(j)].child_link == up) moving[l] = 1;
  LineProximity proximity;
  if (world.options().mode == CollisionMode::kProxy)
    proximity = [&](const VecX& q) { return near_pairs(world, q, kProximityDistance, moving, scratch); };
  // Rejections of candidates whose line the optimiser brought within its shares (for `why`:
  // what stops the lines that get that far).
  std::array<int, static_cast<std::size_t>(RejectReason::kCount)> refused_optimised{};
  bool line_optimised = false;  // the candidate being tried has such a line
  auto reject = [&](RejectReason why) {
    ++out.rejected[static_cast<std::size_t>(why)];
    if (line_optimised) ++refused_optimised[static_cast<std::size_t>(why)];
  };
  std::optional<Candidate> best;
  int executable = 0;
  out.stopped_by = "candidates";

  // A candidate is tried greedily first (track_line alone); one whose greedy line asks
  // too much is deferred to a second round that optimises its line (line_optimizer.hpp,
  // tens of ms each), so cheap candidates are not starved of the budget by expensive ones.
  enum class Tried { kDone, kDeferred, kStop };
  auto clamp_into_limits = [&](std::vector<VecX>& poses) {
    for (VecX& q : poses)
      for (int qi : chain_q) {
        const Joint& J = model.q_joint(qi);
        if (std::isfinite(J.lower) && std::isfinite(J.upper))
          q[qi] = std::clamp(q[qi], J.lower + kLimitInset, J.upper - kLimitInset);
      }
  };
  // Torque ratio of an entry ramp into the line (commands 0..K: the ramp, at rest before
  // its first, and L_d(0)), and of a stop ramp out of it (from L_d(N) on); one definition
  // for the ramp searches, the optimiser's guesses and the check of its result.
  auto entry_torque = [&](const std::vector<VecX>& ramp, const std::vector<VecX>& line_q, int rel) {
    std::vector<VecX> probe = ramp;
    probe.insert(probe.end(), line_q.begin(), line_q.begin() + std::min<int>(3, N + 1));
    const int K = static_cast<int>(ramp.size());
    return detail::torque_ratio_window(model, chain_q, ball, probe, 0, K + 1, r.T_r, K + rel, r.gravity, limits, kin,
                                       true, false);
  };
  auto stop_torque = [&](const std::vector<VecX>& line_q, const std::vector<VecX>& ramp) {
    std::vector<VecX> probe(line_q.end() - std::min<int>(3, N + 1), line_q.end());
    const int k0 = static_cast<int>(probe.size()) - 1;
    probe.insert(probe.end(), ramp.begin(), ramp.end());
    return detail::torque_ratio_window(model, chain_q, ball, probe, k0, static_cast<int>(probe.size()), r.T_r, -1,
                                       r.gravity, limits, kin, false, true);
  };
  auto all_within_limits = [&](const std::vector<VecX>& poses) {
    return std::all_of(poses.begin(), poses.end(), [&](const VecX& q) { return model.within_limits(q, 1e-9); });
  };
  auto all_free = [&](const std::vector<VecX>& poses) {
    return std::all_of(poses.begin(), poses.end(), [&](const VecX& q) { return world.is_free(q, scratch); });
  };
  // A guess clamped into the joint limits; where it touches the body, drawn towards the
  // line's end pose (its displacement scaled by 1/2, 1/4, 0) until it is free: the
  // optimiser then lengthens it within the limits and clear of the body.
  auto shrink_until_free = [&](std::vector<VecX> ramp, const VecX& q_line) -> std::vector<VecX> {
    clamp_into_limits(ramp);
    for (double scale : {1.0, 0.5, 0.25, 0.0}) {
      std::vector<VecX> trial = ramp;
      for (VecX& q : trial) q = q_line + scale * (q - q_line);
      if (all_free(trial)) return trial;
    }
    return {};
  };
  // The shortest ramp of 1..kMaxRampSteps steps within the ramps' torque share, else
  // the one with the least torque ratio; .second: whether it is within the share.
  auto gentlest_ramp = [&](const auto& ramp_of, const auto& ratio_of) {
    std::pair<std::vector<VecX>, bool> gentlest{{}, false};
    double gentlest_ratio = std::numeric_limits<double>::infinity();
    for (int K = 1; K <= kMaxRampSteps; ++K) {
      std::vector<VecX> trial = ramp_of(K);
      const double ratio = ratio_of(trial);
      if (ratio <= kRampTorqueShare) return std::pair<std::vector<VecX>, bool>{std::move(trial), true};
      if (ratio < gentlest_ratio) {
        gentlest_ratio = ratio;
        gentlest.first = std::move(trial);
      }
    }
    return gentlest;
  };
  // The line optimiser's first guess of a ramp. Strict (the first pass, on the greedy line):
  // a ramp within the share, clamped into the joint limits, kept only if collision-free,
  // else none (the line alone is optimised: three times fewer poses). Gentle (the second
  // pass, on a line already within its shares): the gentlest ramp, made free
  // (shrink_until_free), so that the optimiser fits it into the joint ranges.
  enum class Guess { kStrict, kGentle };
  auto ramp_guess = [&](std::pair<std::vector<VecX>, bool> ramp, const VecX& q_line, Guess how) -> std::vector<VecX> {
    if (how == Guess::kGentle) return shrink_until_free(std::move(ramp.first), q_line);
    if (!ramp.second) return {};
    clamp_into_limits(ramp.first);
    return all_free(ramp.first) ? ramp.first : std::vector<VecX>{};
  };
  // From rest to the line's first velocity.
  auto entry_guess = [&](const std::vector<VecX>& line_q, int rel, Guess how) -> std::vector<VecX> {
    const VecX c0 = chain_part(line_q.front()), qd0 = (chain_part(line_q[1]) - c0) / r.T_r;
    const auto ramp_of = [&](int K) {
      std::vector<VecX> ramp;
      for (const VecX& c : entry_ramp(c0, qd0, K, r.T_r)) ramp.push_back(with_chain(line_q.front(), c));
      return ramp;
    };
    const auto ratio_of = [&](const std::vector<VecX>& ramp) { return entry_torque(ramp, line_q, rel); };
    return ramp_guess(gentlest_ramp(ramp_of, ratio_of), line_q.front(), how);
  };
  // From the line's last velocity to rest.
  auto stop_guess = [&](const std::vector<VecX>& line_q, Guess how) -> std::vector<VecX> {
    const VecX cN = chain_part(line_q.back()), qdN = (cN - chain_part(line_q[line_q.size() - 2])) / r.T_r;
    const auto ramp_of = [&](int K) {
      std::vector<VecX> ramp;
      for (const VecX& c : stop_ramp(cN, qdN, K, r.T_r)) ramp.push_back(with_chain(line_q.back(), c));
      return ramp;
    };
    const auto ratio_of = [&](const std::vector<VecX>& ramp) { return stop_torque(line_q, ramp); };
    return ramp_guess(gentlest_ramp(ramp_of, ratio_of), line_q.back(), how);
  };
  auto try_candidate = [&](int i, bool optimise) -> Tried {
    line_optimised = false;
    SampleRng rng(r.seed, static_cast<std::uint64_t>(i));
    const std::uint32_t s =
        pool[std::min(pool.size() - 1, static_cast<std::size_t>(rng.uniform01() * static_cast<double>(pool.size())))];
    const int rel = window[0] + std::min(window[1] - window[0], static_cast<int>(rng.uniform01() * (window[1] - window[0] + 1)));
    double pitch = *r.pitch;
    if (r.pitch_band && i > 0) pitch = rng.uniform((*r.pitch_band)[0], (*r.pitch_band)[1]);

    // The sample anchors line point m, drawn in 0..N: capable poses lie near the edge of
    // the workspace (the arm stretched), where the line must end rather than pass through;
    // V_e from the release point L_d(rel) = p_s + (rel - m) T_r V_e by fixed-point passes.
    const int anchor = std::min(N, static_cast<int>(rng.uniform01() * (N + 1)));
    const VecX q_s = srm_configuration(binding, map.joints(s));
    const Vec3 p_s = X_WB * map.point(s).cast<double>();
    ReleaseRequest here = rr;
    here.pitch = pitch;
    here.p_WR = p_s;
    ReleaseVelocity V = solve_release_velocity(here);
    for (int pass = 0; pass < 3 && V.ok(); ++pass) {
      here.p_WR = p_s + (rel - anchor) * r.T_r * V.V_W;
      V = solve_release_velocity(here);
    }
    if (!V.ok()) {
      reject(RejectReason::kStyleRegion);
      return Tried::kDone;
    }
    if (!matches_style(r.style, arm_at(q_s), here.p_WR, V.V_W)) {
      reject(RejectReason::kStyleRegion);
      return Tried::kDone;
    }
    // Velocity capability along V_e at the release pose (an LP): a necessary condition.
    update_kinematics(model, q_s, kin);
    const CapabilityResult cap = capability.solve(point_jacobian(model, chain, kin), v_max, V.V_W);
    if (!optimise) {  // counted once per candidate, in round 1
      ++out.capability_tried;
      out.capability_best = std::max(out.capability_best, cap.speed);
      if (cap.speed >= V.speed) ++out.capability_reached;
    }
    if (!(cap.speed >= kCapabilityMargin * V.speed)) {
      reject(RejectReason::kCapability);
      return Tried::kDone;
    }
    // Eq (7) through the sample at n = anchor. Eq (9) (every point within d of a sample) is
    // the paper's proxy for reachability; here the line's IK proves it point by point.
    std::vector<Vec3> line_W(uz(N) + 1);
    for (int n = 0; n <= N; ++n) line_W[uz(n)] = p_s + (n - anchor) * r.T_r * V.V_W;
    LineTrackingResult line = track_line(model, chain, line_W, anchor, q_s, v_max, r.T_r, line_options, kin);
    if (!line.ok()) {
      reject(line.status == LineTrackingStatus::kJointLimit ? RejectReason::kJointLimit : RejectReason::kIkFailed);
      return Tried::kDone;
    }
    // The greedy line often asks more than the limits somewhere: optimise all its poses
    // together with its entry (and let it slide), following its release point with V_e.
    std::vector<VecX> optimised_entry, optimised_stop;
    if (line.max_velocity_ratio > kLineSpeedShare ||
        (N >= 2 && detail::torque_ratio_window(model, chain_q, ball, line.q, 1, N, r.T_r, rel, r.gravity, limits, kin, false, false) > 1.0)) {
      if (!optimise) return Tried::kDeferred;
      optimised_entry = entry_guess(line.q, rel, Guess::kStrict);
      optimised_stop = stop_guess(line.q, Guess::kStrict);
      const auto line_deadline = clocked ? std::optional<Clock::time_point>(deadline) : std::nullopt;
      double ratio = 0.0;
      const bool refined = refine_line(model, chain, here, rel, r.T_r, dynamics, collision_free, proximity, line, line_W, V,
                                       optimised_entry, optimised_stop, ratio, line_deadline, kin);
      if (ratio > 0.0 && (out.best_line_ratio == 0.0 || ratio < out.best_line_ratio)) out.best_line_ratio = ratio;
      // A line within its shares whose entry or stop was not optimised with it: once more,
      // from the optimised line, with gentle guesses of both (the ramp searches below
      // often cannot fit them into the joint ranges left behind and beyond the line).
      if (refined && (optimised_entry.empty() || optimised_stop.empty())) {
        LineTrackingResult line_2 = line;
        std::vector<Vec3> line_W_2 = line_W;
        ReleaseVelocity V_2 = V;
        std::vector<VecX> entry_2 = optimised_entry.empty() ? entry_guess(line.q, rel, Guess::kGentle) : optimised_entry;
        std::vector<VecX> stop_2 = optimised_stop.empty() ? stop_guess(line.q, Guess::kGentle) : optimised_stop;
        double ratio_2 = 0.0;
        if (!entry_2.empty() && !stop_2.empty() &&
            refine_line(model, chain, here, rel, r.T_r, dynamics, collision_free, proximity, line_2, line_W_2, V_2,
                        entry_2, stop_2, ratio_2, line_deadline, kin)) {
          line = std::move(line_2);
          line_W = std::move(line_W_2);
          V = V_2;
          optimised_entry = std::move(entry_2);
          optimised_stop = std::move(stop_2);
        }
      }
      if (!refined) {
        reject(RejectReason::kLineSpeed);
        return Tried::kDone;
      }
      ++out.lines_optimised;
      line_optimised = true;
      if (!matches_style(r.style, arm_at(line.q[uz(rel)]), line_W[uz(rel)], V.V_W)) {
        reject(RejectReason::kStyleRegion);
        return Tried::kDone;
      }
    }
    if (line.max_velocity_ratio > kLineSpeedShare) {
      reject(RejectReason::kLineSpeed);
      return Tried::kDone;
    }
    bool free = true;
    for (const VecX& q : line.q) free = free && world.is_free(q, scratch);
    if (!free) {
      reject(RejectReason::kCollision);
      return Tried::kDone;
    }
    // Torque along the line alone (its interior points, where both neighbours are known).
    if (N >= 2 && detail::torque_ratio_window(model, chain_q, ball, line.q, 1, N, r.T_r, rel, r.gravity, limits, kin, false, false) > 1.0) {
      reject(RejectReason::kLineTorque);
      return Tried::kDone;
    }

    // Entry: the shortest ramp within the torque limits (and the joint limits) that is
    // collision-free and keeps the hand's speed along V_e at or below |V_e| before t_e
    // (the paper's condition); a longer ramp is gentler and may pass where a short one hits.
    const VecX c0 = chain_part(line.q.front()), c1 = chain_part(line.q[1]);
    const VecX cN = chain_part(line.q.back()), cN1 = chain_part(line.q[uz(N) - 1]);
    const VecX qd0 = (c1 - c0) / r.T_r, qdN = (cN - cN1) / r.T_r;
    std::vector<VecX> entry_q;
    RejectReason entry_fail = RejectReason::kEntryTorque;
    const Vec3 u = V.V_W.normalized();
    auto slow_before_line = [&](const std::vector<VecX>& ramp) {
      Vec3 prev = Vec3::Zero();
      for (std::size_t k = 0; k < ramp.size(); ++k) {
        forward_kinematics(model, ramp[k], kin);
        const Vec3 p = chain_point(chain, kin);
        if (k > 0 && (p - prev).dot(u) / r.T_r > V.speed * (1 + 1e-3)) return false;
        prev = p;
      }
      return true;
    };
    if (!optimised_entry.empty()) {
      // Judged by the same rules as a ramp (the optimiser's own figures are not trusted).
      std::vector<VecX> with_start = optimised_entry;
      with_start.push_back(line.q.front());
      if (all_within_limits(optimised_entry) && all_free(optimised_entry) && slow_before_line(with_start) &&
          entry_torque(optimised_entry, line.q, rel) <= kRampTorqueShare * (1 + 1e-6))
        entry_q = optimised_entry;
    }
    for (int K = 1; K <= kMaxRampSteps && entry_q.empty(); ++K) {
      std::vector<VecX> trial;
      for (const VecX& c : entry_ramp(c0, qd0, K, r.T_r)) trial.push_back(with_chain(line.q.front(), c));
      if (!all_within_limits(trial)) {
        entry_fail = RejectReason::kSetupJointLimit;
        break;  // longer ramps reach further back
      }
      if (entry_torque(trial, line.q, rel) > kRampTorqueShare) continue;
      if (!slow_before_line(trial)) {
        entry_fail = RejectReason::kEntryTorque;
        continue;
      }
      if (!all_free(trial)) {
        entry_fail = RejectReason::kSetupCollision;
        continue;
      }
      entry_q = std::move(trial);
    }
    if (entry_q.empty()) {
      reject(entry_fail);
      return Tried::kDone;
    }
    // Stop: the shortest ramp to rest within the torque and joint limits, collision-checked.
    std::vector<VecX> stop_q;
    RejectReason stop_fail = RejectReason::kStopTorque;
    if (!optimised_stop.empty()) {
      // Judged by the same rules as a ramp.
      if (all_within_limits(optimised_stop) && stop_torque(line.q, optimised_stop) <= kRampTorqueShare * (1 + 1e-6))
        stop_q = optimised_stop;
    }
    for (int K = 1; K <= kMaxRampSteps && stop_q.empty(); ++K) {
      std::vector<VecX> trial;
      for (const VecX& c : stop_ramp(cN, qdN, K, r.T_r)) trial.push_back(with_chain(line.q.back(), c));
      if (!all_within_limits(trial)) {
        stop_fail = RejectReason::kStopJointLimit;
        continue;  // a longer ramp travels further: keep looking only while torque fails
      }
      if (stop_torque(line.q, trial) <= kRampTorqueShare)
        stop_q = std::move(trial);
      else
        stop_fail = RejectReason::kStopTorque;
    }
    if (stop_q.empty()) {
      reject(stop_fail);
      return Tried::kDone;
    }
    if (!all_free(stop_q)) {
      reject(RejectReason::kStopCollision);
      return Tried::kDone;
    }

    // Setup: the TMP from the initial pose (at rest) to the ramp's first command (at
    // rest), accelerations from the torque headroom over the arm's inertia plus the
    // rotor's, verified by inverse dynamics and halved until the torques fit.
    const VecX c_init = chain_part(r.q_initial), c_start = chain_part(entry_q.front());
    VecX a_max(nc);
    {
      DynamicsOptions dyn;
      dyn.gravity = r.gravity;
      dyn.payload = ball;
      VecX g_abs = VecX::Zero(model.nq()), I_max = VecX::Zero(model.nq());
      for (const VecX* q : {&r.q_initial, &entry_q.front()}) {
        g_abs = g_abs.cwiseMax(gravity_torques(model, *q, dyn, kin).cwiseAbs());
        DynamicsOptions no_g = dyn;
        no_g.gravity = 0.0;
        for (int qi : chain_q) {
          VecX e = VecX::Zero(model.nq());
          e[qi] = 1.0;
          I_max[qi] = std::max(I_max[qi], inverse_dynamics(model, *q, VecX::Zero(model.nq()), e, no_g, kin)[qi]);
        }
      }
      for (Eigen::Index k = 0; k < nc; ++k) {
        const int qi = chain_q[uz(static_cast<int>(k))];
        const double headroom = std::max(0.05 * tau_max[k], kSetupTorqueShare * (tau_max[k] - g_abs[qi]));
        a_max[k] = headroom / (I_max[qi] + armature_c[k]);
      }
    }
    TmpOptions tmp;
    tmp.period = r.T_r;
    tmp.synchronize = true;
    tmp.max_steps = 20000;
    std::vector<VecX> setup_q;
    bool setup_ok = false;
    RejectReason setup_fail = RejectReason::kSetupTorque;
    for (int attempt = 0; attempt < 5 && !setup_ok; ++attempt, a_max *= 0.5) {
      const TmpTrajectory setup = plan_tmp(c_init, VecX::Zero(nc), c_start, kSetupSpeedShare * v_max, a_max, tmp);
      if (setup.status != TmpStatus::kArrived) {
        setup_fail = RejectReason::kSetupNotArrived;
        break;
      }
      setup_q.clear();
      for (std::size_t k = 0; k + 1 < setup.q.size(); ++k) setup_q.push_back(with_chain(r.q_initial, setup.q[k]));
      std::vector<VecX> probe = setup_q;
      probe.push_back(entry_q.front());
      if (detail::torque_ratio_window(model, chain_q, ball, probe, 0, static_cast<int>(probe.size()), r.T_r,
                                      static_cast<int>(probe.size()), r.gravity, limits, kin, true, false) <= 1.0)
        setup_ok = true;
    }
    if (!setup_ok) {
      reject(setup_fail);
      return Tried::kDone;
    }
    bool setup_free = true;
    for (std::size_t k = 1; k < setup_q.size() && setup_free; ++k) {
      if (!model.within_limits(setup_q[k], 1e-9)) {
        reject(RejectReason::kSetupJointLimit);
        setup_free = false;
      } else if (!world.is_free(setup_q[k], scratch)) {
        reject(RejectReason::kSetupCollision);
        setup_free = false;
      }
    }
    if (!setup_free) return Tried::kDone;

    // Assemble and judge the whole trajectory with the one feasibility report.
    Candidate c;
    ThrowPlan& p = c.plan;
    p.status = PlanStatus::kOk;
    p.candidate = i;
    p.srm_sample = s;
    p.release = V;
    p.line_W = line_W;
    p.line_q = line.q;
    p.line_residual = line.residual;
    p.p_WR_actual = line_W[uz(rel)];
    auto push = [&](const VecX& q, Phase ph) {
      p.t.push_back(static_cast<double>(p.q.size()) * r.T_r);
      p.q.push_back(q);
      p.phase.push_back(ph);
    };
    for (const VecX& q : setup_q) push(q, Phase::kSetup);
    for (const VecX& q : entry_q) push(q, Phase::kSetup);
    p.line_start_step = static_cast<int>(p.q.size());
    for (const VecX& q : line.q) push(q, Phase::kVelocity);
    p.release_step = p.line_start_step + rel;
    for (const VecX& q : stop_q) push(q, Phase::kStop);
    p.feasibility = trajectory_feasibility(model, chain, p.q, r.T_r, p.release_step, r.ball_mass, r.gravity, limits);
    c.score = limit_ratio(p.feasibility);
    ++out.solutions_found;
    if (c.score <= 1.0 + 1e-9) ++executable;
    if (!best || c.score < best->score) {
      best = std::move(c);
      best->plan.request.release_index = rel;
      best->plan.request.pitch = pitch;
    }
    if (executable >= r.solutions) {
      out.stopped_by = "solutions";
      return Tried::kStop;
    }
    return Tried::kDone;
  };

  // Round 1: greedy lines, within half the budget; round 2: the deferred ones, optimised,
  // in draw order (so a run without a clock is deterministic), until the budget ends.
  const auto round_1_deadline = t0 + (deadline - t0) / 2;
  std::vector<int> deferred;
  bool done = false;
  for (int i = 0; i < r.max_candidates && !pool.empty() && !done; ++i) {
    if (clocked && Clock::now() > round_1_deadline) break;
    out.candidates_tried = i + 1;
    const Tried t = try_candidate(i, false);
    if (t == Tried::kDeferred) deferred.push_back(i);
    done = t == Tried::kStop;
  }
  for (std::size_t k = 0; k < deferred.size() && !done; ++k) {
    if (clocked && Clock::now() > deadline) {
      out.stopped_by = "budget";
      break;
    }
    done = try_candidate(deferred[k], true) == Tried::kStop;
  }
  if (clocked && !done && out.stopped_by == "candidates" && out.candidates_tried < r.max_candidates && !pool.empty())
    out.stopped_by = "budget";

  if (!best) {
    out.status = PlanStatus::kNoCandidate;
    // Why, backed by the capability bound where it decides.
    if (out.capability_tried > 0 && out.capability_reached == 0) {
      const double range = ballistic_range(out.capability_best, *r.pitch, r.p_WT.z() - r.p_WR->z(), r.gravity);
      out.why = "no SRM pose tried (" + std::to_string(out.capability_tried) + ") reaches " +
                std::to_string(out.release.speed).substr(0, 5) + " m/s along V_e within the joint speed limits (best " +
                std::to_string(out.capability_best).substr(0, 5) + " m/s); at that speed and pitch the farthest target " +
                "in this direction lies about " + std::to_string(range).substr(0, 4) + " m from the release point";
    } else if (pool.empty()) {
      out.why = "no SRM sample fits the " + std::string(to_string(r.style)) + " style for this release direction";
    } else {
      int worst = 0;
      for (std::size_t k = 1; k < out.rejected.size(); ++k)
        if (out.rejected[k] > out.rejected[static_cast<std::size_t>(worst)]) worst = static_cast<int>(k);
      out.why = "no candidate passed within the " + out.stopped_by + " limit (" + std::to_string(out.candidates_tried) +
                " tried); " + std::to_string(out.capability_reached) + " of the " + std::to_string(out.capability_tried) +
                " SRM poses checked can move the hand at " + std::to_string(out.release.speed).substr(0, 4) +
                " m/s along V_e within the speed limits (best " + std::to_string(out.capability_best).substr(0, 4) +
                " m/s), but no line from them holds it for t_e within the limits; most candidates were rejected for " +
                std::string(to_string(static_cast<RejectReason>(worst)));
      if (out.best_line_ratio > 0.0)
        out.why += "; the best optimised line asks " +
                   std::to_string(out.best_line_ratio).substr(0, 4) + "x the limits' shares";
      if (out.lines_optimised > 0) out.why += "; " + refused_statement(out.lines_optimised, refused_optimised);
      // The line's reach bound (line_reach_bound.hpp) over the whole map, about a second
      // for 100k samples: only where the budget allows it.
      if (r.explain_bound) {
        if (!clocked || Clock::now() + std::chrono::seconds(2) < deadline)
          out.why += "; " + line_bound_statement(r);
        else
          out.why += " (budget_ms 0 adds the joint speed limits' bound on any line toward the target)";
      }
    }
    return;
  }
  ThrowPlan& b = best->plan;
  out.request.release_index = b.request.release_index;
  out.request.pitch = b.request.pitch;
  detail::adopt_candidate(out, std::move(b));
  if (!within_limits(out.feasibility)) {
    const JointFeasibility* w = &out.feasibility.front();
    for (const JointFeasibility& f : out.feasibility)
      if (f.ratio() > w->ratio()) w = &f;
    out.why = "the best line found exceeds " + w->name + "'s " +
              (w->torque_ratio() >= w->velocity_ratio() ? "peak torque" : "no-load speed") + " by a factor " +
              std::to_string(w->ratio()).substr(0, 4);
  }
}

std::string ThrowPlanner::Impl::line_bound_statement(const ThrowRequest& r) const {
  const ReleaseRequest rr = nominal_release(r);
  const ReleaseVelocity nominal = solve_release_velocity(rr);
  if (!nominal.ok()) return "";
  const std::vector<float> capability = srm_velocity_capability(model, map, nominal.V_W, limits, 1);
  LineReachOptions o;
  o.line_time = r.t_e;
  // A release point counts where the style allows it (with a torso yaw in the chain the
  // shoulder moves with the pose, which a point alone does not fix: then any point).
  const std::vector<Vec3> p_W = srm_hand_points_W(model, map);
  const ReleaseSpeedNeeded need = release_speed_needed(rr, r.style, arm.moves_with_chain ? nullptr : &arm);
  LineReachBound b;
  try {
    b = line_reach_bound(p_W, capability, nominal.V_W, o, need);
  } catch (const InputError&) {
    return "the map is too large for the speed limits' bound at 2 cm (`throwmap srm reach --cell`)";
  }
  const std::string fastest = std::to_string(b.line_speed).substr(0, 4) + " m/s";
  if (!b.target_speed)
    return "no straight line the map holds toward the target within the joint speed limits passes a release point "
           "of the " + std::string(to_string(r.style)) + " style that reaches it (the fastest held for t_e: " + fastest +
           "; `throwmap srm reach`): out of reach";
  std::string statement = "within the joint speed limits alone a line of " +
                          std::to_string(*b.target_speed).substr(0, 4) + " m/s could reach it (the fastest held for t_e: " +
                          fastest + ")";
  // The same bound at the share of the speeds this method's lines use: the capability LP
  // is linear in the speed limits, so every sample's capability scales by the share.
  std::vector<float> shared = capability;
  for (float& c : shared) c *= static_cast<float>(kLineSpeedShare);
  const LineReachBound at_share = line_reach_bound(p_W, shared, nominal.V_W, o, need);  // the same grid: no throw
  const std::string share = std::to_string(static_cast<int>(std::lround(100 * kLineSpeedShare))) + " %";
  if (!at_share.target_speed)
    return statement + ", but not within the " + share + " of them this method's lines use (`srm reach --speed-share`)";
  return statement + ", and within the " + share + " of them this method's lines use one of " +
         std::to_string(*at_share.target_speed).substr(0, 4) + " m/s, so torques, the body or the entry and stop decide";
}

}  // namespace throwmap
