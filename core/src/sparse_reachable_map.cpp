#include "throwmap/sparse_reachable_map.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <numbers>
#include <set>
#include <thread>

#include "srm_detail.hpp"
#include "throwmap/error.hpp"
#include "throwmap/random.hpp"

namespace throwmap {

namespace {

std::uint64_t checked_pairs_hash(const CollisionWorld& world) {
  srm_detail::Fnv f;
  const Model& model = world.model();
  f.u64(world.checked_pairs().size());
  for (const auto& [a, b] : world.checked_pairs()) {
    f.str(model.links[static_cast<std::size_t>(a)].name);
    f.str(model.links[static_cast<std::size_t>(b)].name);
  }
  return f.h;
}

// The range a joint is sampled in.
std::pair<double, double> sample_range(const Joint& joint) {
  if (joint.type == JointType::kContinuous) return {-std::numbers::pi, std::numbers::pi};
  return {joint.lower, joint.upper};
}

const Joint& movable_joint(const Model& model, const std::string& name, const std::string& field) {
  const auto j = model.find_joint(name);
  if (!j) throw InputError(field, "unknown joint '" + name + "'");
  const Joint& joint = model.joints[static_cast<std::size_t>(*j)];
  if (!joint.movable()) throw InputError(field, "joint '" + name + "' is fixed");
  return joint;
}

}  // namespace

bool SrmHeader::same_request(const SrmHeader& o) const {
  return model_name == o.model_name && model_hash == o.model_hash && acm_hash == o.acm_hash &&
         chain_base == o.chain_base && chain_tip == o.chain_tip && p_TE == o.p_TE && active == o.active &&
         static_joints == o.static_joints && seed == o.seed && samples == o.samples && mode == o.mode &&
         inflation == o.inflation && margin == o.margin && mesh_fit == o.mesh_fit &&
         sampler_version == o.sampler_version;
}

std::uint64_t SrmHeader::request_key() const {
  srm_detail::Fnv f;
  f.str("throwmap-srm-request");
  f.u64(sampler_version);
  f.str(model_name);
  f.u64(model_hash);
  f.u64(acm_hash);
  f.str(chain_base);
  f.str(chain_tip);
  for (int k = 0; k < 3; ++k) f.f64(p_TE[k]);
  f.u64(active.size());
  for (const auto& a : active) {
    f.str(a.name);
    f.f64(a.lower);
    f.f64(a.upper);
  }
  f.u64(static_joints.size());
  for (const auto& s : static_joints) {
    f.str(s.name);
    f.f64(s.value);
  }
  f.u64(seed);
  f.u64(samples);
  f.u64(static_cast<std::uint64_t>(mode));
  f.f64(inflation);
  f.f64(margin);
  f.u64(static_cast<std::uint64_t>(mesh_fit));
  return f.h;
}

SrmHeader make_srm_header(const CollisionWorld& world, const SrmRequest& request) {
  const Model& model = world.model();
  if (!model.find_link(request.chain_base))
    throw InputError("chain_base", "unknown link '" + request.chain_base + "'");
  if (!model.find_link(request.chain_tip)) throw InputError("chain_tip", "unknown link '" + request.chain_tip + "'");
  if (!request.p_TE.allFinite()) throw InputError("p_TE", "end-effector point must be finite");
  Chain chain;
  try {
    chain = make_chain(model, request.chain_base, request.chain_tip, request.p_TE);
  } catch (const InputError& e) {
    throw InputError("chain_base", e.rule());
  }
  if (request.samples == 0 || request.samples > kMaxSrmSamples)
    throw InputError("samples", "must be in [1, " + std::to_string(kMaxSrmSamples) + "], got " +
                                    std::to_string(request.samples));

  SrmHeader h;
  h.tool_version = THROWMAP_VERSION;
  h.model_name = model.name;
  h.model_hash = model.hash();
  h.acm_hash = checked_pairs_hash(world);
  h.chain_base = request.chain_base;
  h.chain_tip = request.chain_tip;
  h.p_TE = request.p_TE;
  h.seed = request.seed;
  h.samples = request.samples;
  h.mode = world.options().mode;
  h.inflation = world.options().inflation;
  h.margin = world.options().margin;
  h.mesh_fit = world.options().mesh_fit;

  std::vector<std::string> names = request.active_joints;
  if (names.empty()) {
    for (int j : chain.joints) names.push_back(model.joints[static_cast<std::size_t>(j)].name);
    if (names.empty()) throw InputError("active_joints", "the chain has no movable joint; name the active joints");
  }
  if (names.size() > kMaxSrmActiveJoints)
    throw InputError("active_joints", "at most " + std::to_string(kMaxSrmActiveJoints) + " joints");
  std::set<std::string> seen;
  for (const auto& name : names) {
    const Joint& joint = movable_joint(model, name, "active_joints");
    if (!seen.insert(name).second) throw InputError("active_joints", "joint '" + name + "' listed twice");
    const auto [lo, hi] = sample_range(joint);
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
      throw InputError("active_joints", "joint '" + name + "' has no finite limits to sample");
    h.active.push_back({name, lo, hi});
  }
  for (const auto& [name, value] : request.static_values) {
    movable_joint(model, name, "static_values");
    if (seen.count(name)) throw InputError("static_values", "joint '" + name + "' is also active");
    if (!std::isfinite(value)) throw InputError("static_values", "value of '" + name + "' must be finite");
  }
  const VecX home = model.home_configuration();
  for (int qi = 0; qi < model.nq(); ++qi) {
    const Joint& joint = model.q_joint(qi);
    if (seen.count(joint.name)) continue;
    const auto it = request.static_values.find(joint.name);
    const double value = it == request.static_values.end() ? home[qi] : it->second;
    if (joint.type != JointType::kContinuous && (value < joint.lower - 1e-9 || value > joint.upper + 1e-9))
      throw InputError("static_values", "joint '" + joint.name + "' = " + std::to_string(value) +
                                            (it == request.static_values.end() ? " (default)" : "") +
                                            " is outside its limits [" + std::to_string(joint.lower) + ", " +
                                            std::to_string(joint.upper) + "]");
    h.static_joints.push_back({joint.name, value});
  }
  return h;
}

namespace {

// bind_srm without the model hash check (Model::hash() walks every mesh vertex: tens of ms).
SrmBinding bind_names(const Model& model, const SrmHeader& header) {
  SrmBinding b;
  b.chain = make_chain(model, header.chain_base, header.chain_tip, header.p_TE);
  b.q_template = model.home_configuration();
  for (const auto& a : header.active) {
    const auto qi = model.find_q(a.name);
    if (!qi) throw InputError("active_joints", "unknown joint '" + a.name + "'");
    b.active_q.push_back(*qi);
  }
  for (const auto& s : header.static_joints) {
    const auto qi = model.find_q(s.name);
    if (!qi) throw InputError("static_values", "unknown joint '" + s.name + "'");
    b.q_template[*qi] = s.value;
  }
  return b;
}

}  // namespace

SrmBinding bind_srm(const Model& model, const SrmHeader& header) {
  const std::uint64_t hash = model.hash();
  if (hash != header.model_hash)
    throw InputError("model", "the map was built for model '" + header.model_name + "' (hash " +
                                  hash_to_hex(header.model_hash) + "), not this one (hash " + hash_to_hex(hash) + ")");
  return bind_names(model, header);
}

VecX srm_configuration(const SrmBinding& binding, const float* q_active) {
  VecX q = binding.q_template;
  for (std::size_t k = 0; k < binding.active_q.size(); ++k) q[binding.active_q[k]] = q_active[k];
  return q;
}

Vec3 srm_point_in_base(const SrmBinding& binding, const KinematicsData& data) {
  const Iso3& X_WB = data.X_WL[static_cast<std::size_t>(binding.chain.base_link)];
  return X_WB.inverse(Eigen::Isometry) * chain_point(binding.chain, data);
}

Iso3 srm_end_effector_pose(const Model& model, const SrmBinding& binding, const float* q_active,
                           KinematicsData& data) {
  update_kinematics(model, srm_configuration(binding, q_active), data);
  const Iso3& X_WB = data.X_WL[static_cast<std::size_t>(binding.chain.base_link)];
  Iso3 X_WE = data.X_WL[static_cast<std::size_t>(binding.chain.tip_link)];
  X_WE.translation() = chain_point(binding.chain, data);
  return X_WB.inverse(Eigen::Isometry) * X_WE;
}

void srm_draw_sample(const SrmHeader& header, const SrmBinding& binding, std::uint64_t index, VecX& q,
                     float* q_active_out) {
  SampleRng rng(header.seed, index);
  for (std::size_t k = 0; k < header.active.size(); ++k) {
    const double lo = header.active[k].lower;
    const double hi = header.active[k].upper;
    float f = static_cast<float>(rng.uniform(lo, hi));
    // Rounding to float may step past a limit; step back inside where a float fits.
    if (static_cast<double>(f) > hi) f = std::nextafter(f, -INFINITY);
    if (static_cast<double>(f) < lo && static_cast<double>(std::nextafter(f, INFINITY)) <= hi)
      f = std::nextafter(f, INFINITY);
    q[binding.active_q[k]] = static_cast<double>(f);
    q_active_out[k] = f;
  }
}

namespace {

class WorldChecker final : public SrmChecker {
 public:
  explicit WorldChecker(const CollisionWorld& world) : world_(world), scratch_(world) {}
  bool is_free(const VecX& q) override { return world_.is_free(q, scratch_); }
  const KinematicsData* kinematics() const override { return &scratch_.kinematics(); }

