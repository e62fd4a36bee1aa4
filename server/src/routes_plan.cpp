// Throw plans: create (synchronous: a plan takes milliseconds), list, fetch, delete, the
// commanded trajectory, link poses per frame for playback, and the feasibility report.
// A plan runs on an SRM: a built map job named by "srm", or the robot's default map
// (core's RobotContext::default_map_request, the CLI's map: the Hubo's Torso ->
// rightHandGrasp): an ordinary SRM job, marked
// "default" in its parameters, started by the first plan that needs it and reused (also
// after a restart) while it exists. The plan records the map's id either way.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <list>
#include <mutex>

#include "collision_entry.hpp"
#include "job_wait.hpp"
#include "json_util.hpp"
#include "plan_defaults.hpp"
#include "srm_jobs.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/server/app.hpp"
#include "throwmap/srm_file.hpp"
#include "throwmap/srm_index.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_planner.hpp"

namespace throwmap::server {

namespace {

constexpr const char* kDefaultSrm = "default";
constexpr std::size_t kMaxPoseFrames = 5000;

// Everything a planner needs for one map; planners (each with its scratch) are pooled.
struct PlanningContext {
  std::string srm;
  std::shared_ptr<const SparseReachableMap> map;
  std::unique_ptr<SrmIndex> index;
  const CollisionWorld* world = nullptr;
  ActuatorLimits limits;
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<ThrowPlanner>> pool;
  JobManager::Pin pin;  // the map stays while a planner may use it

  std::unique_ptr<ThrowPlanner> acquire() {
    {
      std::lock_guard lock(pool_mutex);
      if (!pool.empty()) {
        auto p = std::move(pool.back());
        pool.pop_back();
        return p;
      }
    }
    return std::make_unique<ThrowPlanner>(*world, *map, *index, limits);
  }
  void release(std::unique_ptr<ThrowPlanner> p) {
    std::lock_guard lock(pool_mutex);
    pool.push_back(std::move(p));
  }
};

class Planning {
 public:
  explicit Planning(App& app) : app_(app) {
    const int hw = static_cast<int>(std::thread::hardware_concurrency());
    max_in_flight_ = app.config().max_concurrent_plans > 0 ? app.config().max_concurrent_plans : 2 * (hw > 0 ? hw : 1);
  }

  // The planning context of a built map (its id, never "default": see default_map()).
  std::shared_ptr<PlanningContext> context(const std::string& srm) {
    {  // a deleted map must not live on in the cache
      const auto info = app_.jobs().get(srm);
      if (!info || info->kind != "srm") throw ApiError(404, "not_found", "no map '" + srm + "'", "srm");
    }
    std::lock_guard lock(mutex_);  // contexts are built rarely; one at a time
    for (auto it = contexts_.begin(); it != contexts_.end(); ++it)
      if ((*it)->srm == srm) {
        contexts_.splice(contexts_.begin(), contexts_, it);
        return contexts_.front();
      }
    auto ctx = job_context(srm);
    ctx->index = std::make_unique<SrmIndex>(*ctx->map, SrmIndexKind::kVoxelHash);
    ctx->limits = app_.profile().actuators;
    contexts_.push_front(ctx);
    if (contexts_.size() > 4) contexts_.pop_back();  // in-flight plans keep theirs alive
    return ctx;
  }

  // Bounds the planner runs at once: past the cap the client gets 503 and retries.
  class Slot {
   public:
    explicit Slot(Planning& p) : p_(p) {
      if (p_.in_flight_.fetch_add(1) >= p_.max_in_flight_) {
        p_.in_flight_.fetch_sub(1);
        ApiError e(503, "busy", "all " + std::to_string(p_.max_in_flight_) + " planner slots are busy; retry shortly");
        e.headers.emplace_back("Retry-After", "1");
        throw e;
      }
    }
    ~Slot() { p_.in_flight_.fetch_sub(1); }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;

   private:
    Planning& p_;
  };

 private:
 public:
  // The default map's job: the newest done job marked default with today's sample count
  // (second: true), else the one building, else a new build (concurrent first plans share it).
  std::pair<std::string, bool> default_map() {
    std::lock_guard lock(default_mutex_);
    const auto samples = static_cast<long long>(app_.config().default_srm_samples);
    std::optional<std::string> pending;
    for (const JobInfo& j : app_.jobs().list("srm")) {
      if (!is_default_map(app_, j)) continue;
      if (j.state == JobState::kDone) return {j.id, true};
      if (!is_terminal(j.state) && !pending) pending = j.id;
    }
    if (!pending) {
      // Core's default map: the profile's first arm (the Hubo: Torso -> rightHandGrasp).
      const auto r = app_.robot().default_map_request(static_cast<std::uint64_t>(samples));
      if (!r)
        throw ApiError(422, "invalid_value",
                       "the robot profile has no arm chain for the default map; build an SRM and pass its id", "srm");
      pending = submit_srm_job(app_, *r, "proxy",
                               {{"chain_base", r->chain_base}, {"chain_tip", r->chain_tip},
                                {"active_joints", r->active_joints}, {"samples", samples}, {"seed", r->seed},
                                {"default", true}});
    }
    return {*pending, false};
  }

