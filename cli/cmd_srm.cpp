// `throwmap srm build|info|export|slice`: sparse reachable maps (paper II-B).
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "collision_cli.hpp"
#include "commands.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/error.hpp"
#include "throwmap/line_reach_bound.hpp"
#include "throwmap/release_velocity.hpp"
#include "throwmap/velocity_capability.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/srm_cache.hpp"
#include "throwmap/srm_diagnosis.hpp"
#include "throwmap/srm_export.hpp"
#include "throwmap/srm_file.hpp"
#include "throwmap/throw_planner.hpp"
#include "throwmap/throw_style.hpp"

namespace throwmap::cli {

namespace {

using nlohmann::json;

struct BuildArgs {
  std::string chain_base;  // empty: the profile's / the tree's base for the tip
  std::string chain_tip;   // empty: the profile's first arm
  std::string tip_point;
  std::vector<std::string> active;
  std::string static_json;
  std::string samples = "1000000";
  std::string seed = std::to_string(kDefaultMapSeed);
  std::string mode = "proxy";
  std::string inflation = "0.05";
  std::string acm;
  std::string out;
  std::string cache_dir;
  bool json = false;
};

struct InfoArgs {
  std::string file;
  bool json = false;
};

struct ExportArgs {
  std::string file;
  std::string format = "json";
  std::string color = "manipulability";
  std::string out;
};

struct ReachArgs {
  std::string file;
  std::string pitch = "45";
  std::string yaw = "4";
  std::vector<std::string> extra;
  std::string line_time = "0.1";
  std::string cell = "0.02";
  std::string cover = "2";
  std::string height = "0.8";
  std::string gravity = "9.81";
  std::string target;
  std::string probe;
  std::string style = "free";
  std::string speed_share = "1";
  bool json = false;
};

struct SliceArgs {
  std::string file;
  std::string axis = "y";
  std::string min;
  std::string max;
  std::string format = "csv";
  std::string out;
};

// Numbers are parsed here (not by CLI11) so that bad ones are InputErrors: exit code 2
// with the flag named, like every other bad input.
double parse_double(const std::string& flag, const std::string& text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    throw InputError(flag, "'" + text + "' is not a finite number");
  return v;
}

std::uint64_t parse_u64(const std::string& flag, const std::string& text) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || text.empty())
    throw InputError(flag, "'" + text + "' is not a non-negative integer");
  return v;
}

// Core names request fields; the CLI user knows flags.
[[noreturn]] void rethrow_as_flag(const InputError& e) {
  static const std::map<std::string, std::string> kFlags = {
      {"chain_base", "--chain-base"}, {"chain_tip", "--chain-tip"}, {"active_joints", "--active"},
      {"static_values", "--static"},  {"samples", "--samples"},     {"p_TE", "--tip-point"},
      {"model", "--model"},           {"cache_dir", "--cache-dir"}, {"axis", "--axis"},
      {"slice bounds", "--min/--max"}, {"mode", "--mode"},           {"color", "--color"},
      {"cell", "--cell"},             {"line_time", "--line-time"}, {"cover_cells", "--cover"}};
  const auto it = kFlags.find(e.field());
  if (it == kFlags.end()) throw e;
  throw InputError(it->second, e.rule());
}

// A progress bar with ETA on stderr, only when stderr is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) == 1) {}
  void operator()(std::uint64_t done, std::uint64_t total) {
    if (!tty_ || total == 0) return;
    const double f = static_cast<double>(done) / static_cast<double>(total);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(f * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '-');
    char eta[32] = "";
    if (done > 0 && done < total) std::snprintf(eta, sizeof eta, "ETA %.1f s", elapsed * (1.0 / f - 1.0));
    if (done == total) std::snprintf(eta, sizeof eta, "%.1f s", elapsed);
    std::fprintf(stderr, "\r%s [%s] %3.0f%% %llu/%llu %-14s", label_.c_str(), bar.c_str(), 100.0 * f,
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), eta);
    if (done == total) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  std::string label_;
  bool tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

Vec3 parse_vec3(const std::string& flag, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) v.push_back(parse_double(flag, part));
  if (v.size() != 3) throw InputError(flag, "expected three comma-separated numbers x,y,z [m]");
  return Vec3(v[0], v[1], v[2]);
}

