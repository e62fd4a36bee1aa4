#include "throwmap/render/figure.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"

extern char** environ;

namespace throwmap::render {

namespace {

// A private temporary directory, removed with the object.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "throwmap-render-XXXXXX").string();
    TM_ASSERT(::mkdtemp(tmpl.data()) != nullptr);
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string tail_of(const std::filesystem::path& log) {
  std::string s = read_bytes(log);
  if (s.size() > 400) s = "..." + s.substr(s.size() - 400);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

void run_tool(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  TM_ASSERT(!argv.empty());
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc == ENOENT)
    throw RenderError(RenderError::Kind::kToolMissing,
                      argv[0] + " is not installed (Debian: apt-get install " +
                          (argv[0] == "gnuplot" ? std::string("gnuplot-nox") : argv[0]) + ")");
  if (rc != 0) throw RenderError(RenderError::Kind::kToolFailed, argv[0] + ": cannot start: " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string why = WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : "killed by a signal";
    throw RenderError(RenderError::Kind::kToolFailed, argv[0] + " failed (" + why + "): " + tail_of(log));
  }
}

Scene fig2_scene(const SceneSources& src, int width, int height, const Fig2Options& o) {
  TM_ASSERT(src.model != nullptr);
  if (src.srm == nullptr) throw InputError("srm", "Fig. 2 needs a map");
  validate_image_size(width, height);
  const Palette palette;
  Scene scene;
  scene.width = width;
  scene.height = height;
  SrmStyle style;
  style.coloring = SrmColoring::kUniform;
  style.color = palette.srm;
  style.size_px = std::max(2.0f, static_cast<float>(height) / 360.0f);
  style.slab_axis = 1;
  style.slab_lo = o.slab_y - o.half_width;
  style.slab_hi = o.slab_y + o.half_width;
  add_srm(scene, *src.model, *src.srm, style);
  if (scene.points.empty())
    throw InputError("srm", "no samples within " + std::to_string(o.half_width) + " m of y = " + std::to_string(o.slab_y));
  if (src.track) {
    // The paper's figure: the setup trajectory and the velocity (line) trajectory.
    const std::vector<Vec3> path = tip_path_W(*src.track, *src.model);
    std::vector<Vec3> setup, velocity;
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (src.track->phase[k] == Phase::kSetup) setup.push_back(path[k]);
      if (src.track->phase[k] == Phase::kVelocity) {
        if (velocity.empty() && !setup.empty()) velocity.push_back(setup.back());
        velocity.push_back(path[k]);
      }
    }
    const float w = std::max(3.0f, static_cast<float>(height) / 240.0f);
    add_polyline(scene, setup, palette.setup, w, true);
    add_polyline(scene, velocity, palette.velocity, w, true);
    if (!path.empty() && src.track->line_start_step >= 0)
      add_sphere(scene, path[static_cast<std::size_t>(src.track->line_start_step)], 0.006, palette.velocity);
  }
  // A 10 cm grid in the slab's plane, just behind it as seen from -y.
  const Bounds b = scene.subject;
  const Vec3 half = 0.5 * (b.max - b.min) + Vec3::Constant(0.15);
  MeshInstance grid;
  grid.mesh = unit_quad();
  grid.X_WM = Eigen::Translation3d(b.center().x(), o.slab_y + o.half_width + 0.05, b.center().z()) *
              Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()) * Eigen::Scaling(Vec3(half.x(), half.z(), 1.0));
  grid.color = {246, 246, 246, 255};
  grid.shading = Shading::kGrid;
  grid.grid_spacing = 0.1;
  grid.grid_u = Vec3::UnitX();
  grid.grid_v = Vec3::UnitZ();
  scene.meshes.push_back(grid);
  scene.extent.extend(grid.X_WM * Vec3(-1, -1, 0));
  scene.extent.extend(grid.X_WM * Vec3(1, 1, 0));
  frame_camera(scene, CameraPreset::kSide, Projection::kOrthographic);
  return scene;
}

