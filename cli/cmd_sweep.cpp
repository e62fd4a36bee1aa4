// `throwmap sweep`: a throwability map (issue 17). One request template planned, simulated
// and optionally Monte Carlo'd at every target of a floor grid or list (core/sweep.hpp);
// `sweep merge` joins shards into the table of one run; `sweep submit --slurm` writes (and
// submits) a Slurm job array of the shards plus a merge job that waits for it.
// Columns and files: docs/sweep.md.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "collision_cli.hpp"
#include "commands.hpp"
#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"
#include "throwmap/render/figure.hpp"
#include "throwmap/render/renderer.hpp"
#include "throwmap/srm_cache.hpp"
#include "throwmap/sweep.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap::cli {

namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

struct SweepArgs {
  std::string x, y, targets, request;
  // Defaults are core's (SweepDefinition, MonteCarloOptions, the default map), as text to parse.
  std::string seed = std::to_string(SweepDefinition{}.seed);
  std::string monte_carlo = std::to_string(SweepDefinition{}.monte_carlo);
  std::string radius = default_text(SweepDefinition{}.within_radius);
  std::string jitter_ms = default_text(MonteCarloOptions{}.release_jitter_s * 1e3);
  std::string noise_rad = default_text(MonteCarloOptions{}.tracking_noise_rad);
  std::string gain_jitter = default_text(MonteCarloOptions{}.gain_jitter);
  std::string mass_jitter = default_text(MonteCarloOptions{}.mass_jitter);
  std::string shard;
  std::string srm_cache;
  std::string out;
  std::string acm;
  std::string chain_tip;  // empty: the profile's first arm (the Hubo: rightHandGrasp)
  std::uint64_t srm_samples = kDefaultMapSamples;
  std::uint64_t srm_seed = kDefaultMapSeed;
  std::string map_column = "limit_ratio";
  bool no_simulate = false;
  bool no_heatmap = false;
  bool no_progress = false;
};

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
};

struct SubmitArgs {
  bool slurm = false;
  int shards = 0;
  std::string partition;
  int cpus_per_task = 2;
  std::string time = "01:00:00";
  bool dry_run = false;
  std::string binary;
};

double number(const std::string& flag, const std::string& text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    throw InputError(flag, "'" + text + "' is not a finite number");
  return v;
}

std::uint64_t unsigned_integer(const std::string& flag, const std::string& text, std::uint64_t max) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw InputError(flag, "'" + text + "' is not a non-negative integer");
  if (v > max) throw InputError(flag, "must be at most " + std::to_string(max));
  return v;
}

SweepDefinition definition_of(const SweepArgs& a, const SelectedRobot& robot) {
  const Model& model = robot.model;
  SweepDefinition d;
  if (!a.targets.empty() && (!a.x.empty() || !a.y.empty()))
    throw InputError("--targets", "give either --x and --y (a grid) or --targets (a list), not both");
  if (!a.targets.empty()) {
    if (a.targets == "-" && a.request == "-") throw InputError("--targets", "only one of --targets and --request can be '-'");
    d.grid = parse_sweep_targets_csv(read_input(a.targets, "--targets"), "--targets");
  } else {
    if (a.x.empty() || a.y.empty())
      throw InputError(a.x.empty() ? "--x" : "--y", "give --x MIN:MAX:N and --y MIN:MAX:N, or --targets CSV");
    d.grid = make_sweep_grid(parse_sweep_axis(a.x, "--x"), parse_sweep_axis(a.y, "--y"));
  }
  // Targets on the robot's own floor (the ball's centre one radius up), as plan's [x, y].
  d.request = robot.context.sweep_request();
  if (!a.request.empty()) d.request = read_throw_request(model, a.request, d.request, robot.context.request_limits());
  const ArmChain arm = select_chain(robot, "", a.chain_tip);
  d.srm = robot.context.map_request(arm, a.srm_samples, a.srm_seed);
  d.seed = unsigned_integer("--seed", a.seed, std::numeric_limits<std::uint64_t>::max());
  d.simulate = !a.no_simulate;
  d.monte_carlo = static_cast<int>(unsigned_integer("--monte-carlo", a.monte_carlo, 100000));
  d.within_radius = number("--radius", a.radius);
  if (!(d.within_radius > 0)) throw InputError("--radius", "must be > 0 [m]");
  d.mc.release_jitter_s = number("--release-jitter-ms", a.jitter_ms) * 1e-3;
  d.mc.tracking_noise_rad = number("--tracking-noise-rad", a.noise_rad);
  d.mc.gain_jitter = number("--gain-jitter", a.gain_jitter);
  d.mc.mass_jitter = number("--mass-jitter", a.mass_jitter);
  const std::pair<const char*, double> perturbations[] = {{"--release-jitter-ms", d.mc.release_jitter_s},
                                                          {"--tracking-noise-rad", d.mc.tracking_noise_rad},
                                                          {"--gain-jitter", d.mc.gain_jitter},
                                                          {"--mass-jitter", d.mc.mass_jitter}};
  for (const auto& [flag, v] : perturbations)
    if (v < 0) throw InputError(flag, "must be >= 0");
  return d;
}

