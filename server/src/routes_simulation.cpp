// Simulations of a plan in Bullet physics, as jobs (kind "simulation"): status, cancel,
// events and delete are the job routes too. Artifacts: result.json (core's result JSON
// with the time series, the plan id, the options and q_rest), series.csv.
// POST waits up to wait_ms for the end, so a short run answers in one round trip.
#include <cmath>
#include <list>
#include <mutex>

#include "job_wait.hpp"
#include "json_util.hpp"
#include "lru_cache.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/robot_context.hpp"
#include "throwmap/server/app.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::server {

namespace {

constexpr const char* kKind = "simulation";
constexpr std::size_t kMaxFrames = 5000;

// get_number & co. look the key up in the object and report it under that name, so the
// nested objects are re-keyed once with their dotted names ("options.dt").
nlohmann::json dotted(const nlohmann::json& obj, const std::string& prefix) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : obj.items()) out[prefix + k] = v;
  return out;
}

// Fields absent keep the robot's defaults (RobotContext::simulation_options); the feedforward
// follows the robot's rule for the actuators asked for (RobotContext::feedforward).
SimulationOptions decode_options(const nlohmann::json& raw, const RobotContext& robot) {
  SimulationOptions o = robot.simulation_options();
  if (raw.is_null()) return o;
  if (!raw.is_object()) throw ApiError(400, "bad_request", "must be an object", "options");
  reject_unknown_fields(raw, {"dt", "interpolation", "bandwidth_hz", "damping_ratio", "feedforward", "ideal",
                              "drag_coefficient", "time_cap", "record_every", "ball_radius", "ball_mass",
                              "explicit_velocity_loop", "armature", "shutdown"});
  const nlohmann::json j = dotted(raw, "options.");
  o.dt = require_range(get_number(j, "options.dt", o.dt), 1e-4, 0.01, "options.dt");
  o.ideal = get_bool(j, "options.ideal", o.ideal);
  // Ablation switches of the actuator model (docs/simulation.md).
  o.implicit_velocity_loop = !get_bool(j, "options.explicit_velocity_loop", false);
  o.armature = get_bool(j, "options.armature", o.armature);
  o.shutdown = get_bool(j, "options.shutdown", o.shutdown);
  try {
    // The core default (cubic) unless the request names one.
    o.interpolation =
        interpolation_from_string(get_string(j, "options.interpolation", std::string(to_string(o.interpolation))));
    o.feedforward = feedforward_from_string(
        get_string(j, "options.feedforward", std::string(to_string(robot.feedforward(o.ideal)))));
  } catch (const InputError& e) {
    throw ApiError(422, "invalid_value", e.rule(), "options." + e.field());
  }
  o.bandwidth_hz = require_range(get_number(j, "options.bandwidth_hz", o.bandwidth_hz), 0.1, 200, "options.bandwidth_hz");
  o.damping_ratio = require_range(get_number(j, "options.damping_ratio", o.damping_ratio), 0.05, 10, "options.damping_ratio");
  o.drag_coefficient =
      require_range(get_number(j, "options.drag_coefficient", o.drag_coefficient), 0, 5, "options.drag_coefficient");
  o.time_cap = require_range(get_number(j, "options.time_cap", o.time_cap), 0, 30, "options.time_cap");
  o.record_every = static_cast<int>(get_integer(j, "options.record_every", 1, 1000, o.record_every));
  o.ball_radius = require_range(get_number(j, "options.ball_radius", o.ball_radius), 0.005, 0.2, "options.ball_radius");
  o.ball_mass = require_range(get_number(j, "options.ball_mass", o.ball_mass), 0.001, 5, "options.ball_mass");
  return o;
}

struct MonteCarloRequest {
  bool enabled = false;
  MonteCarloOptions options;
};

MonteCarloRequest decode_monte_carlo(const nlohmann::json& body, int max_runs) {
  MonteCarloRequest m;
  const auto it = body.find("monte_carlo");
  if (it == body.end() || it->is_null()) return m;
  if (!it->is_object()) throw ApiError(400, "bad_request", "must be an object", "monte_carlo");
  reject_unknown_fields(*it, {"runs", "seed", "release_jitter_ms", "tracking_noise_rad", "gain_jitter", "mass_jitter"});
  const nlohmann::json j = dotted(*it, "monte_carlo.");
  m.enabled = true;
  // Absent fields keep core's defaults (MonteCarloOptions).
  m.options.runs = static_cast<int>(get_integer(j, "monte_carlo.runs", 1, max_runs, m.options.runs));
  m.options.seed = static_cast<std::uint64_t>(get_integer(j, "monte_carlo.seed", 0, std::numeric_limits<long long>::max(),
                                                          static_cast<long long>(m.options.seed)));
  m.options.release_jitter_s = require_range(get_number(j, "monte_carlo.release_jitter_ms", m.options.release_jitter_s * 1e3),
                                             0, 100, "monte_carlo.release_jitter_ms") *
                               1e-3;
  m.options.tracking_noise_rad = require_range(get_number(j, "monte_carlo.tracking_noise_rad", m.options.tracking_noise_rad),
                                               0, 0.5, "monte_carlo.tracking_noise_rad");
  m.options.gain_jitter = require_range(get_number(j, "monte_carlo.gain_jitter", m.options.gain_jitter), 0, 1, "monte_carlo.gain_jitter");
  m.options.mass_jitter = require_range(get_number(j, "monte_carlo.mass_jitter", m.options.mass_jitter), 0, 1, "monte_carlo.mass_jitter");
  return m;
}

