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
#include <limits>
#include <numbers>
#include <algorithm>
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
  const float w = std::max(3.0f, static_cast<float>(height) / 240.0f);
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
    add_polyline(scene, setup, palette.setup, w, true);
    add_polyline(scene, velocity, palette.velocity, w, true);
    if (!path.empty() && src.track->line_start_step >= 0)
      add_sphere(scene, path[static_cast<std::size_t>(src.track->line_start_step)], 0.006, palette.velocity);
  }
  if (src.track || (src.simulation && src.simulation->has_series())) {
    // The measured path, and L_d where it lies in the slab (projected pieces paler: GL
    // lines have no dashes; the gnuplot figure marks them in its legend).
    const Fig2Data d = fig2_data(src, o);
    add_polyline(scene, d.simulated_W, Rgba{26, 26, 128, 255}, std::max(1.5f, 0.5f * w), true);
    for (const SlabPiece& piece : d.line_W)
      add_polyline(scene, piece.p, piece.in_slab ? palette.desired_line : Rgba{160, 215, 170, 255},
                   piece.in_slab ? w : 0.5f * w, true);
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

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else if (c != '\n' && c != '\r') out += c;
  }
  return out + "'";
}

namespace {

void put_number(std::ostream& out, double v) {
  if (std::isfinite(v)) out << v;
  else out << "NaN";
}

// The range of the finite values, for common axes.
struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void extend(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  // Room above the data for the legend (top left).
  std::string gnuplot() const {
    const double span = std::max(hi - lo, 1e-3);
    std::ostringstream o;
    o.precision(9);
    o << "[" << lo - 0.05 * span << ":" << hi + 0.3 * span << "]";
    return o.str();
  }
};

// Short decimal text for labels: -0.2145, 0.005.
std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string header_of(int width, int height) {
  // noenhanced: labels and file-derived names are printed as written (no _ subscripts).
  return "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced font 'Sans,10'\nset output 'figure.png'\nset datafile missing 'NaN'\n";
}

}  // namespace

std::string run_gnuplot(const GnuplotJob& job) {
  TempDir dir;
  for (const auto& [name, contents] : job.data) {
    TM_ASSERT(name.find('/') == std::string::npos && !name.empty());
    std::ofstream f(dir.path() / name, std::ios::binary);
    f << contents;
    if (!f.flush()) throw std::runtime_error("cannot write the gnuplot data in " + dir.path().string());
  }
  {
    std::ofstream gp(dir.path() / "figure.gp");
    // Relative names in the job: gnuplot works in the temporary directory.
    gp << "cd " << gnuplot_quote(dir.path().string()) << "\n" << job.script;
    if (!gp.flush()) throw std::runtime_error("cannot write the gnuplot script in " + dir.path().string());
  }
  run_tool({"gnuplot", (dir.path() / "figure.gp").string()}, dir.path() / "gnuplot.log");
  return read_bytes(dir.path() / "figure.png");
}

