// Loading a URDF (urdfdom) with its meshes (assimp) into a constant Model.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "throwmap/proxy_source.hpp"

#include "throwmap/model.hpp"

namespace throwmap {

// A URDF <joint type="floating"> (a humanoid's base): kFix holds it at its <origin> as a
// fixed joint (recorded in Model::fixed_floating_joints, so callers can say so); kRefuse
// throws InputError naming the joint.
enum class FloatingBase { kFix, kRefuse };

struct ModelLoadOptions {
  FloatingBase floating_base = FloatingBase::kFix;
  // package://NAME/rest resolves to package_dirs[NAME]/rest when given, else to the
  // first ancestor directory of the URDF named NAME (or containing package.xml for NAME).
  std::map<std::string, std::filesystem::path> package_dirs;
  bool load_visual_meshes = true;
  bool load_collision_meshes = true;
  // Hold the robot at this link instead of the URDF's root (reroot(), at the home pose
  // after poses.json is read); empty: the URDF's root.
  std::string root_link;
  // Where the collision proxies come from (proxy_source.hpp); applied before root_link.
  // The library default keeps the URDF's own; the CLI and the server default to kAuto.
  ProxySource proxies = ProxySource::kPublished;
  int proxy_threads = 0;  // decomposition threads (<= 0: all cores)
  std::filesystem::path proxy_cache_dir;  // decomposed parts cached here (apply_proxy_source); empty: none
};

// A `poses.json` beside the URDF adds named configurations (Model::named_poses).
// Throws InputError naming the element (file, link, joint, mesh) on any problem:
// missing or unparsable file, unknown joint type, missing mesh, non-finite numbers,
// non-positive sizes, a second root, a closed loop.
Model load_model(const std::filesystem::path& urdf_path, const ModelLoadOptions& options = {});

// Same, from URDF text; relative mesh paths resolve against `base_dir`.
Model load_model_from_string(const std::string& urdf_xml, const std::filesystem::path& base_dir,
                             const ModelLoadOptions& options = {});

// The shipped Hubo KHR-4 model (assets/hubo_khr4/hubo_khr4.urdf).
std::filesystem::path default_assets_dir();
std::filesystem::path hubo_urdf_path();

}  // namespace throwmap
