// The Sparse Reachable Map (paper section II-B): end-effector positions reached by
// uniform random samples of the active joints that are free of self-collision, with the
// joint values that reach them. Static joints hold one value for the whole map.
//
// Sample i draws its joints from SampleRng(seed, i), so a map depends on the request
// only, never on the thread count. Positions are stored in the chain's base frame (B)
// as float, joint values as float; a sample's configuration is rounded to float
// *before* it is checked, so the stored values are exactly the checked ones.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "throwmap/chain.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

inline constexpr std::uint64_t kMaxSrmSamples = 50'000'000;
inline constexpr std::size_t kMaxSrmActiveJoints = 64;
// Bumped whenever the sampler would produce a different map for the same request
// (part of the cache key, unlike the tool version).
inline constexpr std::uint32_t kSrmSamplerVersion = 1;

// What the caller asks for; canonicalised into an SrmHeader by make_srm_header().
struct SrmRequest {
  std::string chain_base;                    // link names
  std::string chain_tip;
  Vec3 p_TE = Vec3::Zero();                  // end-effector point in the tip link frame
  std::vector<std::string> active_joints;    // empty: every movable joint of the chain
  std::map<std::string, double> static_values;  // other movable joints; unlisted ones hold the home pose
  std::uint64_t samples = 0;                 // configurations drawn, 1..kMaxSrmSamples
  std::uint64_t seed = 0;
};

struct SrmActiveJoint {
  std::string name;
  double lower = 0.0;  // the sampled range (continuous joints: [-pi, pi])
  double upper = 0.0;
  bool operator==(const SrmActiveJoint&) const = default;
};

struct SrmStaticJoint {
  std::string name;
  double value = 0.0;
  bool operator==(const SrmStaticJoint&) const = default;
};

// The canonical request plus provenance: everything a map depends on. Equal headers
// (ignoring tool_version) mean equal maps.
struct SrmHeader {
  std::string tool_version;      // provenance only, not part of the key
  std::string model_name;
  std::uint64_t model_hash = 0;  // Model::hash(): kinematics, limits, geometry
  std::uint64_t acm_hash = 0;    // hash of the world's checked link pairs (by name)
  std::string chain_base;
  std::string chain_tip;
  Vec3 p_TE = Vec3::Zero();
  std::vector<SrmActiveJoint> active;      // sampling order = storage order
  std::vector<SrmStaticJoint> static_joints;  // every other movable joint, model q order
  std::uint64_t seed = 0;
  std::uint64_t samples = 0;
  CollisionMode mode = CollisionMode::kProxy;
  double inflation = 0.0;
  double margin = 0.0;
  MeshProxyFit mesh_fit = MeshProxyFit::kConvexHull;
  std::uint32_t sampler_version = kSrmSamplerVersion;

  std::size_t dof() const { return active.size(); }
  // Same map, whatever tool wrote it.
  bool same_request(const SrmHeader& other) const;
  // FNV-1a over the canonical fields (model hash included): the cache key.
  std::uint64_t request_key() const;
};

struct SparseReachableMap {
  SrmHeader header;
  std::uint64_t rejected_collision = 0;  // samples drawn but in self-collision
  std::vector<float> p_BE;               // 3 per kept sample: end-effector in the base frame [m]
  std::vector<float> q_active;           // dof() per kept sample, header.active order

  std::size_t size() const { return p_BE.size() / 3; }
  std::uint64_t tried() const { return header.samples; }
  Eigen::Vector3f point(std::size_t i) const { return {p_BE[3 * i], p_BE[3 * i + 1], p_BE[3 * i + 2]}; }
  const float* joints(std::size_t i) const { return q_active.data() + i * header.dof(); }
  // Heap bytes of the sample arrays.
  std::size_t memory_bytes() const { return (p_BE.capacity() + q_active.capacity()) * sizeof(float); }
  bool operator==(const SparseReachableMap& o) const {
    return header.same_request(o.header) && rejected_collision == o.rejected_collision && p_BE == o.p_BE &&
           q_active == o.q_active;
  }
};

struct SrmStats {
  std::uint64_t tried = 0;
  std::uint64_t kept = 0;
  std::uint64_t rejected_collision = 0;
  double seconds = 0.0;  // wall time of the sampling
  int threads = 0;
  double kept_per_second() const { return seconds > 0 ? static_cast<double>(kept) / seconds : 0.0; }
};

// Validates the request against the world's model (InputError naming the field:
// "chain_base", "active_joints", "static_values", "samples", ...) and fills in defaults.
SrmHeader make_srm_header(const CollisionWorld& world, const SrmRequest& request);

// A header bound to a model: names resolved to indices once.
struct SrmBinding {
  Chain chain;
  std::vector<int> active_q;  // q index of each active joint
  VecX q_template;            // static values; active entries 0
};
// InputError when the model's hash differs from the header's or a name is unknown.
SrmBinding bind_srm(const Model& model, const SrmHeader& header);
// Full configuration of a stored sample.
VecX srm_configuration(const SrmBinding& binding, const float* q_active);
// End-effector pose X_BE (orientation of the tip link) of a stored sample, by FK.
Iso3 srm_end_effector_pose(const Model& model, const SrmBinding& binding, const float* q_active,
                           KinematicsData& data);
// End-effector position in the base frame from updated kinematics.
Vec3 srm_point_in_base(const SrmBinding& binding, const KinematicsData& data);

// A self-collision test owned by one thread. The sampler calls is_free() with the
// configuration of each sample; it may leave the kinematics of q in kinematics()
// (a null pointer, or data whose q_last differs, makes the sampler do its own FK).
class SrmChecker {
 public:
  virtual ~SrmChecker() = default;
  virtual bool is_free(const VecX& q) = 0;
  virtual const KinematicsData* kinematics() const { return nullptr; }
};
using SrmCheckerFactory = std::function<std::unique_ptr<SrmChecker>()>;

struct SrmBuildOptions {
  int threads = 0;  // <= 0: all cores
  // Called on the calling thread about 10 times a second, and once at the end.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

// Samples the map with the world's checker (one CollisionScratch per thread).
SparseReachableMap build_srm(const CollisionWorld& world, const SrmRequest& request,
                             const SrmBuildOptions& options = {}, SrmStats* stats = nullptr);
// Same sampler, any checker (e.g. FCL, for comparison); `header` from make_srm_header.
SparseReachableMap build_srm(const Model& model, const SrmHeader& header, const SrmCheckerFactory& checker,
                             const SrmBuildOptions& options = {}, SrmStats* stats = nullptr);

// The configuration sample `index` of the header's stream draws, rounded to float and
// kept inside the limits (what build_srm checks), written into the active entries of q.
void srm_draw_sample(const SrmHeader& header, const SrmBinding& binding, std::uint64_t index, VecX& q,
                     float* q_active_out);

// Cross-section (the paper's Fig. 2): indices of samples whose coordinate `axis`
// (0 = x, 1 = y, 2 = z, base frame) lies in [lo, hi], ascending.
std::vector<std::uint32_t> srm_slice(const SparseReachableMap& map, int axis, double lo, double hi);

}  // namespace throwmap
