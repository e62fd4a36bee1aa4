#include "throwmap/robot_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "throwmap/acm_sampler.hpp"
#include "throwmap/atomic_file.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/random.hpp"

namespace throwmap {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kFootBand = 0.02;      // feet: leaves within this of the lowest leaf [m]
constexpr double kSupportBand = 0.01;   // support polygon: geometry within this of the floor [m]
constexpr int kMinArmJoints = 4;        // a limb has at least this many movable joints
constexpr int kRestSearchDraws = 4000;  // rest pose search: bounded

// Points of a link's collision geometry in W (box corners, cylinder rims, sphere poles and
// equator, mesh vertices): enough for lowest points and support polygons.
void collision_points(const Model& model, int link, const Iso3& X_WL, std::vector<Vec3>& out) {
  for (const Shape& s : model.links[static_cast<std::size_t>(link)].collisions) {
    const Iso3 X_WG = X_WL * s.X_LG;
    switch (s.type) {
      case ShapeType::kBox:
        for (int k = 0; k < 8; ++k)
          out.push_back(X_WG * Vec3((k & 1 ? 1 : -1) * s.half_extents.x(), (k & 2 ? 1 : -1) * s.half_extents.y(),
                                    (k & 4 ? 1 : -1) * s.half_extents.z()));
        break;
      case ShapeType::kCylinder:
        for (int k = 0; k < 64; ++k) {
          const double a = 2.0 * M_PI * (k % 32) / 32.0;
          out.push_back(X_WG * Vec3(s.radius * std::cos(a), s.radius * std::sin(a), (k < 32 ? -0.5 : 0.5) * s.length));
        }
        break;
      case ShapeType::kSphere:
        // The lowest point of a sphere is straight below its centre whatever the rotation.
        out.push_back(X_WG.translation() - Vec3(0, 0, s.radius));
        for (int k = 0; k < 16; ++k) {
          const double a = 2.0 * M_PI * k / 16.0;
          out.push_back(X_WG.translation() + s.radius * Vec3(std::cos(a), std::sin(a), 0));
        }
        break;
      case ShapeType::kMesh:
        if (s.mesh)
          for (const Eigen::Vector3f& v : s.mesh->vertices) out.push_back(X_WG * v.cast<double>());
        break;
    }
  }
}

// A leaf link, walked up past links without collision geometry (a grasp frame, a hand
// with only a visual) to the first with some; -1 when none has.
int leaf_geometry_link(const Model& model, int leaf) {
  for (int l = leaf; l >= 0; l = model.links[static_cast<std::size_t>(l)].parent_link)
    if (!model.links[static_cast<std::size_t>(l)].collisions.empty()) return l;
  return -1;
}

std::vector<int> leaves(const Model& model) {
  std::vector<int> out;
  for (std::size_t l = 1; l < model.links.size(); ++l)
    if (model.links[l].child_joints.empty()) out.push_back(static_cast<int>(l));
  return out;
}

// The nearest ancestor of `link` with more than one child joint (the root for a serial
// chain), and the number of movable joints between it and `link`.
int branch_ancestor(const Model& model, int link, int* movable) {
  int n = 0;
  int l = link;
  while (model.links[static_cast<std::size_t>(l)].parent_link >= 0) {
    const Link& L = model.links[static_cast<std::size_t>(l)];
    if (model.joints[static_cast<std::size_t>(L.parent_joint)].movable()) ++n;
    const int p = L.parent_link;
    if (model.links[static_cast<std::size_t>(p)].child_joints.size() > 1) {
      l = p;
      break;
    }
    l = p;
  }
  if (movable) *movable = n;
  return l;
}

std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> p) {
  // Andrew's monotone chain; counter-clockwise, no repeated first point.
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// q indices of the movable joints between links a and b and their common ancestor.
std::vector<int> joints_between(const Model& model, int a, int b) {
  std::set<int> above_a;
  for (int l = a; l >= 0; l = model.links[static_cast<std::size_t>(l)].parent_link) above_a.insert(l);
  int common = b;
  while (common >= 0 && !above_a.count(common)) common = model.links[static_cast<std::size_t>(common)].parent_link;
  std::vector<int> out;
  for (int from : {a, b})
    for (int l = from; l >= 0 && l != common; l = model.links[static_cast<std::size_t>(l)].parent_link) {
      const Joint& j = model.joints[static_cast<std::size_t>(model.links[static_cast<std::size_t>(l)].parent_joint)];
      if (j.movable()) out.push_back(j.q_index);
    }
  std::sort(out.begin(), out.end());
  return out;
}

double round_micrometre(double z) { return std::round(z * 1e6) / 1e6; }

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), "cannot open the robot profile");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ActuatorLimits derive_actuators(const Model& model, std::string* source, std::vector<std::string>& warnings) {
  ActuatorLimits a = default_actuator_limits(model);
  *source = a.sidecar_path.empty() ? "urdf" : a.sidecar_path;
  std::vector<std::string> no_speed, no_torque;
  for (int i = 0; i < model.nq(); ++i) {
    if (!(a.max_velocity[i] > 0)) {
      a.max_velocity[i] = kDefaultVelocity;
      no_speed.push_back(model.q_joint(i).name);
    }
    if (!(a.max_torque[i] > 0)) {
      a.max_torque[i] = kDefaultEffort;
      no_torque.push_back(model.q_joint(i).name);
    }
  }
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size() && i < 6; ++i) s += (i ? ", " : "") + v[i];
    if (v.size() > 6) s += ", ... (" + std::to_string(v.size()) + " joints)";
    return s;
  };
  if (!no_speed.empty())
    warnings.push_back("no velocity limit in the URDF for " + list(no_speed) + ": the stated default " +
                       std::to_string(kDefaultVelocity) + " rad/s is used (set it in the profile's actuators)");
  if (!no_torque.empty())
    warnings.push_back("no effort limit in the URDF for " + list(no_torque) + ": the stated default " +
                       std::to_string(kDefaultEffort) + " N m is used (set it in the profile's actuators)");
  return a;
}

