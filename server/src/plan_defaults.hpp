// Private: what the plan and sweep routes share, so neither holds its own copy: the bounds
// a request (or a sweep's template) may ask within, and which SRM job is the server's
// default map.
#pragma once

#include "throwmap/server/app.hpp"
#include "throwmap/server/jobs.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap::server {

// A request holds a planner (and a thread) for at most max_budget_ms; a target [x, y] is
// on the robot's floor.
inline ThrowRequestLimits request_limits(const App& app) {
  ThrowRequestLimits caps;
  caps.max_candidates = 5000;
  caps.max_solutions = 32;
  caps.max_budget_ms = 5000;
  return app.robot().request_limits(caps);
}

// A job of the default map at today's sample count (in any state).
inline bool is_default_map(const App& app, const JobInfo& j) {
  return j.kind == "srm" && j.params.is_object() && j.params.value("default", false) &&
         j.params.value("samples", 0LL) == static_cast<long long>(app.config().default_srm_samples);
}

}  // namespace throwmap::server