// A progress bar with ETA on a terminal's stderr (nothing when stderr is a file or pipe).
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : tty_(enabled && ::isatty(STDERR_FILENO) == 1) {}
  void update(std::size_t done, std::size_t total) {
    if (!tty_ || total == 0) return;
    const double elapsed = seconds();
    const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(total - done) : 0.0;
    const int width = 30;
    const auto filled = static_cast<int>(static_cast<double>(width) * static_cast<double>(done) / static_cast<double>(total));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(static_cast<std::size_t>(width), '.');
    std::fprintf(stderr, "\rsweep [%s] %zu/%zu targets %3d%%  elapsed %s  ETA %s ", bar.c_str(), done, total,
                 static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total)), hms(elapsed).c_str(),
                 done > 0 ? hms(eta).c_str() : "--:--");
    std::fflush(stderr);
    shown_ = true;
  }
  void finish() {
    if (shown_) std::fputc('\n', stderr);
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  static std::string hms(double s) {
    const auto t = static_cast<long>(std::lround(s));
    char buf[32];
    if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
    return buf;
  }
  bool tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// The heat map of one numeric column over the targets' floor positions (gnuplot, as Fig. 6):
// a square per target coloured by the value, a cross where the row has none (no plan).
render::GnuplotJob heatmap_job(const SweepTable& t, const std::string& column) {
  std::ostringstream cells, empty;
  cells.precision(17);
  empty.precision(17);
  double lo = INFINITY, hi = -INFINITY, xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  int with_value = 0;
  for (const ojson& r : t.rows) {
    const double x = r["x"].get<double>(), y = r["y"].get<double>();
    xlo = std::min(xlo, x);
    xhi = std::max(xhi, x);
    ylo = std::min(ylo, y);
    yhi = std::max(yhi, y);
    if (r.contains(column) && r[column].is_number()) {
      const double v = r[column].get<double>();
      cells << x << ' ' << y << ' ' << v << '\n';
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      ++with_value;
    } else {
      empty << x << ' ' << y << '\n';
    }
  }
  const auto& g = t.definition["grid"];
  const int nx = g.value("kind", "") == "grid" ? g["x"]["n"].get<int>() : 20;
  const int ny = g.value("kind", "") == "grid" ? g["y"]["n"].get<int>() : 20;
  const double pad_x = std::max((xhi - xlo) / std::max(1, nx - 1) * 0.6, 0.1);
  const double pad_y = std::max((yhi - ylo) / std::max(1, ny - 1) * 0.6, 0.1);
  std::ostringstream gp;
  gp.precision(9);
  gp << "set terminal pngcairo size 1000,800 noenhanced font 'Sans,10'\nset output 'figure.png'\n"
     << "set title " << render::gnuplot_quote("throwmap sweep: " + column + " per target (x: no value)") << "\n"
     << "set xlabel 'x (ahead) [m]'\nset ylabel 'y (left) [m]'\nset cblabel " << render::gnuplot_quote(column) << "\n"
     << "set size ratio -1\nset grid\nset key outside bottom center horizontal\n"
     << "set xrange [" << xlo - pad_x << ":" << xhi + pad_x << "]\nset yrange [" << ylo - pad_y << ":" << yhi + pad_y << "]\n"
     << "set palette defined (0 '#1a9850', 0.5 '#fee08b', 1 '#d73027')\n";
  if (column == "limit_ratio") gp << "set cbrange [0:2]\n";
  else if (with_value > 0 && hi > lo) gp << "set cbrange [" << lo << ":" << hi << "]\n";
  // Squares sized to the cell pitch on the 1000 px wide canvas.
  const double ps = std::clamp(40.0 / std::max(nx, ny), 0.8, 6.0);
  std::string plot = "plot ";
  if (with_value > 0) plot += "'cells.dat' using 1:2:3 with points pt 5 ps " + std::to_string(ps) + " lc palette title " + render::gnuplot_quote(column);
  if (with_value < static_cast<int>(t.rows.size()))
    plot += std::string(with_value > 0 ? ", " : "") + "'empty.dat' using 1:2 with points pt 2 ps 1.5 lc rgb '#555555' title 'no value'";
  gp << plot << "\n";
  render::GnuplotJob job;
  job.script = gp.str();
  job.data = {{"cells.dat", cells.str()}, {"empty.dat", empty.str()}};
  return job;
}

void write_heatmap(const fs::path& dir, const SweepTable& t, const std::string& column) {
  try {
    write_file_atomic(dir / "heatmap.png", render::run_gnuplot(heatmap_job(t, column)), "--out");
  } catch (const render::RenderError& e) {
    // The map is optional: the table is the result.
    std::cerr << "throwmap: sweep: no heat map (" << e.what() << ")\n";
  }
}

void check_column(const std::string& column) {
  if (std::find(sweep_columns().begin(), sweep_columns().end(), column) == sweep_columns().end())
    throw InputError("--map-column", "'" + column + "' is not a column (docs/sweep.md)");
}

void run_sweep_command(const SweepArgs& a, const GlobalOptions& global) {
  const SelectedRobot& robot = load_selected_robot(global);
  const Model& model = robot.model;
  if (a.out.empty()) throw InputError("--out", "give --out DIR (results.csv, results.jsonl, summary.json)");
  check_column(a.map_column);
  const SweepDefinition d = definition_of(a, robot);
  std::optional<SweepShard> shard;
  if (!a.shard.empty()) shard = parse_sweep_shard(a.shard, "--shard");
  const std::vector<std::size_t> indices = sweep_shard_indices(d.grid.targets.size(), shard.value_or(SweepShard{}));
  if (d.request.budget_ms > 0)
    std::cerr << "throwmap: sweep: warning: budget_ms " << d.request.budget_ms
              << " puts a clock in every search: the table then depends on the machine's speed and load, and shards of it"
                 " need not merge into what one run gives (the sweep default is 0, docs/sweep.md)\n";

  ProgressBar progress(!a.no_progress);
  CollisionWorld world(model, CollisionOptions{}, robot_acm(robot, a.acm, CollisionMode::kProxy));
  SrmBuildOptions bo;
  bo.threads = global.threads;
  const SparseReachableMap map =
      a.srm_cache.empty() ? build_srm(world, d.srm, bo) : build_srm_cached(world, d.srm, SrmCache(a.srm_cache), bo);
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  const SweepContext c = robot.context.sweep_context(world, map, index);
  SweepRunOptions ro;
  ro.threads = global.threads;
  ro.progress = [&progress](std::size_t done, std::size_t total) { progress.update(done, total); };
  const auto t0 = std::chrono::steady_clock::now();
  SweepTable table;
  table.definition = to_json(d, model);
  table.shard = shard;
  table.rows = run_sweep(c, d, indices, ro);
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int threads = global.threads > 0 ? global.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  table.timing = {{"wall_s", wall},
                  {"threads", threads},
                  {"targets_per_s", wall > 0 ? static_cast<double>(indices.size()) / wall : 0.0}};
  const fs::path dir(a.out);
  write_sweep_table(dir, table);
  if (!a.no_heatmap) write_heatmap(dir, table, a.map_column);
  int executable = 0;
  for (const ojson& r : table.rows) executable += r.value("executable", false);
  std::cerr << "sweep: " << indices.size() << " targets" << (shard ? " (shard " + a.shard + ")" : std::string())
            << " in " << wall << " s (" << static_cast<double>(indices.size()) / std::max(wall, 1e-9)
            << " targets/s, " << threads << " threads), " << executable << " executable; " << dir.string() << "\n";
}

void run_merge_command(const MergeArgs& a, const SweepArgs& sweep) {
  if (a.out.empty()) throw InputError("--out", "give --out DIR for the merged table");
  if (a.dirs.empty()) throw InputError("merge", "give the shard directories to merge");
  check_column(sweep.map_column);
  std::vector<SweepTable> parts;
  std::error_code ec;
  for (const std::string& dir : a.dirs) {
    if (fs::exists(a.out) && fs::exists(dir) && fs::equivalent(dir, a.out, ec))
      throw InputError("--out", "'" + a.out + "' is one of the shards; merge into another directory");
    parts.push_back(read_sweep_table(dir, "merge"));
  }
  // Everything is checked before anything is written: a refused merge leaves --out as it was.
  const SweepTable merged = merge_sweep_tables(parts, "merge");
  write_sweep_table(a.out, merged);
  if (!sweep.no_heatmap) write_heatmap(a.out, merged, sweep.map_column);
  std::cerr << "sweep merge: " << parts.size() << " shards, " << merged.rows.size() << " targets; " << a.out << "\n";
}

// ---- Slurm ----

std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void check_slurm_path(const std::string& flag, const fs::path& p) {
  // #SBATCH lines are not shell-parsed: a blank or '%' (Slurm's filename pattern) would break them.
  if (p.string().find_first_of(" \t\n%") != std::string::npos)
    throw InputError(flag, "'" + p.string() + "' contains a blank or '%', which #SBATCH --output cannot hold");
}

struct SlurmScripts {
  std::string shard, merge, submit;
  std::vector<std::pair<fs::path, std::string>> copies;  // inputs copied next to the scripts
};

// `tip`: the chain tip the definition resolved (the shards plan on the same arm).
SlurmScripts slurm_scripts(const SweepArgs& a, const SubmitArgs& s, const GlobalOptions& global, const std::string& key,
                           const std::string& tip) {
  const fs::path out = fs::absolute(a.out).lexically_normal();
  const fs::path slurm = out / "slurm";
  check_slurm_path("--out", out);
  SlurmScripts r;
  std::string bin = s.binary;
  if (bin.empty()) {
    std::error_code ec;
    bin = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec || bin.empty()) throw InputError("--binary", "cannot find this executable; give --binary PATH");
  }
  std::string common = sh_quote(bin);
  if (!global.model_path.empty()) common += " --model " + sh_quote(fs::absolute(global.model_path).string());
  std::string args;
  auto opt = [&args](const std::string& flag, const std::string& v) { args += " " + flag + " " + sh_quote(v); };
  if (!a.targets.empty()) {
    // Inputs go with the scripts: the job runs later, maybe elsewhere, and '-' is gone by then.
    r.copies.emplace_back(slurm / "targets.csv", read_input(a.targets, "--targets"));
    opt("--targets", (slurm / "targets.csv").string());
  } else {
    opt("--x", a.x);
    opt("--y", a.y);
  }
  if (!a.request.empty()) {
    r.copies.emplace_back(slurm / "request.json", read_input(a.request, "--request"));
    opt("--request", (slurm / "request.json").string());
  }
  opt("--seed", a.seed);
  opt("--monte-carlo", a.monte_carlo);
  opt("--radius", a.radius);
  opt("--release-jitter-ms", a.jitter_ms);
  opt("--tracking-noise-rad", a.noise_rad);
  opt("--gain-jitter", a.gain_jitter);
  opt("--mass-jitter", a.mass_jitter);
  const fs::path cache = a.srm_cache.empty() ? out / "srm-cache" : fs::absolute(a.srm_cache);
  opt("--srm-cache", cache.string());
  opt("--srm-samples", std::to_string(a.srm_samples));
  opt("--srm-seed", std::to_string(a.srm_seed));
  opt("--tip", tip);
  if (!a.acm.empty()) opt("--acm", fs::absolute(a.acm).string());
  if (a.no_simulate) args += " --no-simulate";
  const std::string n = std::to_string(s.shards);
  const std::string tag = key.substr(0, 8);
  std::ostringstream shard;
  shard << "#!/bin/bash\n"
        << "# throwmap sweep shards (definition key " << key << "), written by `throwmap sweep submit --slurm`.\n"
        << "#SBATCH --job-name=throwmap-sweep-" << tag << "\n"
        << "#SBATCH --array=0-" << s.shards - 1 << "\n"
        << "#SBATCH --ntasks=1\n"
        << "#SBATCH --cpus-per-task=" << s.cpus_per_task << "\n"
        << "#SBATCH --time=" << s.time << "\n";
  if (!s.partition.empty()) shard << "#SBATCH --partition=" << s.partition << "\n";
  shard << "#SBATCH --output=" << (slurm / "shard-%a.log").string() << "\n"
        << "set -euo pipefail\n"
        << "exec " << common << " --threads \"${SLURM_CPUS_PER_TASK:-" << s.cpus_per_task << "}\" sweep" << args
        << " --no-progress --no-heatmap --shard \"${SLURM_ARRAY_TASK_ID}/" << n << "\" --out "
        << sh_quote((out / "shard-").string()) << "\"${SLURM_ARRAY_TASK_ID}\"\n";
  r.shard = shard.str();
  std::ostringstream merge;
  merge << "#!/bin/bash\n"
        << "# throwmap sweep merge (definition key " << key << "): runs after every shard succeeded.\n"
        << "#SBATCH --job-name=throwmap-merge-" << tag << "\n"
        << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
        << "#SBATCH --time=" << s.time << "\n";
  if (!s.partition.empty()) merge << "#SBATCH --partition=" << s.partition << "\n";
  merge << "#SBATCH --output=" << (slurm / "merge.log").string() << "\n"
        << "set -euo pipefail\n"
        << "exec " << common << " sweep merge";
  for (int i = 0; i < s.shards; ++i) merge << " " << sh_quote((out / ("shard-" + std::to_string(i))).string());
  merge << " --out " << sh_quote(out.string()) << " --map-column " << sh_quote(a.map_column)
        << (a.no_heatmap ? " --no-heatmap" : "") << "\n";
  r.merge = merge.str();
  std::ostringstream submit;
  submit << "#!/bin/sh\n"
         << "# Submits the shard array, then the merge with --dependency=afterok on the whole array.\n"
         << "set -eu\n"
         << "array=$(sbatch --parsable " << sh_quote((slurm / "shard.sbatch").string()) << ")\n"
         << "array=${array%%;*}\n"
         << "merge=$(sbatch --parsable --dependency=afterok:\"$array\" " << sh_quote((slurm / "merge.sbatch").string())
         << ")\n"
         << "merge=${merge%%;*}\n"
         << "printf '{\"array_job\": \"%s\", \"merge_job\": \"%s\", \"out\": \"%s\"}\\n' \"$array\" \"$merge\" "
         << sh_quote(out.string()) << "\n";
  r.submit = submit.str();
  return r;
}

