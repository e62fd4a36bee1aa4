// throwmap: plan and simulate collision-free throws. See `throwmap --help`.
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <thread>

#include "commands.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/robot_context.hpp"

namespace throwmap::cli {

namespace {
Model load_model_once(const GlobalOptions& global) {
  ModelLoadOptions options;
  if (global.floating_base == "refuse")
    options.floating_base = FloatingBase::kRefuse;
  else if (global.floating_base != "fix")
    throw InputError("--floating-base", "must be fix or refuse, got '" + global.floating_base + "'");
  options.root_link = global.root_link;
  options.proxies = proxy_source_from_string(global.proxies, "--proxies");
  options.proxy_threads = global.threads;
  options.proxy_cache_dir = global.cache_dir.empty() ? default_cache_dir() : std::filesystem::path(global.cache_dir);
  Model model = load_robot_model(global.model_path, options);
  for (const std::string& j : model.fixed_floating_joints)
    std::cerr << "throwmap: note: floating joint '" << j
              << "' is held fixed at its origin (the robot stands at its rest pose); --floating-base refuse refuses it\n";
  return model;
}
}  // namespace

const Model& load_selected_model(const GlobalOptions& global) {
  static const Model model = load_model_once(global);
  return model;
}

const SelectedRobot& load_selected_robot(const GlobalOptions& global) {
  static const RobotContext context = [&] {
    ProfileOptions o;
    o.cache_dir = global.cache_dir.empty() ? default_cache_dir() : std::filesystem::path(global.cache_dir);
    o.threads = global.threads;
    RobotContext c(load_selected_model(global), global.robot_path, std::move(o));
    for (const std::string& n : c.profile().notes) std::cerr << "throwmap: " << n << "\n";
    for (const std::string& w : c.profile().warnings) std::cerr << "throwmap: warning: " << w << "\n";
    return c;
  }();
  static const SelectedRobot robot{context, context.model(), context.profile()};
  return robot;
}

AllowedCollisionMatrix robot_acm(const SelectedRobot& robot, const std::string& acm_path, CollisionMode mode) {
  if (!acm_path.empty()) {
    AllowedCollisionMatrix acm = load_acm(robot.model, acm_path, robot.model.hash());
    if (!acm.mode.empty() && acm.mode != to_string(mode))
      std::cerr << "throwmap: warning: --acm " << acm_path << " was sampled in " << acm.mode << " mode, used for "
                << to_string(mode) << " mode\n";
    return acm;
  }
  RobotAcm chosen = robot.context.acm(mode);
  if (!chosen.note.empty()) std::cerr << "throwmap: " << chosen.note << "\n";
  return std::move(chosen.acm);
}

ArmChain select_chain(const SelectedRobot& robot, const std::string& base, const std::string& tip) {
  if (auto c = robot.context.chain(base, tip, "--chain-tip")) return *c;
  throw InputError("--chain-tip", "no arm was found in the model's tree: give --chain-tip (and --chain-base)");
}

std::string default_text(double value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

void write_output(const std::string& path, const std::string& text, const std::string& field) {
  if (path.empty() || path == "-") {
    std::cout << text;
    if (!text.empty() && text.back() != '\n') std::cout << '\n';
    std::cout.flush();
    if (!std::cout) throw FileWriteError(field, "stdout", "cannot write to", errno);
    return;
  }
  // Atomic: an interrupted or failed write leaves the old file (or none), never a torn one.
  write_file_atomic(path, text, field);
}

std::string read_input(const std::string& path, const std::string& field) {
  if (path == "-") return std::string(std::istreambuf_iterator<char>(std::cin), {});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(field, "cannot open '" + path + "'");
  std::string text(std::istreambuf_iterator<char>(in), {});
  if (in.bad()) throw InputError(field, "cannot read '" + path + "'");
  return text;
}

namespace {
bool job_failed = false;
}  // namespace

void report_failed_outcome(const std::string& why) {
  job_failed = true;
  std::cerr << "throwmap: job failed: " << why << "\n";
}
bool job_failed_reported() { return job_failed; }

}  // namespace throwmap::cli

namespace {

// The documented exit codes (`throwmap --help`, README).
constexpr int kExitOk = 0;
constexpr int kExitJobFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInternal = 70;  // EX_SOFTWARE

constexpr const char* kExitCodeHelp =
    "Exit codes: 0 success; 1 the job ran but failed (a plan with status other than ok, a simulation\n"
    "whose ball did not land or whose run went non-finite); 2 usage error or bad input (unknown or\n"
    "misplaced option, value out of range, missing required option, unreadable or malformed input,\n"
    "unwritable output); 69 rendering unavailable (no EGL / gnuplot / ffmpeg); 70 internal error.\n"
    "Global options (--model, --root, --robot, --proxies, --threads, --floating-base, --acm-cache) go before or after the\n"
    "subcommand.";

// Every CLI11 parse error is a usage error (CLI11's own codes are 100+); help and version are
// successes. The one place CLI11's parse errors are mapped.
int usage_exit(const CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
  // CLI::RuntimeError carries a deliberate exit code (throwmap serve's).
  if (dynamic_cast<const CLI::RuntimeError*>(&e) != nullptr) return e.get_exit_code();
  std::cerr << "throwmap: usage error: " << e.what() << "\n";
  std::cerr << "Run with --help for more information.\n";
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace throwmap;
  CLI::App app{"throwmap: collision-free throwing trajectories with sparse reachable maps"};
  app.set_version_flag("--version", std::string("throwmap ") + THROWMAP_VERSION);
  app.require_subcommand(1);
  cli::GlobalOptions global;
  app.add_option("--model", global.model_path, "URDF of the robot (default: the embedded Hubo KHR-4)");
  app.add_option("--root", global.root_link,
                 "Hold the robot at this link instead of the URDF's root (the Hubo: Hip, so the torso yaw TY turns "
                 "the upper body); the world frame stays the URDF root's at the home pose");
  app.add_option("--threads", global.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 256));
  app.add_option("--robot", global.robot_path,
                 "Robot profile JSON (chains, rest pose, floor, actuators, ACM; `throwmap model profile` writes one); "
                 "default: derived from the model");
  app.add_option("--floating-base", global.floating_base,
                 "A URDF floating joint: fix (held at its origin, the default) or refuse");
  app.add_option("--proxies", global.proxies,
                 "Collision proxies: published (the URDF's <collision>), decomposed (convex parts of each link's "
                 "meshes) or auto (published when an ACM for them ships beside the URDF, as for the Hubo; else "
                 "decomposed)")
      ->check(CLI::IsMember({"published", "decomposed", "auto"}))
      ->capture_default_str();
  app.add_option("--acm-cache", global.cache_dir,
                 "Where sampled ACMs and decomposed proxies are cached (default $THROWMAP_CACHE_DIR, $XDG_CACHE_HOME/throwmap or ~/.cache/throwmap)");
  // Global options are accepted after the subcommand too (subcommands inherit this).
  app.fallthrough();
  cli::register_model_commands(app, global);
  cli::register_collide_command(app, global);
  cli::register_srm_commands(app, global);
  cli::register_plan_command(app, global);
  cli::register_simulate_command(app, global);
  cli::register_render_command(app, global);
  cli::register_sweep_command(app, global);
  cli::register_serve_command(app, global);
  app.footer(kExitCodeHelp);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return usage_exit(app, e);
  } catch (const InputError& e) {
    std::cerr << "throwmap: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "throwmap: internal error: " << e.what() << "\n";
    return kExitInternal;
  } catch (...) {
    std::cerr << "throwmap: internal error: unknown exception\n";
    return kExitInternal;
  }
  return cli::job_failed_reported() ? kExitJobFailed : kExitOk;
}
