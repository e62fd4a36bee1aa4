#include "throwmap/model.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace throwmap {

const char* to_string(JointType type) {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kFixed: return "fixed";
  }
  return "?";
}

const char* to_string(ShapeType type) {
  switch (type) {
    case ShapeType::kBox: return "box";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kMesh: return "mesh";
  }
  return "?";
}

std::optional<int> Model::find_link(const std::string& n) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> Model::find_joint(const std::string& n) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> Model::find_q(const std::string& joint_name) const {
  const auto j = find_joint(joint_name);
  if (!j || joints[*j].q_index < 0) return std::nullopt;
  return joints[*j].q_index;
}

VecX Model::home_configuration() const {
  const auto it = named_poses.find("home");
  return it == named_poses.end() ? zero_configuration() : it->second;
}

VecX Model::lower_limits() const {
  VecX v(nq());
  for (int i = 0; i < nq(); ++i) v[i] = q_joint(i).lower;
  return v;
}

VecX Model::upper_limits() const {
  VecX v(nq());
  for (int i = 0; i < nq(); ++i) v[i] = q_joint(i).upper;
  return v;
}

double Model::total_mass() const {
  double m = 0.0;
  for (const auto& l : links) m += l.inertial.mass;
  return m;
}

bool Model::within_limits(const VecX& q, double tol) const {
  if (q.size() != nq()) return false;
  for (int i = 0; i < nq(); ++i) {
    if (!std::isfinite(q[i])) return false;
    if (q[i] < q_joint(i).lower - tol || q[i] > q_joint(i).upper + tol) return false;
  }
  return true;
}

namespace {

// FNV-1a, 64 bit: stable across runs and platforms, enough to tell models apart.
struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= c[i];
      h *= 1099511628211ULL;
    }
  }
  void str(const std::string& s) {
    bytes(s.data(), s.size());
    bytes("\0", 1);
  }
  void num(double d) {
    if (d == 0.0) d = 0.0;  // +0 and -0 hash alike
    bytes(&d, sizeof d);
  }
  void i(std::int64_t v) { bytes(&v, sizeof v); }
  void iso(const Iso3& X) {
    for (int k = 0; k < 16; ++k) num(X.matrix().data()[k]);
  }
  void vec(const Vec3& v) {
    for (int k = 0; k < 3; ++k) num(v[k]);
  }
};

void hash_shape(Fnv& f, const Shape& s) {
  f.i(static_cast<int>(s.type));
  f.iso(s.X_LG);
  f.vec(s.half_extents);
  f.num(s.radius);
  f.num(s.length);
  if (s.mesh) {
    f.i(static_cast<std::int64_t>(s.mesh->vertices.size()));
    f.bytes(s.mesh->vertices.data(), s.mesh->vertices.size() * sizeof(Eigen::Vector3f));
    f.bytes(s.mesh->triangles.data(), s.mesh->triangles.size() * sizeof(Eigen::Vector3i));
  }
}

}  // namespace

std::uint64_t Model::hash() const {
  Fnv f;
  f.str(name);
  for (const auto& j : joints) {
    f.str(j.name);
    f.i(static_cast<int>(j.type));
    f.i(j.parent_link);
    f.i(j.child_link);
    f.iso(j.X_PJ);
    f.vec(j.axis);
    f.num(j.lower);
    f.num(j.upper);
    f.num(j.max_velocity);
    f.num(j.max_effort);
  }
  for (const auto& l : links) {
    f.str(l.name);
    f.num(l.inertial.mass);
    f.vec(l.inertial.p_LCom);
    for (int k = 0; k < 9; ++k) f.num(l.inertial.I_Com.data()[k]);
    f.i(static_cast<std::int64_t>(l.visuals.size()));
    for (const auto& s : l.visuals) hash_shape(f, s);
    f.i(static_cast<std::int64_t>(l.collisions.size()));
    for (const auto& s : l.collisions) hash_shape(f, s);
  }
  return f.h;
}

}  // namespace throwmap