GnuplotJob fig6_gnuplot(const std::vector<Fig6Run>& runs, const std::string& joint, int width, int height) {
  validate_image_size(width, height);
  if (runs.empty()) throw InputError("simulation", "Fig. 6 needs at least one simulation");
  GnuplotJob job;
  Range range[3], t_range;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    TM_ASSERT(runs[r].simulation != nullptr);
    const SimulationTrack& sim = *runs[r].simulation;
    const SimulationTrack::Joint* j = sim.find(joint);
    const std::string who = runs[r].label.empty() ? std::string() : " (" + runs[r].label + ")";
    if (j == nullptr)
      throw InputError("joint", "'" + joint + "' has no time series in the simulation" + who + " (run it with --series)");
    std::ostringstream data;
    data.precision(9);
    data << "# " << (runs[r].label.empty() ? "simulation" : runs[r].label) << ", joint " << joint
         << "\n# t q_cmd q qd_cmd qd qdd_cmd qdd\n";
    for (std::size_t i = 0; i < sim.t.size(); ++i) {
      data << sim.t[i];
      t_range.extend(sim.t[i]);
      int k = 0;
      for (const auto* s : {&j->q_cmd, &j->q, &j->qd_cmd, &j->qd, &j->qdd_cmd, &j->qdd}) {
        data << ' ';
        put_number(data, (*s)[i]);
        range[k++ / 2].extend((*s)[i]);
      }
      data << '\n';
    }
    job.data.emplace_back("run" + std::to_string(r) + ".dat", data.str());
  }
  std::ostringstream gp;
  gp.precision(9);
  gp << header_of(width, height);
  const int cols = static_cast<int>(runs.size());
  gp << "set multiplot layout 3," << cols << " columnsfirst title "
     << gnuplot_quote(joint + ": commanded vs simulated (measured)" + (cols > 1 ? ", one column per method" : "") +
                 "; dashed: the release")
     << "\n"
     << "set grid\nset key top left Left reverse opaque\nset xlabel 't [s]'\n";
  if (t_range.valid()) gp << "set xrange [" << std::min(0.0, t_range.lo) << ":" << t_range.hi << "]\n";
  const char* ylabels[3] = {"angle [rad]", "velocity [rad/s]", "acceleration [rad/s²]"};
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const SimulationTrack& sim = *runs[r].simulation;
    const std::string prefix = runs[r].label.empty() ? std::string() : runs[r].label + " ";
    gp << "unset arrow\n";
    if (sim.released)
      gp << "set arrow from " << sim.t_release << ", graph 0 to " << sim.t_release
         << ", graph 1 nohead dashtype 2 lc rgb '#888888'\n";
    for (int k = 0; k < 3; ++k) {
      gp << "set title " << gnuplot_quote(k == 0 && !runs[r].label.empty() ? runs[r].label : "") << "\n"
         << "set ylabel " << gnuplot_quote(ylabels[k]) << "\n";
      // Common axes per row, so the methods compare at a glance.
      if (range[k].valid()) gp << "set yrange " << range[k].gnuplot() << "\n";
      else gp << "set autoscale y\n";
      gp << "plot 'run" << r << ".dat' using 1:" << 2 + 2 * k << " with lines lw 3.5 lc rgb '#e8686a' title "
         << gnuplot_quote(prefix + "commanded") << ", '' using 1:" << 3 + 2 * k
         << " with lines lw 1.5 lc rgb '#1f77b4' title " << gnuplot_quote(prefix + "simulated") << "\n";
    }
  }
  gp << "unset multiplot\n";
  job.script = gp.str();
  return job;
}

std::string fig6_png(const std::vector<Fig6Run>& runs, const std::string& joint, int width, int height) {
  return run_gnuplot(fig6_gnuplot(runs, joint, width, height));
}

std::string fig6_png(const SimulationTrack& sim, const std::string& joint, int width, int height) {
  return fig6_png({Fig6Run{"", &sim}}, joint, width, height);
}

std::vector<SlabPiece> split_at_slab(const std::vector<Vec3>& p, int axis, double lo, double hi) {
  TM_ASSERT(axis >= 0 && axis < 3 && lo <= hi);
  const double centre = 0.5 * (lo + hi);
  auto inside = [&](const Vec3& x) { return x[axis] >= lo && x[axis] <= hi; };
  std::vector<SlabPiece> out;
  auto put = [&](Vec3 x) {
    if (!out.back().in_slab) x[axis] = centre;
    out.back().p.push_back(x);
  };
  auto start = [&](const Vec3& x, bool in) {
    out.push_back(SlabPiece{{}, in});
    put(x);
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i == 0) {
      start(p[0], inside(p[0]));
      continue;
    }
    const Vec3& a = p[i - 1];
    const Vec3& b = p[i];
    // Faces crossed strictly inside the segment, in order along it: each one toggles.
    const double da = b[axis] - a[axis];
    std::vector<std::pair<double, double>> crossings;  // (t, face)
    if (da != 0.0)
      for (double face : {lo, hi})
        if (const double t = (face - a[axis]) / da; t > 0.0 && t < 1.0) crossings.emplace_back(t, face);
    std::sort(crossings.begin(), crossings.end());
    for (const auto& [t, face] : crossings) {
      Vec3 x = a + t * (b - a);
      x[axis] = face;  // exactly on the face, despite rounding
      put(x);
      start(x, !out.back().in_slab);
    }
    // Without an interior crossing the state can still change at a vertex on a face:
    // leaving from a (on the face) or entering at b (on the face).
    if (inside(b) == out.back().in_slab) {
      put(b);
    } else if (out.back().in_slab) {
      start(a, false);
      put(b);
    } else {
      put(b);
      start(b, true);
    }
  }
  // A piece that changed again at the same vertex is a single point: drop it.
  std::vector<SlabPiece> kept;
  for (SlabPiece& piece : out)
    if (piece.p.size() >= 2 || out.size() == 1) kept.push_back(std::move(piece));
  return kept;
}

