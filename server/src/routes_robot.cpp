// The loaded robot: summary, joints, meshes for the viewer, forward kinematics.
#include <map>
#include <mutex>

#include "compress.hpp"
#include "json_util.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/robot_profile.hpp"
#include "throwmap/server/app.hpp"

namespace throwmap::server {

namespace {

// gzip copies of the two mesh buffers, by ETag (the buffers never change while serving).
class GzipByEtag {
 public:
  std::shared_ptr<const std::string> get(const std::string& etag, const std::string& plain) {
    std::lock_guard lock(mutex_);
    auto& slot = entries_[etag];
    if (!slot) slot = std::make_shared<const std::string>(gzip_compress(plain));
    return slot;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const std::string>> entries_;
};

bool collision_set(const Request& req) {
  const std::string set = req.query_value("set").value_or("visual");
  if (set == "visual") return false;
  if (set == "collision") return true;
  throw ApiError(422, "invalid_value", "must be 'visual' or 'collision'", "set");
}

nlohmann::json joint_json(const Model& m, const Joint& j) {
  return {{"name", j.name},
          {"type", to_string(j.type)},
          {"q_index", j.q_index >= 0 ? nlohmann::json(j.q_index) : nlohmann::json(nullptr)},
          {"parent_link", m.links[static_cast<std::size_t>(j.parent_link)].name},
          {"child_link", m.links[static_cast<std::size_t>(j.child_link)].name},
          {"axis", vec3_json(j.axis)},
          {"origin", pose_json(j.X_PJ)},
          {"lower", finite_or_null(j.lower)},
          {"upper", finite_or_null(j.upper)},
          {"max_velocity", j.max_velocity},
          {"max_effort", j.max_effort}};
}

}  // namespace

void add_robot_routes(App& app, Router& r) {
  r.add(Method::kGet, "/api/robot", "Model summary: name, hash, degrees of freedom, links, the robot profile", [&app](Request&) {
    const Model& m = app.model();
    nlohmann::json links = nlohmann::json::array();
    for (const Link& l : m.links)
      links.push_back({{"name", l.name},
                       {"parent", l.parent_link >= 0 ? nlohmann::json(m.links[static_cast<std::size_t>(l.parent_link)].name)
                                                     : nlohmann::json(nullptr)},
                       {"mass", l.inertial.mass},
                       {"visuals", l.visuals.size()},
                       {"collisions", l.collisions.size()}});
    return Response::json({{"name", m.name},
                           {"hash", hex16(m.hash())},
                           {"nq", m.nq()},
                           {"num_links", m.links.size()},
                           {"num_joints", m.joints.size()},
                           {"total_mass", m.total_mass()},
                           {"root_link", m.links.empty() ? std::string() : m.links[0].name},
                           {"proxies", m.proxies},
                           {"links", std::move(links)},
                           // What `throwmap model profile` writes: chains, rest pose, floor, actuators, sources.
                           {"profile", nlohmann::json::parse(robot_profile_json(app.profile(), m))}});
  });

  r.add(Method::kGet, "/api/robot/joints", "Movable joints in configuration order with limits (SI units)",
        [&app](Request& req) {
          const Model& m = app.model();
          const bool all = req.query_value("all").value_or("false") == "true";
          nlohmann::json joints = nlohmann::json::array();
          if (all) {
            for (const Joint& j : m.joints) joints.push_back(joint_json(m, j));
          } else {
            for (int i = 0; i < m.nq(); ++i) joints.push_back(joint_json(m, m.q_joint(i)));
          }
          return Response::json({{"nq", m.nq()}, {"joints", std::move(joints)}});
        });

  r.add(Method::kGet, "/api/robot/meshes", "Index of the link geometry for the viewer (JSON beside the buffer)",
        [&app](Request& req) {
          const auto& set = app.meshes(collision_set(req));
          Response res = Response::json(set.index);
          res.headers.emplace_back("ETag", set.etag);
          return res;
        });

  r.add(Method::kGet, "/api/robot/meshes.bin", "Link mesh buffer: float32 xyz vertices and uint32 indices",
        [&app, gz = std::make_shared<GzipByEtag>()](Request& req) {
          const auto& set = app.meshes(collision_set(req));
          Response res;
          if (!req.if_none_match.empty() && req.if_none_match == set.etag) {
            res = Response::bytes({}, "application/octet-stream", 304);
          } else {
            res = Response::shared(set.buffer, "application/octet-stream");
            // The plain length, for a progress bar over a compressed transfer.
            res.headers.emplace_back("X-Uncompressed-Length", std::to_string(set.buffer->size()));
            if (accepts_gzip(req.accept_encoding)) use_gzip(res, gz->get(set.etag, *set.buffer));
          }
          add_vary_accept_encoding(res);
          res.headers.emplace_back("ETag", set.etag);
          res.headers.emplace_back("Cache-Control", "no-cache");
          return res;
        });

  r.add(Method::kPost, "/api/robot/fk", "Forward kinematics: every link pose for a joint configuration",
        [&app](Request& req) {
          const Model& m = app.model();
          const auto body = parse_json_body(req, app.config().decode);
          reject_unknown_fields(body, {"q"});
          const VecX q = decode_configuration(body, "q", m);
          KinematicsData data(m);
          forward_kinematics(m, q, data);
          nlohmann::json links = nlohmann::json::array();
          for (std::size_t i = 0; i < m.links.size(); ++i) {
            nlohmann::json l = pose_json(data.X_WL[i]);
            l["name"] = m.links[i].name;
            links.push_back(std::move(l));
          }
          std::vector<double> qv(q.data(), q.data() + q.size());
          return Response::json({{"q", qv}, {"frame", "world"}, {"links", std::move(links)}});
        });
}

}  // namespace throwmap::server
