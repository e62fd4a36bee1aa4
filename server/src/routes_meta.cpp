// Health, version and the OpenAPI document.
#include "json_util.hpp"
#include "throwmap/server/app.hpp"

namespace throwmap::server {

void add_meta_routes(App& app, Router& r) {
  r.add(Method::kGet, "/api/health", "Liveness and job queue load",
        [&app](Request&) {
          const App::StorageStatus st = app.storage_status();
          nlohmann::json j = {{"status", st.ok ? "ok" : "degraded"},
                              {"uptime_s", app.uptime_s()},
                              {"jobs",
                               {{"queued", app.jobs().queued()},
                                {"running", app.jobs().running()},
                                {"stored", app.jobs().stored()},
                                {"disk_bytes", app.jobs().disk_bytes()}}},
                              {"storage", {{"ok", st.ok}, {"free_bytes", st.free_bytes}}}};
          j["reason"] = st.ok ? nlohmann::json(nullptr) : nlohmann::json(st.reason);
          return Response::json(j);
        },
        true);
  r.add(Method::kGet, "/api/version", "Server, API and model versions",
        [&app](Request&) {
          return Response::json({{"name", "throwmap"},
                                 {"version", THROWMAP_VERSION},
                                 {"api", 1},
                                 {"model", app.model().name},
                                 {"model_hash", hex16(app.model().hash())}});
        },
        true);
  r.add(Method::kGet, "/api/openapi.json", "This API as an OpenAPI 3 document",
        [](Request&) { return Response::bytes(openapi_document(), "application/json"); }, true);
}

}  // namespace throwmap::server
