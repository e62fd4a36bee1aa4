// Offscreen images: GET /api/render.png draws the robot, a map, a plan and a simulation
// through the render module (EGL), and GET /api/render/status says which GL it uses.
// The renderer (one thread owning the GL context) starts on the first request; when
// no EGL display opens (or THROWMAP_RENDER=off) both routes still answer: the image
// route with 503 and the reason.
#include <mutex>

#include "lru_cache.hpp"
#include "srm_jobs.hpp"
#include "throwmap/render/render_request.hpp"
#include "throwmap/server/app.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap::server {

namespace {

class RenderState {
 public:
  explicit RenderState(const Model& model) : model_(model) {}

  render::Renderer& renderer() {
    std::call_once(started_, [this] {
      renderer_ = std::make_unique<render::Renderer>();
      if (renderer_->status().available) geometry_ = std::make_unique<render::RobotGeometry>(model_);
    });
    return *renderer_;
  }
  const render::RobotGeometry& geometry() const { return *geometry_; }

  // The last maps drawn: a map never changes once built.
  std::shared_ptr<const SparseReachableMap> map(JobManager& jobs, const std::string& id) {
    const auto info = JobManager::valid_id(id) ? jobs.get(id) : std::nullopt;
    if (!info || info->kind != "srm") throw ApiError(404, "not_found", "no map '" + id + "'", "srm");
    if (info->state != JobState::kDone)
      throw ApiError(409, "conflict", std::string("the map is not built (job ") + to_string(info->state) + ")", "srm");
    return maps_.get(id, [&] {
      const auto path = jobs.artifact(id, "map.srm");
      if (!path) throw ApiError(404, "not_found", "the map file of '" + id + "' is missing", "srm");
      return load_stored_map(*path, id);
    });
  }

 private:
  const Model& model_;
  std::once_flag started_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::RobotGeometry> geometry_;
  LruCache<SparseReachableMap> maps_{2};  // the last maps drawn: a map never changes once built
};

nlohmann::json status_json(const render::RenderStatus& s) {
  return {{"available", s.available}, {"reason", s.reason},     {"platform", s.platform},
          {"vendor", s.vendor},       {"renderer", s.renderer}, {"gl_version", s.gl_version},
          {"max_side", render::kMaxImageSide}, {"max_pixels", render::kMaxImagePixels}};
}

ApiError unavailable(const std::string& reason) {
  ApiError e(503, "render_unavailable", reason);
  e.headers.emplace_back("Retry-After", "60");
  return e;
}

}  // namespace

void add_render_routes(App& app, Router& r) {
  auto state = std::make_shared<RenderState>(app.model());

  r.add(Method::kGet, "/api/render/status", "Offscreen rendering: available or why not, EGL platform, GL renderer",
        [state](Request&) { return Response::json(status_json(state->renderer().status())); });

  r.add(Method::kGet, "/api/render.png",
        "Render the robot (pose, plan or simulation time), an SRM, a plan's paths and a throw, or Fig. 2 / 3, as PNG",
        [&app, state](Request& req) {
          const Model& model = app.model();
          std::map<std::string, std::string, std::less<>> params;
          for (const auto& [k, v] : req.query)
            // access_token: an <img src> cannot send a header (the router checked it).
            if (k != "srm" && k != "plan" && k != "simulation" && k != "access_token") params.emplace(k, v);
          // Bad parameters are 422 before anything is loaded or queued.
          const render::RenderRequest request = render::render_request_from_params(params, model);
          render::Renderer& renderer = state->renderer();
          if (!renderer.status().available) throw unavailable(renderer.status().reason);

          std::shared_ptr<const SparseReachableMap> map;
          if (const auto id = req.query_value("srm")) map = state->map(app.jobs(), *id);
          std::optional<render::ThrowTrack> track;
          std::optional<render::SimulationTrack> simulation;
          std::string plan_id = req.query_value("plan").value_or("");
          if (const auto id = req.query_value("simulation")) {
            const auto info = JobManager::valid_id(*id) ? app.jobs().get(*id) : std::nullopt;
            if (!info || info->kind != "simulation")
              throw ApiError(404, "not_found", "no simulation '" + *id + "'", "simulation");
            if (info->state != JobState::kDone)
              throw ApiError(409, "conflict", std::string("the simulation has not finished (job ") +
                                                  to_string(info->state) + ")", "simulation");
            const auto path = app.jobs().artifact(*id, "result.json");
            if (!path) throw ApiError(404, "not_found", "the result of '" + *id + "' is missing", "simulation");
            const std::string text = read_file_bytes(*path);
            try {
              simulation = render::simulation_track_from_json(text);
            } catch (const std::exception&) {  // the server's own file: its fault, not the client's 422
              throw data_corrupt("the result of simulation '" + *id + "' does not read back");
            }
            // The simulated plan gives the trajectory and the joints the series leave out.
            if (plan_id.empty()) {
              const auto j = nlohmann::json::parse(text, nullptr, false);
              if (j.is_object() && j.contains("plan") && j["plan"].is_string()) plan_id = j["plan"].get<std::string>();
            }
          }
          if (!plan_id.empty()) {
            const auto stored = JobManager::valid_id(plan_id) ? app.plans().get(plan_id) : nullptr;
            if (!stored) throw ApiError(404, "not_found", "no plan '" + plan_id + "'", "plan");
            if (stored->plan.status != PlanStatus::kOk)
              throw ApiError(409, "conflict", std::string("the plan has no trajectory (status ") +
                                                  to_string(stored->plan.status) + ")", "plan");
            track = render::throw_track_from_plan(stored->plan, model);
          }
          render::SceneSources sources;
          sources.model = &model;
          sources.geometry = &state->geometry();
          sources.srm = map.get();
          sources.track = track ? &*track : nullptr;
          sources.simulation = simulation ? &*simulation : nullptr;
          render::Image image;
          try {
            image = render::render_request(renderer, request, sources);
          } catch (const render::RenderError& e) {
            if (e.kind() == render::RenderError::Kind::kBusy) {
              ApiError busy(503, "render_busy", e.what());
              busy.headers.emplace_back("Retry-After", "1");
              throw busy;
            }
            throw unavailable(e.what());
          }
          Response res = Response::bytes(render::encode_png(image), "image/png");
          res.headers.emplace_back("Cache-Control", "no-store");
          res.headers.emplace_back("X-Renderer", renderer.status().platform + "; " + renderer.status().renderer);
          return res;
        });
}

}  // namespace throwmap::server
