// `throwmap render`: offscreen images through EGL (render/): a scene of the robot in a
// pose with an SRM, a plan and a simulation; the paper's Fig. 2, Fig. 3 and Fig. 6; and
// an animation of a simulated throw (frames, GIF / MP4 through ffmpeg).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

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
  std::string srm;
  // Repeatable for Fig. 6 (one column per run, paired in order); one each elsewhere.
  std::vector<std::string> plans, simulations;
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
  const bool fig6 = a.figure == "fig6";
  if (!(a.slab_half_width > 0)) throw InputError("--slab-half-width", "must be > 0 [m]");
  if (!fig6 && a.plans.size() > 1) throw InputError("--plan", "only --figure fig6 takes more than one plan");
  if (!fig6 && a.simulations.size() > 1)
    throw InputError("--simulation", "only --figure fig6 takes more than one simulation");
  if (!a.plans.empty() && !a.simulations.empty() && a.plans.size() != a.simulations.size())
    throw InputError("--simulation", "give one per --plan, in the same order (" + std::to_string(a.plans.size()) +
                                         " plans, " + std::to_string(a.simulations.size()) + " simulations)");
  std::optional<SparseReachableMap> srm;
  if (!a.srm.empty()) srm = load_srm(a.srm);
  // Runs: plan i with simulation i; a plan without a simulation is simulated here for
  // the figures that need the series (default options).
  const std::size_t runs = std::max(a.plans.size(), a.simulations.size());
  std::vector<ThrowTrack> tracks;
  std::vector<SimulationTrack> simulations;
  const bool needs_series = fig6 || a.figure == "animation";
  for (std::size_t i = 0; i < runs; ++i) {
    if (i < a.plans.size()) tracks.push_back(throw_track_from_plan_json(read_text(a.plans[i], "--plan"), model));
    if (i < a.simulations.size()) {
      simulations.push_back(simulation_track_from_json(read_text(a.simulations[i], "--simulation")));
    } else if (needs_series) {
      // The robot's defaults: its profile's actuators, its own floor.
      const SelectedRobot& robot = load_selected_robot(global);
      simulations.push_back(simulation_track_from_result(simulate_throw(
          model, robot.profile.actuators, command_trajectory(tracks[i], model), robot.context.simulation_options())));
    }
  }
  if (needs_series && simulations.empty())
    throw InputError("--simulation", "--figure " + a.figure + " needs --simulation or --plan");
  std::optional<ThrowTrack> track;
  std::optional<SimulationTrack> simulation;
  if (!tracks.empty()) track = tracks.front();
  if (!simulations.empty()) simulation = simulations.front();
  const RobotGeometry geometry(model);
  SceneSources sources;
  sources.model = &model;
  sources.geometry = &geometry;
  sources.srm = srm ? &*srm : nullptr;
  sources.track = track ? &*track : nullptr;
  sources.simulation = simulation ? &*simulation : nullptr;
  const RenderRequest request = render_request_from_params(a.params, model);
  if (a.out.empty() && a.figure != "animation") throw InputError("--out", "required (a .png file)");

  if (fig6) {
    // The legend names each run by its plan's method (paper / executable), else by file.
    std::vector<Fig6Run> fig6_runs;
    for (std::size_t i = 0; i < simulations.size(); ++i) {
      std::string label;
      if (i < tracks.size()) label = tracks[i].method;
      else if (simulations.size() > 1) label = std::filesystem::path(a.simulations[i]).stem().string();
      fig6_runs.push_back({label, &simulations[i]});
    }
    // Two plans of the same method: their file names tell them apart.
    for (std::size_t i = 0; i < fig6_runs.size(); ++i)
      for (std::size_t k = 0; k < fig6_runs.size(); ++k)
        if (k != i && !fig6_runs[i].label.empty() && fig6_runs[i].label == fig6_runs[k].label && i < a.plans.size()) {
          fig6_runs[i].label += " (" + std::filesystem::path(a.plans[i]).stem().string() + ")";
          break;
        }
    if (fig6_runs.size() == 1 && a.plans.empty()) fig6_runs[0].label.clear();
    write_output(a.out, fig6_png(fig6_runs, a.joint, request.width, request.height));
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
    // gnuplot: metric axes and a legend over the map's cross-section (no GL needed).
    write_output(a.out, fig2_png(sources, request.width, request.height, o));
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
  cmd->add_option("--plan", a->plans, "Plan JSON (throwmap plan); fig6: repeat to compare methods");
  cmd->add_option("--simulation", a->simulations,
                  "Simulation JSON with series (throwmap simulate --series); fig6: one per --plan, same order");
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