Fig2Data fig2_data(const SceneSources& src, const Fig2Options& o) {
  TM_ASSERT(src.model != nullptr);
  if (src.srm == nullptr) throw InputError("srm", "Fig. 2 needs a map");
  if (!(o.half_width > 0) || !std::isfinite(o.slab_y)) throw InputError("slab_half_width", "must be > 0 (and slab_y finite)");
  const Model& model = *src.model;
  const SparseReachableMap& map = *src.srm;
  Fig2Data d;
  d.options = o;
  const SrmBinding binding = bind_srm(model, map.header);
  KinematicsData data(model);
  forward_kinematics(model, binding.q_template, data);
  const Iso3 X_WB = data.X_WL[static_cast<std::size_t>(binding.chain.base_link)];
  const double lo = o.slab_y - o.half_width, hi = o.slab_y + o.half_width;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Vec3 p_B = map.point(i).cast<double>();
    if (p_B.y() >= lo && p_B.y() <= hi) d.srm_W.push_back(X_WB * p_B);
  }
  if (d.srm_W.empty())
    throw InputError("srm", "no samples within " + std::to_string(o.half_width) + " m of y = " + std::to_string(o.slab_y));
  const std::string tip_name = src.track ? src.track->tip_link : model.links[static_cast<std::size_t>(binding.chain.tip_link)].name;
  const auto tip = model.find_link(tip_name);
  if (!tip) throw InputError("tip_link", "'" + tip_name + "' is not a link of the model");
  if (src.track) {
    const ThrowTrack& tr = *src.track;
    d.method = tr.method;
    d.commanded_W = tip_path_W(tr, model);
    if (tr.release_step >= 0 && static_cast<std::size_t>(tr.release_step) < d.commanded_W.size())
      d.commanded_release_W = d.commanded_W[static_cast<std::size_t>(tr.release_step)];
    // L_d in the slab's frame, split at its faces, back in W.
    std::vector<Vec3> line_B;
    for (const Vec3& p : tr.line_W) {
      line_B.push_back(X_WB.inverse() * p);
      d.line_y_lo = std::min(d.line_y_lo, line_B.back().y());
      d.line_y_hi = std::max(d.line_y_hi, line_B.back().y());
    }
    for (SlabPiece& piece : split_at_slab(line_B, 1, lo, hi)) {
      for (Vec3& p : piece.p) p = X_WB * p;
      d.line_W.push_back(std::move(piece));
    }
  }
  if (src.simulation && src.simulation->has_series()) {
    const SimulationTrack& sim = *src.simulation;
    // The joints the series leave out are the plan's at that time (else the home pose).
    for (std::size_t i = 0; i < sim.t.size(); ++i) {
      const VecX base = src.track ? src.track->q[src.track->row_at(sim.t[i])] : model.home_configuration();
      update_kinematics(model, sim.configuration_at(sim.t[i], model, base), data);
      d.simulated_W.push_back(data.X_WL[static_cast<std::size_t>(*tip)].translation());
    }
    if (sim.released) d.simulated_release_W = d.simulated_W[sim.index_at(sim.t_release)];
  }
  return d;
}