SrmRequest make_request(const BuildArgs& a, const SelectedRobot& robot) {
  SrmRequest r;
  const ArmChain arm = select_chain(robot, a.chain_base, a.chain_tip);
  r.chain_base = arm.base;
  r.chain_tip = arm.tip;
  if (!a.tip_point.empty()) r.p_TE = parse_vec3("--tip-point", a.tip_point);
  r.active_joints = a.active;
  if (!a.static_json.empty()) {
    json j;
    try {
      j = json::parse(a.static_json);
    } catch (const json::exception& e) {
      throw InputError("--static", std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw InputError("--static", "expected an object {\"JOINT\": value, ...}");
    for (const auto& [name, value] : j.items()) {
      if (!value.is_number()) throw InputError("--static", "value of '" + name + "' must be a number");
      r.static_values[name] = value.get<double>();
    }
  }
  r.samples = parse_u64("--samples", a.samples);
  if (r.samples == 0 || r.samples > kMaxSrmSamples)
    throw InputError("--samples", "must be in [1, " + std::to_string(kMaxSrmSamples) + "]");
  r.seed = parse_u64("--seed", a.seed);
  return r;
}

void print_build_summary(const SparseReachableMap& map, const SrmStats& stats, bool hit, const std::string& where) {
  const double acceptance = map.tried() ? 100.0 * static_cast<double>(map.size()) / static_cast<double>(map.tried()) : 0.0;
  std::ostringstream out;
  out << "srm: " << map.size() << " of " << map.tried() << " samples kept (" << acceptance << "%), "
      << map.rejected_collision << " rejected by self-collision\n";
  if (hit)
    out << "srm: cache hit, nothing sampled\n";
  else
    out << "srm: " << stats.seconds << " s on " << stats.threads << " threads, " << stats.kept_per_second()
        << " kept samples/s\n";
  out << "srm: key " << hash_to_hex(map.header.request_key()) << ", written to " << where << "\n";
  std::cout << out.str();
}

void run_build(const GlobalOptions& global, const BuildArgs& a) {
  if (a.out.empty() && a.cache_dir.empty()) throw InputError("--out", "give --out FILE and/or --cache-dir DIR");
  const SelectedRobot& robot = load_selected_robot(global);
  const SrmRequest request = make_request(a, robot);
  CollisionOptions options;
  try {
    options.mode = collision_mode_from_string(a.mode);
  } catch (const InputError& e) {
    rethrow_as_flag(e);
  }
  options.inflation = parse_double("--inflation", a.inflation);
  if (options.inflation < 0 || options.inflation > 1) throw InputError("--inflation", "must be in [0, 1]");
  const CollisionWorld world(robot.model, options, robot_acm(robot, a.acm, options.mode));
  ProgressBar bar("srm build");
  SrmBuildOptions build;
  build.threads = global.threads;
  build.progress = [&bar](std::uint64_t done, std::uint64_t total) { bar(done, total); };
  SrmStats stats;
  bool hit = false;
  SparseReachableMap map;
  std::string where;
  try {
    if (!a.cache_dir.empty()) {
      const SrmCache cache(a.cache_dir);
      map = build_srm_cached(world, request, cache, build, &stats, &hit);
      where = cache.path_for(map.header).string();
    } else {
      map = build_srm(world, request, build, &stats);
    }
  } catch (const InputError& e) {
    rethrow_as_flag(e);
  }
  // Empty or degenerate maps: a warning naming the pairs that rejected most samples.
  const std::vector<std::string> warnings = srm_warnings(world, map);
  for (const std::string& w : warnings) std::cerr << "throwmap: warning: " << w << "\n";
  if (!a.out.empty()) {
    save_srm(map, a.out);
    where = where.empty() ? a.out : where + " and " + a.out;
  }
  if (a.json) {
    // The summary as `srm info --json` prints it, plus `warnings` when there are any.
    if (warnings.empty()) {
      write_output("", srm_summary_json(map));
    } else {
      json summary = json::parse(srm_summary_json(map));
      summary["warnings"] = warnings;
      write_output("", summary.dump(2));
    }
  } else
    print_build_summary(map, stats, hit, where);
}

void run_info(const InfoArgs& a) {
  if (a.json) {
    write_output("", srm_summary_json(load_srm(a.file)));
    return;
  }
  const SrmFileInfo info = read_srm_info(a.file);
  const SrmHeader& h = info.header;
  std::ostringstream out;
  out << "file:        " << a.file << " (" << info.file_bytes << " bytes, format " << kSrmFormatVersion << ")\n"
      << "model:       " << h.model_name << " (hash " << hash_to_hex(h.model_hash) << ", acm " << hash_to_hex(h.acm_hash)
      << ")\n"
      << "chain:       " << h.chain_base << " -> " << h.chain_tip << " + [" << h.p_TE.transpose() << "]\n"
      << "active:     ";
  for (const auto& j : h.active) out << " " << j.name << "[" << j.lower << ", " << j.upper << "]";
  out << "\nstatic:     ";
  std::size_t nonzero = 0;
  for (const auto& j : h.static_joints)
    if (j.value != 0.0) {
      out << " " << j.name << "=" << j.value;
      ++nonzero;
    }
  out << " (" << h.static_joints.size() - nonzero << " others at 0)\n"
      << "collision:   " << to_string(h.mode) << ", inflation " << h.inflation << ", margin " << h.margin << "\n"
      << "samples:     " << h.samples << " drawn (seed " << h.seed << "), " << info.kept << " kept, "
      << info.rejected_collision << " rejected by self-collision\n"
      << "key:         " << hash_to_hex(h.request_key()) << " (tool " << h.tool_version << ", sampler v"
      << h.sampler_version << ")\n";
  write_output("", out.str());
}

void run_export(const GlobalOptions& global, const ExportArgs& a) {
  const SparseReachableMap map = load_srm(a.file);
  if (a.format == "json") {
    write_output(a.out, srm_summary_json(map));
  } else if (a.format == "csv") {
    write_output(a.out, srm_csv(map));
  } else if (a.format == "ply") {
    if (a.out.empty() || a.out == "-") throw InputError("--out", "PLY is binary: give a file");
    std::vector<float> values;
    try {
      const SrmColor color = srm_color_from_string(a.color);
      values = color == SrmColor::kJointMargin ? srm_measure(Model{}, map, color, global.threads)
                                               : srm_measure(load_selected_model(global), map, color, global.threads);
    } catch (const InputError& e) {
      rethrow_as_flag(e);
    }
    write_output(a.out, srm_ply(map, values));
  } else {
    throw InputError("--format", "must be ply, csv or json, got '" + a.format + "'");
  }
}

// srm reach's flags, parsed and checked.
struct ReachSetup {
  double pitch = 0, yaw = 0;  // [deg]
  Vec3 d_W = Vec3::UnitX();
  LineReachOptions options;
  double height = 0, gravity = 0;
  ThrowStyle style = ThrowStyle::kFree;
  std::optional<Vec3> p_WT;
  double speed_share = 1.0;  // of the no-load speeds a line may use
};

// The no-load speeds the bound allows: the model's, scaled by --speed-share.
ActuatorLimits reach_limits(const Model& model, const ReachSetup& s) {
  ActuatorLimits limits = default_actuator_limits(model);
  limits.max_velocity *= s.speed_share;
  return limits;
}

ReachSetup parse_reach(const ReachArgs& a) {
  constexpr double kDeg = M_PI / 180.0;
  ReachSetup s;
  s.pitch = parse_double("--pitch", a.pitch);
  s.yaw = parse_double("--yaw", a.yaw);
  if (!(s.pitch >= 0 && s.pitch <= 90)) throw InputError("--pitch", "must be within 0..90 degrees");
  s.d_W = Vec3(std::cos(s.pitch * kDeg) * std::cos(s.yaw * kDeg), std::cos(s.pitch * kDeg) * std::sin(s.yaw * kDeg),
               std::sin(s.pitch * kDeg));
  s.options.line_time = parse_double("--line-time", a.line_time);
  s.options.cell = parse_double("--cell", a.cell);
  const double cover = parse_double("--cover", a.cover);
  if (!(cover >= 0 && cover <= 10 && cover == std::floor(cover))) throw InputError("--cover", "must be a whole number 0..10");
  s.options.cover_cells = static_cast<int>(cover);
  s.height = parse_double("--height", a.height);
  s.gravity = parse_double("--gravity", a.gravity);
  if (!(s.gravity > 0)) throw InputError("--gravity", "must be > 0");
  try {
    s.style = throw_style_from_string(a.style);
  } catch (const InputError& e) {
    rethrow_as_flag(e);
  }
  if (!a.target.empty()) s.p_WT = parse_vec3("--target", a.target);
  s.speed_share = parse_double("--speed-share", a.speed_share);
  if (!(s.speed_share > 0 && s.speed_share <= 1)) throw InputError("--speed-share", "must be within (0, 1]");
  return s;
}

// The target's speed need from a release point, of the style (line_reach_bound.hpp).
// The style judges a release point by the shoulder: where chain joints above it (a torso
// yaw) move it, a point alone does not fix it.
ReleaseSpeedNeeded reach_need(const ReachSetup& s, const Model& model, const SparseReachableMap& map) {
  const SrmBinding binding = bind_srm(model, map.header);
  const ArmFrame arm = arm_frame(model, binding.chain, binding.q_template);
  if (s.style != ThrowStyle::kFree && arm.moves_with_chain)
    throw InputError("--style", "needs a map whose chain does not move the shoulder (use free)");
  if (!s.p_WT) return {};
  ReleaseRequest to_target;
  to_target.p_WT = *s.p_WT;
  to_target.pitch = s.pitch * M_PI / 180.0;
  to_target.gravity = s.gravity;
  return release_speed_needed(to_target, s.style, &arm);
}

// Of a second map of the same chain (another seed): the fraction of its samples at the
// line speed inside the first map's cover, the bound's premise.
double probe_cover(const GlobalOptions& global, const ReachArgs& a, const ReachSetup& s, const Model& model,
                   const SparseReachableMap& map, const std::vector<Vec3>& p_W, const std::vector<float>& capability,
                   double v, std::size_t& probe_samples) {
  const SparseReachableMap probe = load_srm(a.probe);
  if (probe.header.chain_base != map.header.chain_base || probe.header.chain_tip != map.header.chain_tip)
    throw InputError("--probe", "must be a map of the same chain as the file");
  probe_samples = probe.size();
  const std::vector<float> probe_c =
      srm_velocity_capability(model, probe, s.d_W, reach_limits(model, s), global.threads, a.extra);
  return cover_fraction(p_W, capability, srm_hand_points_W(model, probe), probe_c, v, s.options);
}

// The fastest line the map can hold along a launch direction (line_reach_bound.hpp),
// next to the pointwise capability, and the farthest floor target each allows.
void run_reach(const GlobalOptions& global, const ReachArgs& a) {
  const ReachSetup s = parse_reach(a);
  const Model model = load_selected_model(global);
  const SparseReachableMap map = load_srm(a.file);
  std::vector<float> capability;
  try {
    capability = srm_velocity_capability(model, map, s.d_W, reach_limits(model, s), global.threads, a.extra);
  } catch (const InputError& e) {
    rethrow_as_flag(e);
  }
  const std::vector<Vec3> p_W = srm_hand_points_W(model, map);
  const ReleaseSpeedNeeded need = reach_need(s, model, map);
  LineReachBound b;
  try {
    b = line_reach_bound(p_W, capability, s.d_W, s.options, need);
  } catch (const InputError& e) {
    rethrow_as_flag(e);
  }
  std::size_t probe_samples = 0;
  const bool probed = !a.probe.empty();
  const double covered =
      probed ? probe_cover(global, a, s, model, map, p_W, capability, b.line_speed, probe_samples) : 1.0;
  const double pitch_rad = s.pitch * M_PI / 180.0;
  const double range_point = ballistic_range(b.pointwise_speed, pitch_rad, -s.height, s.gravity);
  const double range_line = ballistic_range(b.line_speed, pitch_rad, -s.height, s.gravity);
  if (a.json) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& p : p_W) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    json j = {{"direction", {s.d_W.x(), s.d_W.y(), s.d_W.z()}},
              {"pitch_deg", s.pitch},
              {"yaw_deg", s.yaw},
              {"extra_joints", a.extra},
              {"line_time", s.options.line_time},
              {"speed_share", s.speed_share},
              {"cell", s.options.cell},
              {"cover_cells", s.options.cover_cells},
              {"samples", map.size()},
              {"hand_min", {lo.x(), lo.y(), lo.z()}},
              {"hand_max", {hi.x(), hi.y(), hi.z()}},
              {"pointwise_speed", b.pointwise_speed},
              {"line_speed", b.line_speed},
              {"line_length", b.line_length},
              {"samples_at_line_speed", b.samples_at_line_speed},
              {"release_height", s.height},
              {"range_pointwise", range_point},
              {"range_line", range_line}};
    if (probed) {
      j["probe_samples"] = probe_samples;
      j["probe_covered"] = covered;
    }
    if (s.p_WT) {
      j["target"] = {s.p_WT->x(), s.p_WT->y(), s.p_WT->z()};
      j["target_reached"] = b.target_speed.has_value();
      j["target_speed"] = b.target_speed ? json(*b.target_speed) : json(nullptr);
    }
    write_output("", j.dump(2));
    return;
  }
  std::ostringstream out;
  out << "direction:  pitch " << s.pitch << " deg, yaw " << s.yaw << " deg; " << map.size() << " samples\n"
      << "pointwise:  " << b.pointwise_speed << " m/s (farthest target " << range_point << " m from a release "
      << s.height << " m above it)\n"
      << "line:       " << b.line_speed << " m/s held for " << s.options.line_time << " s (a " << b.line_length
      << " m segment; " << b.samples_at_line_speed << " samples that fast; farthest target " << range_line << " m)\n";
  if (probed)
    out << "premise:    " << 100.0 * covered << " % of the probe map's samples that reach " << b.line_speed
        << " m/s lie in the cover\n";
  if (s.p_WT)
    out << "target:     " << (b.target_speed ? "a line at " + std::to_string(*b.target_speed).substr(0, 5) +
                                                   " m/s passes a release point that reaches it"
                                             : std::string("no line the map holds toward it passes a release point that "
                                                           "reaches it: out of reach within the speed limits"))
        << "\n";
  write_output("", out.str());
}

