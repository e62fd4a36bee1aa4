// Bullet side of the throw simulation (see throw_simulation_bullet.hpp).
#include "throw_simulation_bullet.hpp"

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "throwmap/error.hpp"

namespace throwmap::sim {

namespace {

btScalar f(double v) { return static_cast<btScalar>(v); }
btVector3 bt(const Vec3& v) { return btVector3(f(v.x()), f(v.y()), f(v.z())); }
Vec3 eig(const btVector3& v) {
  return Vec3(static_cast<double>(v.x()), static_cast<double>(v.y()), static_cast<double>(v.z()));
}
btQuaternion bt_quat(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(f(q.x()), f(q.y()), f(q.z()), f(q.w()));
}
Mat3 eig(const btMatrix3x3& m) {
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = static_cast<double>(m[r][c]);
  return R;
}

// Quadratic drag acceleration of the ball at velocity v.
Vec3 drag_acceleration(const BallParameters& ball, const Vec3& v_W) {
  if (ball.drag_coefficient <= 0.0) return Vec3::Zero();
  const double area = M_PI * ball.radius * ball.radius;
  return -0.5 * ball.air_density * ball.drag_coefficient * area * v_W.norm() * v_W / ball.mass;
}

}  // namespace

Iso3 principal_frame(const Inertial& inertial, Vec3* principal_moments) {
  Iso3 X_LI = Iso3::Identity();
  X_LI.translation() = inertial.p_LCom;
  if (inertial.mass < kTinyMass) {
    *principal_moments = Vec3::Constant(kTinyInertia);
    return X_LI;
  }
  const Mat3 I = 0.5 * (inertial.I_Com + inertial.I_Com.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> es(I);
  Mat3 R = es.eigenvectors();
  // A proper rotation: eigenvectors may come out as a reflection.
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  X_LI.linear() = R;
  *principal_moments = es.eigenvalues().cwiseMax(kTinyInertia);
  return X_LI;
}

struct BulletWorld::Impl {
  const Model* model = nullptr;
  BallParameters ball;
  Vec3 g_W = Vec3::Zero();
  double floor_z = 0.0;

  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;

  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::unique_ptr<btCollisionObject> ground;
  std::unique_ptr<btSphereShape> ball_shape;
  std::unique_ptr<btDefaultMotionState> ball_motion;
  std::unique_ptr<btRigidBody> ball_body;
  bool ball_in_world = false;
  // The free ball's velocity at the current time. Bullet integrates semi-implicit Euler
  // (v += a h; x += v h), which is exact for constant acceleration when the velocity it
  // holds is the half-step one: each step hands Bullet v(t) - a h/2 and reads back
  // v(t + h) = v_bullet + a h/2 (velocity Verlet). Without this, a 1 ms step lands the
  // ball ~3 mm short on a 3 m throw.
  Vec3 v_WBall = Vec3::Zero();

  std::unique_ptr<btMultiBody> mb;
  std::vector<Iso3> X_LI;           // principal frame per model link
  std::vector<int> q_to_bullet;     // q index -> Bullet link index
  int ball_link = -1;               // Bullet index of the held-ball link
};

BulletWorld::BulletWorld(const Model* model, int grasp_link, const BallParameters& ball, double gravity,
                         double floor_z)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.model = model;
  s.ball = ball;
  s.g_W = Vec3(0, 0, -gravity);
  s.floor_z = floor_z;
  s.world = std::make_unique<btMultiBodyDynamicsWorld>(&s.dispatcher, &s.broadphase, &s.solver, &s.config);
  s.world->setGravity(bt(s.g_W));

  s.ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), f(floor_z));
  s.ground = std::make_unique<btCollisionObject>();
  s.ground->setCollisionShape(s.ground_shape.get());
  s.world->addCollisionObject(s.ground.get());

  s.ball_shape = std::make_unique<btSphereShape>(f(ball.radius));
  s.ball_motion = std::make_unique<btDefaultMotionState>();
  // Hollow rubber ball: thin-shell inertia 2/3 m r^2.
  const double I_ball = 2.0 / 3.0 * ball.mass * ball.radius * ball.radius;
  btRigidBody::btRigidBodyConstructionInfo info(f(ball.mass), s.ball_motion.get(), s.ball_shape.get(),
                                                btVector3(f(I_ball), f(I_ball), f(I_ball)));
  info.m_linearDamping = 0;
  info.m_angularDamping = 0;
  s.ball_body = std::make_unique<btRigidBody>(info);
  s.ball_body->setActivationState(DISABLE_DEACTIVATION);

  if (!model) return;
  const int n = static_cast<int>(model->links.size());
  const int n_bullet = n - 1 + (grasp_link >= 0 ? 1 : 0);
  s.X_LI.resize(static_cast<std::size_t>(n));
  std::vector<Vec3> moments(static_cast<std::size_t>(n));
  std::vector<double> mass(static_cast<std::size_t>(n));
  for (int l = 0; l < n; ++l) {
    const Inertial& in = model->links[static_cast<std::size_t>(l)].inertial;
    s.X_LI[static_cast<std::size_t>(l)] = principal_frame(in, &moments[static_cast<std::size_t>(l)]);
    mass[static_cast<std::size_t>(l)] = in.mass < kTinyMass ? kTinyMass : in.mass;
  }
  s.mb = std::make_unique<btMultiBody>(n_bullet, f(mass[0]), bt(moments[0]), true, false);
  // The root link frame is W, so Bullet's base frame is the root's principal frame.
  const Iso3& X_WI0 = s.X_LI[0];
  s.mb->setBaseWorldTransform(btTransform(bt_quat(X_WI0.linear()), bt(X_WI0.translation())));
  s.q_to_bullet.assign(static_cast<std::size_t>(model->nq()), -1);

  // Link l (model) = Bullet link l - 1; Bullet frames are the principal frames I. At
  // q = 0 the child link frame C is the joint frame J, so R_{I_c <- I_p} = R_CI^T R_PJ^T R_PI,
  // the pivot is C's origin, and the axis (given in J = C) is R_CI^T axis in I_c.
  for (int l = 1; l < n; ++l) {
    const Link& link = model->links[static_cast<std::size_t>(l)];
    const Joint& J = model->joints[static_cast<std::size_t>(link.parent_joint)];
    const int p = J.parent_link;
    const Iso3& X_PIp = s.X_LI[static_cast<std::size_t>(p)];
    const Iso3& X_CIc = s.X_LI[static_cast<std::size_t>(l)];
    const Mat3 R_IcIp = X_CIc.linear().transpose() * J.X_PJ.linear().transpose() * X_PIp.linear();
    const Vec3 e_Ip = X_PIp.linear().transpose() * (J.X_PJ.translation() - X_PIp.translation());
    const Vec3 d_Ic = X_CIc.linear().transpose() * X_CIc.translation();
    const Vec3 axis_Ic = X_CIc.linear().transpose() * J.axis.normalized();
    const int b = l - 1;
    const int bp = p - 1;
    const btScalar m = f(mass[static_cast<std::size_t>(l)]);
    const btVector3 I = bt(moments[static_cast<std::size_t>(l)]);
    switch (J.type) {
      case JointType::kRevolute:
      case JointType::kContinuous:
        s.mb->setupRevolute(b, m, I, bp, bt_quat(R_IcIp), bt(axis_Ic), bt(e_Ip), bt(d_Ic), true);
        break;
      case JointType::kPrismatic:
        s.mb->setupPrismatic(b, m, I, bp, bt_quat(R_IcIp), bt(axis_Ic), bt(e_Ip), bt(d_Ic), true);
        break;
      case JointType::kFixed:
        s.mb->setupFixed(b, m, I, bp, bt_quat(R_IcIp), bt(e_Ip), bt(d_Ic));
        break;
    }
    if (J.q_index >= 0) s.q_to_bullet[static_cast<std::size_t>(J.q_index)] = b;
  }
  if (grasp_link >= 0) {
    // The held ball: a fixed child whose frame is the grasp link frame (its origin = the
    // ball centre), principal axes any (a sphere).
    const Iso3& X_GIg = s.X_LI[static_cast<std::size_t>(grasp_link)];
    const Vec3 e_Ig = X_GIg.linear().transpose() * (-X_GIg.translation());
    s.ball_link = n - 1;
    s.mb->setupFixed(s.ball_link, f(ball.mass), btVector3(f(I_ball), f(I_ball), f(I_ball)), grasp_link - 1,
                     bt_quat(X_GIg.linear()), bt(e_Ig), btVector3(0, 0, 0));
  }
  // Bullet's defaults damp every link (0.04) and clamp joint speeds at 100 rad/s.
  s.mb->setLinearDamping(0);
  s.mb->setAngularDamping(0);
  s.mb->setMaxCoordinateVelocity(f(1e4));
  s.mb->setUseGyroTerm(true);
  s.mb->setCanSleep(false);
  s.mb->setHasSelfCollision(false);
  s.mb->finalizeMultiDof();
  s.world->addMultiBody(s.mb.get());
}