nlohmann::json sim_json(const JobInfo& info) {
  nlohmann::json j = info.to_json(true);
  const std::string base = "/api/simulations/" + info.id;
  j["links"] = {{"self", base},
                {"job", "/api/jobs/" + info.id},
                {"events", "/api/jobs/" + info.id + "/events"},
                {"series", base + "/series"},
                {"csv", base + "/series.csv"},
                {"poses", base + "/poses"},
                {"download", base + "/result.json"}};
  return j;
}

JobInfo require_sim(App& app, const Request& req, bool done) {
  auto info = app.jobs().get(req.param("id"));
  if (!info || info->kind != kKind) throw ApiError(404, "not_found", "no simulation '" + req.param("id") + "'", "id");
  if (done && info->state != JobState::kDone)
    throw ApiError(409, "conflict", std::string("the simulation has not finished (job ") + to_string(info->state) + ")",
                   "id");
  return *info;
}

// The parsed result.json of the last simulations served.
std::shared_ptr<const nlohmann::json> cached_result(LruCache<nlohmann::json>& cache, JobManager& jobs,
                                                    const std::string& id) {
  return cache.get(id, [&] {
    const auto path = jobs.artifact(id, "result.json");
    if (!path) throw ApiError(404, "not_found", "the result of '" + id + "' is missing", "id");
    auto j = nlohmann::json::parse(read_file_bytes(*path), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("series"))
      throw data_corrupt("the result of simulation '" + id + "' does not read back");
    return std::make_shared<const nlohmann::json>(std::move(j));
  });
}

// every=N keeps every N-th record; max_frames=M (instead) picks the smallest such N.
std::size_t decimation(const Request& req, std::size_t n) {
  if (req.query_value("max_frames")) {
    if (req.query_value("every")) throw ApiError(400, "bad_request", "give every or max_frames, not both", "max_frames");
    const auto m = static_cast<std::size_t>(query_integer(req, "max_frames", 1, static_cast<long long>(kMaxFrames), 1));
    return std::max<std::size_t>(1, (n + m - 1) / m);
  }
  const auto every = static_cast<std::size_t>(query_integer(req, "every", 1, 100000, 1));
  if ((n + every - 1) / every > kMaxFrames)
    throw ApiError(422, "invalid_value",
                   "gives " + std::to_string((n + every - 1) / every) + " samples; at most " + std::to_string(kMaxFrames) +
                       " (raise every to " + std::to_string((n + kMaxFrames - 1) / kMaxFrames) + ")",
                   "every");
  return every;
}

nlohmann::json take_every(const nlohmann::json& a, std::size_t every) {
  if (every == 1 || !a.is_array()) return a;
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < a.size(); i += every) out.push_back(a[i]);
  return out;
}

// A finished simulation's artifact as an attachment named simulation-<id><ext>.
Response download(App& app, const Request& req, const std::string& artifact, const std::string& type,
                  const std::string& ext) {
  const JobInfo info = require_sim(app, req, true);
  const auto path = app.jobs().artifact(info.id, artifact);
  if (!path) throw ApiError(404, "not_found", "the file " + artifact + " is missing", "id");
  Response res = Response::bytes(read_file_bytes(*path), type);
  res.headers.emplace_back("Content-Disposition", "attachment; filename=\"simulation-" + info.id + ext + "\"");
  return res;
}

}  // namespace