void run_slice(const SliceArgs& a) {
  int axis = -1;
  if (a.axis == "x") axis = 0;
  if (a.axis == "y") axis = 1;
  if (a.axis == "z") axis = 2;
  if (axis < 0) throw InputError("--axis", "must be x, y or z, got '" + a.axis + "'");
  const double lo = parse_double("--min", a.min);
  const double hi = parse_double("--max", a.max);
  if (lo > hi) throw InputError("--min/--max", "min must not exceed max");
  if (a.format != "csv" && a.format != "json") throw InputError("--format", "must be csv or json, got '" + a.format + "'");
  const SparseReachableMap map = load_srm(a.file);
  const auto idx = srm_slice(map, axis, lo, hi);
  write_output(a.out, a.format == "csv" ? srm_csv(map, &idx) : srm_slice_json(map, axis, lo, hi, idx));
}

}  // namespace

void register_srm_commands(CLI::App& app, GlobalOptions& global) {
  CLI::App* srm = app.add_subcommand("srm", "Sparse reachable maps: build, inspect, export, slice");
  srm->require_subcommand(1);

  auto b = std::make_shared<BuildArgs>();
  CLI::App* build = srm->add_subcommand("build", "Sample a map (progress on a terminal's stderr)");
  build->add_option("--chain-base", b->chain_base,
                    "Base link of the chain; positions are in its frame (default: where the tip's arm meets the torso)");
  build->add_option("--chain-tip", b->chain_tip, "End-effector link (default: the profile's first arm)");
  build->add_option("--tip-point", b->tip_point, "End-effector point in the tip link frame: x,y,z [m] (default 0,0,0)");
  build->add_option("--active", b->active, "Sampled joints, comma-separated (default: the chain's movable joints)")
      ->delimiter(',');
  build->add_option("--static", b->static_json, "Values of other joints as JSON {\"LSP\": 0.1}; unlisted ones hold the home pose");
  build->add_option("--samples", b->samples, "Configurations to draw, 1..50000000")->capture_default_str();
  build->add_option("--seed", b->seed, "Random seed")->capture_default_str();
  build->add_option("--mode", b->mode, "Collision geometry: proxy | mesh")->capture_default_str();
  build->add_option("--inflation", b->inflation, "Proxy volume inflation (0.05 = 5%)")->capture_default_str();
  build->add_option("--acm", b->acm, "ACM file (default: the profile's: acm.json next to the URDF, else sampled and cached)");
  build->add_option("--out", b->out, "Write the map here (atomically)");
  build->add_option("--cache-dir", b->cache_dir, "Reuse or store the map in this directory, keyed by the request");
  build->add_flag("--json", b->json, "Print the JSON summary instead of text");
  build->callback([&global, b] { run_build(global, *b); });

  auto i = std::make_shared<InfoArgs>();
  CLI::App* info = srm->add_subcommand("info", "Header and counts of a map file");
  info->add_option("file", i->file, "Map file")->required();
  info->add_flag("--json", i->json, "Full JSON summary (reads the samples: extents, mean)");
  info->callback([i] { run_info(*i); });

  auto e = std::make_shared<ExportArgs>();
  CLI::App* exp = srm->add_subcommand("export", "PLY point cloud, CSV or JSON summary");
  exp->add_option("file", e->file, "Map file")->required();
  exp->add_option("--format", e->format, "ply | csv | json")->capture_default_str();
  exp->add_option("--color", e->color, "PLY colouring: manipulability | joint_margin")->capture_default_str();
  exp->add_option("--out", e->out, "Output file (default stdout; required for ply)");
  exp->callback([&global, e] { run_export(global, *e); });

  auto s = std::make_shared<SliceArgs>();
  auto r = std::make_shared<ReachArgs>();
  CLI::App* reach = srm->add_subcommand(
      "reach", "Fastest straight line the map can hold along a launch direction, within the joint speed limits");
  reach->add_option("file", r->file, "Map file")->required();
  reach->add_option("--pitch", r->pitch, "Launch pitch [deg], 0..90")->capture_default_str();
  reach->add_option("--yaw", r->yaw, "Launch yaw [deg] about the world z axis")->capture_default_str();
  reach->add_option("--extra-joint", r->extra, "A joint outside the map whose speed adds (repeatable; e.g. TY)");
  reach->add_option("--line-time", r->line_time, "How long the line is held, t_e [s]")->capture_default_str();
  reach->add_option("--cell", r->cell, "Cover cell side [m]")->capture_default_str();
  reach->add_option("--cover", r->cover, "A sample covers the cells within this many of its own")->capture_default_str();
  reach->add_option("--height", r->height, "Release height above the target, for the ranges [m]")->capture_default_str();
  reach->add_option("--gravity", r->gravity, "Gravity [m/s^2]")->capture_default_str();
  reach->add_option("--target", r->target,
                    "x,y,z [m]: also decide whether a held line passes a release point that reaches this target "
                    "at the pitch (aim --yaw at it)");
  reach->add_option("--style", r->style,
                    "With --target: release points of this style only (underhand | overhand | sidearm | free)")
      ->capture_default_str();
  reach->add_option("--probe", r->probe,
                    "Another map of the same chain (another seed): report the fraction of its samples at the line "
                    "speed that the cover contains (the bound's premise)");
  reach->add_option("--speed-share", r->speed_share,
                    "Share of the no-load speeds a line may use, (0, 1]; the executable planner's lines use " +
                        std::to_string(kExecutableLineSpeedShare).substr(0, 4))
      ->capture_default_str();
  reach->add_flag("--json", r->json, "Print JSON");
  reach->callback([&global, r] { run_reach(global, *r); });

  CLI::App* slice = srm->add_subcommand("slice", "Points of a slab, e.g. the paper's Fig. 2 (y in [-0.22, -0.21])");
  slice->add_option("file", s->file, "Map file")->required();
  slice->add_option("--axis", s->axis, "x | y | z")->capture_default_str();
  slice->add_option("--min", s->min, "Lower bound [m]")->required();
  slice->add_option("--max", s->max, "Upper bound [m]")->required();
  slice->add_option("--format", s->format, "csv | json")->capture_default_str();
  slice->add_option("--out", s->out, "Output file (default stdout)");
  slice->callback([s] { run_slice(*s); });
}

}  // namespace throwmap::cli