json actuators_to_json(const ActuatorLimits& a, const Model& model) {
  json joints = json::object();
  for (int i = 0; i < model.nq(); ++i) {
    json j = {{"max_velocity_rad_s", a.max_velocity[i]}, {"max_torque_Nm", a.max_torque[i]}};
    auto opt = [&](const char* key, const VecX& v) {
      if (v.size() > i && v[i] > 0) j[key] = v[i];
    };
    opt("continuous_torque_Nm", a.continuous_torque);
    opt("reduction", a.reduction);
    opt("rotor_inertia_kgm2", a.rotor_inertia);
    opt("shutdown_torque_Nm", a.shutdown_torque);
    opt("max_acceleration_rad_s2", a.caps.max_acceleration);
    opt("cap_velocity_rad_s", a.caps.max_velocity);
    joints[model.q_joint(i).name] = j;
  }
  json out = {{"joints", joints}};
  if (a.shutdown_window_s > 0) out["shutdown_window_s"] = a.shutdown_window_s;
  if (!a.caps.name.empty() || !a.caps.source.empty())
    out["caps_profile"] = {{"name", a.caps.name}, {"source", a.caps.source}};
  return out;
}

fs::path acm_cache_path(const Model& model, CollisionMode mode, const fs::path& dir) {
  return dir / "acm" / (hash_to_hex(model.collision_hash()) + "-" + to_string(mode) + ".json");
}

}  // namespace

std::optional<ArmChain> RobotProfile::chain_for_tip(const std::string& tip) const {
  for (const ArmChain& c : chains)
    if (tip.empty() || c.tip == tip) return c;
  return std::nullopt;
}

