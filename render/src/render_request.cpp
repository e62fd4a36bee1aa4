#include "throwmap/render/render_request.hpp"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/render/figure.hpp"
#include "throwmap/srm_export.hpp"

namespace throwmap::render {

namespace {

double parse_number(const std::string& field, std::string_view text) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    throw InputError(field, "'" + std::string(text) + "' is not a finite number");
  return v;
}

int parse_int(const std::string& field, const std::string& text) {
  int v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) throw InputError(field, "'" + text + "' is not an integer");
  return v;
}

Vec3 parse_vec3(const std::string& field, const std::string& text) {
  Vec3 v;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find(',', start) : text.size();
    if (end == std::string::npos) throw InputError(field, "must be x,y,z");
    v[i] = parse_number(field, std::string_view(text).substr(start, end - start));
    start = end + 1;
  }
  return v;
}

VecX parse_q(const std::string& text, const Model& model, VecX q) {
  auto set = [&](const std::string& name, double value) {
    const auto qi = model.find_q(name);
    if (!qi) throw InputError("q", "'" + name + "' is not a movable joint");
    const Joint& j = model.q_joint(*qi);
    if (value < j.lower - 1e-9 || value > j.upper + 1e-9)
      throw InputError("q", "'" + name + "' = " + std::to_string(value) + " is outside its limits");
    q[*qi] = value;
  };
  if (!text.empty() && text.front() == '{') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception&) {
      throw InputError("q", "not valid JSON");
    }
    for (const auto& [name, v] : j.items()) {
      if (!v.is_number()) throw InputError("q", "'" + name + "' must be a number");
      set(name, v.get<double>());
    }
    return q;
  }
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw InputError("q", "'" + item + "' is not NAME:VALUE");
    set(item.substr(0, colon), parse_number("q", std::string_view(item).substr(colon + 1)));
  }
  return q;
}

VecX release_or_time_pose(const RenderRequest& r, const SceneSources& src) {
  const Model& model = *src.model;
  if (r.q.size() != 0) return r.q;
  VecX base = model.home_configuration();
  if (src.track && !src.track->q.empty()) {
    const std::size_t row = r.t ? src.track->row_at(*r.t) : static_cast<std::size_t>(std::max(0, src.track->release_step));
    base = src.track->q[row];
  }
  if (src.simulation && src.simulation->has_series())
    return src.simulation->configuration_at(r.t ? *r.t : src.simulation->t_release, model,
                                            src.track && !src.track->q.empty() ? src.track->q.front() : base);
  return base;
}

// Ball centre at time t of the simulation: the recorded flight after release, else the grasp point.
std::optional<Vec3> ball_at(const SimulationTrack& sim, double t) {
  if (!sim.released || sim.ball_t.empty() || t < sim.ball_t.front()) return std::nullopt;
  const auto it = std::lower_bound(sim.ball_t.begin(), sim.ball_t.end(), t);
  const std::size_t i = std::min(static_cast<std::size_t>(it - sim.ball_t.begin()), sim.ball_t.size() - 1);
  return sim.ball_p_W[i];
}

}  // namespace

RenderRequest render_request_from_params(const std::map<std::string, std::string, std::less<>>& params,
                                         const Model& model) {
  static const std::set<std::string, std::less<>> kKnown = {
      "width", "height", "camera", "eye", "look_at", "up", "fov_deg", "projection", "ortho_height",
      "show",  "q",      "pose",   "t",   "figure",  "srm_color"};
  RenderRequest r;
  for (const auto& [key, value] : params)
    if (!kKnown.count(key)) throw InputError(key, "unknown render parameter");
  auto get = [&](const char* key) -> const std::string* {
    const auto it = params.find(key);
    return it == params.end() ? nullptr : &it->second;
  };
  if (auto v = get("width")) r.width = parse_int("width", *v);
  if (auto v = get("height")) r.height = parse_int("height", *v);
  validate_image_size(r.width, r.height);
  if (auto v = get("camera")) r.preset = camera_preset_from_string(*v);
  if (auto v = get("eye")) r.eye = parse_vec3("eye", *v);
  if (auto v = get("look_at")) r.look_at = parse_vec3("look_at", *v);
  if (auto v = get("up")) r.up = parse_vec3("up", *v);
  if (r.look_at && !r.eye) throw InputError("eye", "required with look_at");
  if (auto v = get("fov_deg")) r.fov_deg = parse_number("fov_deg", *v);
  if (!(r.fov_deg > 1.0 && r.fov_deg < 170.0)) throw InputError("fov_deg", "must lie in (1, 170) degrees");
  if (auto v = get("projection")) r.projection = projection_from_string(*v);
  if (auto v = get("ortho_height")) {
    r.ortho_height = parse_number("ortho_height", *v);
    if (!(*r.ortho_height > 0)) throw InputError("ortho_height", "must be positive");
  }
  if (auto v = get("show")) r.show = parse_show(*v);
  if (auto v = get("pose")) {
    const auto it = model.named_poses.find(*v);
    if (it == model.named_poses.end()) throw InputError("pose", "'" + *v + "' is not a named pose of the model");
    r.q = it->second;
  }
  if (auto v = get("q")) r.q = parse_q(*v, model, r.q.size() ? r.q : model.home_configuration());
  if (auto v = get("t")) r.t = parse_number("t", *v);
  if (auto v = get("figure")) {
    if (*v == "fig2") r.figure = Figure::kFig2;
    else if (*v == "fig3") r.figure = Figure::kFig3;
    else if (!v->empty()) throw InputError("figure", "'" + *v + "' is not fig2 or fig3");
  }
  if (auto v = get("srm_color")) {
    if (*v == "height") r.srm_coloring = SrmColoring::kHeight;
    else if (*v == "uniform") r.srm_coloring = SrmColoring::kUniform;
    else if (*v == "manipulability") r.srm_coloring = SrmColoring::kMeasure;
    else throw InputError("srm_color", "'" + *v + "' is not height, uniform or manipulability");
  }
  return r;
}

