// Self-collision check of one configuration. One CollisionWorld per mode, built on
// first use; per-thread scratch comes from a small pool so requests never share one.
#include <mutex>
#include <string>

#include "collision_entry.hpp"
#include "json_util.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/server/app.hpp"

namespace throwmap::server {

App::CollisionEntry& App::collision(const std::string& mode_name) {
  const CollisionMode mode = collision_mode_from_string(mode_name);  // InputError -> 422
  std::lock_guard lock(collision_mutex_);
  for (auto& e : collision_worlds_)
    if (e->mode == to_string(mode)) return *e;
  auto e = std::make_shared<CollisionEntry>();
  e->mode = to_string(mode);
  // The robot's ACM for the mode (core's policy: the profile's file, the shipped one, or
  // sampled once and cached by model hash), and where it came from for the answer.
  RobotAcm acm = robot_->acm(mode);
  e->acm_source = std::move(acm.source);
  CollisionOptions options;
  options.mode = mode;
  e->world = std::make_unique<CollisionWorld>(model(), options, std::move(acm.acm));
  collision_worlds_.push_back(e);
  return *e;
}

void add_collision_routes(App& app, Router& r) {
  r.add(Method::kPost, "/api/robot/collision", "Self-collision check of a configuration: colliding link pairs",
        [&app](Request& req) {
          const Model& m = app.model();
          const auto body = parse_json_body(req, app.config().decode);
          reject_unknown_fields(body, {"q", "mode"});
          const VecX q = decode_configuration(body, "q", m);
          auto& entry = app.collision(get_string(body, "mode", std::string("proxy")));
          std::unique_ptr<CollisionScratch> scratch;
          {
            std::lock_guard lock(entry.pool_mutex);
            if (!entry.pool.empty()) {
              scratch = std::move(entry.pool.back());
              entry.pool.pop_back();
            }
          }
          if (!scratch) scratch = std::make_unique<CollisionScratch>(*entry.world);
          const CollisionResult res = entry.world->check(q, *scratch);
          {
            std::lock_guard lock(entry.pool_mutex);
            entry.pool.push_back(std::move(scratch));
          }
          nlohmann::json contacts = nlohmann::json::array();
          for (const auto& c : res.contacts)
            contacts.push_back({{"link_a", m.links[static_cast<std::size_t>(c.link_a)].name},
                                {"link_b", m.links[static_cast<std::size_t>(c.link_b)].name},
                                {"depth", c.depth}});
          return Response::json({{"free", res.free},
                                 {"mode", entry.mode},
                                 {"acm", entry.acm_source},
                                 {"contacts", std::move(contacts)},
                                 {"pairs_checked", entry.world->checked_pairs().size()},
                                 {"pairs_tested", res.pairs_tested}});
        });
}

}  // namespace throwmap::server
