// /api/sweeps: throwability maps (core/sweep.hpp) as jobs. A sweep plans (and simulates,
// and optionally Monte Carlos) a request template at every target of a floor grid or
// list, on a built map; its rows come back as JSON or CSV, and any cell can be re-planned
// exactly as the sweep planned it, to be viewed and simulated like any plan.
#include <cmath>
#include <limits>
#include <sstream>

#include "collision_entry.hpp"
#include "json_util.hpp"
#include "plan_defaults.hpp"
#include "srm_jobs.hpp"
#include "throwmap/server/app.hpp"
#include "throwmap/server/plan_store.hpp"
#include "throwmap/error.hpp"
#include "throwmap/srm_index.hpp"
#include "throwmap/sweep.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap::server {

namespace {

constexpr const char* kKind = "sweep";
// A server sweep is bounded like a request: each target is a full search and simulation.
constexpr int kMaxTargets = 2500;
constexpr long long kMaxMonteCarlo = 1000;

nlohmann::json sweep_links(const std::string& id) {
  const std::string base = "/api/sweeps/" + id;
  return {{"self", base},
          {"job", "/api/jobs/" + id},
          {"events", "/api/jobs/" + id + "/events"},
          {"results", base + "/results"},
          {"csv", base + "/results.csv"}};
}

nlohmann::json sweep_json(const JobInfo& info) {
  nlohmann::json j = info.to_json(true);
  j["links"] = sweep_links(info.id);
  return j;
}

SweepAxis axis_of(const nlohmann::json& body, const std::string& field) {
  const auto it = body.find(field);
  if (it == body.end() || !it->is_array() || it->size() != 3 || !(*it)[0].is_number() || !(*it)[1].is_number() ||
      !(*it)[2].is_number_integer())
    throw ApiError(400, "bad_request", "must be [min, max, n] (metres, metres, count)", field);
  SweepAxis a;
  a.min = (*it)[0].get<double>();
  a.max = (*it)[1].get<double>();
  const long long n = (*it)[2].get<long long>();
  if (!std::isfinite(a.min) || !std::isfinite(a.max)) throw ApiError(422, "invalid_value", "must be finite", field);
  if (n < 1) throw ApiError(422, "invalid_value", "n must be at least 1 (an empty grid has no targets)", field);
  if (n > kMaxTargets) throw ApiError(422, "invalid_value", "n must be at most " + std::to_string(kMaxTargets), field);
  if (a.max < a.min) throw ApiError(422, "invalid_value", "max must be >= min", field);
  if (n == 1 && a.max != a.min) throw ApiError(422, "invalid_value", "n = 1 needs min = max", field);
  a.n = static_cast<int>(n);
  return a;
}

SweepGrid grid_of(const nlohmann::json& body) {
  const bool listed = body.contains("targets") && !body["targets"].is_null();
  if (listed && (body.contains("x") || body.contains("y")))
    throw ApiError(400, "bad_request", "give either x and y (a grid) or targets (a list), not both", "targets");
  SweepGrid g;
  if (listed) {
    const auto& t = body["targets"];
    if (!t.is_array() || t.empty()) throw ApiError(400, "bad_request", "must be a non-empty array of [x, y]", "targets");
    if (t.size() > static_cast<std::size_t>(kMaxTargets))
      throw ApiError(422, "invalid_value", "at most " + std::to_string(kMaxTargets) + " targets", "targets");
    g.kind = "list";
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string f = "targets[" + std::to_string(i) + "]";
      if (!t[i].is_array() || t[i].size() != 2 || !t[i][0].is_number() || !t[i][1].is_number())
        throw ApiError(400, "bad_request", "must be [x, y] in metres", f);
      const double x = t[i][0].get<double>(), y = t[i][1].get<double>();
      if (!std::isfinite(x) || !std::isfinite(y)) throw ApiError(422, "invalid_value", "must be finite", f);
      g.targets.push_back({x, y, -1, -1});
    }
    return g;
  }
  if (!body.contains("x") || !body.contains("y"))
    throw ApiError(400, "bad_request", "give x and y as [min, max, n], or targets", body.contains("x") ? "y" : "x");
  const SweepAxis x = axis_of(body, "x"), y = axis_of(body, "y");
  if (static_cast<long long>(x.n) * y.n > kMaxTargets)
    throw ApiError(422, "invalid_value", "the grid has more than " + std::to_string(kMaxTargets) + " targets", "x");
  return make_sweep_grid(x, y);
}

// The map a sweep plans on: the body's "srm" (a built map), else the newest built default
// map (a sweep does not start one: plan once, or build one and pass its id).
std::string map_of(App& app, const nlohmann::json& body) {
  if (body.contains("srm") && !body["srm"].is_null()) {
    const std::string id = get_string(body, "srm");
    const auto info = JobManager::valid_id(id) ? app.jobs().get(id) : std::nullopt;
    if (!info || info->kind != "srm") throw ApiError(404, "not_found", "no map '" + id + "'", "srm");
    if (info->state != JobState::kDone)
      throw ApiError(409, "conflict", std::string("the map is not built (job ") + to_string(info->state) + ")", "srm");
    return id;
  }
  for (const JobInfo& j : app.jobs().list("srm"))
    if (is_default_map(app, j) && j.state == JobState::kDone) return j.id;
  throw ApiError(409, "conflict",
                 "the default map is not built yet: plan once (POST /api/plans) or build a map (POST /api/srm) and pass "
                 "its id",
                 "srm");
}