BulletWorld::~BulletWorld() {
  Impl& s = *impl_;
  if (s.ball_in_world) s.world->removeRigidBody(s.ball_body.get());
  if (s.mb) s.world->removeMultiBody(s.mb.get());
  s.world->removeCollisionObject(s.ground.get());
}

void BulletWorld::set_state(const VecX& q, const VecX& qd) {
  Impl& s = *impl_;
  for (std::size_t i = 0; i < s.q_to_bullet.size(); ++i) {
    s.mb->setJointPos(s.q_to_bullet[i], f(q[static_cast<Eigen::Index>(i)]));
    s.mb->setJointVel(s.q_to_bullet[i], f(qd[static_cast<Eigen::Index>(i)]));
  }
}

void BulletWorld::get_state(VecX& q, VecX& qd) const {
  const Impl& s = *impl_;
  const auto nq = static_cast<Eigen::Index>(s.q_to_bullet.size());
  q.resize(nq);
  qd.resize(nq);
  for (Eigen::Index i = 0; i < nq; ++i) {
    const int b = s.q_to_bullet[static_cast<std::size_t>(i)];
    q[i] = static_cast<double>(s.mb->getJointPos(b));
    qd[i] = static_cast<double>(s.mb->getJointVel(b));
  }
}

void BulletWorld::set_torques(const VecX& tau) {
  Impl& s = *impl_;
  s.mb->clearForcesAndTorques();
  for (std::size_t i = 0; i < s.q_to_bullet.size(); ++i)
    s.mb->addJointTorque(s.q_to_bullet[i], f(tau[static_cast<Eigen::Index>(i)]));
}

