// The robot both front ends work with, and the robot-level defaults and policy they share,
// so `throwmap` (cli/) and the server (server/) only translate flags and HTTP into these
// calls. As Drake and MuJoCo split the constant model from per-query state, RobotContext
// is the constant part: the model (its home pose the profile's rest pose), its profile
// (chains, floor, actuators, ACM) and the profile's options (the ACM cache); plans,
// simulations and maps carry their own state.
//
// Policy that lives here and nowhere else:
//  * the default map: the profile's first arm (the Hubo: Torso -> rightHandGrasp), every
//    chain joint active, the others at the rest pose, kDefaultMapSamples samples, seed
//    kDefaultMapSeed (`throwmap plan` / `sweep` without --srm, the server's "default" map);
//  * a plan starts from the rest pose with its map's static joints (initial_pose);
//  * a target [x, y] is on the robot's own floor (request_limits, sweep_request), and the
//    simulated ball lands on it (simulation_options, sweep_context);
//  * ideal actuators, and actuators known only from the URDF, track with computed torque
//    unless told otherwise (feedforward);
//  * which ACM a collision world of a mode gets (acm).
// The JSON of the simulation options and the Monte Carlo metadata is throw_plan_json.hpp's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/collision_mode.hpp"
#include "throwmap/model.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/robot_profile.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/sweep.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {

// The map a plan works on when it names none.
constexpr std::uint64_t kDefaultMapSamples = 100000;
constexpr std::uint64_t kDefaultMapSeed = 1;

// The URDF at `urdf`, or the embedded Hubo KHR-4 when it is empty (load_model's errors).
Model load_robot_model(const std::filesystem::path& urdf, const ModelLoadOptions& options = {});

// Where an ACM of a collision world came from, for a front end to say.
struct RobotAcm {
  AllowedCollisionMatrix acm;
  // The shipped file's name ("acm.json", "acm_mesh.json") when the one beside the URDF was
  // used, else what profile_acm said (sampled, cached, mode mismatch) or, when it said
  // nothing, "the robot profile's".
  std::string source;
  // profile_acm's note (empty when the shipped file or the profile's stored ACM was used).
  std::string note;
};

class RobotContext {
 public:
  // Loads the profile of `raw` (`profile_file`, or derived when empty: load_robot_profile,
  // its InputErrors) and gives the model the profile's rest pose as its home pose. The
  // profile's notes and warnings are for the caller to report.
  RobotContext(const Model& raw, const std::filesystem::path& profile_file, ProfileOptions options);

  const Model& model() const { return model_; }
  const RobotProfile& profile() const { return profile_; }
  const ProfileOptions& profile_options() const { return options_; }

  // The ACM for a world in `mode`: the profile's own file when it names one, else the one
  // shipped beside the URDF for the mode, else the profile's (cached or sampled once:
  // profile_acm).
  RobotAcm acm(CollisionMode mode) const;

  // The chain for a base and a tip, either of which may be empty: the profile's chain of
  // the tip (with an empty tip, its first chain), else the tip with the base derived from
  // the tree (InputError naming `tip_field` when the tip is not a link); a base given
  // replaces the chain's. nullopt when both are empty and the profile has no arm.
  std::optional<ArmChain> chain(const std::string& base, const std::string& tip,
                                const std::string& tip_field = "chain_tip") const;

  // The map of an arm: every chain joint active, the others at the rest pose
  // (chain_srm_request; InputError from make_chain for unknown links).
  SrmRequest map_request(const ArmChain& arm, std::uint64_t samples = kDefaultMapSamples,
                         std::uint64_t seed = kDefaultMapSeed) const;
  // The default map (the profile's first arm); nullopt when the profile has no arm.
  std::optional<SrmRequest> default_map_request(std::uint64_t samples = kDefaultMapSamples) const;

  // The pose a plan on a map starts from when its request gives none: the rest pose, with
  // the map's static joints (bind_srm's InputError for a map of another model).
  VecX initial_pose(const SrmHeader& map) const;

  // `caps` with the robot's floor, so a request's target [x, y] lies on it.
  ThrowRequestLimits request_limits(ThrowRequestLimits caps = {}) const;
  // A planner preset (preset_request, its InputError naming `field`) placed on this robot:
  // the target 3 m ahead (+x, REP 103's forward) with the ball on the robot's floor, and the
  // paper's reference point 0.8 m above the floor in the vertical slice through the first
  // arm's shoulder centre (where its first three joint axes meet, at the rest pose, to
  // 0.1 mm). The Hubo's are the paper's numbers: floor -1.074453, right shoulder y = -0.2145.
  ThrowRequest preset_request(const std::string& name, const std::string& field = "preset") const;
  // The sweep's base request with its targets' ball centre one ball radius above the floor.
  ThrowRequest sweep_request() const;
  // The feedforward when none is asked for. Ideal actuators (unlimited torque and velocity)
  // track with computed torque. So do actuators known only from the URDF's effort and
  // velocity: the robot has no servo model of its own, and the PD gain rule (sized on each
  // joint's least inertia, after the Hubo's high-gain servos) does not carry over (the
  // vendor robot's arm: least inertia 40x below its largest, 0.75 m miss at 2 m against
  // 1.5 cm with computed torque). A robot's own actuator model (the Hubo's actuators.json)
  // is a pure PD servo, as the Hubo's motor controllers are.
  Feedforward feedforward(bool ideal) const;
  // The simulation defaults with the robot's floor (where the ball lands and is measured)
  // and feedforward(false).
  SimulationOptions simulation_options() const;
  // What a sweep on `map` needs: this model, its actuators and its floor.
  SweepContext sweep_context(const CollisionWorld& world, const SparseReachableMap& map, const SrmIndex& index) const;

 private:
  ProfileOptions options_;
  RobotProfile profile_;
  Model model_;
};

}  // namespace throwmap