GnuplotJob fig2_gnuplot(const Fig2Data& d, int width, int height) {
  validate_image_size(width, height);
  GnuplotJob job;
  auto xz = [](const std::vector<Vec3>& pts) {
    std::ostringstream out;
    out.precision(7);
    for (const Vec3& p : pts) out << p.x() << ' ' << p.z() << '\n';
    return out.str();
  };
  // Pieces of one kind in one file, separated by blank lines (gnuplot's line breaks).
  auto pieces = [&](bool in_slab) {
    std::string out;
    for (const SlabPiece& piece : d.line_W)
      if (piece.in_slab == in_slab) out += xz(piece.p) + "\n";
    return out;
  };
  std::vector<std::string> plots;
  job.data.emplace_back("srm.dat", xz(d.srm_W));
  plots.push_back("'srm.dat' using 1:2 with points pt 7 ps 0.35 lc rgb '#8fb0e8' title " +
                  gnuplot_quote("SRM samples in the slab (" + std::to_string(d.srm_W.size()) + ")"));
  // The commanded path wide and light under the measured one, so both show where they agree.
  if (!d.commanded_W.empty()) {
    job.data.emplace_back("commanded.dat", xz(d.commanded_W));
    plots.push_back("'commanded.dat' using 1:2 with lines lw 6 lc rgb '#f4a0a0' title " +
                    gnuplot_quote("commanded hand path" + (d.method.empty() ? std::string() : " (" + d.method + " plan)")));
  }
  if (!d.simulated_W.empty()) {
    job.data.emplace_back("simulated.dat", xz(d.simulated_W));
    plots.push_back("'simulated.dat' using 1:2 with lines lw 1.5 lc rgb '#1a1a80' title 'simulated (measured) hand path'");
  }
  // L_d over the paths: its velocity-phase part follows it.
  const std::string in_line = pieces(true), projected_line = pieces(false);
  if (!in_line.empty()) {
    job.data.emplace_back("line_in_slab.dat", in_line);
    plots.push_back("'line_in_slab.dat' using 1:2 with lines lw 3 lc rgb '#14a03c' title 'L_d (in the slab)'");
  }
  if (!projected_line.empty()) {
    job.data.emplace_back("line_projected.dat", projected_line);
    plots.push_back("'line_projected.dat' using 1:2 with lines lw 2.5 dashtype 2 lc rgb '#14a03c' title " +
                    gnuplot_quote("L_d outside the slab, projected onto y_B = " + fmt(d.options.slab_y) + " (L_d spans y_B " +
                             fmt(d.line_y_lo) + " to " + fmt(d.line_y_hi) + " m)"));
  }
  if (d.commanded_release_W) {
    job.data.emplace_back("release_commanded.dat", xz({*d.commanded_release_W}));
    plots.push_back("'release_commanded.dat' using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb '#d62728' title 'commanded release'");
  }
  if (d.simulated_release_W) {
    job.data.emplace_back("release_simulated.dat", xz({*d.simulated_release_W}));
    plots.push_back("'release_simulated.dat' using 1:2 with points pt 8 ps 2 lw 2 lc rgb '#1a1a80' title 'simulated release'");
  }
  std::ostringstream gp;
  gp.precision(6);
  // The legend beside a wide image; under a tall or square one, in a bottom margin kept
  // for it (gnuplot's own "below" overlaps the x label when the aspect ratio is fixed).
  std::string key = "set key outside right top vertical Left reverse box spacing 1.3\n";
  if (width < 1.4 * height) {
    const double row_px = 21.0, key_px = row_px * static_cast<double>(plots.size()) + 12.0;
    const double key_top = std::min(0.45, (key_px + 10.0) / height);
    const double plot_bottom = std::min(0.6, key_top + 60.0 / height);  // tick labels and the x label
    std::ostringstream k;
    k.precision(4);
    k << "set bmargin at screen " << plot_bottom << "\nset key at screen 0.5, screen " << key_top
      << " center top vertical maxrows " << plots.size() << " Left reverse box spacing 1.3\n";
    key = k.str();
  }
  gp << header_of(width, height)
     << "set title \"SRM cross-section: samples with |y_B " << (d.options.slab_y < 0 ? "+ " : "- ")
     << fmt(std::abs(d.options.slab_y)) << "| ≤ " << fmt(d.options.half_width)
     << " m (map base frame B)\\nhand paths: their x-z projection\"\n"
     // One metre is as long on both axes: the cross-section keeps its shape.
     << "set size ratio -1\nset mxtics 2\nset mytics 2\nset grid xtics ytics mxtics mytics lc rgb '#c8c8c8', lc rgb '#ececec'\n"
     << "set xlabel 'x [m] (forward, robot root frame)'\nset ylabel 'z [m] (up, robot root frame)'\n"
     << key << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) gp << (i ? ", \\\n     " : "") << plots[i];
  gp << "\n";
  job.script = gp.str();
  return job;
}

std::string fig2_png(const SceneSources& src, int width, int height, const Fig2Options& o) {
  validate_image_size(width, height);
  return run_gnuplot(fig2_gnuplot(fig2_data(src, o), width, height));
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
