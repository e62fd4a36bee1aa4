#include "throwmap/inverse_dynamics.hpp"

#include <cmath>
#include <vector>

#include "throwmap/error.hpp"

namespace throwmap {

namespace {

void check(const Model& model, const VecX& v, const char* name) {
  if (v.size() != model.nq() || !v.allFinite()) throw InputError(name, "must be finite with one value per movable joint");
}

void check_options(const Model& model, const DynamicsOptions& o) {
  if (!std::isfinite(o.gravity)) throw InputError("gravity", "must be finite");
  const PointMass& p = o.payload;
  if (p.link < -1 || p.link >= static_cast<int>(model.links.size())) throw InputError("payload.link", "no such link");
  if (!(std::isfinite(p.mass) && p.mass >= 0)) throw InputError("payload.mass", "must be finite and >= 0");
  if (!p.p_L.allFinite()) throw InputError("payload.point", "must be finite");
}

// World-frame velocities of every link origin: angular w, linear v (and, with
// accelerations, dw and a), propagated root to leaves.
struct LinkMotion {
  Vec3 w = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec3 dw = Vec3::Zero();
  Vec3 a = Vec3::Zero();
};

void forward_pass(const Model& model, const VecX& q, const VecX& qd, const VecX* qdd, double gravity,
                  KinematicsData& data, std::vector<LinkMotion>& m) {
  forward_kinematics(model, q, data);
  m.assign(model.links.size(), LinkMotion{});
  // Gravity enters as an upward acceleration of the base (the usual RNEA device).
  m[0].a = Vec3(0, 0, gravity);
  for (std::size_t i = 1; i < model.links.size(); ++i) {
    const Link& link = model.links[i];
    const Joint& joint = model.joints[static_cast<std::size_t>(link.parent_joint)];
    const LinkMotion& p = m[static_cast<std::size_t>(link.parent_link)];
    const Vec3 r = data.X_WL[i].translation() - data.X_WL[static_cast<std::size_t>(link.parent_link)].translation();
    const Vec3 z = data.X_WL[i].linear() * joint.axis;
    const double qdi = joint.q_index >= 0 ? qd[joint.q_index] : 0.0;
    const double qddi = (joint.q_index >= 0 && qdd) ? (*qdd)[joint.q_index] : 0.0;
    LinkMotion& c = m[i];
    c.w = p.w;
    c.dw = p.dw;
    c.v = p.v + p.w.cross(r);
    c.a = p.a + p.dw.cross(r) + p.w.cross(p.w.cross(r));
    if (joint.type == JointType::kRevolute || joint.type == JointType::kContinuous) {
      c.w += z * qdi;
      c.dw += z * qddi + p.w.cross(z * qdi);
    } else if (joint.type == JointType::kPrismatic) {
      c.v += z * qdi;
      c.a += z * qddi + 2.0 * p.w.cross(z * qdi);
    }
  }
}

}  // namespace

VecX inverse_dynamics(const Model& model, const VecX& q, const VecX& qd, const VecX& qdd,
                      const DynamicsOptions& options, KinematicsData& data) {
  check(model, q, "q");
  check(model, qd, "qd");
  check(model, qdd, "qdd");
  check_options(model, options);
  std::vector<LinkMotion> m;
  forward_pass(model, q, qd, &qdd, options.gravity, data, m);
  const std::size_t L = model.links.size();
  // Net force f and moment n (about the link origin) each link's parent joint transmits.
  std::vector<Vec3> f(L, Vec3::Zero()), n(L, Vec3::Zero());
  for (std::size_t i = 0; i < L; ++i) {
    const Inertial& in = model.links[i].inertial;
    const Mat3 R = data.X_WL[i].linear();
    const Vec3 c = R * in.p_LCom;
    const Vec3 a_c = m[i].a + m[i].dw.cross(c) + m[i].w.cross(m[i].w.cross(c));
    const Mat3 I_W = R * in.I_Com * R.transpose();
    const Vec3 F = in.mass * a_c;                                     // Newton
    const Vec3 N = I_W * m[i].dw + m[i].w.cross(I_W * m[i].w);       // Euler, about the COM
    f[i] = F;
    n[i] = N + c.cross(F);
    if (options.payload.link == static_cast<int>(i) && options.payload.mass > 0) {
      const Vec3 p = R * options.payload.p_L;
      const Vec3 Fp = options.payload.mass * (m[i].a + m[i].dw.cross(p) + m[i].w.cross(m[i].w.cross(p)));
      f[i] += Fp;
      n[i] += p.cross(Fp);
    }
  }
  VecX tau = VecX::Zero(model.nq());
  for (std::size_t i = L; i-- > 1;) {
    const Link& link = model.links[i];
    const Joint& joint = model.joints[static_cast<std::size_t>(link.parent_joint)];
    if (joint.q_index >= 0) {
      const Vec3 z = data.X_WL[i].linear() * joint.axis;
      tau[joint.q_index] = joint.type == JointType::kPrismatic ? z.dot(f[i]) : z.dot(n[i]);
    }
    const auto p = static_cast<std::size_t>(link.parent_link);
    const Vec3 r = data.X_WL[i].translation() - data.X_WL[p].translation();
    f[p] += f[i];
    n[p] += n[i] + r.cross(f[i]);
  }
  return tau;
}

VecX gravity_torques(const Model& model, const VecX& q, const DynamicsOptions& options, KinematicsData& data) {
  const VecX zero = VecX::Zero(model.nq());
  return inverse_dynamics(model, q, zero, zero, options, data);
}

double kinetic_energy(const Model& model, const VecX& q, const VecX& qd, const DynamicsOptions& options,
                      KinematicsData& data) {
  check(model, q, "q");
  check(model, qd, "qd");
  check_options(model, options);
  std::vector<LinkMotion> m;
  forward_pass(model, q, qd, nullptr, 0.0, data, m);
  double T = 0.0;
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    const Inertial& in = model.links[i].inertial;
    const Mat3 R = data.X_WL[i].linear();
    const Vec3 v_c = m[i].v + m[i].w.cross(R * in.p_LCom);
    T += 0.5 * in.mass * v_c.squaredNorm() + 0.5 * m[i].w.dot(R * in.I_Com * R.transpose() * m[i].w);
    if (options.payload.link == static_cast<int>(i)) {
      const Vec3 v_p = m[i].v + m[i].w.cross(R * options.payload.p_L);
      T += 0.5 * options.payload.mass * v_p.squaredNorm();
    }
  }
  return T;
}

double potential_energy(const Model& model, const VecX& q, const DynamicsOptions& options, KinematicsData& data) {
  check(model, q, "q");
  check_options(model, options);
  forward_kinematics(model, q, data);
  double V = 0.0;
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    V += model.links[i].inertial.mass * options.gravity * (data.X_WL[i] * model.links[i].inertial.p_LCom).z();
    if (options.payload.link == static_cast<int>(i))
      V += options.payload.mass * options.gravity * (data.X_WL[i] * options.payload.p_L).z();
  }
  return V;
}

}  // namespace throwmap