 private:
  std::shared_ptr<PlanningContext> job_context(const std::string& id) {
    const auto info = app_.jobs().get(id);
    if (!info || info->kind != "srm") throw ApiError(404, "not_found", "no map '" + id + "'", "srm");
    if (info->state != JobState::kDone)
      throw ApiError(409, "conflict", std::string("the map is not built (job ") + to_string(info->state) + ")", "srm");
    const auto path = app_.jobs().artifact(id, "map.srm");
    if (!path) throw ApiError(404, "not_found", "the map file of '" + id + "' is missing", "srm");
    auto ctx = std::make_shared<PlanningContext>();
    ctx->srm = id;
    ctx->pin = app_.jobs().pin(id);
    ctx->map = load_stored_map(*path, id);
    const std::string mode = info->params.value("mode", std::string("proxy"));
    ctx->world = app_.collision(mode).world.get();
    return ctx;
  }

  App& app_;
  std::mutex mutex_;
  std::mutex default_mutex_;
  std::list<std::shared_ptr<PlanningContext>> contexts_;
  std::atomic<int> in_flight_{0};
  int max_in_flight_ = 1;
};

std::shared_ptr<const StoredPlan> require_plan(App& app, const Request& req) {
  const std::string& id = req.param("id");
  auto p = JobManager::valid_id(id) ? app.plans().get(id) : nullptr;
  if (!p) throw ApiError(404, "not_found", "no plan '" + id + "'", "id");
  return p;
}

const StoredPlan& require_trajectory(const std::shared_ptr<const StoredPlan>& p) {
  if (p->plan.status != PlanStatus::kOk || p->plan.q.empty())
    throw ApiError(409, "conflict", std::string("the plan has no trajectory (status ") + to_string(p->plan.status) + ")",
                   "id");
  return *p;
}

}  // namespace

nlohmann::json plan_links(const std::string& id) {
  const std::string base = "/api/plans/" + id;
  return {{"self", base},
          {"trajectory", base + "/trajectory"},
          {"csv", base + "/trajectory.csv"},
          {"poses", base + "/poses"},
          {"feasibility", base + "/feasibility"}};
}

namespace {

nlohmann::json plan_summary(const StoredPlan& s) {
  const ThrowPlan& p = s.plan;
  nlohmann::json j = {{"id", s.id},
                      {"status", to_string(p.status)},
                      {"created_unix", s.created_unix},
                      {"srm", s.srm},
                      {"method", to_string(p.request.method)},
                      {"style", to_string(p.request.style)},
                      {"entry", to_string(p.request.entry)},
                      {"why", p.why},
                      {"release_speed", p.release.speed},
                      {"plan_ms", p.plan_seconds * 1e3},
                      {"links", plan_links(s.id)}};
  if (p.status == PlanStatus::kOk) {
    j["feasible"] = p.feasible;
    j["landing_miss_m"] = p.landing_miss;
    j["limit_ratio"] = p.limit_ratio;
  }
  return j;
}

// Violations first-class for the viewer's table: one row per (joint, quantity) over its limit.
nlohmann::json feasibility_json(const ThrowPlan& p, const nlohmann::json& stored_feasibility) {
  nlohmann::json violations = nlohmann::json::array();
  for (const JointFeasibility& f : p.feasibility) {
    const auto add = [&](const char* quantity, double peak, double limit, int step) {
      violations.push_back({{"joint", f.name},
                            {"quantity", quantity},
                            {"peak", peak},
                            {"limit", limit},
                            {"ratio", limit > 0 ? peak / limit : 0.0},
                            {"time", step * p.request.T_r}});
    };
    if (!f.velocity_ok) add("velocity", f.peak_velocity, f.max_velocity, f.peak_velocity_step);
    if (!f.acceleration_ok) add("acceleration", f.peak_acceleration, f.max_acceleration, f.peak_acceleration_step);
    if (!f.torque_ok) add("torque", f.peak_torque, f.max_torque, f.peak_torque_step);
  }
  std::sort(violations.begin(), violations.end(),
            [](const nlohmann::json& a, const nlohmann::json& b) { return a.at("ratio").get<double>() > b.at("ratio").get<double>(); });
  return {{"feasible", p.feasible},
          {"limit_ratio", p.limit_ratio},
          {"why", p.why},
          {"joints", stored_feasibility},
          {"violations", std::move(violations)}};
}

// Bounds the planner's own checks leave open: a target 1e155 m away is "valid" to the
// ballistics, gives a release speed no double holds and a plan that does not read back.
// A throwing robot's world is metres: 1 km bounds the target and the release point.
void check_request_ranges(const ThrowRequest& r) {
  constexpr double kMaxDistance = 1000.0;  // [m]
  const auto check = [](const Vec3& v, const char* field) {
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(v[i]) <= kMaxDistance))
        throw ApiError(422, "invalid_value", "each coordinate must be within +-1000 m of the world origin",
                       std::string("request.") + field + "[" + std::to_string(i) + "]");
  };
  check(r.p_WT, "target");
  if (r.p_WR) check(*r.p_WR, "release_point");
  if (!(r.gravity > 0.0 && r.gravity <= 100.0))
    throw ApiError(422, "invalid_value", "must be in (0, 100] m/s^2", "request.gravity");
}

}  // namespace

