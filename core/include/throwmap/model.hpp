// The constant robot model: kinematic tree, joints, limits, links, geometry and inertias.
// Loaded once (see model_loader.hpp), then shared read-only by every thread; all
// per-query state lives in separate Data objects (KinematicsData, CollisionScratch, ...).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace throwmap {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Iso3 = Eigen::Isometry3d;
using VecX = Eigen::VectorXd;

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed };

const char* to_string(JointType type);

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;  // index into Model::links
  int child_link = -1;
  Iso3 X_PJ = Iso3::Identity();  // joint frame in the parent link frame (URDF <origin>)
  Vec3 axis = Vec3::UnitZ();     // unit axis in the joint (= child link) frame
  double lower = 0.0;            // position limits [rad or m]; +-inf for continuous
  double upper = 0.0;
  double max_velocity = 0.0;  // [rad/s or m/s], 0 when the URDF gives none
  double max_effort = 0.0;    // [N m or N], 0 when the URDF gives none
  int q_index = -1;           // index into the configuration vector, -1 for fixed joints

  bool movable() const { return type != JointType::kFixed; }
};

// Triangle mesh, vertices in the mesh file's own frame after the URDF scale is applied.
struct MeshData {
  std::string path;  // resolved absolute path it was loaded from
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

enum class ShapeType { kBox, kCylinder, kSphere, kMesh };

const char* to_string(ShapeType type);

struct Shape {
  ShapeType type = ShapeType::kBox;
  Iso3 X_LG = Iso3::Identity();            // geometry frame in the link frame
  Vec3 half_extents = Vec3::Zero();        // box
  double radius = 0.0;                     // cylinder (axis = geometry z) and sphere
  double length = 0.0;                     // cylinder, full length
  std::shared_ptr<const MeshData> mesh;    // kMesh
};

struct Inertial {
  double mass = 0.0;
  Vec3 p_LCom = Vec3::Zero();     // centre of mass in the link frame
  Mat3 I_Com = Mat3::Zero();      // rotational inertia about the COM, link-frame axes
};

struct Link {
  std::string name;
  int parent_joint = -1;  // index into Model::joints, -1 for the root
  int parent_link = -1;   // shortcut: Model::joints[parent_joint].parent_link
  std::vector<int> child_joints;
  Inertial inertial;
  std::vector<Shape> visuals;     // render shells ("mesh" collision mode)
  std::vector<Shape> collisions;  // proxies ("proxy" collision mode)
};

struct Model {
  std::string name;
  std::string source_path;  // the URDF file
  // Links in topological order: every parent precedes its children; links[0] is the root.
  std::vector<Link> links;
  std::vector<Joint> joints;
  // Movable joints in configuration order: q[i] belongs to joints[q_joints[i]].
  std::vector<int> q_joints;

  int nq() const { return static_cast<int>(q_joints.size()); }
  std::optional<int> find_link(const std::string& name) const;
  std::optional<int> find_joint(const std::string& name) const;
  // Index into q of the movable joint `name`; nullopt for unknown or fixed joints.
  std::optional<int> find_q(const std::string& joint_name) const;
  const Joint& q_joint(int qi) const { return joints[q_joints[qi]]; }

  // URDF floating joints loaded as fixed joints at their origin (ModelLoadOptions::floating_base).
  std::vector<std::string> fixed_floating_joints;
  // Where the collision shapes came from: "published" (the URDF's) or "decomposed"
  // (apply_proxy_source, proxy_source.hpp); the shapes themselves are in hash().
  std::string proxies = "published";

  // Set by reroot() (model_reroot.hpp): the link the robot is held at, and hash() of the
  // tree before it. Re-rooting moves no link relative to another, so an allowed-collision
  // matrix sampled for that tree holds for this one: collision_hash() is its hash.
  std::string reroot_link;
  std::uint64_t loaded_hash = 0;
  std::uint64_t collision_hash() const { return loaded_hash != 0 ? loaded_hash : hash(); }

  // Named configurations from the `poses.json` beside the URDF (like SRDF group states);
  // not part of hash(): they change no geometry.
  std::map<std::string, VecX> named_poses;

  VecX zero_configuration() const { return VecX::Zero(nq()); }
  // The rest pose every default starts from (static joints of a map, a plan's initial
  // pose): named_poses["home"] when the model has one, else the zero pose.
  VecX home_configuration() const;
  // Joint limits in q order (continuous joints: -inf, +inf).
  VecX lower_limits() const;
  VecX upper_limits() const;
  double total_mass() const;
  // True when q has the right size, is finite, and lies within the limits (+tol).
  bool within_limits(const VecX& q, double tol = 1e-9) const;

  // FNV-1a hash over kinematics, limits, inertias and geometry (mesh vertices included):
  // a cache built for one model is never reused for another.
  std::uint64_t hash() const;
};

}  // namespace throwmap
