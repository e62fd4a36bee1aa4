// `throwmap collide`: is one pose free of self-collision, and which link pairs touch.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "collision_cli.hpp"
#include "commands.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/error.hpp"

namespace throwmap::cli {

namespace {

using nlohmann::json;

struct CollideArgs {
  std::string q;
  std::string q_file;
  std::string mode = "proxy";
  double inflation = 0.05;
  std::string acm;
};

// {"RSP": -0.5, ...}: named joints, the others at zero.
VecX pose_from_json(const Model& model, const std::string& text, const std::string& field) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(field, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(field, "expected an object {\"JOINT\": value, ...}");
  VecX q = model.home_configuration();
  for (const auto& [name, value] : j.items()) {
    const auto qi = model.find_q(name);
    if (!qi) throw InputError(field, "unknown or fixed joint '" + name + "'");
    if (!value.is_number()) throw InputError(field + " '" + name + "'", "expected a number");
    q[*qi] = value.get<double>();
    const Joint& joint = model.q_joint(*qi);
    if (!std::isfinite(q[*qi]) || q[*qi] < joint.lower || q[*qi] > joint.upper)
      throw InputError(field + " '" + name + "'", "must lie within the joint limits [" + std::to_string(joint.lower) +
                                                      ", " + std::to_string(joint.upper) + "]");
  }
  return q;
}

void run_collide(const GlobalOptions& global, const CollideArgs& args) {
  const Model& model = load_selected_model(global);
  std::string text = args.q, field = "--q";
  if (!args.q_file.empty()) {
    std::ifstream in(args.q_file, std::ios::binary);
    if (!in) throw InputError("--q-file", "cannot open '" + args.q_file + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    field = "--q-file";
  }
  const VecX q = pose_from_json(model, text, field);
  CollisionOptions options;
  options.mode = collision_mode_from_string(args.mode);
  options.inflation = args.inflation;
  const CollisionWorld world(model, options, select_acm(model, args.acm, options.mode));
  CollisionScratch scratch(world);
  const CollisionResult result = world.check(q, scratch);
  json contacts = json::array();
  for (const LinkPairContact& c : result.contacts)
    contacts.push_back({{"a", model.links[static_cast<std::size_t>(c.link_a)].name},
                        {"b", model.links[static_cast<std::size_t>(c.link_b)].name},
                        {"depth", c.depth}});
  const json out{{"free", result.free},
                 {"mode", to_string(options.mode)},
                 {"inflation", options.inflation},
                 {"margin", options.margin},
                 {"contacts", contacts},
                 {"checked_pairs", world.checked_pairs().size()},
                 {"model_hash", hash_to_hex(model.hash())}};
  write_output("", out.dump(1));
}

}  // namespace

void register_collide_command(CLI::App& app, GlobalOptions& global) {
  auto args = std::make_shared<CollideArgs>();
  CLI::App* cmd = app.add_subcommand("collide", "Self-collision check of one pose (JSON out)");
  auto* q = cmd->add_option("--q", args->q, "Pose as JSON {\"RSP\": -0.5, ...}; unnamed joints hold the home pose");
  auto* qf = cmd->add_option("--q-file", args->q_file, "File holding that JSON");
  q->excludes(qf);
  qf->excludes(q);
  cmd->add_option("--mode", args->mode, "proxy | mesh");
  cmd->add_option("--inflation", args->inflation, "Proxy volume inflation (0.05 = 5%)");
  cmd->add_option("--acm", args->acm, "ACM file (default: acm.json next to the URDF)");
  cmd->callback([&global, args] {
    if (args->q.empty() && args->q_file.empty()) throw InputError("--q", "give --q or --q-file");
    run_collide(global, *args);
  });
}

}  // namespace throwmap::cli
