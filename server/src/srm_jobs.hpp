// Private: SRM builds as jobs (routes_srm.cpp), shared with the plan routes, which start
// the default right-arm map through the same path so it is an ordinary map resource.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "throwmap/server/app.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap::server {

// Queues the build (InputError -> 422 before queuing; ApiError 503 when the queue is full)
// and returns the job id. `params` is stored with the job (mode is filled in).
std::string submit_srm_job(App& app, const SrmRequest& request, const std::string& mode, nlohmann::json params);

}  // namespace throwmap::server