void run_submit_command(const SweepArgs& a, const SubmitArgs& s, const GlobalOptions& global) {
  if (!s.slurm) throw InputError("submit", "give --slurm (the only scheduler supported)");
  if (s.shards < 1) throw InputError("--shards", "must be at least 1");
  if (s.cpus_per_task < 1) throw InputError("--cpus-per-task", "must be at least 1");
  if (s.time.empty() || s.time.find_first_not_of("0123456789:-") != std::string::npos)
    throw InputError("--time", "'" + s.time + "' is not a Slurm time (MM, HH:MM:SS or D-HH:MM:SS)");
  if (s.partition.find_first_of(" \t\n'\"") != std::string::npos)
    throw InputError("--partition", "'" + s.partition + "' is not a partition name");
  if (a.out.empty()) throw InputError("--out", "give --out DIR (the shards, the logs and the merged table go there)");
  if (!a.shard.empty()) throw InputError("--shard", "submit makes the shards itself (--shards N)");
  if (a.targets == "-" || a.request == "-")
    throw InputError(a.targets == "-" ? "--targets" : "--request", "give a file, not '-': the jobs read it when they run");
  check_column(a.map_column);
  const SelectedRobot& robot = load_selected_robot(global);
  const Model& model = robot.model;
  const SweepDefinition d = definition_of(a, robot);  // bad input fails here, before anything is submitted
  if (static_cast<std::size_t>(s.shards) > d.grid.targets.size())
    throw InputError("--shards", "more shards (" + std::to_string(s.shards) + ") than targets (" +
                                     std::to_string(d.grid.targets.size()) + ")");
  const std::string key = sweep_definition_key(to_json(d, model));
  const SlurmScripts scripts = slurm_scripts(a, s, global, key, d.srm.chain_tip);
  const fs::path out = fs::absolute(a.out).lexically_normal(), slurm = out / "slurm";
  if (s.dry_run) {
    std::cout << "# " << (slurm / "shard.sbatch").string() << "\n" << scripts.shard << "\n# "
              << (slurm / "merge.sbatch").string() << "\n" << scripts.merge << "\n# " << (slurm / "submit.sh").string()
              << "\n" << scripts.submit;
    return;
  }
  std::error_code ec;
  fs::create_directories(slurm, ec);
  if (ec) throw InputError("--out", "cannot create '" + slurm.string() + "': " + ec.message());
  for (const auto& [path, text] : scripts.copies) write_file_atomic(path, text, "--out");
  write_file_atomic(slurm / "shard.sbatch", scripts.shard, "--out");
  write_file_atomic(slurm / "merge.sbatch", scripts.merge, "--out");
  write_file_atomic(slurm / "submit.sh", scripts.submit, "--out");
  // The map once, here, into the cache every shard reads (so no shard samples it).
  {
    CollisionWorld world(model, CollisionOptions{}, robot_acm(robot, a.acm, CollisionMode::kProxy));
    SrmBuildOptions bo;
    bo.threads = global.threads;
    bool hit = false;
    build_srm_cached(world, d.srm, SrmCache(a.srm_cache.empty() ? out / "srm-cache" : fs::path(a.srm_cache)), bo,
                     nullptr, &hit);
    std::cerr << "sweep submit: map " << (hit ? "found in" : "built into") << " the cache\n";
  }
  try {
    render::run_tool({"sh", (slurm / "submit.sh").string()}, slurm / "submit.log");
  } catch (const render::RenderError& e) {
    throw InputError("--slurm", std::string("sbatch failed: ") + e.what() + " (the scripts are in " + slurm.string() + ")");
  }
  std::ifstream log(slurm / "submit.log");
  std::cout << log.rdbuf();
}

}  // namespace