// The definition of a sweep from its stored parameters (the same at submission and when a
// cell is re-planned): grid, template over the sweep defaults, seed, Monte Carlo options.
SweepDefinition definition_of(const App& app, const nlohmann::json& params) {
  SweepDefinition d;
  d.grid = grid_of(params);
  d.request = app.robot().sweep_request();
  if (const auto it = params.find("request"); it != params.end() && !it->is_null()) {
    if (!it->is_object()) throw ApiError(400, "bad_request", "must be an object", "request");
    try {
      d.request = throw_request_from_json(*it, app.model(), d.request, request_limits(app));
    } catch (const InputError& e) {
      throw ApiError(422, "invalid_value", e.rule(), "request." + e.field());
    }
  }
  // Absent fields keep core's sweep defaults (SweepDefinition).
  d.seed = static_cast<std::uint64_t>(get_integer(params, "seed", 0, std::numeric_limits<long long>::max(),
                                                  static_cast<long long>(d.seed)));
  d.simulate = get_bool(params, "simulate", d.simulate);
  d.monte_carlo = static_cast<int>(get_integer(params, "monte_carlo", 0, kMaxMonteCarlo, d.monte_carlo));
  d.within_radius = get_number(params, "radius", d.within_radius);
  if (!(d.within_radius > 0) || !std::isfinite(d.within_radius))
    throw ApiError(422, "invalid_value", "must be > 0 [m]", "radius");
  return d;
}

// What planning on a stored map needs, held for one job or one cell re-plan.
struct MapContext {
  std::shared_ptr<const SparseReachableMap> map;
  std::unique_ptr<SrmIndex> index;
  const CollisionWorld* world = nullptr;
};

MapContext load_map(App& app, const std::string& srm) {
  const auto info = app.jobs().get(srm);
  const auto path = app.jobs().artifact(srm, "map.srm");
  if (!info || !path) throw ApiError(404, "not_found", "the map '" + srm + "' is gone", "srm");
  MapContext m;
  m.map = load_stored_map(*path, srm);
  m.index = std::make_unique<SrmIndex>(*m.map, SrmIndexKind::kVoxelHash);
  m.world = app.collision(info->params.value("mode", std::string("proxy"))).world.get();
  return m;
}

SweepContext sweep_context(App& app, const MapContext& m) {
  return app.robot().sweep_context(*m.world, *m.map, *m.index);
}

JobInfo require_sweep(App& app, const Request& req) {
  const std::string& id = req.param("id");
  auto info = JobManager::valid_id(id) ? app.jobs().get(id) : std::nullopt;
  if (!info || info->kind != kKind) throw ApiError(404, "not_found", "no sweep '" + id + "'", "id");
  return *info;
}

JobInfo require_done(App& app, const Request& req) {
  JobInfo info = require_sweep(app, req);
  if (info.state != JobState::kDone)
    throw ApiError(409, "conflict", std::string("the sweep is not done (job ") + to_string(info.state) + ")", "id");
  return info;
}

}  // namespace

