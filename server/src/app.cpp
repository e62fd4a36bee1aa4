#include "throwmap/server/app.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>

#include "json_util.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap::server {

namespace {

void append_bytes(std::string& buf, const void* data, std::size_t n) {
  buf.append(static_cast<const char*>(data), n);
}

}  // namespace

App::MeshSet build_mesh_set(const Model& model, bool collision) {
  static_assert(sizeof(float) == 4, "float32 buffer");
  App::MeshSet set;
  std::string buffer;
  std::map<const MeshData*, nlohmann::json> placed;  // meshes shared by several shapes are stored once
  nlohmann::json links = nlohmann::json::array();
  for (std::size_t li = 0; li < model.links.size(); ++li) {
    const Link& link = model.links[li];
    nlohmann::json shapes = nlohmann::json::array();
    for (const Shape& s : collision ? link.collisions : link.visuals) {
      nlohmann::json js = pose_json(s.X_LG);
      js["type"] = to_string(s.type);
      switch (s.type) {
        case ShapeType::kBox: js["half_extents"] = {s.half_extents.x(), s.half_extents.y(), s.half_extents.z()}; break;
        case ShapeType::kCylinder:
          js["radius"] = s.radius;
          js["length"] = s.length;
          break;
        case ShapeType::kSphere: js["radius"] = s.radius; break;
        case ShapeType::kMesh: {
          if (!s.mesh) continue;  // not loaded (load options)
          auto it = placed.find(s.mesh.get());
          if (it == placed.end()) {
            const MeshData& m = *s.mesh;
            nlohmann::json jm;
            jm["vertex_offset"] = buffer.size();
            jm["vertex_count"] = m.vertices.size();
            for (const auto& v : m.vertices) {
              const float xyz[3] = {v.x(), v.y(), v.z()};
              append_bytes(buffer, xyz, sizeof xyz);
            }
            jm["index_offset"] = buffer.size();
            jm["index_count"] = m.triangles.size() * 3;
            for (const auto& t : m.triangles) {
              const std::uint32_t idx[3] = {static_cast<std::uint32_t>(t.x()), static_cast<std::uint32_t>(t.y()),
                                            static_cast<std::uint32_t>(t.z())};
              append_bytes(buffer, idx, sizeof idx);
            }
            it = placed.emplace(s.mesh.get(), std::move(jm)).first;
          }
          js["mesh"] = it->second;
          break;
        }
      }
      shapes.push_back(std::move(js));
    }
    links.push_back({{"index", li}, {"name", link.name}, {"shapes", std::move(shapes)}});
  }
  set.buffer = std::make_shared<const std::string>(std::move(buffer));
  const std::string set_name = collision ? "collision" : "visual";
  // Built by appends: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  set.etag = "\"";
  set.etag += hex16(model.hash());
  set.etag += "-" + set_name + "\"";
  set.index = {{"format", "throwmap-mesh-1"},
               {"set", set_name},
               {"byte_order", "little"},
               {"vertex_type", "float32x3"},
               {"index_type", "uint32"},
               {"frame", "link"},
               {"units", "m"},
               {"byte_length", set.buffer->size()},
               {"buffer_url", "/api/robot/meshes.bin?set=" + set_name},
               {"links", std::move(links)}};
  return set;
}