void add_plan_routes(App& app, Router& r) {
  auto planning = std::make_shared<Planning>(app);

  r.add(Method::kGet, "/api/presets/plan",
        "Request presets for the planner: the paper's experiment (section III) by its method and by the executable one",
        [&app](Request&) {
          nlohmann::json j = nlohmann::json::object();
          for (const std::string& name : preset_names()) j[name] = to_json(app.robot().preset_request(name), app.model());
          return Response::json(j);
        });

  r.add(Method::kPost, "/api/plans", "Plan a throw (synchronous): release velocity, SRM line, IK, setup/stop phases, report",
        [&app, planning](Request& req) {
          const auto body = parse_json_body(req, app.config().decode);
          reject_unknown_fields(body, {"preset", "request", "srm"});
          ThrowRequest base;
          const std::string preset = get_string(body, "preset", std::string());
          if (!preset.empty()) {
            try {
              base = app.robot().preset_request(preset);
            } catch (const InputError& e) {
              throw ApiError(422, "invalid_value", e.rule(), "preset");
            }
          }
          ThrowRequest request = base;
          if (const auto it = body.find("request"); it != body.end() && !it->is_null()) {
            if (!it->is_object()) throw ApiError(400, "bad_request", "must be an object", "request");
            try {
              request = throw_request_from_json(*it, app.model(), base, request_limits(app));
            } catch (const InputError& e) {
              throw ApiError(422, "invalid_value", e.rule(), "request." + e.field());
            }
          }
          std::string srm = get_string(body, "srm", std::string(kDefaultSrm));
          if (srm != kDefaultSrm && !JobManager::valid_id(srm))
            throw ApiError(404, "not_found", "no map '" + srm + "'", "srm");
          check_request_ranges(request);
          auto run = [&app, planning, request](const std::string& map_id) {
            Planning::Slot slot(*planning);
            const auto ctx = planning->context(map_id);
            auto planner = ctx->acquire();
            ThrowPlan plan;
            try {
              // As the CLI: the rest pose with the map's static joints unless the request gives one.
              ThrowRequest with_pose = request;
              if (with_pose.q_initial.size() == 0) with_pose.q_initial = app.robot().initial_pose(ctx->map->header);
              plan = planner->plan(with_pose);
            } catch (const InputError& e) {
              ctx->release(std::move(planner));
              throw ApiError(422, "invalid_value", e.rule(), "request." + e.field());
            }
            ctx->release(std::move(planner));
            const auto stored = app.plans().add(std::move(plan), map_id);
            nlohmann::json j = stored->json;
            j["links"] = plan_links(stored->id);
            Response res = Response::json(j, 201);
            res.headers.emplace_back("Location", "/api/plans/" + stored->id);
            return res;
          };
          if (srm != kDefaultSrm) return run(srm);
          const auto default_map = planning->default_map();
          const std::string map_id = default_map.first;
          if (default_map.second) return run(map_id);
          // The default map is still building: wait for it without holding a thread, then
          // plan on a worker (the first plan on a fresh server).
          Response waiting;
          waiting.deferred = std::make_shared<JobWait>(
              app.jobs(), map_id, std::chrono::minutes(2),
              [&app, run, map_id](const std::optional<JobInfo>& info, bool ended) {
                if (!ended || !info || info->state != JobState::kDone) {
                  ApiError e(503, "unavailable",
                             "the default map (job " + map_id + ") is " +
                                 (info ? std::string(to_string(info->state)) + (info->error.empty() ? "" : ": " + info->error)
                                       : std::string("gone")),
                             "srm");
                  e.headers.emplace_back("Retry-After", "10");
                  return error_response(e);
                }
                Response next;
                next.on_worker = [&app, run, map_id] {
                  Request log;
                  log.method = Method::kPost;
                  log.target = log.path = "/api/plans";
                  return app.router().guarded([&] { return run(map_id); }, log);
                };
                return next;
              });
          return waiting;
        });

  r.add(Method::kGet, "/api/plans", "Plans, newest first (summaries)", [&app](Request&) {
    nlohmann::json plans = nlohmann::json::array();
    for (const auto& p : app.plans().list()) plans.push_back(plan_summary(*p));
    return Response::json({{"plans", std::move(plans)}});
  });

  r.add(Method::kGet, "/api/plans/{id}", "One plan: request, release, line, feasibility, trajectory", [&app](Request& req) {
    const auto p = require_plan(app, req);
    nlohmann::json j = p->json;
    j["links"] = plan_links(p->id);
    return Response::json(j);
  });

  r.add(Method::kDelete, "/api/plans/{id}", "Delete a plan", [&app](Request& req) {
    require_plan(app, req);
    app.plans().remove(req.param("id"));
    return Response::bytes({}, "application/json", 204);
  });

  r.add(Method::kGet, "/api/plans/{id}/trajectory", "Commanded joint trajectory at T_r (chain joints) with phases",
        [&app](Request& req) {
          const auto sp = require_plan(app, req);
          const ThrowPlan& p = require_trajectory(sp).plan;
          nlohmann::json q = nlohmann::json::array(), phase = nlohmann::json::array();
          for (std::size_t k = 0; k < p.q.size(); ++k) {
            nlohmann::json row = nlohmann::json::array();
            for (int qi : p.chain_q) row.push_back(p.q[k][qi]);
            q.push_back(std::move(row));
            phase.push_back(to_string(p.phase[k]));
          }
          return Response::json({{"id", sp->id},
                                 {"T_r", p.request.T_r},
                                 {"joints", p.joint_names},
                                 {"t", p.t},
                                 {"phase", std::move(phase)},
                                 {"q", std::move(q)},
                                 {"line_start_step", p.line_start_step},
                                 {"release_step", p.release_step},
                                 {"release_time", p.t[static_cast<std::size_t>(p.release_step)]}});
        });

  r.add(Method::kGet, "/api/plans/{id}/trajectory.csv", "The commanded trajectory as CSV (t, phase, joints)",
        [&app](Request& req) {
          const auto sp = require_plan(app, req);
          Response res = Response::bytes(trajectory_csv(require_trajectory(sp).plan), "text/csv; charset=utf-8");
          res.headers.emplace_back("Content-Disposition", "attachment; filename=\"plan-" + sp->id + ".csv\"");
          return res;
        });

  r.add(Method::kGet, "/api/plans/{id}/poses",
        "Link poses per frame for playback (every N-th command): [x, y, z, qw, qx, qy, qz] per link, world frame",
        [&app](Request& req) {
          const auto sp = require_plan(app, req);
          const ThrowPlan& p = require_trajectory(sp).plan;
          const Model& m = app.model();
          const auto every = static_cast<std::size_t>(query_integer(req, "every", 1, 1000, 1));
          const std::size_t frames = (p.q.size() + every - 1) / every;
          if (frames > kMaxPoseFrames)
            throw ApiError(422, "invalid_value", "gives " + std::to_string(frames) + " frames; at most " +
                                                    std::to_string(kMaxPoseFrames) + " (raise every)", "every");
          const auto tip = m.find_link(p.grasp_link);
          KinematicsData data(m);
          nlohmann::json out_frames = nlohmann::json::array();
          nlohmann::json ee = nlohmann::json::array();
          for (std::size_t k = 0; k < p.q.size(); k += every) {
            update_kinematics(m, p.q[k], data);
            const Vec3 p_WE = data.X_WL[static_cast<std::size_t>(*tip)] * p.p_TP;
            ee.push_back(vec3_json(p_WE));
            out_frames.push_back({{"k", k}, {"t", p.t[k]}, {"phase", to_string(p.phase[k])}, {"poses", link_poses_json(data)}});
          }
          nlohmann::json line = nlohmann::json::array();
          for (const Vec3& v : p.line_W) line.push_back(vec3_json(v));
          return Response::json({{"id", sp->id},
                                 {"frame", "world"},
                                 {"pose_layout", pose_layout_json()},
                                 {"every", every},
                                 {"T_r", p.request.T_r},
                                 {"links", link_names_json(m)},
                                 {"frames", std::move(out_frames)},
                                 {"ee", std::move(ee)},
                                 {"line", std::move(line)},
                                 {"release_step", p.release_step},
                                 {"line_start_step", p.line_start_step},
                                 {"target", vec3_json(p.request.p_WT)}});
        });

  r.add(Method::kGet, "/api/plans/{id}/feasibility",
        "Feasibility report: per-joint peaks against the actuator limits, and the violations", [&app](Request& req) {
          const auto sp = require_plan(app, req);
          const ThrowPlan& p = require_trajectory(sp).plan;
          return Response::json(feasibility_json(p, sp->json.at("feasibility")));
        });
}

}  // namespace throwmap::server
