// `throwmap render`: offscreen images through EGL (render/): a scene of the robot in a
// pose with an SRM, a plan and a simulation; the paper's Fig. 2, Fig. 3 and Fig. 6; and
// an animation of a simulated throw (frames, GIF / MP4 through ffmpeg).
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/error.hpp"
#include "throwmap/render/figure.hpp"
#include "throwmap/render/render_request.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap::cli {

namespace {

struct RenderArgs {
  std::string figure;
  std::string out;
  std::map<std::string, std::string, std::less<>> params;  // the render request, by the server's names
  std::string srm, plan, simulation;
  std::string joint = "RSP";
  std::string frames_dir, video;
  double fps = 30.0;
  double slab_y = -0.2145, slab_half_width = 0.005;
  bool status = false;
};

std::string read_text(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(flag, "cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json status_json(const render::RenderStatus& s) {
  return {{"available", s.available}, {"reason", s.reason},     {"platform", s.platform},
          {"vendor", s.vendor},       {"renderer", s.renderer}, {"gl_version", s.gl_version}};
}

render::Renderer& renderer_or_throw(std::unique_ptr<render::Renderer>& r) {
  if (!r) r = std::make_unique<render::Renderer>();
  if (!r->status().available) throw render::RenderError(render::RenderError::Kind::kUnavailable, r->status().reason);
  return *r;
}

void run_render(RenderArgs& a, const GlobalOptions& global) {
  using namespace render;
  std::unique_ptr<Renderer> renderer;
  if (a.status) {
    renderer = std::make_unique<Renderer>();
    write_output(a.out, status_json(renderer->status()).dump(2));
    return;
  }
  const Model& model = load_selected_model(global);
  std::optional<SparseReachableMap> srm;
  std::optional<ThrowTrack> track;
  std::optional<SimulationTrack> simulation;
  if (!a.srm.empty()) srm = load_srm(a.srm);
  if (!a.plan.empty()) track = throw_track_from_plan_json(read_text(a.plan, "--plan"), model);
  if (!a.simulation.empty()) simulation = simulation_track_from_json(read_text(a.simulation, "--simulation"));
  const bool needs_series = a.figure == "fig6" || a.figure == "animation";
  if (needs_series && !simulation) {
    // No simulation given: run the plan through the simulator here (default options).
    if (!track) throw InputError("--simulation", "--figure " + a.figure + " needs --simulation or --plan");
    SimulationOptions options;
    simulation = simulation_track_from_result(
        simulate_throw(model, default_actuator_limits(model), command_trajectory(*track, model), options));
  }
  const RobotGeometry geometry(model);
  SceneSources sources;
  sources.model = &model;
  sources.geometry = &geometry;
  sources.srm = srm ? &*srm : nullptr;
  sources.track = track ? &*track : nullptr;
  sources.simulation = simulation ? &*simulation : nullptr;
  const RenderRequest request = render_request_from_params(a.params, model);
  if (a.out.empty() && a.figure != "animation") throw InputError("--out", "required (a .png file)");

  if (a.figure == "fig6") {
    write_output(a.out, fig6_png(*simulation, a.joint, request.width, request.height));
  } else if (a.figure == "animation") {
    AnimationOptions o;
    o.frames_dir = a.frames_dir.empty() ? std::filesystem::path("frames") : std::filesystem::path(a.frames_dir);
    o.video = a.video;
    o.fps = a.fps;
    o.width = request.width;
    o.height = request.height;
    // From the side by default: the throw goes along +x, the arc and the target in view.
    o.preset = a.params.count("camera") ? request.preset : CameraPreset::kSide;
    const AnimationResult r = export_animation(renderer_or_throw(renderer), sources, o);
    std::cerr << "render: " << r.frames << " frames in " << o.frames_dir.string()
              << (o.video.empty() ? "" : ", video " + o.video.string()) << "\n";
  } else if (a.figure == "fig2") {
    Fig2Options o;
    o.slab_y = a.slab_y;
    o.half_width = a.slab_half_width;
    write_output(a.out, encode_png(renderer_or_throw(renderer).render(fig2_scene(sources, request.width, request.height, o))));
  } else if (a.figure == "fig3") {
    write_output(a.out, encode_png(render_fig3(renderer_or_throw(renderer), sources, request.width, request.height,
                                               request.preset)));
  } else if (a.figure.empty()) {
    write_output(a.out, encode_png(render_request(renderer_or_throw(renderer), request, sources)));
  } else {
    throw InputError("--figure", "'" + a.figure + "' is not fig2, fig3, fig6 or animation");
  }
  if (renderer) std::cerr << "render: " << renderer->status().platform << " / " << renderer->status().renderer << "\n";
}

}  // namespace

void register_render_command(CLI::App& app, GlobalOptions& global) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Offscreen images (EGL): scenes, Fig. 2 / 3 / 6, throw animations");
  cmd->add_option("--figure", a->figure, "fig2 | fig3 | fig6 | animation (default: a plain scene)");
  cmd->add_option("--out", a->out, "PNG output");
  cmd->add_option("--srm", a->srm, "SRM file (throwmap srm build)");
  cmd->add_option("--plan", a->plan, "Plan JSON (throwmap plan)");
  cmd->add_option("--simulation", a->simulation, "Simulation JSON with series (throwmap simulate --series)");
  // The request parameters carry the server's names (see docs/render.md).
  for (const auto& [flag, key, help] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"--width", "width", "Image width [px] (default 1280, max 4096)"},
           {"--height", "height", "Image height [px] (default 720, max 4096)"},
           {"--camera", "camera", "Camera preset: front | side | top | oblique (default oblique)"},
           {"--eye", "eye", "Explicit camera position x,y,z [m] (robot root frame)"},
           {"--look-at", "look_at", "Point looked at x,y,z (default: the scene's centre)"},
           {"--up", "up", "Up vector x,y,z (default 0,0,1)"},
           {"--fov", "fov_deg", "Vertical field of view [deg] (default 40)"},
           {"--projection", "projection", "perspective | ortho"},
           {"--ortho-height", "ortho_height", "View height [m] of an orthographic camera"},
           {"--show", "show", "Comma list of shells,proxies,srm,trajectory,ball,target,ground"},
           {"--q", "q", "Pose: {\"RSP\": -0.5} or RSP:-0.5,REP:-1 over the home pose"},
           {"--pose", "pose", "Named pose of the model (poses.json)"},
           {"--t", "t", "Time [s] into the plan / simulation for the pose (default: the release)"},
           {"--srm-color", "srm_color", "height | uniform | manipulability"}}) {
    cmd->add_option_function<std::string>(
        flag, [a, key = key](const std::string& v) { a->params[key] = v; }, help);
  }
  cmd->add_option("--joint", a->joint, "Fig. 6 joint (default RSP)");
  cmd->add_option("--slab-y", a->slab_y, "Fig. 2 slab centre y [m] (default -0.2145)");
  cmd->add_option("--slab-half-width", a->slab_half_width, "Fig. 2 slab half width [m] (default 0.005)");
  cmd->add_option("--frames-dir", a->frames_dir, "Animation frame directory (default ./frames)");
  cmd->add_option("--video", a->video, "Animation video through ffmpeg: FILE.gif or FILE.mp4");
  cmd->add_option("--fps", a->fps, "Animation frames per second (default 30)");
  cmd->add_flag("--status", a->status, "Print which EGL platform and GL renderer would be used, as JSON");
  cmd->callback([a, &global] {
    try {
      run_render(*a, global);
    } catch (const render::RenderError& e) {
      // An expected outcome (no GL here, no gnuplot): a message and EX_UNAVAILABLE, not an internal error.
      std::cerr << "throwmap: render: " << e.what() << "\n";
      std::exit(69);
    }
  });
}

}  // namespace throwmap::cli