void register_sweep_command(CLI::App& app, GlobalOptions& global) {
  auto a = std::make_shared<SweepArgs>();
  auto m = std::make_shared<MergeArgs>();
  auto s = std::make_shared<SubmitArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Throwability map: plan (and simulate) a request at every target of a floor grid");
  cmd->add_option("--x", a->x, "Targets ahead: MIN:MAX:N [m] (with --y)");
  cmd->add_option("--y", a->y, "Targets aside (+ left): MIN:MAX:N [m] (with --x)");
  cmd->add_option("--targets", a->targets, "Or a CSV of targets, one 'x,y' per line ('-' = stdin)");
  cmd->add_option("--request", a->request,
                  "Request template JSON as `plan --request` takes ('-' = stdin); sweep defaults: budget_ms 0, max_candidates 400");
  cmd->add_option("--seed", a->seed, "Sweep seed: every target's plan and Monte Carlo seeds derive from it and its index (default 1)");
  cmd->add_option("--monte-carlo", a->monte_carlo, "Monte Carlo runs per target (default 0: the nominal simulation only)");
  cmd->add_option("--radius", a->radius, "Radius [m] of mc_within, the fraction of runs landing that close (default 0.1)");
  cmd->add_option("--release-jitter-ms", a->jitter_ms, "Monte Carlo release-time std dev [ms] (default 2)");
  cmd->add_option("--tracking-noise-rad", a->noise_rad, "Monte Carlo command noise std dev [rad] (default 0.002)");
  cmd->add_option("--gain-jitter", a->gain_jitter, "Monte Carlo servo gain log-normal sigma (default 0.1)");
  cmd->add_option("--mass-jitter", a->mass_jitter, "Monte Carlo link mass log-normal sigma (default 0.05)");
  cmd->add_flag("--no-simulate", a->no_simulate, "Plan only (no nominal simulation; --monte-carlo still simulates)");
  cmd->add_option("--shard", a->shard, "Run shard I of N (I/N): the targets whose index i has i % N == I");
  cmd->add_option("--srm-cache", a->srm_cache, "SRM cache directory: the map is built once and shared (shards, reruns)");
  cmd->add_option("--srm-samples", a->srm_samples, "SRM samples")->check(CLI::Range(std::uint64_t{1}, kMaxSrmSamples));
  cmd->add_option("--srm-seed", a->srm_seed, "SRM seed");
  cmd->add_option("--tip", a->chain_tip, "Chain tip link (the ball's centre; default: the profile's first arm)");
  cmd->add_option("--acm", a->acm, "Allowed-collision matrix JSON (default: the shipped acm.json)");
  cmd->add_option("--out", a->out, "Output directory: results.csv, results.jsonl, summary.json, heatmap.png");
  cmd->add_option("--map-column", a->map_column, "Column the heat map colours by (default limit_ratio)");
  cmd->add_flag("--no-heatmap", a->no_heatmap, "Do not draw heatmap.png");
  cmd->add_flag("--no-progress", a->no_progress, "No progress bar on the terminal");

  CLI::App* merge = cmd->add_subcommand("merge", "Join shard directories into the table of one run (byte for byte)");
  merge->add_option("dirs", m->dirs, "Shard output directories (every shard of one sweep)")->required();
  merge->add_option("--out", m->out, "Output directory of the merged table")->required();
  merge->add_option("--map-column", a->map_column, "Column the heat map colours by (default limit_ratio)");
  merge->add_flag("--no-heatmap", a->no_heatmap, "Do not draw heatmap.png");
  merge->callback([m, a] { run_merge_command(*m, *a); });

  CLI::App* submit = cmd->add_subcommand("submit", "Write (and submit) a Slurm job array of the shards and a dependent merge");
  submit->fallthrough();  // the sweep's own options may follow `submit`
  submit->add_flag("--slurm", s->slurm, "Submit to Slurm (sbatch)")->required();
  submit->add_option("--shards", s->shards, "Array size N: shards 0..N-1")->required()->check(CLI::Range(1, 100000));
  submit->add_option("--partition", s->partition, "Slurm partition (default: the cluster's default)");
  submit->add_option("--cpus-per-task", s->cpus_per_task, "CPUs per shard, its --threads (default 2)")->check(CLI::Range(1, 1024));
  submit->add_option("--time", s->time, "Time limit per job (default 01:00:00)");
  submit->add_flag("--dry-run", s->dry_run, "Print the scripts; write and submit nothing");
  submit->add_option("--binary", s->binary, "throwmap executable the jobs run (default: this one)");
  submit->callback([a, s, &global] { run_submit_command(*a, *s, global); });

  cmd->callback([a, merge, submit, &global] {
    if (merge->parsed() || submit->parsed()) return;
    run_sweep_command(*a, global);
  });
}

}  // namespace throwmap::cli