App::App(AppConfig config)
    : config_(std::move(config)), compute_(config_.compute_threads), started_(std::chrono::steady_clock::now()) {
  {
    ModelLoadOptions mo;
    mo.root_link = config_.root_link;
    mo.proxies = config_.proxies;
    mo.proxy_threads = config_.compute_threads;
    mo.proxy_cache_dir = config_.acm_cache.empty() ? config_.data_dir : config_.acm_cache;
    const Model raw = load_robot_model(config_.model_path, mo);
    for (const std::string& j : raw.fixed_floating_joints)
      std::fprintf(stderr, "throwmap-server: floating joint '%s' is held fixed at its origin\n", j.c_str());
    // Sampled ACMs are cached in the data directory unless told otherwise (DIR/acm/).
    ProfileOptions po;
    po.cache_dir = config_.acm_cache.empty() ? config_.data_dir : config_.acm_cache;
    po.threads = config_.compute_threads;
    // The profile's rest pose is the model's home pose (map static joints, plans' initial pose).
    robot_ = std::make_unique<const RobotContext>(raw, config_.robot_path, std::move(po));
    for (const std::string& n : profile().notes) std::fprintf(stderr, "throwmap-server: %s\n", n.c_str());
    for (const std::string& w : profile().warnings) std::fprintf(stderr, "throwmap-server: warning: %s\n", w.c_str());
  }
  jobs_ = std::make_unique<JobManager>(config_.data_dir, config_.jobs);
  jobs_->set_storage_observer([this](const std::exception& e) { report_storage_failure(e); });
  // The right-arm map plans use when they name none is never evicted.
  jobs_->set_keep([](const JobInfo& j) {
    return j.kind == "srm" && j.state == JobState::kDone && j.params.is_object() && j.params.value("default", false);
  });
  router_.set_storage_observer([this](const std::exception& e) { report_storage_failure(e); });
  plans_ = std::make_unique<PlanStore>(config_.data_dir, model(), config_.max_plans);
  visual_meshes_ = build_mesh_set(model(), false);
  collision_meshes_ = build_mesh_set(model(), true);
  add_meta_routes(*this, router_);
  add_robot_routes(*this, router_);
  add_collision_routes(*this, router_);
  add_job_routes(*this, router_);
  add_srm_routes(*this, router_);
  add_plan_routes(*this, router_);
  add_sweep_routes(*this, router_);
  add_simulation_routes(*this, router_);
  add_render_routes(*this, router_);
  add_static_routes(*this, router_);
  // Slow routes run on the worker pool (server.cpp); query-string tokens are accepted only
  // where a browser cannot send an Authorization header: EventSource streams and the
  // <a href> / <img src> downloads the page links to.
  struct Flags {
    Method method;
    const char* pattern;
    bool worker;
    bool query_token;
  };
  static constexpr Flags kFlags[] = {
      {Method::kPost, "/api/robot/collision", true, false},  // builds a collision world on first use
      {Method::kPost, "/api/srm", true, false},
      {Method::kDelete, "/api/srm/{id}", true, false},
      {Method::kGet, "/api/srm/{id}/points", true, false},
      {Method::kGet, "/api/srm/{id}/points.ply", true, true},
      {Method::kGet, "/api/srm/{id}/points.csv", true, true},
      {Method::kGet, "/api/srm/{id}/slice", true, true},
      {Method::kPost, "/api/plans", true, false},
      {Method::kPost, "/api/sweeps", true, false},  // checks the template against the model
      {Method::kGet, "/api/sweeps/{id}/results", true, false},
      {Method::kGet, "/api/sweeps/{id}/results.csv", true, true},
      {Method::kPost, "/api/sweeps/{id}/cells/{index}/plan", true, false},
      {Method::kGet, "/api/plans/{id}", false, true},
      {Method::kGet, "/api/plans/{id}/trajectory.csv", true, true},
      {Method::kGet, "/api/plans/{id}/poses", true, false},
      {Method::kDelete, "/api/plans/{id}", true, false},
      {Method::kPost, "/api/simulations", true, false},
      {Method::kDelete, "/api/simulations/{id}", true, false},
      {Method::kGet, "/api/simulations/{id}/result.json", true, true},
      {Method::kGet, "/api/simulations/{id}/series", true, false},
      {Method::kGet, "/api/simulations/{id}/series.csv", true, true},
      {Method::kGet, "/api/simulations/{id}/poses", true, false},
      {Method::kDelete, "/api/jobs/{id}", true, false},
      {Method::kGet, "/api/jobs/{id}/events", false, true},
      {Method::kGet, "/api/jobs/{id}/artifacts/{name}", true, true},
      {Method::kGet, "/api/render.png", true, true},
      {Method::kGet, "/api/render/status", true, false},  // opens the EGL display on first use
  };
  for (const Flags& f : kFlags) {
    Route* route = router_.route(f.method, f.pattern);
    if (!route) throw std::logic_error(std::string("route flags name no route ") + f.pattern);
    route->worker = f.worker;
    route->query_token = f.query_token;
  }
}

App::~App() { jobs_->shutdown(); }

void App::report_storage_failure(const std::exception& e) {
  std::lock_guard lock(storage_mutex_);
  const auto* se = dynamic_cast<const StorageError*>(&e);
  storage_failure_ = se ? se->reason() : std::string("a storage operation failed");
  storage_failed_at_ = std::chrono::steady_clock::now();
  probed_at_ = {};  // the next health call probes again
}

App::StorageStatus App::storage_status() {
  constexpr std::uint64_t kLowSpace = 64ull << 20;
  std::lock_guard lock(storage_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (probed_at_ != std::chrono::steady_clock::time_point{} && now - probed_at_ < std::chrono::seconds(2)) return probed_;
  probed_at_ = now;
  StorageStatus st;
  // A small write (no fsync: this must stay cheap) tells whether the directory takes files.
  const std::string probe = (config_.data_dir / (".health-probe-" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    st.ok = false;
    st.reason = std::string("the data directory does not take writes: ") + std::strerror(errno);
  } else {
    const bool wrote = ::write(fd, "ok", 2) == 2;
    const int err = errno;
    ::close(fd);
    ::unlink(probe.c_str());
    if (!wrote) {
      st.ok = false;
      st.reason = std::string("the data directory does not take writes: ") + std::strerror(err);
    }
  }
  struct statvfs vfs {};
  if (::statvfs(config_.data_dir.c_str(), &vfs) == 0) {
    st.free_bytes = static_cast<std::uint64_t>(vfs.f_bavail) * vfs.f_frsize;
    if (st.ok && st.free_bytes < kLowSpace) {
      st.ok = false;
      st.reason = "less than 64 MiB free in the data directory";
    }
  }
  if (st.ok && !storage_failure_.empty()) {
    // A probe write works again: an old failure (disk full, then freed) is over after a minute.
    if (now - storage_failed_at_ < std::chrono::minutes(1)) {
      st.ok = false;
      st.reason = storage_failure_;
    } else {
      storage_failure_.clear();
    }
  }
  probed_ = st;
  return st;
}

double App::uptime_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

}  // namespace throwmap::server