Scene build_scene(const RenderRequest& r, const SceneSources& src) {
  TM_ASSERT(src.model != nullptr && src.geometry != nullptr);
  const Model& model = *src.model;
  ShowSet show;
  if (r.show) {
    show = *r.show;
  } else {
    show.shells = show.ground = true;
    show.srm = src.srm != nullptr;
    show.trajectory = show.target = src.track != nullptr;
    show.ball = src.simulation != nullptr || src.track != nullptr;
    show.target = show.target || (src.simulation != nullptr && src.simulation->target_W.allFinite());
  }
  if (show.srm && !src.srm) throw InputError("srm", "show=srm needs a map");
  if (show.trajectory && !src.track) throw InputError("plan", "show=trajectory needs a plan");
  const Palette palette;
  Scene scene;
  scene.width = r.width;
  scene.height = r.height;
  const VecX q = release_or_time_pose(r, src);
  if (show.proxies) add_robot(scene, *src.geometry, model, q, RobotView::kProxies, palette.proxies);
  if (show.shells) {
    Rgba c = palette.shells;
    if (show.proxies) c.a = 90;  // both: the shells as a veil over the proxies
    add_robot(scene, *src.geometry, model, q, RobotView::kShells, c);
  }
  if (show.srm) {
    SrmStyle style;
    style.coloring = r.srm_coloring;
    style.color = palette.srm;
    style.max_points = r.srm_max_points;
    if (style.coloring == SrmColoring::kMeasure) style.measure = srm_measure(model, *src.srm, SrmColor::kManipulability);
    add_srm(scene, model, *src.srm, style);
  }
  if (show.trajectory) add_throw_track(scene, model, *src.track, palette, 3.0f, r.trajectory_on_top);
  Vec3 target = Vec3::Constant(std::nan(""));
  if (src.track) target = src.track->target_W;
  if (src.simulation && src.simulation->target_W.allFinite()) target = src.simulation->target_W;
  if (show.target && target.allFinite()) add_sphere(scene, target, 0.04, palette.target);
  if (show.ball) {
    if (src.simulation && src.simulation->ball_p_W.size() >= 2) {
      add_polyline(scene, src.simulation->ball_p_W, palette.ball, 3.0f);
    } else if (src.track) {
      const double z_end = target.allFinite() ? target.z() : src.track->release_p_W.z() - 1.0;
      add_polyline(scene, ballistic_arc(src.track->release_p_W, src.track->release_v_W, src.track->gravity, z_end),
                   palette.ball, 3.0f);
    }
    const double t = r.t ? *r.t : (src.simulation ? src.simulation->t_release : 0.0);
    std::optional<Vec3> p = src.simulation ? ball_at(*src.simulation, t) : std::nullopt;
    if (!p && src.track) {
      KinematicsData data(model);
      forward_kinematics(model, q, data);
      if (const auto tip = model.find_link(src.track->tip_link)) p = data.X_WL[static_cast<std::size_t>(*tip)].translation();
    }
    if (p && p->allFinite()) add_sphere(scene, *p, 0.0285, palette.ball);
  }
  if (show.ground && !scene.subject.empty()) {
    // The floor under the lowest geometry (the soles), big enough for the throw.
    const double z = std::min(scene.subject.min.z(), target.allFinite() ? target.z() : scene.subject.min.z());
    const double half = std::max(2.0, 0.75 * (scene.subject.max - scene.subject.min).head<2>().norm() + 1.0);
    add_ground(scene, scene.subject.center(), z - 1e-3, half, palette.ground);
  }
  if (r.eye) {
    Camera& c = scene.camera;
    c.eye = *r.eye;
    c.look_at = r.look_at ? *r.look_at : (scene.subject.empty() ? Vec3::Zero() : scene.subject.center());
    c.up = r.up;
    c.fov_deg = r.fov_deg;
    c.projection = r.projection;
    const double dist = (c.look_at - c.eye).norm();
    const double reach = scene.extent.empty() ? dist + 10 : (scene.extent.center() - c.eye).norm() + scene.extent.radius();
    c.near_m = std::max(1e-3, 0.01 * dist);
    c.far_m = std::max(reach * 1.05, c.near_m * 10);
    c.ortho_height = r.ortho_height ? *r.ortho_height : 2.0 * std::tan(0.5 * r.fov_deg * std::numbers::pi / 180.0) * dist;
  } else {
    scene.camera = preset_camera(r.preset, scene.subject, static_cast<double>(r.width) / r.height, r.projection,
                                 scene.extent, r.fov_deg);
    if (r.ortho_height) scene.camera.ortho_height = *r.ortho_height;
  }
  return scene;
}

Image render_request(Renderer& renderer, const RenderRequest& r, const SceneSources& src) {
  switch (r.figure) {
    case Figure::kFig2: return renderer.render(fig2_scene(src, r.width, r.height));
    case Figure::kFig3: return render_fig3(renderer, src, r.width, r.height, r.preset);
    case Figure::kNone: break;
  }
  return renderer.render(build_scene(r, src));
}

}  // namespace throwmap::render
