#include "throwmap/robot_context.hpp"

#include "throwmap/chain.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/throw_style.hpp"

#include <algorithm>
#include <Eigen/LU>
#include <cmath>
#include <utility>

namespace throwmap {

Model load_robot_model(const std::filesystem::path& urdf, const ModelLoadOptions& options) {
  return load_model(urdf.empty() ? hubo_urdf_path() : urdf, options);
}

Feedforward RobotContext::feedforward(bool ideal) const {
  return ideal || profile_.actuators_source == "urdf" ? Feedforward::kInverseDynamics : Feedforward::kNone;
}

RobotContext::RobotContext(const Model& raw, const std::filesystem::path& profile_file, ProfileOptions options)
    : options_(std::move(options)),
      profile_(load_robot_profile(raw, profile_file, options_)),
      model_(with_profile(raw, profile_)) {}

RobotAcm RobotContext::acm(CollisionMode mode) const {
  RobotAcm out;
  // The shipped file first (unless the profile names its own), so a front end can say
  // which file it is; profile_acm would return the same matrix without saying so.
  if (profile_.acm_path.empty()) {
    std::string why;
    if (auto shipped = try_load_default_acm(model_, why, mode)) {
      out.acm = std::move(*shipped);
      out.source = default_acm_path(model_, mode).filename().string();
      return out;
    }
  }
  out.acm = profile_acm(model_, profile_, mode, options_, &out.note);
  out.source = out.note.empty() ? "the robot profile's" : out.note;
  return out;
}

std::optional<ArmChain> RobotContext::chain(const std::string& base, const std::string& tip,
                                            const std::string& tip_field) const {
  ArmChain c;
  if (auto known = profile_.chain_for_tip(tip)) {
    c = *known;
  } else if (!tip.empty()) {
    c.name = tip;
    c.tip = tip;
    c.base = derive_chain_base(model_, tip, tip_field);
  } else {
    return std::nullopt;
  }
  if (!base.empty()) c.base = base;
  return c;
}

SrmRequest RobotContext::map_request(const ArmChain& arm, std::uint64_t samples, std::uint64_t seed) const {
  return chain_srm_request(model_, arm.base, arm.tip, samples, seed);
}

std::optional<SrmRequest> RobotContext::default_map_request(std::uint64_t samples) const {
  const auto arm = profile_.chain_for_tip("");
  if (!arm) return std::nullopt;
  return map_request(*arm, samples, kDefaultMapSeed);
}

VecX RobotContext::initial_pose(const SrmHeader& map) const {
  const SrmBinding b = bind_srm(model_, map);
  VecX q = model_.home_configuration();
  for (int i = 0; i < model_.nq(); ++i)
    if (std::find(b.active_q.begin(), b.active_q.end(), i) == b.active_q.end()) q[i] = b.q_template[i];
  return q;
}

ThrowRequestLimits RobotContext::request_limits(ThrowRequestLimits caps) const {
  caps.floor_z = profile_.floor_z;
  return caps;
}

namespace {

// The shoulder's centre at q: the point nearest (least squares) to the axes of the arm's
// first three joints from shoulder_joint(), the centre of a spherical shoulder (the Hubo:
// RSP, RSR, RSY meet at y = -0.2145, the paper's Fig. 2 slice); the shoulder joint's origin
// when the arm has fewer joints or the axes are parallel.
Vec3 shoulder_centre(const Model& model, const Chain& chain, const VecX& q) {
  KinematicsData data(model);
  forward_kinematics(model, q, data);
  const std::size_t first = shoulder_joint(model, chain);
  auto origin = [&](std::size_t k) {
    const Joint& j = model.joints[static_cast<std::size_t>(chain.joints[k])];
    return std::pair<Vec3, Vec3>(data.X_WL[static_cast<std::size_t>(j.child_link)].translation(),
                                 data.X_WL[static_cast<std::size_t>(j.child_link)].linear() * j.axis);
  };
  const Vec3 fallback = origin(first).first;
  if (first + 3 > chain.joints.size()) return fallback;
  Mat3 A = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (std::size_t k = first; k < first + 3; ++k) {
    const auto [o, a] = origin(k);
    const Mat3 P = Mat3::Identity() - a.normalized() * a.normalized().transpose();  // off-axis projector
    A += P;
    b += P * o;
  }
  const Eigen::FullPivLU<Mat3> lu(A);
  return lu.rank() == 3 ? Vec3(lu.solve(b)) : fallback;
}

}  // namespace

ThrowRequest RobotContext::preset_request(const std::string& name, const std::string& field) const {
  ThrowRequest r = throwmap::preset_request(name, field);
  const double ball = SimulationOptions{}.ball_radius;
  r.p_WT.z() = profile_.floor_z + ball;
  double shoulder_y = r.p_WR ? r.p_WR->y() : 0.0;
  if (const auto arm = profile_.chain_for_tip("")) {
    const Chain chain = make_chain(model_, arm->base, arm->tip);
    shoulder_y = std::round(shoulder_centre(model_, chain, profile_.rest).y() * 1e4) / 1e4;
  }
  r.p_WR = Vec3(0.0, shoulder_y, profile_.floor_z + 0.8);
  return r;
}

ThrowRequest RobotContext::sweep_request() const {
  return sweep_base_request(profile_.floor_z + SimulationOptions{}.ball_radius);
}

SimulationOptions RobotContext::simulation_options() const {
  SimulationOptions o;
  o.floor_z = profile_.floor_z;
  o.feedforward = feedforward(o.ideal);
  return o;
}

SweepContext RobotContext::sweep_context(const CollisionWorld& world, const SparseReachableMap& map,
                                         const SrmIndex& index) const {
  SweepContext c;
  c.model = &model_;
  c.world = &world;
  c.map = &map;
  c.index = &index;
  c.limits = profile_.actuators;
  c.floor_z = profile_.floor_z;
  c.feedforward = feedforward(false);
  return c;
}

}  // namespace throwmap
