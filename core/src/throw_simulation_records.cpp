// Whole-body mechanics, limit events and the support rectangle (see throw_simulation_records.hpp).
#include "throw_simulation_records.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace throwmap::sim {

namespace {
std::size_t uz(int i) { return static_cast<std::size_t>(i); }
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

Mechanics::Mechanics(const Model& m, int grasp_link, const SimulationOptions& o, const VecX& armature_)
    : model(m), grasp(grasp_link), m_ball(o.ball_mass),
      I_ball(2.0 / 3.0 * o.ball_mass * o.ball_radius * o.ball_radius), g_W(0, 0, -o.gravity),
      armature(armature_.size() == m.nq() ? armature_ : VecX(VecX::Zero(m.nq()))), kin(m), w_WL(m.links.size()),
      v_WLo(m.links.size()) {}

void Mechanics::update(const VecX& q, const VecX& qd) {
  forward_kinematics(model, q, kin);
  const std::size_t n = model.links.size();
  w_WL[0].setZero();
  v_WLo[0].setZero();
  m_robot = 0.0;
  Vec3 mc = Vec3::Zero();
  P_robot.setZero();
  L_robot.setZero();
  G_robot.setZero();
  E_robot = 0.0;
  for (std::size_t l = 0; l < n; ++l) {
    const Link& link = model.links[l];
    const Iso3& X_WL = kin.X_WL[l];
    if (l > 0) {
      const Joint& J = model.joints[uz(link.parent_joint)];
      const std::size_t p = uz(J.parent_link);
      const Vec3 r = X_WL.translation() - kin.X_WL[p].translation();
      w_WL[l] = w_WL[p];
      v_WLo[l] = v_WLo[p] + w_WL[p].cross(r);
      if (J.q_index >= 0) {
        const Vec3 a_W = X_WL.linear() * J.axis.normalized();
        if (J.type == JointType::kPrismatic)
          v_WLo[l] += a_W * qd[J.q_index];
        else
          w_WL[l] += a_W * qd[J.q_index];
      }
    }
    const double m = link.inertial.mass;
    if (m <= 0.0) continue;
    const Vec3 c = X_WL * link.inertial.p_LCom;
    const Vec3 v_c = v_WLo[l] + w_WL[l].cross(c - X_WL.translation());
    const Mat3 I_W = X_WL.linear() * link.inertial.I_Com * X_WL.linear().transpose();
    m_robot += m;
    mc += m * c;
    P_robot += m * v_c;
    L_robot += m * c.cross(v_c) + I_W * w_WL[l];
    G_robot += c.cross(m * g_W);
    E_robot += 0.5 * m * v_c.squaredNorm() + 0.5 * w_WL[l].dot(I_W * w_WL[l]) - m * g_W.dot(c);
  }
  // The rotors behind the gears spin with the joints: their kinetic energy is the
  // armature's, 1/2 J_a qd^2 (their momentum is not in P, L: a reaction on the links).
  E_robot += 0.5 * qd.dot(armature.cwiseProduct(qd));
  p_WCom_robot = mc / m_robot;
  const std::size_t g = uz(grasp);
  p_WBall = kin.X_WL[g].translation();
  v_WBall = v_WLo[g];
  P_ball = m_ball * v_WBall;
  L_ball = m_ball * p_WBall.cross(v_WBall) + I_ball * w_WL[g];
  G_ball = p_WBall.cross(m_ball * g_W);
  E_ball = 0.5 * m_ball * v_WBall.squaredNorm() + 0.5 * I_ball * w_WL[g].squaredNorm() - m_ball * g_W.dot(p_WBall);
}

void EventTracker::init(const Model& model, std::vector<LimitEvent>* sink, double gap) {
  open.assign(uz(model.nq()), LimitEvent{});
  state.assign(uz(model.nq()), kIdle);
  out = sink;
  merge_gap = gap;
  for (int i = 0; i < model.nq(); ++i) {
    open[uz(i)].joint = model.q_joint(i).name;
    open[uz(i)].q_index = i;
  }
}

void EventTracker::update(int i, bool over, double t, double demand, double limit, double T_r) {
  LimitEvent& e = open[uz(i)];
  State& st = state[uz(i)];
  if (st == kPending && t - e.t_end > merge_gap + 1e-12) {
    out->push_back(e);
    st = kIdle;
  }
  if (!over) {
    if (st == kActive) st = kPending;
    return;
  }
  if (st == kIdle) {
    e.t_start = t;
    e.peak_demand = 0.0;
  }
  st = kActive;
  e.t_end = t;
  e.limit = limit;
  if (std::abs(demand) > std::abs(e.peak_demand)) {
    e.peak_demand = demand;
    e.t_peak = t;
    e.tick = static_cast<int>(std::floor(t / T_r + 1e-9));
  }
}

void EventTracker::close() {
  for (std::size_t i = 0; i < open.size(); ++i)
    if (state[i] != kIdle) {
      out->push_back(open[i]);
      state[i] = kIdle;
    }
  std::sort(out->begin(), out->end(), [](const LimitEvent& a, const LimitEvent& b) {
    return a.t_start < b.t_start || (a.t_start == b.t_start && a.q_index < b.q_index);
  });
}

bool support_box(const Model& model, const VecX& q, double floor_z, Vec3* lo, Vec3* hi) {
  KinematicsData kin(model);
  forward_kinematics(model, q.allFinite() ? q : model.zero_configuration(), kin);
  bool any = false;
  *lo = Vec3::Constant(kInf);
  *hi = Vec3::Constant(-kInf);
  auto add = [&](const Vec3& p_W) {
    if (p_W.z() > floor_z + 0.01) return;
    any = true;
    *lo = lo->cwiseMin(p_W);
    *hi = hi->cwiseMax(p_W);
  };
  for (std::size_t l = 0; l < model.links.size(); ++l)
    for (const Shape& s : model.links[l].collisions) {
      const Iso3 X_WG = kin.X_WL[l] * s.X_LG;
      switch (s.type) {
        case ShapeType::kBox:
          for (int k = 0; k < 8; ++k)
            add(X_WG * Vec3((k & 1 ? 1 : -1) * s.half_extents.x(), (k & 2 ? 1 : -1) * s.half_extents.y(),
                            (k & 4 ? 1 : -1) * s.half_extents.z()));
          break;
        case ShapeType::kCylinder:
          for (int k = 0; k < 32; ++k) {
            const double a = 2.0 * M_PI * (k % 16) / 16.0;
            add(X_WG * Vec3(s.radius * std::cos(a), s.radius * std::sin(a), (k < 16 ? -0.5 : 0.5) * s.length));
          }
          break;
        case ShapeType::kSphere:
          add(X_WG.translation() - Vec3(0, 0, s.radius));
          break;
        case ShapeType::kMesh:
          if (s.mesh)
            for (const Eigen::Vector3f& v : s.mesh->vertices) add(X_WG * v.cast<double>());
          break;
      }
    }
  lo->z() = hi->z() = floor_z;
  return any;
}

}  // namespace throwmap::sim