void add_sweep_routes(App& app, Router& r) {
  r.add(Method::kPost, "/api/sweeps",
        "Start a throwability map: plan (and simulate) a request at every target of a floor grid (a job)",
        [&app](Request& req) {
          const auto body = parse_json_body(req, app.config().decode);
          reject_unknown_fields(body, {"x", "y", "targets", "request", "srm", "seed", "simulate", "monte_carlo", "radius"});
          const SweepDefinition d = definition_of(app, body);  // every field checked before the job is queued
          nlohmann::json params = body;
          params["srm"] = map_of(app, body);
          // The template's own rules (and those against the map: the chain, q_initial) are
          // the planner's: one candidate of the first target finds them now, not mid-job.
          // The map, loaded once, is the job's too.
          const auto m = std::make_shared<const MapContext>(load_map(app, params["srm"].get<std::string>()));
          {
            ThrowPlanner planner(*m->world, *m->map, *m->index, app.profile().actuators);
            ThrowRequest probe = d.request;
            probe.p_WT.x() = d.grid.targets.front().x;
            probe.p_WT.y() = d.grid.targets.front().y;
            probe.max_candidates = 1;
            probe.solutions = 1;
            try {
              (void)planner.plan(probe);
            } catch (const InputError& e) {
              throw ApiError(422, "invalid_value", e.rule(), "request." + e.field());
            }
          }
          App* a = &app;
          const std::string id = app.jobs().submit(kKind, params, [a, m, d](JobContext& ctx) {
            std::vector<std::size_t> indices(d.grid.targets.size());
            for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = i;
            // The targets' threads come from the process's budget (the rows do not depend on it).
            ComputeBudget::Lease lease = a->compute().acquire(a->config().srm_threads);
            SweepRunOptions options;
            options.threads = lease.threads();
            options.stop = ctx.stop_token();
            options.progress = [&ctx](std::size_t done, std::size_t total) {
              ctx.progress(0.98 * static_cast<double>(done) / static_cast<double>(total ? total : 1), "planning");
            };
            SweepTable table;
            table.definition = to_json(d, a->model());
            try {
              table.rows = run_sweep(sweep_context(*a, *m), d, indices, options);
            } catch (const SimulationCancelled&) {
              throw JobCancelled{};
            }
            ctx.throw_if_cancelled();
            ctx.progress(0.98, "writing");
            std::string csv = sweep_csv_header(), jsonl;
            for (const auto& row : table.rows) {
              csv += sweep_csv_line(row);
              jsonl += sweep_jsonl_line(row);
            }
            const nlohmann::ordered_json summary = sweep_summary(table);
            ctx.write_artifact("results.csv", csv);
            ctx.write_artifact("results.jsonl", jsonl);
            ctx.write_artifact("summary.json", summary.dump(2));
            return nlohmann::json::parse(summary.dump());
          });
          return Response::json(sweep_json(*app.jobs().get(id)), 202);
        });

  r.add(Method::kGet, "/api/sweeps", "Sweeps (queued, running and ended), newest first", [&app](Request&) {
    nlohmann::json list = nlohmann::json::array();
    for (const JobInfo& j : app.jobs().list(kKind)) list.push_back(sweep_json(j));
    return Response::json({{"sweeps", list}});
  });

  r.add(Method::kGet, "/api/sweeps/{id}", "One sweep: state, progress and, when done, its summary",
        [&app](Request& req) { return Response::json(sweep_json(require_sweep(app, req))); });

  r.add(Method::kGet, "/api/sweeps/{id}/results", "The sweep's rows as JSON (columns: docs/sweep.md)",
        [&app](Request& req) {
          const JobInfo info = require_done(app, req);
          const auto path = app.jobs().artifact(info.id, "results.jsonl");
          if (!path) throw ApiError(404, "not_found", "the results of '" + info.id + "' are missing", "id");
          nlohmann::json rows = nlohmann::json::array();
          std::istringstream in(read_file_bytes(*path));
          for (std::string line; std::getline(in, line);) {
            if (line.empty()) continue;
            try {
              rows.push_back(nlohmann::json::parse(line));
            } catch (const nlohmann::json::exception&) {
              throw data_corrupt("the results of sweep '" + info.id + "' do not read back");
            }
          }
          return Response::json({{"columns", sweep_columns()}, {"rows", rows}});
        });

  r.add(Method::kGet, "/api/sweeps/{id}/results.csv", "The sweep's rows as CSV (columns: docs/sweep.md)",
        [&app](Request& req) {
          const JobInfo info = require_done(app, req);
          const auto path = app.jobs().artifact(info.id, "results.csv");
          if (!path) throw ApiError(404, "not_found", "the results of '" + info.id + "' are missing", "id");
          Response res = Response::bytes(read_file_bytes(*path), "text/csv; charset=utf-8");
          res.headers.emplace_back("Content-Disposition", "attachment; filename=\"sweep-" + info.id + ".csv\"");
          return res;
        });

  r.add(Method::kPost, "/api/sweeps/{id}/cells/{index}/plan",
        "Re-plan one cell exactly as the sweep planned it (same request and seed) and store the plan",
        [&app](Request& req) {
          const JobInfo info = require_sweep(app, req);
          const SweepDefinition d = definition_of(app, info.params);
          long long index = -1;
          try {
            std::size_t used = 0;
            index = std::stoll(req.param("index"), &used);
            if (used != req.param("index").size()) index = -1;
          } catch (const std::exception&) {
            index = -1;
          }
          if (index < 0 || static_cast<std::size_t>(index) >= d.grid.targets.size())
            throw ApiError(404, "not_found",
                           "no cell " + req.param("index") + " (the sweep has " + std::to_string(d.grid.targets.size()) +
                               ")",
                           "index");
          const std::string srm = info.params.value("srm", std::string());
          const auto srm_info = app.jobs().get(srm);
          if (!srm_info || srm_info->state != JobState::kDone)
            throw ApiError(409, "conflict", "the sweep's map '" + srm + "' is gone", "srm");
          const auto pin = app.jobs().pin(srm);
          const MapContext m = load_map(app, srm);
          ThrowPlanner planner(*m.world, *m.map, *m.index, app.profile().actuators);
          ThrowRequest request = d.request;
          const SweepTarget& t = d.grid.targets[static_cast<std::size_t>(index)];
          request.p_WT.x() = t.x;
          request.p_WT.y() = t.y;
          request.seed = sweep_target_seed(d.seed, static_cast<std::size_t>(index), 0);  // as sweep_row
          const auto stored = app.plans().add(planner.plan(request), srm);
          nlohmann::json j = stored->json;
          j["links"] = plan_links(stored->id);
          j["links"]["sweep"] = "/api/sweeps/" + info.id;
          Response res = Response::json(j, 201);
          res.headers.emplace_back("Location", "/api/plans/" + stored->id);
          return res;
        });
}

}  // namespace throwmap::server
