// reroot(): reverse the joints between the new root and the old one, re-express the path
// links in new frames, hang the tree from a fixed anchor, and re-order the links.
//
// Path links L_0 = new root, L_1 = its parent, ..., L_m = old root; joint j_i joins parent
// L_i to child L_{i-1}: X_{L_i L_{i-1}}(q) = X_PJ_i Rot(a_i, q). With new frames
// L_i' = L_i T_i, T_0 = I and T_i = X_PJ_i (i >= 1), the reversed joint is
//   X_{L_{i-1}' L_i'}(q) = T_{i-1}^-1 X_PJ_i^-1 ... = T_{i-1}^-1 Rot(-a_i, q)
// (since L_i' = L_{i-1} Rot(a_i, q)^-1): origin T_{i-1}^-1, axis -a_i, the same q
// (prismatic: Trans(-a_i q), the same form).
#include "throwmap/model_reroot.hpp"

#include <algorithm>

#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"

namespace throwmap {

namespace {

std::size_t uz(int i) { return static_cast<std::size_t>(i); }

// Geometry, inertia and the other child joints of a link re-expressed in its new frame
// L' = L T.
void reframe_link(Model& m, int l, const Iso3& T, const std::vector<int>& path_joints) {
  const Iso3 T_inv = T.inverse();
  Link& link = m.links[uz(l)];
  for (Shape& s : link.visuals) s.X_LG = T_inv * s.X_LG;
  for (Shape& s : link.collisions) s.X_LG = T_inv * s.X_LG;
  link.inertial.p_LCom = T_inv * link.inertial.p_LCom;
  const Mat3 R = T.linear();
  link.inertial.I_Com = R.transpose() * link.inertial.I_Com * R;
  for (int j : link.child_joints)
    if (std::find(path_joints.begin(), path_joints.end(), j) == path_joints.end()) m.joints[uz(j)].X_PJ = T_inv * m.joints[uz(j)].X_PJ;
}

// Links in depth-first order from links[root] (children in their joints' order), every
// index in joints and links rewritten.
void reorder_links(Model& m, int root) {
  std::vector<int> order;
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    order.push_back(l);
    const auto& cj = m.links[uz(l)].child_joints;
    for (auto it = cj.rbegin(); it != cj.rend(); ++it) stack.push_back(m.joints[uz(*it)].child_link);
  }
  TM_ASSERT(order.size() == m.links.size());
  std::vector<int> new_index(m.links.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_index[uz(order[k])] = static_cast<int>(k);
  std::vector<Link> links;
  links.reserve(order.size());
  for (int l : order) links.push_back(std::move(m.links[uz(l)]));
  m.links = std::move(links);
  for (Joint& j : m.joints) {
    j.parent_link = new_index[uz(j.parent_link)];
    j.child_link = new_index[uz(j.child_link)];
  }
  for (Link& l : m.links) l.parent_link = l.parent_joint < 0 ? -1 : m.joints[uz(l.parent_joint)].parent_link;
}

}  // namespace

std::string anchor_link_name(const std::string& link) { return link + "_anchor"; }

Model reroot(const Model& model, const std::string& link) { return reroot(model, link, model.home_configuration()); }

Model reroot(const Model& model, const std::string& link, const VecX& q_place) {
  const auto r = model.find_link(link);
  if (!r) throw InputError("root link", "'" + link + "' is not a link of the model");
  if (q_place.size() != model.nq())
    throw InputError("root link", "the placing configuration needs " + std::to_string(model.nq()) + " entries");
  if (*r == 0) return model;
  const std::string anchor = anchor_link_name(link);
  if (model.find_link(anchor)) throw InputError("root link", "the model already has a link named '" + anchor + "'");

  KinematicsData kin(model);
  forward_kinematics(model, q_place, kin);
  const Iso3 X_WR = kin.X_WL[uz(*r)];

  Model m = model;
  // The path and its joints: path[i] = L_i, path_joints[i - 1] = j_i (parent L_i, child L_{i-1}).
  std::vector<int> path{*r}, path_joints;
  while (m.links[uz(path.back())].parent_joint >= 0) {
    path_joints.push_back(m.links[uz(path.back())].parent_joint);
    path.push_back(m.links[uz(path.back())].parent_link);
  }
  std::vector<Iso3> T(path.size(), Iso3::Identity());
  for (std::size_t i = 1; i < path.size(); ++i) T[i] = m.joints[uz(path_joints[i - 1])].X_PJ;
  for (std::size_t i = 1; i < path.size(); ++i) reframe_link(m, path[i], T[i], path_joints);
  // Reverse each path joint: L_{i-1} becomes the parent of L_i.
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int ji = path_joints[i - 1];
    Joint& j = m.joints[uz(ji)];
    j.parent_link = path[i - 1];
    j.child_link = path[i];
    j.X_PJ = T[i - 1].inverse();
    j.axis = -j.axis;
    Link& old_parent = m.links[uz(path[i])];
    old_parent.child_joints.erase(std::find(old_parent.child_joints.begin(), old_parent.child_joints.end(), ji));
    old_parent.parent_joint = ji;
    m.links[uz(path[i - 1])].child_joints.push_back(ji);
  }
  // The anchor: a massless root holding L_0 where it stood at q_place.
  Link a;
  a.name = anchor;
  Joint fix;
  fix.name = anchor + "_joint";
  fix.type = JointType::kFixed;
  fix.parent_link = static_cast<int>(m.links.size());
  fix.child_link = *r;
  fix.X_PJ = X_WR;
  m.joints.push_back(fix);
  a.child_joints.push_back(static_cast<int>(m.joints.size()) - 1);
  m.links[uz(*r)].parent_joint = static_cast<int>(m.joints.size()) - 1;
  m.links.push_back(std::move(a));
  reorder_links(m, static_cast<int>(m.links.size()) - 1);
  m.reroot_link = link;
  m.loaded_hash = model.collision_hash();
  return m;
}

}  // namespace throwmap
