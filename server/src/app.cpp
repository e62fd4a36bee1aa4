#include "throwmap/server/app.hpp"

#include <map>

#include "json_util.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap::server {

namespace {

void append_bytes(std::string& buf, const void* data, std::size_t n) {
  buf.append(static_cast<const char*>(data), n);
}

}  // namespace

App::MeshSet build_mesh_set(const Model& model, bool collision) {
  static_assert(sizeof(float) == 4, "float32 buffer");
  App::MeshSet set;
  std::string buffer;
  std::map<const MeshData*, nlohmann::json> placed;  // meshes shared by several shapes are stored once
  nlohmann::json links = nlohmann::json::array();
  for (std::size_t li = 0; li < model.links.size(); ++li) {
    const Link& link = model.links[li];
    nlohmann::json shapes = nlohmann::json::array();
    for (const Shape& s : collision ? link.collisions : link.visuals) {
      nlohmann::json js = pose_json(s.X_LG);
      js["type"] = to_string(s.type);
      switch (s.type) {
        case ShapeType::kBox: js["half_extents"] = {s.half_extents.x(), s.half_extents.y(), s.half_extents.z()}; break;
        case ShapeType::kCylinder:
          js["radius"] = s.radius;
          js["length"] = s.length;
          break;
        case ShapeType::kSphere: js["radius"] = s.radius; break;
        case ShapeType::kMesh: {
          if (!s.mesh) continue;  // not loaded (load options)
          auto it = placed.find(s.mesh.get());
          if (it == placed.end()) {
            const MeshData& m = *s.mesh;
            nlohmann::json jm;
            jm["vertex_offset"] = buffer.size();
            jm["vertex_count"] = m.vertices.size();
            for (const auto& v : m.vertices) {
              const float xyz[3] = {v.x(), v.y(), v.z()};
              append_bytes(buffer, xyz, sizeof xyz);
            }
            jm["index_offset"] = buffer.size();
            jm["index_count"] = m.triangles.size() * 3;
            for (const auto& t : m.triangles) {
              const std::uint32_t idx[3] = {static_cast<std::uint32_t>(t.x()), static_cast<std::uint32_t>(t.y()),
                                            static_cast<std::uint32_t>(t.z())};
              append_bytes(buffer, idx, sizeof idx);
            }
            it = placed.emplace(s.mesh.get(), std::move(jm)).first;
          }
          js["mesh"] = it->second;
          break;
        }
      }
      shapes.push_back(std::move(js));
    }
    links.push_back({{"index", li}, {"name", link.name}, {"shapes", std::move(shapes)}});
  }
  set.buffer = std::make_shared<const std::string>(std::move(buffer));
  const std::string set_name = collision ? "collision" : "visual";
  // Built by appends: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  set.etag = "\"";
  set.etag += hex16(model.hash());
  set.etag += "-" + set_name + "\"";
  set.index = {{"format", "throwmap-mesh-1"},
               {"set", set_name},
               {"byte_order", "little"},
               {"vertex_type", "float32x3"},
               {"index_type", "uint32"},
               {"frame", "link"},
               {"units", "m"},
               {"byte_length", set.buffer->size()},
               {"buffer_url", "/api/robot/meshes.bin?set=" + set_name},
               {"links", std::move(links)}};
  return set;
}

App::App(AppConfig config) : config_(std::move(config)), started_(std::chrono::steady_clock::now()) {
  model_ = std::make_unique<const Model>(
      load_model(config_.model_path.empty() ? hubo_urdf_path() : config_.model_path));
  jobs_ = std::make_unique<JobManager>(config_.data_dir, config_.jobs);
  plans_ = std::make_unique<PlanStore>(config_.data_dir, *model_, config_.max_plans);
  visual_meshes_ = build_mesh_set(*model_, false);
  collision_meshes_ = build_mesh_set(*model_, true);
  add_meta_routes(*this, router_);
  add_robot_routes(*this, router_);
  add_collision_routes(*this, router_);
  add_job_routes(*this, router_);
  add_srm_routes(*this, router_);
  add_plan_routes(*this, router_);
  add_simulation_routes(*this, router_);
  add_render_routes(*this, router_);
  add_static_routes(*this, router_);
}

App::~App() { jobs_->shutdown(); }

double App::uptime_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

}  // namespace throwmap::server
