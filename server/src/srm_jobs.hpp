// Private: SRM builds as jobs (routes_srm.cpp), shared with the plan routes, which start
// the default right-arm map through the same path so it is an ordinary map resource.
#pragma once

#include <nlohmann/json.hpp>
#include <filesystem>
#include <memory>
#include <string>

#include "throwmap/server/app.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap::server {

// Queues the build (InputError -> 422 before queuing; ApiError 503 when the queue is full)
// and returns the job id. `params` is stored with the job (mode is filled in).
std::string submit_srm_job(App& app, const SrmRequest& request, const std::string& mode, nlohmann::json params);

// A built map's map.srm, read back: a file that does not parse is data_corrupt (500,
// the server's fault, no server path in the answer), never the client's 422.
std::shared_ptr<const SparseReachableMap> load_stored_map(const std::filesystem::path& path, const std::string& id);

}  // namespace throwmap::server
