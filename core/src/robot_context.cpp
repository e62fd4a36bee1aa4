#include "throwmap/robot_context.hpp"

#include <algorithm>
#include <utility>

namespace throwmap {

Model load_robot_model(const std::filesystem::path& urdf, const ModelLoadOptions& options) {
  return load_model(urdf.empty() ? hubo_urdf_path() : urdf, options);
}

Feedforward default_feedforward(bool ideal) { return ideal ? Feedforward::kInverseDynamics : Feedforward::kNone; }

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

ThrowRequest RobotContext::sweep_request() const {
  return sweep_base_request(profile_.floor_z + SimulationOptions{}.ball_radius);
}

SimulationOptions RobotContext::simulation_options() const {
  SimulationOptions o;
  o.floor_z = profile_.floor_z;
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
  return c;
}

}  // namespace throwmap
