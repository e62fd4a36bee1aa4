// The generated hand shell (Body_RHand.stl / Body_LHand.stl): the CAD hand is not
// available, so it is rebuilt from the published hand facts as a rounded palm block plus
// five fingers of three rounded phalanges each, then fitted exactly to the published
// whole-hand bounding box.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facts.hpp"
#include "mesh.hpp"

namespace genmodel {

struct HandDesign {
  // Cumulative curl of the three phalanges about the knuckle axis [deg]. Positive turns the
  // four fingers from their published zero-pose direction towards +x+y, where the ball
  // sits; the thumb turns the other way, towards the same ball. Chosen so the straight
  // published layout, curled, lands within 10 % of the published whole-hand box.
  static constexpr std::array<double, 3> kFingerCurlDeg{10.0, 25.0, 40.0};
  static constexpr std::array<double, 3> kThumbCurlDeg{-5.0, -15.0, -25.0};
  // Phalanx cross-section half size: facts 'phalanx_collision' boxes are (l, 0.008, 0.008).
  static constexpr double kPhalanxHalfWidth = 0.008;
  // Each phalanx reaches this far past its joints so neighbours overlap (no visible gaps).
  static constexpr double kPhalanxOverlap = 0.004;
  static constexpr int kPhalanxTriangles = 1400;
  static constexpr Superquadric kPalmShape{2, 4.0, 4.0};     // boxy-rounded block
  static constexpr Superquadric kPhalanxShape{2, 2.0, 3.0};  // round section, rounded ends
};

struct HandMeshInfo {
  int palm_triangles = 0;
  int phalanx_triangles = 0;  // each of 15
  int total_triangles = 0;
  Vec3 fit_scale;             // per-axis factor of the final bbox fit
};

// Right hand, hand frame (wrist centre, world-aligned at zero pose), metres.
inline Mesh build_right_hand(const nlohmann::json& hands, HandMeshInfo& info) {
  const auto& palm = hands.at("palm");
  const auto& fingers = hands.at("fingers");
  const auto& whole = hands.at("whole_hand_with_fingers_bbox");
  const int target = whole.at("cad_triangles").get<int>();

  const Vec3 knuckle = normalized(vec3_of(fingers.at("knuckle_axis_right_hand")));
  const auto& spacing = fingers.at("joint_spacing_along_finger_m");
  const double k12 = spacing.at("knuckle1_to_knuckle2").get<double>();
  const double k13 = spacing.at("knuckle1_to_knuckle3").get<double>();
  const double k1t = spacing.at("knuckle1_to_tip").get<double>();
  const std::array<double, 3> lengths{k12, k13 - k12, k1t - k13};

  const GridSize phalanx_grid = choose_grid(HandDesign::kPhalanxTriangles);
  Mesh phalanges;
  auto add_finger = [&](const Vec3& base, const Vec3& dir0, const std::array<double, 3>& curl_deg) {
    Vec3 joint = base;
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3 w = normalized(rotate_about(dir0, knuckle, curl_deg[i] * std::numbers::pi / 180.0));
      const Vec3 u = normalized(knuckle - dot(knuckle, w) * w);
      const Rot3 rot{u, cross(w, u), w};  // columns u, v = w x u, w: det +1
      const Vec3 centre = joint + (0.5 * lengths[i]) * w;
      const Vec3 half{HandDesign::kPhalanxHalfWidth, HandDesign::kPhalanxHalfWidth,
                      0.5 * lengths[i] + HandDesign::kPhalanxOverlap};
      append(phalanges, superquadric_posed(HandDesign::kPhalanxShape, phalanx_grid, centre, half, rot));
      joint = joint + lengths[i] * w;
    }
  };
  const Vec3 finger_dir = normalized(vec3_of(fingers.at("finger_long_axis_at_zero").at("four_fingers")));
  for (const char* name : {"index", "middle", "ring", "pinky"})
    add_finger(vec3_of(fingers.at("four_finger_base_points").at(name)), finger_dir, HandDesign::kFingerCurlDeg);
  add_finger(vec3_of(fingers.at("thumb_base_point")), normalized(vec3_of(fingers.at("finger_long_axis_at_zero").at("thumb"))),
             HandDesign::kThumbCurlDeg);

  const int phalanx_total = to_int(phalanges.triangles.size());
  const GridSize palm_grid = choose_grid(target - phalanx_total);
  const Box palm_box{vec3_of(palm.at("palm_block_bbox").at("min")), vec3_of(palm.at("palm_block_bbox").at("max"))};
  Mesh hand = superquadric_in_box(HandDesign::kPalmShape, palm_grid, palm_box);
  append(hand, phalanges);

  // Per-axis affine fit of the design box onto the published whole-hand box; the extreme
  // vertices land exactly on the published numbers.
  const Box design = bounding_box(hand);
  const Box goal{vec3_of(whole.at("min")), vec3_of(whole.at("max"))};
  for (auto& v : hand.vertices) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (v[k] == design.max[k]) {
        v[k] = goal.max[k];
      } else if (v[k] == design.min[k]) {
        v[k] = goal.min[k];
      } else {
        v[k] = goal.min[k] + (v[k] - design.min[k]) * ((goal.max[k] - goal.min[k]) / (design.max[k] - design.min[k]));
      }
    }
  }
  for (std::size_t k = 0; k < 3; ++k) info.fit_scale[k] = (goal.max[k] - goal.min[k]) / (design.max[k] - design.min[k]);
  info.palm_triangles = palm_grid.triangles();
  info.phalanx_triangles = phalanx_grid.triangles();
  info.total_triangles = to_int(hand.triangles.size());
  return hand;
}

}  // namespace genmodel
