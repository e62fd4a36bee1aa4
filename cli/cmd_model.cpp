// `throwmap model info | check | acm | profile`: what the model holds, how well its proxies cover
// the shells, and sampling the allowed-collision matrix.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "collision_cli.hpp"
#include "commands.hpp"
#include "throwmap/acm_sampler.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/error.hpp"
#include "throwmap/proxy_coverage.hpp"

namespace throwmap::cli {

namespace {

using nlohmann::json;

std::size_t triangle_count(const std::vector<Shape>& shapes) {
  std::size_t n = 0;
  for (const Shape& s : shapes)
    if (s.type == ShapeType::kMesh && s.mesh) n += s.mesh->triangles.size();
  return n;
}

json limit_json(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

void run_info(const GlobalOptions& global, bool as_json) {
  const Model& model = load_selected_model(global);
  json joints = json::array(), links = json::array();
  for (const Joint& j : model.joints) {
    joints.push_back({{"name", j.name},
                      {"type", to_string(j.type)},
                      {"parent", model.links[static_cast<std::size_t>(j.parent_link)].name},
                      {"child", model.links[static_cast<std::size_t>(j.child_link)].name},
                      {"q_index", j.q_index},
                      {"lower", limit_json(j.lower)},
                      {"upper", limit_json(j.upper)},
                      {"max_velocity", j.max_velocity},
                      {"max_effort", j.max_effort}});
  }
  std::size_t visual_tris = 0, collision_tris = 0, primitives = 0;
  for (const Link& l : model.links) {
    const std::size_t vt = triangle_count(l.visuals), ct = triangle_count(l.collisions);
    std::size_t prims = 0;
    for (const Shape& s : l.collisions) prims += s.type == ShapeType::kMesh ? 0 : 1;
    visual_tris += vt;
    collision_tris += ct;
    primitives += prims;
    links.push_back({{"name", l.name},
                     {"mass", l.inertial.mass},
                     {"visuals", l.visuals.size()},
                     {"visual_triangles", vt},
                     {"collisions", l.collisions.size()},
                     {"collision_primitives", prims},
                     {"collision_triangles", ct}});
  }
  const json totals{{"links", model.links.size()},           {"joints", model.joints.size()},
                    {"dof", model.nq()},                      {"mass", model.total_mass()},
                    {"visual_triangles", visual_tris},        {"collision_triangles", collision_tris},
                    {"collision_primitives", primitives}};
  if (as_json) {
    const json out{{"model", model.name},     {"source", model.source_path}, {"model_hash", hash_to_hex(model.hash())},
                   {"totals", totals},        {"joints", joints},            {"links", links}};
    write_output("", out.dump(1));
    return;
  }
  std::ostringstream os;
  os << "model " << model.name << "  (" << model.source_path << ")\n"
     << "hash " << hash_to_hex(model.hash()) << "\n\n";
  char line[256];
  os << "joints (" << model.joints.size() << ", " << model.nq() << " movable)\n";
  std::snprintf(line, sizeof line, "  %-16s %-10s %9s %9s %8s %8s\n", "name", "type", "lower", "upper", "vel", "effort");
  os << line;
  for (const Joint& j : model.joints) {
    std::snprintf(line, sizeof line, "  %-16s %-10s %9.4f %9.4f %8.3f %8.2f\n", j.name.c_str(), to_string(j.type), j.lower,
                  j.upper, j.max_velocity, j.max_effort);
    os << line;
  }
  os << "\nlinks (" << model.links.size() << ")\n";
  std::snprintf(line, sizeof line, "  %-18s %8s %8s %10s %6s %10s\n", "name", "mass", "visuals", "vis_tris", "prims",
                "coll_tris");
  os << line;
  for (const json& l : links) {
    std::snprintf(line, sizeof line, "  %-18s %8.3f %8zu %10zu %6zu %10zu\n", l["name"].get<std::string>().c_str(),
                  l["mass"].get<double>(), l["visuals"].get<std::size_t>(), l["visual_triangles"].get<std::size_t>(),
                  l["collision_primitives"].get<std::size_t>(), l["collision_triangles"].get<std::size_t>());
    os << line;
  }
  std::snprintf(line, sizeof line, "\ntotals: mass %.3f kg, %zu visual triangles, %zu collision triangles, %zu primitives\n",
                model.total_mass(), visual_tris, collision_tris, primitives);
  os << line;
  write_output("", os.str());
}

struct CheckArgs {
  std::string mode = "proxy";
  double inflation = 0.05;
  std::string acm;
  std::string fit = "hull";
  std::string proxies_out;
  bool json_out = false;
};

MeshProxyFit fit_from_string(const std::string& s) {
  if (s == "hull") return MeshProxyFit::kConvexHull;
  if (s == "primitive") return MeshProxyFit::kPrimitive;
  throw InputError("--fit", "expected 'hull' or 'primitive', got '" + s + "'");
}

// Exit 0 either way: coverage short of 100% is a finding to read, not a failure.
void run_check(const GlobalOptions& global, const CheckArgs& args) {
  const Model& model = load_selected_model(global);
  CollisionOptions options;
  options.mode = collision_mode_from_string(args.mode);
  options.inflation = args.inflation;
  options.mesh_fit = fit_from_string(args.fit);
  AllowedCollisionMatrix acm = select_acm(model, args.acm, options.mode);
  CollisionOptions proxy_options = options;
  proxy_options.mode = CollisionMode::kProxy;
  const CollisionWorld proxy_world(model, proxy_options, acm);
  const CoverageReport coverage = proxy_coverage(proxy_world);
  if (!args.proxies_out.empty()) write_proxies_json(proxy_world, args.proxies_out);
  const CollisionWorld world(model, options, acm);

  json links = json::array(), shortfalls = json::array();
  for (const LinkCoverage& c : coverage.links) {
    links.push_back({{"link", c.name},
                     {"vertices", c.vertices},
                     {"inside", c.inside},
                     {"fraction", c.fraction},
                     {"fraction_with_parent", c.fraction_with_parent()},
                     {"proxies", c.proxies},
                     {"worst_outside_m", c.worst_outside}});
    if (!c.full()) {
      std::string why = c.proxies == 0 ? "no collision proxy for this shell"
                                       : std::to_string(c.vertices - c.inside) + " shell vertices outside the inflated proxies, up to " +
                                             std::to_string(c.worst_outside * 1000.0) + " mm";
      shortfalls.push_back({{"link", c.name}, {"fraction", c.fraction}, {"why", why}});
    }
  }
  json acm_stats = json::object();
  for (const auto& [r, count] : acm.stats()) acm_stats[to_string(r)] = count;
  const json out{{"model_hash", hash_to_hex(model.hash())},
                 {"proxies", model.proxies},
                 {"mode", to_string(options.mode)},
                 {"inflation", options.inflation},
                 {"margin", options.margin},
                 {"coverage",
                  {{"fraction", coverage.fraction()},
                   {"fraction_with_parent", coverage.fraction_with_parent()},
                   {"vertices", coverage.vertices},
                   {"links", links}}},
                 {"short_links", shortfalls},
                 {"acm", {{"samples", acm.samples}, {"seed", acm.seed}, {"mode", acm.mode}, {"by_reason", acm_stats}}},
                 {"checked_pairs", world.checked_pairs().size()}};
  if (args.json_out) {
    write_output("", out.dump(1));
    return;
  }
  std::ostringstream os;
  char line[256];
  os << "proxy coverage of the shells (" << model.proxies << " proxies) at inflation " << options.inflation
     << " (tolerance 1e-9)\n";
  std::snprintf(line, sizeof line, "  %-18s %9s %9s %9s %7s %12s\n", "link", "vertices", "inside", "coverage", "proxies",
                "worst_out_mm");
  os << line;
  for (const LinkCoverage& c : coverage.links) {
    std::snprintf(line, sizeof line, "  %-18s %9zu %9zu %8.3f%% %7zu %12.3f\n", c.name.c_str(), c.vertices, c.inside,
                  100.0 * c.fraction, c.proxies, 1000.0 * c.worst_outside);
    os << line;
  }
  std::snprintf(line, sizeof line, "  total: %.3f%% of %zu vertices (%.3f%% inside a link's or its parent's proxies)\n",
                100.0 * coverage.fraction(), coverage.vertices, 100.0 * coverage.fraction_with_parent());
  os << line;
  if (shortfalls.empty()) {
    os << "every shell is fully inside its proxies\n";
  } else {
    os << "links short of 100%:\n";
    for (const json& s : shortfalls) os << "  " << s["link"].get<std::string>() << ": " << s["why"].get<std::string>() << "\n";
  }
  os << "\nallowed-collision matrix (" << (acm.samples ? std::to_string(acm.samples) + " samples, seed " + std::to_string(acm.seed)
                                                      : std::string("adjacent only"))
     << ")\n";
  for (const auto& [r, count] : acm.stats()) os << "  " << to_string(r) << ": " << count << " pairs\n";
  os << "checked pairs in " << to_string(options.mode) << " mode: " << world.checked_pairs().size() << "\n";
  write_output("", os.str());
}

struct AcmArgs {
  std::uint64_t samples = 20000;
  std::uint64_t seed = 1;
  std::string out;
  std::string mode = "proxy";
  double inflation = 0.05;
  double near_margin = 0.01;
};

void run_acm(const GlobalOptions& global, const AcmArgs& args) {
  const Model& model = load_selected_model(global);
  CollisionOptions options;
  options.mode = collision_mode_from_string(args.mode);
  options.inflation = args.inflation;
  const AllowedCollisionMatrix acm =
      sample_acm(model, options, args.samples, args.seed, global.threads, args.near_margin);
  write_output(args.out, acm_to_json(acm, model));
  std::cerr << "throwmap: acm from " << args.samples << " samples (seed " << args.seed << ", near margin "
            << args.near_margin << " m):";
  for (const auto& [r, count] : acm.stats()) std::cerr << " " << to_string(r) << "=" << count;
  std::cerr << "\n";
}

// The profile in use (read with --robot, or derived), every field written out to edit.
void run_profile(const GlobalOptions& global, const std::string& out) {
  const SelectedRobot& robot = load_selected_robot(global);
  write_output(out, robot_profile_json(robot.profile, robot.model));
  std::cerr << "throwmap: profile of " << robot.model.name << ": " << robot.profile.chains.size() << " arm chain(s)";
  for (const ArmChain& c : robot.profile.chains) std::cerr << " " << c.name << "=" << c.base << "->" << c.tip;
  std::cerr << ", rest pose (" << robot.profile.rest_source << "), floor z = " << robot.profile.floor_z << " m ("
            << robot.profile.floor_source << "), actuators from " << robot.profile.actuators_source << "\n";
}

}  // namespace

void register_model_commands(CLI::App& app, GlobalOptions& global) {
  CLI::App* model = app.add_subcommand("model", "Inspect the robot model");
  model->require_subcommand(1);

  auto info_json = std::make_shared<bool>(false);
  CLI::App* info = model->add_subcommand("info", "Joints, links, masses, triangle counts, model hash");
  info->add_flag("--json", *info_json, "Print JSON");
  info->callback([&global, info_json] { run_info(global, *info_json); });

  auto check = std::make_shared<CheckArgs>();
  CLI::App* chk = model->add_subcommand("check", "Proxy coverage of the shells and ACM statistics");
  chk->add_option("--mode", check->mode, "Collision mode for the pair count: proxy | mesh");
  chk->add_option("--inflation", check->inflation, "Proxy volume inflation (0.05 = 5%)");
  chk->add_option("--fit", check->fit, "Collision meshes become: hull | primitive");
  chk->add_option("--acm", check->acm, "ACM file (default: acm.json next to the URDF)");
  chk->add_option("--proxies-out", check->proxies_out, "Write the fitted, inflated proxies as JSON");
  chk->add_flag("--json", check->json_out, "Print JSON");
  chk->callback([&global, check] { run_check(global, *check); });

  auto acm = std::make_shared<AcmArgs>();
  CLI::App* a = model->add_subcommand("acm", "Sample the allowed-collision matrix and save it");
  a->add_option("--samples", acm->samples, "Uniform random configurations")->check(CLI::PositiveNumber);
  a->add_option("--seed", acm->seed, "Random seed");
  a->add_option("--out", acm->out, "Output file (default stdout)");
  a->add_option("--mode", acm->mode, "Collision mode: proxy | mesh");
  a->add_option("--inflation", acm->inflation, "Proxy volume inflation");
  a->add_option("--near-margin", acm->near_margin, "Pairs ever closer than this [m] stay checked");
  a->callback([&global, acm] { run_acm(global, *acm); });

  auto profile_out = std::make_shared<std::string>();
  CLI::App* prof = model->add_subcommand(
      "profile", "Write the robot profile (chains, rest pose, floor, support polygon, actuators) for --robot");
  prof->add_option("--out", *profile_out, "Output file (default stdout)");
  prof->callback([&global, profile_out] { run_profile(global, *profile_out); });
}

}  // namespace throwmap::cli