void add_simulation_routes(App& app, Router& r) {
  auto results = std::make_shared<LruCache<nlohmann::json>>(4);

  r.add(Method::kPost, "/api/simulations",
        "Simulate a plan in Bullet (a job; answers 201 with the result when it ends within wait_ms, else 202)",
        [&app](Request& req) {
          const auto body = parse_json_body(req, app.config().decode);
          reject_unknown_fields(body, {"plan", "options", "monte_carlo", "wait_ms"});
          const std::string plan_id = get_string(body, "plan");
          const auto stored = JobManager::valid_id(plan_id) ? app.plans().get(plan_id) : nullptr;
          if (!stored) throw ApiError(404, "not_found", "no plan '" + plan_id + "'", "plan");
          if (stored->plan.status != PlanStatus::kOk)
            throw ApiError(409, "conflict",
                           std::string("the plan has no trajectory (status ") + to_string(stored->plan.status) + ")",
                           "plan");
          // The robot stands (and the ball lands) on its own floor.
          const SimulationOptions options =
              decode_options(body.value("options", nlohmann::json()), app.robot());
          const MonteCarloRequest mc = decode_monte_carlo(body, app.config().max_monte_carlo_runs);
          const int wait_ms = static_cast<int>(get_integer(body, "wait_ms", 0, app.config().max_wait_ms, 0));
          const CommandTrajectory commands = command_trajectory(stored->plan);
          try {  // impossible combinations (T_r not a multiple of dt, ...) are a 422, not a failed job
            check_simulation_input(app.model(), app.profile().actuators, commands, options);
          } catch (const InputError& e) {
            throw ApiError(422, "invalid_value", e.rule(), "options." + e.field());
          }
          nlohmann::json params = body;
          params.erase("wait_ms");
          const Model* model = &app.model();
          const std::string pid = stored->id;
          nlohmann::json phases = nlohmann::json::array();  // per command tick, for playback labels
          for (const Phase ph : stored->plan.phase) phases.push_back(to_string(ph));
          ComputeBudget* budget = &app.compute();
          const std::string id = app.jobs().submit(kKind, params, [model, commands, base_options = options, mc, pid, phases,
                                                                   budget, limits = app.profile().actuators](JobContext& ctx) {
            SimulationOptions run_options = base_options;
            run_options.stop = ctx.stop_token();  // checked every step: a cancel ends the run there
            ctx.progress(0.0, "simulating");
            SimulationResult res;
            try {
              res = simulate_throw(*model, limits, commands, run_options);
            } catch (const SimulationCancelled&) {
              throw JobCancelled{};
            }
            ctx.throw_if_cancelled();
            nlohmann::json full = nlohmann::json::parse(to_json(res, true, -1));
            full["plan"] = pid;
            full["T_r"] = commands.T_r;
            full["command_phases"] = phases;
            nlohmann::json q_rest = nlohmann::json::object();
            for (int i = 0; i < model->nq(); ++i) q_rest[model->q_joint(i).name] = commands.q_rest[i];
            full["q_rest"] = q_rest;
            full["options"] = simulation_options_json(run_options);
            nlohmann::json summary = full;
            summary.erase("series");
            if (mc.enabled) {
              ctx.progress(0.3, "monte carlo");
              MonteCarloOptions m = mc.options;
              // Threads from the process's budget, not one per core per job (the result
              // does not depend on the count).
              const ComputeBudget::Lease lease = budget->acquire();
              m.threads = lease.threads();
              MonteCarloResult mcr;
              try {
                mcr = simulate_monte_carlo(*model, limits, commands, run_options, m);
              } catch (const SimulationCancelled&) {
                throw JobCancelled{};
              }
              nlohmann::json mcj = monte_carlo_json(mcr, m);
              full["monte_carlo"] = mcj;
              summary["monte_carlo"] = std::move(mcj);
            }
            ctx.throw_if_cancelled();
            ctx.progress(0.95, "writing");
            ctx.write_artifact("result.json", full.dump());
            ctx.write_artifact("series.csv", time_series_csv(res));
            return summary;
          });
          auto answer = [id](const std::optional<JobInfo>& info, bool ended) {
            if (!info) throw ApiError(404, "not_found", "the simulation '" + id + "' was deleted while it ran", "id");
            Response res = Response::json(sim_json(*info), ended ? 201 : 202);
            res.headers.emplace_back("Location", "/api/simulations/" + id);
            return res;
          };
          if (wait_ms == 0) {
            const auto info = app.jobs().get(id);
            return answer(info, info && is_terminal(info->state));
          }
          // The wait holds no thread: the session polls (a 10 s wait must not stall /api/health).
          Response res;
          res.deferred = std::make_shared<JobWait>(app.jobs(), id, std::chrono::milliseconds(wait_ms), answer);
          return res;
        });

  r.add(Method::kGet, "/api/simulations", "Simulations, newest first", [&app](Request&) {
    nlohmann::json sims = nlohmann::json::array();
    for (const auto& j : app.jobs().list(kKind)) sims.push_back(j.to_json(false));
    return Response::json({{"simulations", std::move(sims)}});
  });

  r.add(Method::kGet, "/api/simulations/{id}", "One simulation: its job state and, once done, the result summary",
        [&app](Request& req) { return Response::json(sim_json(require_sim(app, req, false))); });

  r.add(Method::kDelete, "/api/simulations/{id}", "Delete a simulation (409 while it runs: cancel first)",
        [&app](Request& req) {
          require_sim(app, req, false);
          app.jobs().remove(req.param("id"));
          return Response::bytes({}, "application/json", 204);
        });

  r.add(Method::kGet, "/api/simulations/{id}/result.json", "The whole result (summary and time series) as a download",
        [&app](Request& req) { return download(app, req, "result.json", "application/json", ".json"); });

  r.add(Method::kGet, "/api/simulations/{id}/series",
        "Time series (every N-th record): commanded vs measured q, qd, qdd, torque per joint, with the actuator limits",
        [&app, results](Request& req) {
          const JobInfo info = require_sim(app, req, true);
          const auto full = cached_result(*results, app.jobs(), info.id);
          const nlohmann::json& s = full->at("series");
          const std::size_t every = decimation(req, s.at("t").size());
          const ActuatorLimits limits = app.profile().actuators;
          nlohmann::json joints = nlohmann::json::array();
          for (const auto& jj : s.at("joints")) {
            nlohmann::json o = nlohmann::json::object();
            for (const auto& [k, v] : jj.items()) o[k] = k == "name" ? v : take_every(v, every);
            const auto qi = app.model().find_q(jj.at("name").get<std::string>());
            if (qi) {
              const Joint& joint = app.model().q_joint(*qi);
              o["limits"] = {{"lower", finite_or_null(joint.lower)},
                             {"upper", finite_or_null(joint.upper)},
                             {"velocity", limits.max_velocity[*qi]},
                             {"acceleration", limits.caps.max_acceleration[*qi]},
                             {"torque", limits.max_torque[*qi]}};
            }
            joints.push_back(std::move(o));
          }
          nlohmann::json out = {{"id", info.id}, {"every", every}, {"records", s.at("t").size()},
                                {"t", take_every(s.at("t"), every)},
                                {"joints", std::move(joints)}};
          for (const char* k : {"com", "base_force", "base_moment", "cop", "ball", "energy", "actuator_work"})
            if (s.contains(k)) out[k] = take_every(s.at(k), every);
          out["torque_events"] = full->at("torque_events");
          out["velocity_events"] = full->at("velocity_events");
          return Response::json(out);
        });

  r.add(Method::kGet, "/api/simulations/{id}/series.csv", "The time series as CSV (one row per internal step)",
        [&app](Request& req) { return download(app, req, "series.csv", "text/csv; charset=utf-8", ".csv"); });

  r.add(Method::kGet, "/api/simulations/{id}/poses",
        "Measured link poses per frame for playback (every N-th record) and the ball; [x, y, z, qw, qx, qy, qz]",
        [&app, results](Request& req) {
          const JobInfo info = require_sim(app, req, true);
          const auto full = cached_result(*results, app.jobs(), info.id);
          const Model& m = app.model();
          const nlohmann::json& s = full->at("series");
          const nlohmann::json& t = s.at("t");
          const std::size_t every = decimation(req, t.size());
          VecX q = m.home_configuration();
          for (const auto& [name, v] : full->at("q_rest").items())
            if (const auto qi = m.find_q(name)) q[*qi] = v.get<double>();
          std::vector<std::pair<int, const nlohmann::json*>> measured;
          for (const auto& jj : s.at("joints"))
            if (const auto qi = m.find_q(jj.at("name").get<std::string>())) measured.emplace_back(*qi, &jj.at("q"));
          KinematicsData data(m);
          const nlohmann::json phases = full->value("command_phases", nlohmann::json::array());
          const double T_r = full->value("T_r", 0.0);
          nlohmann::json frames = nlohmann::json::array();
          const nlohmann::json& ball = s.contains("ball") ? s.at("ball") : nlohmann::json::array();
          for (std::size_t k = 0; k < t.size(); k += every) {
            for (const auto& [qi, series] : measured) q[qi] = (*series)[k].get<double>();
            update_kinematics(m, q, data);
            nlohmann::json f = {{"k", k}, {"t", t[k]}, {"poses", link_poses_json(data)}};
            if (!phases.empty() && T_r > 0) {
              // The command tick in force; after the last command the robot holds it.
              const auto tick = static_cast<std::size_t>(std::floor(t[k].get<double>() / T_r + 1e-9));
              f["phase"] = tick < phases.size() ? phases[tick] : nlohmann::json("hold");
            }
            if (k < ball.size()) f["ball"] = ball[k];
            frames.push_back(std::move(f));
          }
          return Response::json({{"id", info.id},
                                 {"frame", "world"},
                                 {"pose_layout", pose_layout_json()},
                                 {"every", every},
                                 {"records", t.size()},
                                 {"links", link_names_json(m)},
                                 {"frames", std::move(frames)},
                                 {"ball_path", full->at("ball_path")},
                                 {"landing", full->at("landing")},
                                 {"release", full->at("release")}});
        });
}

}  // namespace throwmap::server
