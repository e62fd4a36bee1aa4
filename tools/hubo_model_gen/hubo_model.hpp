// The Hubo KHR-4 model as the generator derives it from the published facts: link frames,
// inertials, collision proxies, render shells, actuator limits, and every value the facts
// do not give (chosen here, with the reason, and written into README.md).
#pragma once

#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facts.hpp"
#include "format.hpp"
#include "mesh.hpp"

namespace genmodel {

using json = nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Inertial {
  double mass = 0.0;
  Vec3 com;                     // in the link frame
  std::array<double, 6> I{};    // ixx ixy ixz iyy iyz izz about the COM, link axes
  bool published_inertia = false;  // true: the six numbers are copied from the facts
  std::string source;           // "published", or how it was chosen
};

struct Visual {
  std::string file;  // relative to the URDF
  Vec3 origin;
  std::string material;
};

struct Collision {
  std::string name;
  std::string type;  // cylinder | box | mesh
  Vec3 origin;
  std::string rpy = "0 0 0";
  double radius = 0.0;
  double length = 0.0;
  Vec3 size;          // box full size
  std::string file;   // mesh
};

struct LinkOut {
  std::string name;
  Vec3 anchor;  // link frame origin in the world at the zero pose
  std::optional<Inertial> inertial;
  std::vector<Visual> visuals;
  std::vector<Collision> collisions;
};

struct JointOut {
  std::string name;
  std::string parent;
  std::string child;
  bool fixed = false;
  Vec3 origin;
  Vec3 axis;
  double lower = 0.0;
  double upper = 0.0;
};

struct Actuator {
  json reduction;  // null when not published
  json max_velocity;
  json max_acceleration;
  json max_torque;
  std::string source;
};

// A render shell or convex proxy to generate: a superquadric in its published box.
struct ShellSpec {
  std::string file;  // meshes/<file>
  Box box;           // in the mesh frame
  int target = 0;    // facts' triangle count
  Superquadric shape;
  std::string shape_reason;
  GridSize grid;
  std::vector<std::string> used_by;
};

struct HullSpec {
  std::string file;
  std::string shell_file;  // the shell it must contain
  std::string link;
  int target = 0;
  GridSize grid;
  double scale = 1.0;        // containing scale f
  int triangles = 0;         // of the hull actually written
  double convexity = 0.0;    // worst vertex-outside-face distance of the written hull [m]
  double containment = 0.0;  // worst shell-vertex-outside-face distance [m]
  Box written_box;
};

struct Model {
  std::vector<LinkOut> links;
  std::vector<JointOut> joints;
  std::map<std::string, Actuator> actuators;  // by joint name
  std::vector<std::string> movable_order;      // joints in facts order
  std::map<std::string, ShellSpec> shells;     // by file name (ordered: deterministic output)
  std::vector<HullSpec> hulls;
  nlohmann::ordered_json control;
};

// ---- the values the facts do not give (all listed in README.md) ----
struct Chosen {
  static constexpr double kHeadMass = 0.8;        // camera head: two CCD cameras, pan-tilt shell
  static constexpr double kNeckMass = 0.05;       // yaw stage bracket
  static constexpr double kNeckEdge = 0.02;       // solid cube edge for the neck inertia
  static constexpr double kNeckPRMass = 0.05;     // neck universal-joint cross
  static constexpr double kFootBaseMass = 0.05;   // sole plate
  static constexpr double kGraspDepth = 0.075;    // ball 0.06-0.09 m below the wrist centre
  static constexpr double kNeckVelocity = 3.14;   // rad/s: small neck servo, half a turn per second
  static constexpr double kNeckAcceleration = 6.0;  // rad/s^2: the arms' acc/vel ratio (about 1.9 / s)
  static constexpr double kNeckTorque = 10.0;     // N m: the head's gravity torque is about 0.8 kg 9.81 0.05 m = 0.4 N m
  // Physical actuator model (issue 12), estimates explained in README.md:
  static constexpr double kShutdownWindow = 0.02;    // s: two command periods above the threshold
  static constexpr double kContinuousFraction = 0.3; // continuous / peak torque of the motor class
  static constexpr double kShoulderRotorInertia = 3.35e-6;  // kg m^2: 60 W Maxon RE 30 class rotor (33.5 g cm^2)
  static constexpr double kWristRotorInertia = 1.08e-6;     // kg m^2: 20 W Maxon RE 25 class rotor (10.8 g cm^2)
  // rad/s: the facts' arm motor speed; their arm no-load speeds are it over the reduction.
  static constexpr double kArmMotorSpeed = 9000.0 * 2.0 * 3.14159265358979323846 / 60.0;
};

inline std::string lower_axis_name(int axis) { return axis == 0 ? "x" : (axis == 1 ? "y" : "z"); }

// Largest-volume cylinder proxy's axis, or -1 when the link has no cylinder proxy.
inline int main_cylinder_axis(const json& link) {
  int axis = -1;
  double best = 0.0;
  if (!link.contains("collision_primitives")) return -1;
  for (const auto& p : link["collision_primitives"]) {
    if (p["type"] != "cylinder") continue;
    const double r = p["radius"].get<double>();
    const double v = std::numbers::pi * r * r * p["length"].get<double>();
    if (v > best) {
      best = v;
      const Vec3 a = vec3_of(p["axis_world"]);
      axis = std::abs(a.x) > 0.5 ? 0 : (std::abs(a.y) > 0.5 ? 1 : 2);
    }
  }
  return axis;
}

inline Superquadric shell_shape(const std::string& link, const json& link_facts, const std::string& mesh, std::string& why) {
  if (mesh == "Body_Torso" || mesh == "Body_Hip") {
    why = "trunk: boxy-rounded, all exponents 4";
    return {2, 4.0, 4.0};
  }
  const int axis = main_cylinder_axis(link_facts);
  if (axis >= 0) {
    why = "round section about " + lower_axis_name(axis) + " (axis of the largest proxy cylinder), exponent 4 along it";
    return {axis, 2.0, 4.0};
  }
  if (link == "Head") {
    why = "camera head: rounded, all exponents 3";
    return {2, 3.0, 3.0};
  }
  why = "box-like proxy: boxy-rounded, all exponents 4";
  return {2, 4.0, 4.0};
}

inline std::string stem(const std::string& cad_file) {
  const auto dot = cad_file.rfind('.');
  return dot == std::string::npos ? cad_file : cad_file.substr(0, dot);
}

inline std::array<double, 6> solid_box_inertia(double m, const Vec3& size) {
  const double a2 = size.x * size.x;
  const double b2 = size.y * size.y;
  const double c2 = size.z * size.z;
  return {m / 12.0 * (b2 + c2), 0.0, 0.0, m / 12.0 * (a2 + c2), 0.0, m / 12.0 * (a2 + b2)};
}

inline std::array<double, 6> solid_sphere_inertia(double m, double r) {
  const double i = 0.4 * m * r * r;
  return {i, 0.0, 0.0, i, 0.0, i};
}

// Number after `key` in a facts note, e.g. "... sphere of radius 0.045 m ...".
inline std::vector<double> numbers_after(const std::string& note, const std::string& key) {
  const auto pos = note.find(key);
  if (pos == std::string::npos) return {};
  std::vector<double> out;
  std::size_t i = pos + key.size();
  while (i < note.size()) {
    while (i < note.size() && (note[i] == ' ' || note[i] == '[' || note[i] == ',')) ++i;
    if (i >= note.size() || !(std::isdigit(static_cast<unsigned char>(note[i])) || note[i] == '-' || note[i] == '.')) break;
    std::size_t used = 0;
    out.push_back(std::stod(note.substr(i), &used));
    i += used;
  }
  return out;
}

inline Inertial published_inertial(const json& l, const Vec3& anchor) {
  Inertial in;
  in.mass = l["mass_kg"].get<double>();
  in.com = vec3_of(l["com_world"]) - anchor;
  in.source = "published";
  if (l.contains("inertia_about_com")) {
    const auto& I = l["inertia_about_com"];
    in.I = {I[0].get<double>(), I[1].get<double>(), I[2].get<double>(),
            I[4].get<double>(), I[5].get<double>(), I[8].get<double>()};
    in.published_inertia = true;
    return in;
  }
  const std::string note = l.value("inertia_note", "");
  if (const auto r = numbers_after(note, "sphere of radius "); r.size() == 1) {
    in.I = solid_sphere_inertia(in.mass, r[0]);
    in.source = "published mass and COM; inertia of a solid sphere r = " + exact(r[0]) + " m (facts: '" + note + "'): I = 2/5 m r^2";
    return in;
  }
  if (const auto h = numbers_after(note, "box of half extents "); h.size() == 3) {
    in.I = solid_box_inertia(in.mass, {2.0 * h[0], 2.0 * h[1], 2.0 * h[2]});
    in.source = "published mass and COM; inertia of a solid box (facts: '" + note + "'): Ixx = m (b^2 + c^2) / 12";
    return in;
  }
  throw std::runtime_error("link " + l["name"].get<std::string>() + ": no inertia and no usable inertia_note");
}

inline Vec3 mirror_y(const Vec3& v) { return {v.x, -v.y, v.z}; }
inline Box mirror_y(const Box& b) { return {{b.min.x, -b.max.y, b.min.z}, {b.max.x, -b.min.y, b.max.z}}; }

// Adds the finger phalanges (right-hand numbers) to the palm inertial as point masses:
// m = m_palm + sum m_i, c = (m_palm c_palm + sum m_i p_i) / m, and about c
// I = I_palm + m_palm S(c_palm - c) + sum m_i S(p_i - c), S(d) = |d|^2 E - d d^T.
inline void add_finger_masses(const json& fingers, Inertial& in) {
  std::vector<std::pair<double, Vec3>> points;
  const auto& spacing = fingers["joint_spacing_along_finger_m"];
  const double k2 = spacing["knuckle1_to_knuckle2"].get<double>();
  const double k3 = spacing["knuckle1_to_knuckle3"].get<double>();
  const double tip = spacing["knuckle1_to_tip"].get<double>();
  const double mids[3] = {0.5 * k2, 0.5 * (k2 + k3), 0.5 * (k3 + tip)};
  auto add_finger = [&](const Vec3& base, Vec3 axis) {
    axis = (1.0 / std::sqrt(dot(axis, axis))) * axis;
    for (std::size_t k = 0; k < 3; ++k)
      points.emplace_back(fingers["phalanx_masses_kg"][k].get<double>(), base + mids[k] * axis);
  };
  for (const char* f : {"index", "middle", "ring", "pinky"})
    add_finger(vec3_of(fingers["four_finger_base_points"][f]), vec3_of(fingers["finger_long_axis_at_zero"]["four_fingers"]));
  add_finger(vec3_of(fingers["thumb_base_point"]), vec3_of(fingers["finger_long_axis_at_zero"]["thumb"]));

  double m = in.mass;
  Vec3 mc = in.mass * in.com;
  for (const auto& [mi, p] : points) {
    m += mi;
    mc = mc + mi * p;
  }
  const Vec3 c = (1.0 / m) * mc;
  auto add_point = [&](double mi, const Vec3& d) {
    in.I[0] += mi * (d.y * d.y + d.z * d.z);
    in.I[1] -= mi * d.x * d.y;
    in.I[2] -= mi * d.x * d.z;
    in.I[3] += mi * (d.x * d.x + d.z * d.z);
    in.I[4] -= mi * d.y * d.z;
    in.I[5] += mi * (d.x * d.x + d.y * d.y);
  };
  add_point(in.mass, in.com - c);
  for (const auto& [mi, p] : points) add_point(mi, p - c);
  in.mass = m;
  in.com = c;
  in.published_inertia = false;
}

// Builds everything but the meshes themselves.
inline Model build_model(const json& facts) {
  Model model;
  std::map<std::string, Vec3> anchor;  // link -> frame origin (world, zero pose)
  std::map<std::string, std::string> parent_link;
  for (const auto& j : facts.at("joints")) {
    anchor[j["child"].get<std::string>()] = vec3_of(j["anchor_world"]);
    parent_link[j["child"].get<std::string>()] = j["parent"].get<std::string>();
  }
  const auto& hands = facts.at("hands");
  const Box palm_block{vec3_of(hands["palm"]["palm_block_bbox"]["min"]), vec3_of(hands["palm"]["palm_block_bbox"]["max"])};
  const Box whole_hand{vec3_of(hands["whole_hand_with_fingers_bbox"]["min"]), vec3_of(hands["whole_hand_with_fingers_bbox"]["max"])};
  const Vec3 thumb_base = vec3_of(hands["fingers"]["thumb_base_point"]);

  for (const auto& l : facts.at("links")) {
    LinkOut link;
    link.name = l["name"].get<std::string>();
    if (l["parent_joint"].is_null()) {
      link.anchor = {};
    } else {
      if (!anchor.count(link.name)) throw std::runtime_error("link " + link.name + " is no joint's child");
      link.anchor = anchor.at(link.name);
    }
    const bool left = link.name.rfind("left", 0) == 0;
    const bool dark_shell = link.name == "NeckPR" || link.name.find("UJoint") != std::string::npos;

    if (l.contains("mass_kg")) {
      link.inertial = published_inertial(l, link.anchor);
    } else if (link.name.find("PalmDummy") != std::string::npos) {
      // Hand link: the published palm inertial (right hand numbers; mirror y for the left:
      // y -> -y flips the sign of y in the COM and of the xy and yz products).
      const auto& p = hands["palm"];
      Inertial in;
      in.mass = p["mass_kg"].get<double>();
      in.com = vec3_of(p["com"]);
      const auto& I = p["inertia_about_com"];
      in.I = {I[0].get<double>(), I[1].get<double>(), I[2].get<double>(),
              I[4].get<double>(), I[5].get<double>(), I[8].get<double>()};
      add_finger_masses(hands["fingers"], in);
      if (left) {
        in.com = mirror_y(in.com);
        in.I[1] = -in.I[1];
        in.I[4] = -in.I[4];
      }
      in.source = std::string("published palm (hands.palm") + (left ? ", mirrored y" : "") +
                  ") plus the 15 published phalanx masses as point masses along each finger's long axis "
                  "(segment midpoints of hands.fingers.joint_spacing_along_finger_m), combined by the parallel-axis theorem";
      link.inertial = in;
    }

    if (l.contains("shell")) {
      for (const auto& s : l["shell"]) {
        const std::string mesh = stem(s["cad_mesh"].get<std::string>());
        const std::string file = mesh + ".stl";
        const Box box{vec3_of(s["bbox_min_local"]), vec3_of(s["bbox_max_local"])};
        auto it = model.shells.find(file);
        if (it == model.shells.end()) {
          ShellSpec spec;
          spec.file = file;
          spec.box = box;
          spec.target = s["triangles"].get<int>();
          spec.shape = shell_shape(link.name, l, mesh, spec.shape_reason);
          spec.grid = choose_grid(spec.target);
          it = model.shells.emplace(file, spec).first;
        } else if (it->second.box.min.x != box.min.x || it->second.box.max.z != box.max.z ||
                   it->second.target != s["triangles"].get<int>()) {
          throw std::runtime_error("shell " + mesh + " is used with different boxes");
        }
        it->second.used_by.push_back(link.name);
        link.visuals.push_back({"meshes/" + file, vec3_of(s["mesh_origin_world"]) - link.anchor,
                                dark_shell ? "hubo_dark" : "hubo_grey"});
      }
    }

    if (l.contains("collision_primitives")) {
      int k = 0;
      for (const auto& p : l["collision_primitives"]) {
        Collision c;
        c.name = link.name + "_" + std::to_string(k++);
        const std::string type = p["type"].get<std::string>();
        if (type == "cylinder") {
          c.type = "cylinder";
          c.origin = vec3_of(p["center_world"]) - link.anchor;
          const Vec3 a = vec3_of(p["axis_world"]);
          // URDF cylinders lie along their z axis; the rotation takes z onto the published
          // axis (a cylinder is symmetric, so -x, -y, -z use the same rotation as +x, +y, +z).
          if (std::abs(a.x) == 1.0 && a.y == 0.0 && a.z == 0.0) {
            c.rpy = "0 " + exact(std::numbers::pi / 2.0) + " 0";  // Ry(pi/2) z = x
          } else if (a.x == 0.0 && std::abs(a.y) == 1.0 && a.z == 0.0) {
            c.rpy = exact(-std::numbers::pi / 2.0) + " 0 0";  // Rx(-pi/2) z = y
          } else if (a.x == 0.0 && a.y == 0.0 && std::abs(a.z) == 1.0) {
            c.rpy = "0 0 0";
          } else {
            throw std::runtime_error("link " + link.name + ": cylinder axis is not a coordinate axis");
          }
          c.radius = p["radius"].get<double>();
          c.length = p["length"].get<double>();
        } else if (type == "box") {
          c.type = "box";
          c.origin = vec3_of(p["center_world"]) - link.anchor;
          c.size = 2.0 * vec3_of(p["half_extents"]);
        } else if (type == "convex_hull_of_cad_mesh") {
          c.type = "mesh";
          const std::string file = stem(p["file"].get<std::string>()) + ".stl";
          c.file = "meshes/" + file;
          c.origin = vec3_of(p["mesh_origin_world"]) - link.anchor;
          HullSpec h;
          h.file = file;
          h.link = link.name;
          h.target = p["triangles"].get<int>();
          if (!l.contains("shell") || l["shell"].size() != 1) throw std::runtime_error(link.name + ": hull without one shell");
          h.shell_file = stem(l["shell"][0]["cad_mesh"].get<std::string>()) + ".stl";
          model.hulls.push_back(h);
        } else {
          throw std::runtime_error("link " + link.name + ": unknown primitive " + type);
        }
        link.collisions.push_back(c);
      }
    }

    if (link.name == "Head" && !link.inertial) {
      // Chosen: the camera head as a solid box of its shell's bounding box.
      const auto& s = l["shell"][0];
      const Box box{vec3_of(s["bbox_min_local"]), vec3_of(s["bbox_max_local"])};
      Inertial in;
      in.mass = Chosen::kHeadMass;
      in.com = vec3_of(s["mesh_origin_world"]) + box.centre() - link.anchor;
      in.I = solid_box_inertia(in.mass, box.max - box.min);
      in.source = "chosen: 0.8 kg camera head, solid box of the Body_Head shell bbox, COM at its centre";
      link.inertial = in;
    } else if (link.name == "Neck" && !link.inertial) {
      Inertial in;
      in.mass = Chosen::kNeckMass;
      in.com = anchor.at("NeckPR") - link.anchor;  // the yaw stage carries the roll joint (HR anchor)
      in.I = solid_box_inertia(in.mass, {Chosen::kNeckEdge, Chosen::kNeckEdge, Chosen::kNeckEdge});
      in.source = "chosen: 0.05 kg yaw-stage bracket, solid 0.02 m cube at the HR anchor";
      link.inertial = in;
    } else if (link.name == "NeckPR" && !link.inertial) {
      const auto& s = l["shell"][0];
      const Box box{vec3_of(s["bbox_min_local"]), vec3_of(s["bbox_max_local"])};
      Inertial in;
      in.mass = Chosen::kNeckPRMass;
      in.com = vec3_of(s["mesh_origin_world"]) + box.centre() - link.anchor;
      in.I = solid_box_inertia(in.mass, box.max - box.min);
      in.source = "chosen: 0.05 kg universal-joint cross, solid box of the Body_UJoint shell bbox";
      link.inertial = in;
    } else if (link.name.find("FootBase") != std::string::npos && !link.inertial) {
      const auto& p = l["collision_primitives"][0];
      Inertial in;
      in.mass = Chosen::kFootBaseMass;
      in.com = vec3_of(p["center_world"]) - link.anchor;
      in.I = solid_box_inertia(in.mass, 2.0 * vec3_of(p["half_extents"]));
      in.source = "chosen: 0.05 kg sole plate, solid box of the published sole box";
      link.inertial = in;
    }

    const bool hand = link.name.find("PalmDummy") != std::string::npos;
    if (hand) {
      // The hand: generated shell, published palm block box, plus closed-finger and thumb
      // boxes so the whole published hand box is covered (right-hand numbers, mirror y left).
      auto mir = [left](const Box& b) { return left ? mirror_y(b) : b; };
      link.visuals.push_back({left ? "meshes/Body_LHand.stl" : "meshes/Body_RHand.stl", {}, "hubo_dark"});
      const Box fingers{whole_hand.min, {whole_hand.max.x, whole_hand.max.y, palm_block.min.z}};
      const Box thumb{{palm_block.max.x, thumb_base.y - 0.008, thumb_base.z - 0.008}, whole_hand.max};
      const std::array<std::pair<const char*, Box>, 3> boxes{{{"palm", palm_block}, {"fingers", fingers}, {"thumb", thumb}}};
      for (const auto& [nm, b] : boxes) {
        const Box mb = mir(b);
        Collision c;
        c.name = link.name + "_" + nm;
        c.type = "box";
        c.origin = mb.centre();
        c.size = mb.max - mb.min;
        link.collisions.push_back(c);
      }
    }
    model.links.push_back(link);

    if (hand) {
      LinkOut grasp;
      grasp.name = left ? "leftHandGrasp" : "rightHandGrasp";
      grasp.anchor = link.anchor + Vec3{0.0, 0.0, -Chosen::kGraspDepth};
      model.links.push_back(grasp);
    }
  }

  std::map<std::string, Vec3> link_anchor;
  for (const auto& l : model.links) link_anchor[l.name] = l.anchor;
  for (const auto& j : facts.at("joints")) {
    JointOut jo;
    jo.name = j["name"].get<std::string>();
    jo.parent = j["parent"].get<std::string>();
    jo.child = j["child"].get<std::string>();
    jo.fixed = j.value("fixed", false);
    jo.origin = vec3_of(j["anchor_world"]) - link_anchor.at(jo.parent);
    jo.axis = vec3_of(j["axis_world"]);
    jo.lower = j["limits_deg"][0].get<double>() * kDeg;
    jo.upper = j["limits_deg"][1].get<double>() * kDeg;
    model.joints.push_back(jo);
    if (!jo.fixed) model.movable_order.push_back(jo.name);
    if (jo.child.find("PalmDummy") != std::string::npos) {
      const bool left = jo.child.rfind("left", 0) == 0;
      JointOut g;
      g.name = left ? "leftHandGraspJoint" : "rightHandGraspJoint";
      g.parent = jo.child;
      g.child = left ? "leftHandGrasp" : "rightHandGrasp";
      g.fixed = true;
      g.origin = {0.0, 0.0, -Chosen::kGraspDepth};
      model.joints.push_back(g);
    }
  }

  // Actuators: right arm by name, left arm mirrored, legs by type, TY and neck chosen.
  const auto& act = facts.at("actuators").at("joints");
  const std::map<std::string, std::string> leg_type{{"HY", "hip_yaw"},   {"HR", "hip_roll"},      {"HP", "hip_pitch"},
                                                    {"KP", "knee"},      {"AP", "ankle_pitch"},   {"AR", "ankle_roll"}};
  auto from = [](const json& e, const std::string& source) {
    Actuator a;
    a.reduction = e.contains("reduction") ? e["reduction"] : json();
    a.max_velocity = e.at("max_velocity_rad_s");
    a.max_acceleration = e.at("max_acceleration_rad_s2");
    a.max_torque = e.at("max_torque_Nm");
    a.source = source;
    return a;
  };
  for (const auto& name : model.movable_order) {
    Actuator a;
    if (name[0] == 'R' && act.contains(name)) {
      a = from(act[name], "published");
    } else if (name[0] == 'L' && act.contains("R" + name.substr(1))) {
      a = from(act["R" + name.substr(1)], "mirror of R" + name.substr(1));
    } else if (name.size() == 3 && (name[0] == 'L' || name[0] == 'R') && leg_type.count(name.substr(1))) {
      const std::string type = leg_type.at(name.substr(1));
      a = from(act.at(type), "leg type " + type);
    } else if (name == "TY") {
      a = from(act.at("hip_yaw"), "chosen: only the 250:1 reduction is published; speed, acceleration and torque "
                                  "are the leg hip_yaw values (the other yaw drive carrying the body's weight)");
      a.reduction = act.at("TY").at("reduction");
    } else if (name == "HY" || name == "HR" || name == "HP") {
      a.reduction = json();
      a.max_velocity = Chosen::kNeckVelocity;
      a.max_acceleration = Chosen::kNeckAcceleration;
      a.max_torque = Chosen::kNeckTorque;
      a.source = "chosen: nothing published for the neck; 3.14 rad/s, 6 rad/s^2 (the arms' acceleration/velocity "
                 "ratio), 10 N m (25x the head's gravity torque of about 0.4 N m)";
    } else {
      throw std::runtime_error("no actuator rule for joint " + name);
    }
    // An arm joint without a published reduction (the wrist roll and pitch): the facts'
    // own rule, no-load speed = 9000 rpm / reduction, rounded to a whole ratio.
    const bool arm = name.size() == 3 && (name[0] == 'R' || name[0] == 'L') &&
                     std::string("SP SR SY EP WY WR WP").find(name.substr(1)) != std::string::npos;
    if (arm && a.reduction.is_null()) {
      a.reduction = std::round(Chosen::kArmMotorSpeed / a.max_velocity.get<double>());
      a.source += "; reduction inferred by the facts' rule (9000 rpm / " + a.max_velocity.dump() + " rad/s)";
    }
    model.actuators[name] = a;
  }

  const std::string control = facts.at("actuators").at("control").get<std::string>();
  const auto& exp = facts.at("throwing_experiment_in_the_paper");
  model.control = nlohmann::ordered_json::object();
  model.control["command_period_s"] = exp.at("command_period_s");
  model.control["reference_rate_hz"] = 100;
  model.control["mode"] = "high-gain PID position control";
  model.control["bus"] = "CAN";
  model.control["source"] = "facts actuators.control: '" + control + "'";
  return model;
}

}  // namespace genmodel