Image render_fig3(Renderer& renderer, const SceneSources& src, int width, int height, CameraPreset preset) {
  validate_image_size(width, height);
  const int left_w = width / 2, right_w = width - left_w;
  RenderRequest left;
  left.width = left_w;
  left.height = height;
  left.preset = preset;
  ShowSet show;
  show.shells = show.ground = true;
  show.srm = src.srm != nullptr;
  show.trajectory = src.track != nullptr;
  left.show = show;
  // Thinned and small, so the robot shows through the map.
  left.srm_max_points = 12000;
  left.trajectory_on_top = true;
  Scene a = build_scene(left, src);
  RenderRequest right = left;
  right.width = right_w;
  show.shells = show.srm = false;
  show.proxies = true;
  right.show = show;
  Scene b = build_scene(right, src);
  // The same view in both panels: the left one frames robot, map and path.
  frame_camera(a, preset);
  b.camera = preset_camera(preset, a.subject, static_cast<double>(right_w) / height, Projection::kPerspective, a.extent);
  auto fa = renderer.submit(std::move(a));
  auto fb = renderer.submit(std::move(b));
  return concat_horizontal(fa.get(), fb.get());
}

std::string fig6_png(const SimulationTrack& sim, const std::string& joint, int width, int height) {
  validate_image_size(width, height);
  const SimulationTrack::Joint* j = sim.find(joint);
  if (j == nullptr) throw InputError("joint", "'" + joint + "' has no time series in the simulation (run it with --series)");
  TempDir dir;
  {
    std::ofstream data(dir.path() / "series.dat");
    data.precision(9);
    data << "# t q_cmd q qd_cmd qd qdd_cmd qdd\n";
    auto put = [&data](double v) {
      data << ' ';
      if (std::isfinite(v)) data << v;
      else data << "NaN";
    };
    for (std::size_t i = 0; i < sim.t.size(); ++i) {
      data << sim.t[i];
      for (const auto* s : {&j->q_cmd, &j->q, &j->qd_cmd, &j->qd, &j->qdd_cmd, &j->qdd}) put((*s)[i]);
      data << '\n';
    }
    if (!data.flush()) throw std::runtime_error("cannot write the gnuplot data in " + dir.path().string());
  }
  const std::filesystem::path png = dir.path() / "fig6.png";
  {
    std::ofstream gp(dir.path() / "fig6.gp");
    gp << "set terminal pngcairo size " << width << "," << height << " enhanced font 'Sans,10'\n"
       << "set output '" << png.string() << "'\n"
       << "set datafile missing 'NaN'\n"
       << "set multiplot layout 3,1 title '" << joint << ": commanded vs measured (simulation)'\n"
       << "set grid\nset key top left\nset xlabel 't [s]'\n";
    if (sim.released) gp << "set arrow from " << sim.t_release << ", graph 0 to " << sim.t_release
                         << ", graph 1 nohead dashtype 2 lc rgb '#888888'\n";
    const char* ylabels[3] = {"position [rad]", "velocity [rad/s]", "acceleration [rad/s^2]"};
    for (int k = 0; k < 3; ++k) {
      gp << "set ylabel '" << ylabels[k] << "'\n"
         << "plot '" << (dir.path() / "series.dat").string() << "' using 1:" << 2 + 2 * k
         << " with lines lw 2 lc rgb '#d62728' title 'commanded', '' using 1:" << 3 + 2 * k
         << " with lines lw 1.5 lc rgb '#1f77b4' title 'measured'\n";
    }
    gp << "unset multiplot\n";
    if (!gp.flush()) throw std::runtime_error("cannot write the gnuplot script in " + dir.path().string());
  }
  run_tool({"gnuplot", (dir.path() / "fig6.gp").string()}, dir.path() / "gnuplot.log");
  return read_bytes(png);
}