 private:
  const CollisionWorld& world_;
  CollisionScratch scratch_;
};

// Fixed chunking (independent of the thread count) so results merge in sample order.
constexpr std::uint64_t kChunk = 8192;

struct ChunkResult {
  std::vector<float> p;
  std::vector<float> q;
  std::uint64_t rejected = 0;
};

SparseReachableMap sample(const Model& model, const SrmHeader& header, const SrmBinding& binding,
                          const SrmCheckerFactory& checker, const SrmBuildOptions& options, SrmStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t n_chunks = (header.samples + kChunk - 1) / kChunk;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = static_cast<int>(std::clamp<std::uint64_t>(static_cast<std::uint64_t>(std::max(threads, 1)), 1, n_chunks));

  std::vector<ChunkResult> chunks(n_chunks);
  std::atomic<std::uint64_t> next_chunk{0};
  std::atomic<std::uint64_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable cv;
  int running = threads;
  const std::size_t dof = header.dof();

  auto work = [&] {
    try {
      const auto check = checker();
      KinematicsData own(model);
      VecX q = binding.q_template;
      std::vector<float> qa(dof);
      std::vector<float> p_buf;
      std::vector<float> q_buf;
      while (!failed.load(std::memory_order_relaxed)) {
        const std::uint64_t c = next_chunk.fetch_add(1);
        if (c >= n_chunks) break;
        const std::uint64_t begin = c * kChunk;
        const std::uint64_t end = std::min(begin + kChunk, header.samples);
        p_buf.clear();
        q_buf.clear();
        std::uint64_t rejected = 0;
        for (std::uint64_t i = begin; i < end; ++i) {
          srm_draw_sample(header, binding, i, q, qa.data());
          if (!check->is_free(q)) {
            ++rejected;
            continue;
          }
          const KinematicsData* kin = check->kinematics();
          if (kin == nullptr || kin->q_last.size() != q.size() || !(kin->q_last.array() == q.array()).all()) {
            update_kinematics(model, q, own);
            kin = &own;
          }
          const Vec3 p_BE = srm_point_in_base(binding, *kin);
          for (int k = 0; k < 3; ++k) p_buf.push_back(static_cast<float>(p_BE[k]));
          q_buf.insert(q_buf.end(), qa.begin(), qa.end());
        }
        ChunkResult& r = chunks[c];
        r.p.assign(p_buf.begin(), p_buf.end());
        r.q.assign(q_buf.begin(), q_buf.end());
        r.rejected = rejected;
        done.fetch_add(end - begin, std::memory_order_relaxed);
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
    std::lock_guard lock(mutex);
    --running;
    cv.notify_all();
  };

  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  {
    std::unique_lock lock(mutex);
    while (running > 0) {
      cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return running == 0; });
      if (options.progress && running > 0) {
        lock.unlock();
        options.progress(done.load(), header.samples);
        lock.lock();
      }
    }
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (options.progress) options.progress(header.samples, header.samples);

  SparseReachableMap map;
  map.header = header;
  std::size_t kept = 0;
  for (const auto& c : chunks) {
    kept += c.p.size() / 3;
    map.rejected_collision += c.rejected;
  }
  map.p_BE.reserve(3 * kept);
  map.q_active.reserve(dof * kept);
  for (auto& c : chunks) {
    map.p_BE.insert(map.p_BE.end(), c.p.begin(), c.p.end());
    map.q_active.insert(map.q_active.end(), c.q.begin(), c.q.end());
    c = ChunkResult{};
  }
  TM_ASSERT(kept + map.rejected_collision == header.samples);
  if (stats) {
    stats->tried = header.samples;
    stats->kept = kept;
    stats->rejected_collision = map.rejected_collision;
    stats->threads = threads;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return map;
}

}  // namespace

SparseReachableMap build_srm(const CollisionWorld& world, const SrmRequest& request, const SrmBuildOptions& options,
                             SrmStats* stats) {
  const SrmHeader header = make_srm_header(world, request);  // hashes the world's model
  return sample(
      world.model(), header, bind_names(world.model(), header),
      [&world] { return std::make_unique<WorldChecker>(world); }, options, stats);
}

SparseReachableMap build_srm(const Model& model, const SrmHeader& header, const SrmCheckerFactory& checker,
                             const SrmBuildOptions& options, SrmStats* stats) {
  if (header.samples == 0 || header.samples > kMaxSrmSamples)
    throw InputError("samples", "must be in [1, " + std::to_string(kMaxSrmSamples) + "]");
  return sample(model, header, bind_srm(model, header), checker, options, stats);
}

std::vector<std::uint32_t> srm_slice(const SparseReachableMap& map, int axis, double lo, double hi) {
  if (axis < 0 || axis > 2) throw InputError("axis", "must be x, y or z (0, 1 or 2)");
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
    throw InputError("slice bounds", "min and max must be finite with min <= max");
  std::vector<std::uint32_t> out;
  const std::size_t n = map.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double v = map.p_BE[3 * i + static_cast<std::size_t>(axis)];
    if (v >= lo && v <= hi) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

}  // namespace throwmap
