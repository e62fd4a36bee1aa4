// Re-rooting a model's tree at another link. A URDF is rooted where its author started
// (the Hubo's at the torso); a robot standing on its feet is held at the hip. With the
// torso as the fixed base, the torso yaw turns the legs, not the upper body; held at the
// hip, the same joint turns the torso and both arms, as on the robot.
#pragma once

#include <string>

#include "throwmap/model.hpp"

namespace throwmap {

// The same robot held at `link`: the joints between it and the old root are reversed
// (parent and child swapped, axis negated, the same q), and a new fixed root link
// `anchor_link_name(link)` holds `link` where it stands, in the old root's frame, at
// configuration q_place (size model.nq(); the home pose by default). So the world frame
// stays the old root's frame at q_place, q vectors keep their order and meaning, and at
// every q the links keep their poses relative to one another: self-collision verdicts are
// unchanged. What moves with respect to the world is what the held link no longer holds.
//
// A link on the reversed path gets a new frame: its old frame times X_PJ of the joint to
// its old child on the path (that joint's frame at q = 0); its geometry, inertia and
// other child joints are re-expressed in it. Model::reroot_link names `link`.
// InputError: unknown link, a q_place of the wrong size. `link` already the root: the
// model is returned as it is.
Model reroot(const Model& model, const std::string& link, const VecX& q_place);
Model reroot(const Model& model, const std::string& link);

std::string anchor_link_name(const std::string& link);

}  // namespace throwmap
