// The robot profile: what a URDF cannot say about a robot, in one file anywhere on disk
// (`throwmap --robot PROFILE.json`, written by `throwmap model profile --out`). Every field
// is optional; a field that is absent is derived from the model:
//  * chains: one per arm, found from the tree: the leaves (walking up past links without
//    collision geometry) reached through >= 4 movable joints from the nearest branching
//    link, that are not feet; the base is that branching link (where the arm meets the
//    torso), the tip the leaf. Named "right" / "left" by the side of the first joint in
//    the base frame (y < 0: right), right first.
//  * rest pose: the model's home pose (poses.json "home", else zero) when it is free of
//    self-collision under the profile's ACM; otherwise the first free pose of a
//    deterministic search outward from it (reported in rest_source and the warnings).
//  * floor: the lowest point of the feet's collision geometry at the rest pose, to 1 um;
//    the feet are the leaves whose lowest point is within 2 cm of the lowest leaf's. The
//    support polygon is the convex hull (xy) of the feet's geometry within 1 cm of it.
//  * actuators: actuators.json beside the URDF when there is one (the sidecar format of
//    actuator_limits.hpp, also accepted inline as "actuators"), else the URDF's effort and
//    velocity; a movable joint with neither gets the stated defaults
//    (kDefaultVelocity, kDefaultEffort) and a warning. Acceleration is bounded through
//    torque (the physical model), never from a rad/s^2 figure.
//  * ACM: the profile's "acm" file, else acm.json beside the URDF (for the mode), else one
//    sampled on first use and cached by model hash and mode (profile_acm()).
// The Hubo's shipped files (poses.json, actuators.json, acm*.json) are its profile.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "throwmap/actuator_limits.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/collision_mode.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

struct ArmChain {
  std::string name;  // "right", "left", or the profile's own
  std::string base;  // link
  std::string tip;   // link; the ball sits at its origin
};

struct RobotProfile {
  std::string path;  // the profile file read; empty when everything was derived
  std::string model_name;
  std::uint64_t model_hash = 0;
  std::vector<ArmChain> chains;
  VecX rest;                 // full q (model order)
  std::string rest_source;   // "profile" | "home" | "zero" | "search"
  double floor_z = 0.0;      // [m] in W
  std::string floor_source;  // "profile" | "feet"
  std::vector<std::string> feet;
  std::vector<Eigen::Vector2d> support_polygon;  // counter-clockwise, xy in W
  ActuatorLimits actuators;
  std::string actuators_source;  // "profile" | the sidecar path | "urdf"
  std::string acm_path;          // an explicit ACM file (the profile's "acm"), else empty
  std::vector<std::string> warnings;
  std::vector<std::string> notes;  // what was derived or sampled (e.g. the ACM), for stderr
  // The proxy-mode ACM the rest pose was checked with (profile_acm returns it again).
  std::optional<AllowedCollisionMatrix> proxy_acm;

  // The chain whose tip is `tip` (or, with an empty tip, the first chain); nullopt when none.
  std::optional<ArmChain> chain_for_tip(const std::string& tip) const;
};

// Stated defaults for a movable joint whose URDF <limit> gives no velocity / effort.
constexpr double kDefaultVelocity = 1.0;  // [rad/s or m/s]: slow enough to be safe on any arm
constexpr double kDefaultEffort = 10.0;   // [N m or N]

struct ProfileOptions {
  // Where sampled ACMs are cached (DIR/acm/<model hash>-<mode>.json); empty: no cache,
  // sampled every time.
  std::filesystem::path cache_dir;
  int threads = 0;                     // ACM sampling threads (0: all cores)
  std::uint64_t acm_samples = 20000;   // as `throwmap model acm`
  std::uint64_t acm_seed = 1;
};

// Derives every field (file: empty) or reads the profile JSON and derives what it lacks.
// InputError naming the file and field for malformed profiles, unknown links / joints,
// a foreign model_hash, a rest pose outside the limits or in collision.
RobotProfile load_robot_profile(const Model& model, const std::filesystem::path& file, const ProfileOptions& options);

// The profile as JSON (every field, derived ones included): what `model profile --out` writes.
std::string robot_profile_json(const RobotProfile& profile, const Model& model);

// The ACM for `mode`: the profile's file, else the shipped one beside the URDF, else the
// cached sample, else sampled now (and cached). `note` (optional) says which, for stderr.
AllowedCollisionMatrix profile_acm(const Model& model, const RobotProfile& profile, CollisionMode mode,
                                   const ProfileOptions& options, std::string* note = nullptr);

// The model with the profile's rest pose as its home pose (named_poses["home"]), so every
// default that starts from the home pose (map static joints, a plan's initial pose) uses it.
Model with_profile(Model model, const RobotProfile& profile);

// The arms found from the tree (see above), right first.
std::vector<ArmChain> derive_chains(const Model& model);
// The base a chain ending at `tip` starts from: the nearest branching ancestor (the root
// for a serial arm). InputError (field) when `tip` is not a link.
std::string derive_chain_base(const Model& model, const std::string& tip, const std::string& field = "chain_tip");

// The floor and support polygon of the feet at pose q; false when no foot has geometry.
bool derive_floor(const Model& model, const VecX& q, double* floor_z, std::vector<std::string>* feet,
                  std::vector<Eigen::Vector2d>* support_polygon);

// Default cache directory: $THROWMAP_CACHE_DIR, else $XDG_CACHE_HOME/throwmap, else
// $HOME/.cache/throwmap; empty when none is set.
std::filesystem::path default_cache_dir();

}  // namespace throwmap