fs::path default_cache_dir() {
  if (const char* d = std::getenv("THROWMAP_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return fs::path(d) / "throwmap";
  if (const char* d = std::getenv("HOME"); d && *d) return fs::path(d) / ".cache" / "throwmap";
  return {};
}

bool derive_floor(const Model& model, const VecX& q, double* floor_z, std::vector<std::string>* feet,
                  std::vector<Eigen::Vector2d>* support_polygon) {
  KinematicsData kin(model);
  forward_kinematics(model, q, kin);
  struct Leaf {
    int link;
    double low;
    std::vector<Vec3> points;
  };
  std::vector<Leaf> found;
  std::set<int> seen;
  for (int leaf : leaves(model)) {
    const int g = leaf_geometry_link(model, leaf);
    if (g < 0 || !seen.insert(g).second) continue;
    Leaf L{g, std::numeric_limits<double>::infinity(), {}};
    collision_points(model, g, kin.X_WL[static_cast<std::size_t>(g)], L.points);
    for (const Vec3& p : L.points) L.low = std::min(L.low, p.z());
    if (!L.points.empty()) found.push_back(std::move(L));
  }
  if (found.empty()) return false;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Leaf& L : found) lowest = std::min(lowest, L.low);
  std::vector<Eigen::Vector2d> xy;
  feet->clear();
  for (const Leaf& L : found) {
    if (L.low > lowest + kFootBand) continue;
    feet->push_back(model.links[static_cast<std::size_t>(L.link)].name);
    for (const Vec3& p : L.points)
      if (p.z() <= lowest + kSupportBand) xy.emplace_back(p.x(), p.y());
  }
  *floor_z = round_micrometre(lowest);
  *support_polygon = convex_hull_2d(std::move(xy));
  return true;
}

std::string derive_chain_base(const Model& model, const std::string& tip, const std::string& field) {
  const auto t = model.find_link(tip);
  if (!t) throw InputError(field, "'" + tip + "' is not a link of the model");
  if (*t == 0) throw InputError(field, "'" + tip + "' is the root link; a chain needs movable joints below its base");
  return model.links[static_cast<std::size_t>(branch_ancestor(model, *t, nullptr))].name;
}

std::vector<ArmChain> derive_chains(const Model& model) {
  double floor_found = 0;
  std::vector<std::string> feet;
  std::vector<Eigen::Vector2d> poly;
  derive_floor(model, model.home_configuration(), &floor_found, &feet, &poly);
  KinematicsData kin(model);
  forward_kinematics(model, model.home_configuration(), kin);
  std::vector<std::pair<double, ArmChain>> arms;  // (y of the shoulder in the base frame, chain)
  for (int leaf : leaves(model)) {
    int movable = 0;
    const int base = branch_ancestor(model, leaf, &movable);
    if (movable < kMinArmJoints) continue;
    const int g = leaf_geometry_link(model, leaf);
    if (g >= 0 && std::find(feet.begin(), feet.end(), model.links[static_cast<std::size_t>(g)].name) != feet.end())
      continue;
    // The first movable joint below the base: its side in the base frame names the arm.
    int first = leaf;
    for (int l = leaf; l != base; l = model.links[static_cast<std::size_t>(l)].parent_link) first = l;
    const Vec3 p_B = kin.X_WL[static_cast<std::size_t>(base)].inverse() * kin.X_WL[static_cast<std::size_t>(first)].translation();
    arms.push_back({p_B.y(), ArmChain{p_B.y() < 0 ? "right" : "left", model.links[static_cast<std::size_t>(base)].name,
                                      model.links[static_cast<std::size_t>(leaf)].name}});
  }
  std::stable_sort(arms.begin(), arms.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ArmChain> out;
  std::set<std::string> names;
  for (auto& entry : arms) {
    ArmChain& c = entry.second;
    // Two arms on one side (unusual): number them.
    if (!names.insert(c.name).second) c.name += "_" + std::to_string(out.size());
    out.push_back(c);
  }
  return out;
}

AllowedCollisionMatrix profile_acm(const Model& model, const RobotProfile& profile, CollisionMode mode,
                                   const ProfileOptions& options, std::string* note) {
  auto say = [&](const std::string& s) {
    if (note) *note = s;
  };
  if (!profile.acm_path.empty()) {
    AllowedCollisionMatrix acm = load_acm(model, profile.acm_path, model.collision_hash());
    if (!acm.mode.empty() && acm.mode != to_string(mode))
      say("the profile's ACM " + profile.acm_path + " was sampled in " + acm.mode + " mode, used for " + to_string(mode));
    return acm;
  }
  if (mode == CollisionMode::kProxy && profile.proxy_acm) return *profile.proxy_acm;
  std::string why;
  if (auto acm = try_load_default_acm(model, why, mode)) return *acm;
  CollisionOptions co;
  co.mode = mode;
  if (!options.cache_dir.empty()) {
    const fs::path p = acm_cache_path(model, mode, options.cache_dir);
    if (fs::exists(p)) {
      try {
        AllowedCollisionMatrix acm = load_acm(model, p, model.collision_hash());
        if (acm.mode == to_string(mode) && acm.inflation == co.inflation && acm.samples == options.acm_samples &&
            acm.seed == options.acm_seed)
          return acm;
      } catch (const InputError&) {
        // A damaged cache entry is sampled again and replaced.
      }
    }
  }
  AllowedCollisionMatrix acm = sample_acm(model, co, options.acm_samples, options.acm_seed, options.threads);
  std::string where = "not cached (no cache directory)";
  if (!options.cache_dir.empty()) {
    const fs::path p = acm_cache_path(model, mode, options.cache_dir);
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw InputError("cache_dir", "cannot create '" + p.parent_path().string() + "': " + ec.message());
    write_file_atomic(p, acm_to_json(acm, model), "cache_dir");
    where = "cached in " + p.string();
  }
  say("no ACM beside the URDF for " + std::string(to_string(mode)) + " mode (" + why + "): sampled " +
      std::to_string(options.acm_samples) + " configurations (seed " + std::to_string(options.acm_seed) + "), " + where);
  return acm;
}

Model with_profile(Model model, const RobotProfile& profile) {
  if (profile.rest.size() == model.nq()) model.named_poses["home"] = profile.rest;
  return model;
}

RobotProfile load_robot_profile(const Model& model, const fs::path& file, const ProfileOptions& options) {
  RobotProfile p;
  p.model_name = model.name;
  p.model_hash = model.hash();
  json j = json::object();
  const std::string where = file.empty() ? std::string("profile") : file.string();
  if (!file.empty()) {
    p.path = file.string();
    try {
      j = json::parse(read_text(file));
    } catch (const json::exception& e) {
      throw InputError(where, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw InputError(where, "must be a JSON object");
  }
  static const std::set<std::string> kKnown = {"format", "version", "model", "model_hash", "chains", "rest_pose",
                                               "rest_source", "floor_z", "floor_source", "feet", "support_polygon",
                                               "actuators", "actuators_source", "acm", "warnings"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!kKnown.count(it.key())) throw InputError(where + " " + it.key(), "unknown profile field");
  auto field = [&](const char* k) { return where + " " + k; };
  if (j.contains("model_hash")) {
    if (!j["model_hash"].is_string()) throw InputError(field("model_hash"), "must be a hex string");
    if (j["model_hash"].get<std::string>() != hash_to_hex(p.model_hash))
      p.warnings.push_back("the profile was written for model hash " + j["model_hash"].get<std::string>() +
                           ", this model's is " + hash_to_hex(p.model_hash) + " (the URDF changed?)");
  }

  // Chains.
  if (j.contains("chains")) {
    const json& c = j["chains"];
    if (!c.is_array()) throw InputError(field("chains"), "must be an array of {name, base, tip}");
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string f = field("chains") + "[" + std::to_string(i) + "]";
      if (!c[i].is_object() || !c[i].contains("tip") || !c[i]["tip"].is_string())
        throw InputError(f, "needs a string 'tip'");
      ArmChain a;
      a.tip = c[i]["tip"].get<std::string>();
      if (!model.find_link(a.tip)) throw InputError(f + ".tip", "'" + a.tip + "' is not a link of the model");
      if (c[i].contains("base")) {
        if (!c[i]["base"].is_string()) throw InputError(f + ".base", "must be a link name");
        a.base = c[i]["base"].get<std::string>();
        if (!model.find_link(a.base)) throw InputError(f + ".base", "'" + a.base + "' is not a link of the model");
      } else {
        a.base = derive_chain_base(model, a.tip, f + ".tip");
      }
      a.name = c[i].contains("name") && c[i]["name"].is_string() ? c[i]["name"].get<std::string>() : a.tip;
      p.chains.push_back(a);
    }
  } else {
    p.chains = derive_chains(model);
    if (p.chains.empty())
      p.warnings.push_back("no arm found in the tree (a leaf >= 4 movable joints from a branch that is not a foot): "
                           "give --chain-tip");
  }

  // Actuators.
  if (j.contains("actuators")) {
    p.actuators = actuator_limits_from_json(model, j["actuators"], field("actuators"));
    p.actuators_source = "profile";
    for (int i = 0; i < model.nq(); ++i)
      if (!(p.actuators.max_velocity[i] > 0) || !(p.actuators.max_torque[i] > 0))
        p.warnings.push_back("joint '" + model.q_joint(i).name + "' has no velocity or torque limit in the profile");
  } else {
    p.actuators = derive_actuators(model, &p.actuators_source, p.warnings);
  }

  // ACM file (relative to the profile).
  if (j.contains("acm")) {
    if (!j["acm"].is_string()) throw InputError(field("acm"), "must be a file name");
    fs::path a = j["acm"].get<std::string>();
    if (a.is_relative()) a = file.parent_path() / a;
    p.acm_path = a.string();
  }

  // Rest pose.
  if (j.contains("rest_pose")) {
    const json& r = j["rest_pose"];
    if (!r.is_object()) throw InputError(field("rest_pose"), "must be an object {joint: value}");
    p.rest = model.zero_configuration();
    for (auto it = r.begin(); it != r.end(); ++it) {
      const auto qi = model.find_q(it.key());
      if (!qi) throw InputError(field("rest_pose") + "." + it.key(), "not a movable joint of the model");
      if (!it.value().is_number() || !std::isfinite(it.value().get<double>()))
        throw InputError(field("rest_pose") + "." + it.key(), "must be a finite number");
      p.rest[*qi] = it.value().get<double>();
    }
    if (!model.within_limits(p.rest)) throw InputError(field("rest_pose"), "outside the joint limits");
    p.rest_source = "profile";
  } else {
    p.rest = model.home_configuration();
    p.rest_source = model.named_poses.count("home") ? "home" : "zero";
  }
  {
    std::string note;
    p.proxy_acm = profile_acm(model, p, CollisionMode::kProxy, options, &note);
    if (!note.empty()) p.notes.push_back(note);
    const CollisionWorld world(model, CollisionOptions{}, *p.proxy_acm);
    CollisionScratch scratch(world);
    if (!world.is_free(p.rest, scratch)) {
      if (p.rest_source == "profile") throw InputError(field("rest_pose"), "in self-collision (proxy mode)");
      const VecX start = p.rest;
      const VecX lo = model.lower_limits(), hi = model.upper_limits();
      // Only the joints between a colliding pair and their common ancestor move: pair by
      // pair (the arms apart), each fixed by the smallest perturbation of its own joints
      // that frees it without touching anything new; then, if pairs interact, all together.
      auto pairs_of = [&](const VecX& q) {
        std::set<std::pair<int, int>> out;
        for (const LinkPairContact& c : world.check(q, scratch).contacts) out.insert({c.link_a, c.link_b});
        return out;
      };
      auto perturb = [&](const VecX& from, const std::vector<int>& joints, int i) {
        SampleRng rng(1, static_cast<std::uint64_t>(i));
        const double radius = 0.02 + 0.48 * i / (kRestSearchDraws - 1);
        VecX q = from;
        for (int k : joints) q[k] = std::clamp(from[k] + rng.uniform(-radius, radius), lo[k], hi[k]);
        return q;
      };
      const std::set<std::pair<int, int>> colliding = pairs_of(start);
      std::vector<int> moving;
      VecX q = start;
      for (const auto& [a, b] : colliding) {
        const std::vector<int> joints = joints_between(model, a, b);
        moving.insert(moving.end(), joints.begin(), joints.end());
        std::set<std::pair<int, int>> now = pairs_of(q);
        if (!now.count({a, b})) continue;
        for (int i = 0; i < kRestSearchDraws && !joints.empty(); ++i) {
          const VecX trial = perturb(q, joints, i);
          const std::set<std::pair<int, int>> after = pairs_of(trial);
          if (after.count({a, b})) continue;
          if (std::includes(now.begin(), now.end(), after.begin(), after.end())) {
            q = trial;
            break;
          }
        }
      }
      std::sort(moving.begin(), moving.end());
      moving.erase(std::unique(moving.begin(), moving.end()), moving.end());
      bool found = world.is_free(q, scratch);
      if (found) p.rest = q;
      for (int i = 0; i < kRestSearchDraws && !found && !moving.empty(); ++i) {
        const VecX trial = perturb(start, moving, i);
        if (world.is_free(trial, scratch)) {
          p.rest = trial;
          found = true;
        }
      }
      if (found) {
        // Back toward the home pose along the segment to the free pose found: the least
        // free fraction t (bisection), then half as far again for clearance.
        const VecX step = p.rest - start;
        double t_lo = 0.0, t_hi = 1.0;
        for (int k = 0; k < 20; ++k) {
          const double t = 0.5 * (t_lo + t_hi);
          (world.is_free(start + t * step, scratch) ? t_hi : t_lo) = t;
        }
        const VecX closer = start + std::min(1.0, 1.5 * t_hi) * step;
        if (world.is_free(closer, scratch)) p.rest = closer;
      }
      if (!found)
        throw InputError("rest_pose", "the " + p.rest_source + " pose is in self-collision and no free pose within 0.5 rad "
                                      "of it was found: give rest_pose in the profile (or an ACM)");
      p.warnings.push_back("the " + p.rest_source + " pose is in self-collision (proxy mode): the rest pose is the first "
                           "free pose of a search around it");
      p.rest_source = "search";
    }
  }

  // Floor and support polygon, at the rest pose.
  double floor_found = 0;
  const bool have_feet = derive_floor(model, p.rest, &floor_found, &p.feet, &p.support_polygon);
  if (j.contains("floor_z")) {
    if (!j["floor_z"].is_number() || !std::isfinite(j["floor_z"].get<double>()))
      throw InputError(field("floor_z"), "must be a finite number [m]");
    p.floor_z = j["floor_z"].get<double>();
    p.floor_source = "profile";
  } else if (have_feet) {
    p.floor_z = floor_found;
    p.floor_source = "feet";
  } else {
    throw InputError("floor_z", "no link has collision geometry to stand on: give floor_z in the profile");
  }
  if (j.contains("support_polygon")) {
    const json& s = j["support_polygon"];
    if (!s.is_array()) throw InputError(field("support_polygon"), "must be an array of [x, y]");
    p.support_polygon.clear();
    for (const json& v : s) {
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
        throw InputError(field("support_polygon"), "must be an array of [x, y]");
      p.support_polygon.emplace_back(v[0].get<double>(), v[1].get<double>());
    }
  }
  return p;
}

std::string robot_profile_json(const RobotProfile& p, const Model& model) {
  nlohmann::ordered_json j;
  j["format"] = "throwmap-robot-profile";
  j["version"] = 1;
  j["model"] = model.name;
  j["model_hash"] = hash_to_hex(model.hash());
  nlohmann::ordered_json chains = nlohmann::ordered_json::array();
  for (const ArmChain& c : p.chains) chains.push_back({{"name", c.name}, {"base", c.base}, {"tip", c.tip}});
  j["chains"] = chains;
  nlohmann::ordered_json rest = nlohmann::ordered_json::object();
  for (int i = 0; i < model.nq() && i < p.rest.size(); ++i) rest[model.q_joint(i).name] = p.rest[i];
  j["rest_pose"] = rest;
  j["rest_source"] = p.rest_source;
  j["floor_z"] = p.floor_z;
  j["floor_source"] = p.floor_source;
  j["feet"] = p.feet;
  nlohmann::ordered_json poly = nlohmann::ordered_json::array();
  for (const auto& v : p.support_polygon) poly.push_back({v.x(), v.y()});
  j["support_polygon"] = poly;
  j["actuators"] = nlohmann::ordered_json::parse(actuators_to_json(p.actuators, model).dump());
  j["actuators_source"] = p.actuators_source;
  if (!p.acm_path.empty()) j["acm"] = fs::absolute(p.acm_path).lexically_normal().string();
  j["warnings"] = p.warnings;
  return j.dump(2) + "\n";
}

}  // namespace throwmap