Iso3 BulletWorld::link_pose_W(int model_link) const {
  const Impl& s = *impl_;
  Iso3 X_WI = Iso3::Identity();
  if (model_link == 0) {
    const btTransform tr = s.mb->getBaseWorldTransform();
    X_WI.linear() = eig(tr.getBasis());
    X_WI.translation() = eig(tr.getOrigin());
  } else {
    btMatrix3x3 identity;
    identity.setIdentity();
    X_WI.linear() = eig(s.mb->localFrameToWorld(model_link - 1, identity));
    X_WI.translation() = eig(s.mb->localPosToWorld(model_link - 1, btVector3(0, 0, 0)));
  }
  return X_WI * s.X_LI[static_cast<std::size_t>(model_link)].inverse();
}

void BulletWorld::release_ball(const Vec3& p_WBall, const Vec3& v_WBall) {
  Impl& s = *impl_;
  TM_ASSERT(!s.ball_in_world);
  if (s.ball_link >= 0) {
    btMultibodyLink& link = s.mb->getLink(s.ball_link);
    link.m_mass = f(kTinyMass);
    link.m_inertiaLocal = btVector3(f(kTinyInertia), f(kTinyInertia), f(kTinyInertia));
  }
  btTransform X_WBall;
  X_WBall.setIdentity();
  X_WBall.setOrigin(bt(p_WBall));
  s.ball_body->setWorldTransform(X_WBall);
  s.ball_motion->setWorldTransform(X_WBall);
  s.ball_body->setLinearVelocity(bt(v_WBall));
  s.ball_body->setAngularVelocity(btVector3(0, 0, 0));
  s.world->addRigidBody(s.ball_body.get());
  s.ball_in_world = true;
  s.v_WBall = v_WBall;
}

bool BulletWorld::ball_free() const { return impl_->ball_in_world; }

Vec3 BulletWorld::ball_position() const { return eig(impl_->ball_body->getWorldTransform().getOrigin()); }

Vec3 BulletWorld::ball_velocity() const { return impl_->v_WBall; }

void BulletWorld::step(double h) {
  Impl& s = *impl_;
  Vec3 a_drag = Vec3::Zero();
  if (s.ball_in_world) {
    a_drag = drag_acceleration(s.ball, s.v_WBall);
    s.ball_body->setLinearVelocity(bt(s.v_WBall - 0.5 * h * (s.g_W + a_drag)));
    s.ball_body->applyCentralForce(bt(s.ball.mass * a_drag));
  }
  // maxSubSteps 0: exactly one internal step of h (Bullet's variable-step mode).
  s.world->stepSimulation(f(h), 0);
  if (s.ball_in_world) {
    const Vec3 v_half = eig(s.ball_body->getLinearVelocity());
    s.v_WBall = v_half + 0.5 * h * (s.g_W + drag_acceleration(s.ball, v_half));
  }
}

bool BulletWorld::ball_touches_ground() const {
  const Impl& s = *impl_;
  if (!s.ball_in_world) return false;
  btDispatcher* d = s.world->getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == s.ball_body.get() && m->getBody1() == s.ground.get()) ||
                      (m->getBody1() == s.ball_body.get() && m->getBody0() == s.ground.get());
    if (!pair) continue;
    for (int c = 0; c < m->getNumContacts(); ++c)
      if (m->getContactPoint(c).getDistance() <= 0) return true;
  }
  return false;
}

}  // namespace throwmap::sim
