// The server's state behind the routes: the loaded model, collision worlds, the job
// manager and the limits. Routes only translate HTTP to core calls.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "throwmap/model.hpp"
#include "throwmap/robot_context.hpp"
#include "throwmap/robot_profile.hpp"
#include "throwmap/server/compute_budget.hpp"
#include "throwmap/server/decode.hpp"
#include "throwmap/server/jobs.hpp"
#include "throwmap/server/plan_store.hpp"
#include "throwmap/server/router.hpp"

namespace throwmap {
class CollisionWorld;
class CollisionScratch;
}  // namespace throwmap

namespace throwmap::server {

struct AppConfig {
  std::filesystem::path model_path;  // empty: the embedded Hubo KHR-4
  std::string root_link;             // hold the robot at this link (ModelLoadOptions::root_link); empty: the URDF's root
  ProxySource proxies = ProxySource::kAuto;  // where the collision proxies come from (proxy_source.hpp)
  std::filesystem::path robot_path;  // robot profile JSON; empty: derived (robot_profile.hpp)
  std::filesystem::path acm_cache;   // sampled ACMs; empty: default_cache_dir()
  std::filesystem::path data_dir = "throwmap-data";
  std::filesystem::path static_dir;  // empty: no static files
  std::string token;                 // empty: no auth
  DecodeLimits decode;
  JobLimits jobs;
  std::uint64_t max_srm_samples = 5'000'000;  // per SRM build request
  std::size_t max_slice_points = 500'000;     // per JSON cross-section
  // Threads all parallel job work shares (SRM sampling, Monte Carlo, PLY measures; 0:
  // the cores); see ComputeBudget.
  int compute_threads = 0;
  int srm_threads = 0;                        // most sampler threads per build (0: what the budget has free)
  std::size_t max_plans = 256;                // kept in memory and on disk; the oldest go first
  int max_concurrent_plans = 0;               // planner runs at once before 503 (0: 2 x cores)
  std::uint64_t default_srm_samples = kDefaultMapSamples;  // the map plans use when they name none
  int max_monte_carlo_runs = 500;             // per simulation request
  int max_wait_ms = 10'000;                   // longest a POST may wait for its job to end
  std::chrono::milliseconds sse_poll_interval{100};
  std::chrono::seconds sse_heartbeat{15};
};

class App {
 public:
  explicit App(AppConfig config);  // loads the model (InputError when it cannot)
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  const AppConfig& config() const { return config_; }
  // The robot (core's RobotContext): the model, its profile (--robot, or derived: chains,
  // rest pose (the model's home pose), floor, actuators, ACM) and the robot-level defaults.
  const RobotContext& robot() const { return *robot_; }
  const Model& model() const { return robot_->model(); }
  const RobotProfile& profile() const { return robot_->profile(); }
  const ProfileOptions& profile_options() const { return robot_->profile_options(); }
  JobManager& jobs() { return *jobs_; }
  ComputeBudget& compute() { return compute_; }
  PlanStore& plans() { return *plans_; }
  const Router& router() const { return router_; }
  Router& router() { return router_; }
  double uptime_s() const;

  // Storage health for /api/health: "ok", or "degraded" with the reason (the last
  // storage failure, a data directory that does not take writes, or a nearly full disk).
  // Probes the data directory at most every 2 s.
  struct StorageStatus {
    bool ok = true;
    std::string reason;
    std::uint64_t free_bytes = 0;
  };
  StorageStatus storage_status();
  void report_storage_failure(const std::exception& e);

  // Prebuilt mesh buffer and its JSON index for the viewer ("visual" / "collision").
  struct MeshSet {
    nlohmann::json index;
    std::shared_ptr<const std::string> buffer;
    std::string etag;
  };
  const MeshSet& meshes(bool collision) const { return collision ? collision_meshes_ : visual_meshes_; }

  // Collision world for a mode (built on first use), with a pool of per-thread scratch.
  struct CollisionEntry;
  CollisionEntry& collision(const std::string& mode);

 private:
  AppConfig config_;
  ComputeBudget compute_;  // before jobs_: outlives the jobs that hold leases
  std::unique_ptr<const RobotContext> robot_;
  std::unique_ptr<JobManager> jobs_;
  std::unique_ptr<PlanStore> plans_;
  Router router_;
  std::chrono::steady_clock::time_point started_;
  MeshSet visual_meshes_;
  MeshSet collision_meshes_;
  std::mutex collision_mutex_;
  std::vector<std::shared_ptr<CollisionEntry>> collision_worlds_;  // shared_ptr: the type is private to routes_collision.cpp
  std::mutex storage_mutex_;
  std::string storage_failure_;  // the last failure, until a probe write succeeds
  std::chrono::steady_clock::time_point storage_failed_at_{};
  std::chrono::steady_clock::time_point probed_at_{};
  StorageStatus probed_;
};

// Route groups; make_routes() calls them all. Each lives in its own routes_*.cpp.
void add_meta_routes(App& app, Router& r);
void add_robot_routes(App& app, Router& r);
void add_collision_routes(App& app, Router& r);
void add_job_routes(App& app, Router& r);
void add_srm_routes(App& app, Router& r);
void add_plan_routes(App& app, Router& r);
void add_sweep_routes(App& app, Router& r);
void add_simulation_routes(App& app, Router& r);
void add_render_routes(App& app, Router& r);
void add_static_routes(App& app, Router& r);

// The OpenAPI 3 document served at /api/openapi.json (embedded at build time).
const std::string& openapi_document();

// The compact mesh format (see openapi.json, RobotMeshes): little-endian float32 xyz
// vertices, then uint32 triangle indices, per shape; offsets in the JSON index.
App::MeshSet build_mesh_set(const Model& model, bool collision);

}  // namespace throwmap::server