AnimationResult export_animation(Renderer& renderer, const SceneSources& src, const AnimationOptions& o) {
  TM_ASSERT(src.model != nullptr && src.geometry != nullptr);
  if (src.simulation == nullptr || !src.simulation->has_series())
    throw InputError("simulation", "the animation needs a simulation with its time series (--series)");
  if (!(o.fps > 0 && o.fps <= 120)) throw InputError("fps", "must lie in (0, 120]");
  validate_image_size(o.width, o.height);
  const SimulationTrack& sim = *src.simulation;
  const double t_end = std::min(sim.t.back(), (sim.landed && !sim.ball_t.empty() ? sim.ball_t.back() : sim.t.back()) + o.tail_s);
  const int frames = static_cast<int>(std::floor(t_end * o.fps)) + 1;
  if (frames > 3000) throw InputError("fps", "the animation would have " + std::to_string(frames) + " frames (cap 3000)");
  std::error_code dir_error;
  std::filesystem::create_directories(o.frames_dir, dir_error);
  if (dir_error || !std::filesystem::is_directory(o.frames_dir))
    throw FileWriteError("frames_dir", o.frames_dir, "cannot create the frame directory", dir_error.value());
  // One camera for every frame: framed on the robot, the ball path and the target.
  RenderRequest req;
  req.width = o.width;
  req.height = o.height;
  req.preset = o.preset;
  ShowSet show;
  show.shells = show.ground = show.ball = true;
  show.target = sim.target_W.allFinite();
  req.show = show;
  req.t = sim.t_release;
  Camera camera = build_scene(req, src).camera;
  if (o.preset == CameraPreset::kSide) {
    // Raised a little so the floor, the arc and the target read as a scene, not a line.
    const double dist = (camera.eye - camera.look_at).norm();
    camera.eye += 0.3 * dist * Vec3::UnitZ();
    camera.look_at -= 0.05 * dist * Vec3::UnitZ();
  }
  AnimationResult result;
  const Palette palette;
  std::vector<Vec3> trail;
  std::size_t next_ball = 0;
  // Two frames in flight: the next scene is built while the last one renders.
  std::future<Image> pending;
  std::filesystem::path pending_path;
  auto finish = [&] {
    if (!pending.valid()) return;
    const std::string png = encode_png(pending.get());
    write_file_atomic(pending_path, png, "frames");
    result.files.push_back(pending_path);
  };
  for (int f = 0; f < frames; ++f) {
    const double t = f / o.fps;
    RenderRequest fr = req;
    fr.t = t;
    ShowSet s = show;
    s.ball = false;
    fr.show = s;
    Scene scene = build_scene(fr, src);
    while (next_ball < sim.ball_t.size() && sim.ball_t[next_ball] <= t) trail.push_back(sim.ball_p_W[next_ball++]);
    Vec3 ball;
    if (sim.released && t >= sim.t_release && !trail.empty()) {
      ball = trail.back();
      add_polyline(scene, trail, palette.ball, 3.0f);
    } else {
      KinematicsData data(*src.model);
      forward_kinematics(*src.model, sim.configuration_at(t, *src.model, src.track ? src.track->q.front() : src.model->home_configuration()), data);
      const auto tip = src.model->find_link(src.track ? src.track->tip_link : std::string("rightHandGrasp"));
      ball = tip ? Vec3(data.X_WL[static_cast<std::size_t>(*tip)].translation()) : Vec3::Zero();
    }
    add_sphere(scene, ball, 0.0285, palette.ball);
    scene.camera = camera;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", f);
    auto next = renderer.submit(std::move(scene));
    finish();
    pending = std::move(next);
    pending_path = o.frames_dir / name;
  }
  finish();
  result.frames = frames;
  if (!o.video.empty()) {
    const std::string ext = o.video.extension().string();
    const std::string fps = std::to_string(o.fps);
    const std::string pattern = (o.frames_dir / "frame_%05d.png").string();
    std::vector<std::string> argv = {"ffmpeg", "-y", "-loglevel", "error", "-framerate", fps, "-i", pattern};
    if (ext == ".gif") {
      argv.insert(argv.end(), {"-vf", "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer", "-loop", "0"});
    } else if (ext == ".mp4") {
      argv.insert(argv.end(), {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"});
    } else {
      throw InputError("--video", "must end in .gif or .mp4");
    }
    // ffmpeg writes a temporary file next to the video; it replaces the video only when complete.
    const std::filesystem::path partial = temporary_path_for(o.video);
    argv.push_back(partial.string());
    try {
      run_tool(argv, o.frames_dir / "ffmpeg.log");
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(partial, ec);
      throw;
    }
    commit_written_file(partial, o.video, "--video");
    result.files.push_back(o.video);
  }
  return result;
}

}  // namespace throwmap::render
