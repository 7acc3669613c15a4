#include "twin/physics/physics_cell.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionDispatch/btInternalEdgeUtility.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleInfoMap.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include "twin/core/contact_surface.h"
#include "twin/core/error.h"

namespace props {
namespace {

// Collision groups: only the tip meets anything.
constexpr int kArmGroup = 1 << 6;
constexpr int kTipGroup = 1 << 7;
constexpr int kDieGroup = 1 << 8;
constexpr int kStaticGroup = 1 << 9;
constexpr btScalar kHullMargin = btScalar(0.001);

btVector3 bt(const Vec3& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}
Vec3 ei(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}

btQuaternion btQuat(const Mat3& R) {
  const Quat q(R);
  return btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w()));
}

btTransform btPose(const Iso3& X) {
  return btTransform(btQuat(X.linear()), bt(X.translation()));
}

// Bullet's one contact-added hook (a global): contacts with a mesh that carries internal-edge
// information get the face normal where they fall on an edge between coplanar-ish triangles.
bool adjustInternalEdges(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int part_a,
                         int index_a, const btCollisionObjectWrapper* b, int part_b, int index_b) {
  // Only a triangle of the mesh has edges to adjust (not a contact with the exact surface).
  const int flag = btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK;
  auto triangle = [](const btCollisionObjectWrapper* w) {
    return w->getCollisionShape()->getShapeType() == TRIANGLE_SHAPE_PROXYTYPE;
  };
  if ((b->getCollisionObject()->getCollisionFlags() & flag) && triangle(b)) {
    btAdjustInternalEdgeContacts(cp, b, a, part_b, index_b);
  } else if ((a->getCollisionObject()->getCollisionFlags() & flag) && triangle(a)) {
    btAdjustInternalEdgeContacts(cp, a, b, part_a, index_a);
  }
  return true;
}

// Substeps by the contact that carried the tip.
struct ContactCounters {
  long exact = 0;  // the exact surface's foot point
  long mesh = 0;   // the mesh (the foot fell on no face's trim: a sharp edge, a face left out)
};

// The ball tip against the die: one contact point at the foot of the ball's centre on the die's
// exact surface (ContactSurface), with that surface's normal and penetration, kept from substep
// to substep (its impulse warm-starts the solver). Where the exact surface has no foot within
// reach, Bullet's own ball-against-mesh algorithm takes over, and its points are dropped again
// as soon as the exact surface has one: the two never both carry the tip.
class ExactTipAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  ExactTipAlgorithm(const btCollisionAlgorithmConstructionInfo& ci,
                    const btCollisionObjectWrapper* body0, const btCollisionObjectWrapper* body1,
                    bool swapped, ContactSurface* surface, btCollisionAlgorithm* mesh,
                    ContactCounters* counters)
      : btActivatingCollisionAlgorithm(ci, body0, body1),
        swapped_(swapped),
        surface_(surface),
        mesh_(mesh),
        counters_(counters) {
    manifold_ =
        m_dispatcher->getNewManifold(body0->getCollisionObject(), body1->getCollisionObject());
  }
  ~ExactTipAlgorithm() override {
    if (manifold_) m_dispatcher->releaseManifold(manifold_);
    if (mesh_) {
      mesh_->~btCollisionAlgorithm();
      m_dispatcher->freeCollisionAlgorithm(mesh_);
    }
  }

  void processCollision(const btCollisionObjectWrapper* body0,
                        const btCollisionObjectWrapper* body1, const btDispatcherInfo& info,
                        btManifoldResult* out) override {
    const btCollisionObjectWrapper* tip = swapped_ ? body1 : body0;
    const auto* ball = static_cast<const btSphereShape*>(tip->getCollisionShape());
    const double r = double(ball->getRadius());
    const double threshold = double(manifold_->getContactBreakingThreshold());
    const btVector3 c = tip->getWorldTransform().getOrigin();
    SurfaceFoot foot;
    if (surface_->closest(Vec3(c.x(), c.y(), c.z()), r + threshold, foot)) {
      clearMesh();
      out->setPersistentManifold(manifold_);
      // One point: the others (an earlier foot the tip has slid away from) go, the remaining
      // point's impulse carries over to the new one.
      while (manifold_->getNumContacts() > 1) manifold_->removeContactPoint(1);
      const btScalar impulse =
          manifold_->getNumContacts() ? manifold_->getContactPoint(0).m_appliedImpulse : 0;
      const double depth = foot.distance_m - r;
      const Vec3& n = foot.n_W;
      if (!swapped_) {
        out->addContactPoint(bt(n), bt(foot.p_W), btScalar(depth));
      } else {
        out->addContactPoint(bt(-n), bt(foot.p_W + depth * n), btScalar(depth));
      }
      if (manifold_->getNumContacts() > 1) {
        manifold_->getContactPoint(1).m_appliedImpulse = impulse;
        manifold_->removeContactPoint(0);
      }
      out->refreshContactPoints();
      if (manifold_->getNumContacts() > 0) ++counters_->exact;
      return;
    }
    manifold_->clearManifold();
    if (!mesh_) return;
    mesh_->processCollision(body0, body1, info, out);
    btManifoldArray manifolds;
    mesh_->getAllContactManifolds(manifolds);
    for (int i = 0; i < manifolds.size(); ++i) {
      if (manifolds[i]->getNumContacts() > 0) {
        ++counters_->mesh;
        break;
      }
    }
  }

  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return btScalar(1);
  }

  void getAllContactManifolds(btManifoldArray& manifolds) override {
    if (manifold_) manifolds.push_back(manifold_);
    if (mesh_) mesh_->getAllContactManifolds(manifolds);
  }

  struct CreateFunc : public btCollisionAlgorithmCreateFunc {
    ContactSurface* surface = nullptr;
    btCollisionAlgorithmCreateFunc* mesh = nullptr;  // Bullet's own for the pair
    ContactCounters* counters = nullptr;
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                   const btCollisionObjectWrapper* body0,
                                                   const btCollisionObjectWrapper* body1) override {
      btCollisionAlgorithm* inner =
          mesh ? mesh->CreateCollisionAlgorithm(ci, body0, body1) : nullptr;
      void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(ExactTipAlgorithm));
      return new (mem) ExactTipAlgorithm(ci, body0, body1, m_swapped, surface, inner, counters);
    }
  };

 private:
  void clearMesh() {
    if (!mesh_) return;
    btManifoldArray manifolds;
    mesh_->getAllContactManifolds(manifolds);
    for (int i = 0; i < manifolds.size(); ++i) manifolds[i]->clearManifold();
  }

  bool swapped_ = false;
  ContactSurface* surface_ = nullptr;
  btCollisionAlgorithm* mesh_ = nullptr;
  ContactCounters* counters_ = nullptr;
  btPersistentManifold* manifold_ = nullptr;
};

// A body of the multibody: every robot link that one chain joint moves, lumped.
struct BodyFrame {
  double mass = 0.0;
  Vec3 c_B = Vec3::Zero();       // centre of mass, base frame, q = 0
  Mat3 I_B = Mat3::Zero();       // about c_B, base axes
  Iso3 X_BF = Iso3::Identity();  // the body's Bullet frame: at c_B, along the principal axes
  Vec3 inertia = Vec3::Zero();   // principal moments
};

// The tip body's frame in the base frame at q = 0, and the tool's axis there.
struct TipFrame {
  Iso3 X_B_tip = Iso3::Identity();
  Vec3 axis_B = Vec3::UnitZ();
};

// Adds a mass m at p_B with inertia I_B (about p_B) to the body (parallel-axis theorem).
void addMass(BodyFrame& b, double m, const Vec3& p_B, const Mat3& I_B) {
  if (!(m > 0.0)) return;
  const double total = b.mass + m;
  const Vec3 c = (b.mass * b.c_B + m * p_B) / total;
  auto shift = [](double mass, const Vec3& r) {
    return Mat3(mass * (r.squaredNorm() * Mat3::Identity() - r * r.transpose()));
  };
  b.I_B = b.I_B + shift(b.mass, b.c_B - c) + I_B + shift(m, p_B - c);
  b.c_B = c;
  b.mass = total;
}

// Principal axes (a right-handed frame) and moments; tiny moments are raised for Bullet.
void principalFrame(BodyFrame& b) {
  Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (b.I_B + b.I_B.transpose()));
  Mat3 R = eig.eigenvectors();
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  b.X_BF.linear() = R;
  b.X_BF.translation() = b.c_B;
  const double floor = std::max(1e-6, 1e-4 * eig.eigenvalues().maxCoeff());
  b.inertia = eig.eigenvalues().cwiseMax(floor);
}

}  // namespace

// Bullet's dispatcher with one contact breaking threshold for every manifold: how far apart two
// shapes may be for a contact point to be made (speculatively) or kept. Bullet's own is a
// fraction of the smaller shape's size.
class FixedThresholdDispatcher : public btCollisionDispatcher {
 public:
  explicit FixedThresholdDispatcher(btCollisionConfiguration* config)
      : btCollisionDispatcher(config) {}
  void setThreshold(double threshold_m) { threshold_ = btScalar(threshold_m); }
  btPersistentManifold* getNewManifold(const btCollisionObject* b0,
                                       const btCollisionObject* b1) override {
    btPersistentManifold* m = btCollisionDispatcher::getNewManifold(b0, b1);
    if (threshold_ > 0) m->setContactBreakingThreshold(threshold_);
    return m;
  }

 private:
  btScalar threshold_ = 0;
};

struct PhysicsCell::Impl {
  PhysicsOptions options;
  Compliance compliance;
  double dt = 1e-3;
  int n_arm = 0;  // arm links; the tip is link n_arm
  Iso3 X_WB = Iso3::Identity();
  std::vector<int> body_of_link;      // RobotModel link -> multibody link (-1 base)
  std::vector<Iso3> X_F_L;            // RobotModel link in its body's frame
  std::vector<BodyFrame> bodies;      // arm bodies
  Iso3 X_Flast_F = Iso3::Identity();  // the flange in the last arm body's frame
  Vec3 axis_tipframe = Vec3::UnitZ();

  // The ball's contact with the die's exact surface (null: the mesh's), and its counters.
  ContactSurface* exact = nullptr;
  ContactCounters counters;
  ExactTipAlgorithm::CreateFunc exact_func, exact_func_swapped;

  // Bullet, in the order it is torn down (reverse).
  btDefaultCollisionConfiguration config;
  FixedThresholdDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btTriangleMesh> die_mesh;  // outlives the shape that reads it
  std::unique_ptr<btTriangleInfoMap> die_edges;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  btMultiBodyLinkCollider* tip = nullptr;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<btMultiBodyJointMotor*> motors;
  std::vector<double> efforts;      // per arm joint
  std::vector<ZrpJoint> joints;     // the chain's
  Eigen::VectorXd feedforward;      // the last substep's inverse-dynamics torques
  Vec3 gravity_B = Vec3::Zero();    // gravity in the robot's base frame
  double tip_mass_on_flange = 0.0;  // the slide's mass, carried by the last body laterally
  Vec3 tip_c_B0 = Vec3::Zero();     // where it sits, base frame, q = 0
  // inverseDynamics' per-body scratch, sized once (it runs every substep).
  mutable std::vector<Vec3> id_u, id_o, id_c, id_F, id_N;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  ~Impl() {
    for (auto& c : constraints) world.removeMultiBodyConstraint(c.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    for (auto& s : statics) world.removeCollisionObject(s.get());
    if (mb) world.removeMultiBody(mb.get());
  }

  btCollisionShape* own(btCollisionShape* s) {
    shapes.emplace_back(s);
    return s;
  }

  // A compound of convex hulls, the pieces moved by X (piece frame -> shape frame).
  btCompoundShape* hulls(const ConvexUnion& u, const Iso3& X) {
    auto* compound = static_cast<btCompoundShape*>(own(new btCompoundShape()));
    for (const auto& piece : u.pieces) {
      auto* hull = static_cast<btConvexHullShape*>(own(new btConvexHullShape()));
      for (const Vec3& v : piece.vertices()) hull->addPoint(bt(X * v), false);
      hull->recalcLocalAabb();
      hull->setMargin(kHullMargin);
      btTransform identity;
      identity.setIdentity();
      compound->addChildShape(identity, hull);
    }
    return compound;
  }

  void addStatic(btCollisionShape* shape, const btTransform& X, int group, int mask) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape);
    obj->setWorldTransform(X);
    obj->setFriction(btScalar(options.friction));
    world.addCollisionObject(obj.get(), group, mask);
    statics.push_back(std::move(obj));
  }

  void addCollider(int link, btCollisionShape* shape, int group, int mask, double friction) {
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), link);
    col->setCollisionShape(shape);
    col->setFriction(btScalar(friction));
    world.addCollisionObject(col.get(), group, mask);
    if (link < 0) {
      mb->setBaseCollider(col.get());
    } else {
      mb->getLink(link).m_collider = col.get();
    }
    if (group == kTipGroup) tip = col.get();
    colliders.push_back(std::move(col));
  }

  void build(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W);
  // Phases of build, in the order they run.
  void lumpLinks(const RobotModel& robot);
  void addToolBody(const Tool& tool, const Iso3& X_BT0);
  void finishBodies();
  TipFrame tipFrame(const Tool& tool, const Iso3& X_BT0);
  void setupLink(int i, int parent, const Iso3& X_BP, const Iso3& X_BF, double mass,
                 const Vec3& inertia, JointType type, const Vec3& u_B, const Vec3& b_B);
  void buildMultiBody(const KinematicChain& chain, const Tool& tool, const TipFrame& tip_frame);
  void placeLinks(const RobotModel& robot);
  void addColliders(const RobotModel& robot, const Tool& tool, const Iso3& X_BT0);
  void addStrokeLimit();
  void addServos(const KinematicChain& chain);
  void addDie(const TriangleMesh& die_W);
  void smoothDieEdges(btBvhTriangleMeshShape* shape, const TriangleMesh& die_W);
  void useExactSurface();
  Iso3 bodyPose(int link) const;
  void inverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) const;
};

namespace {

void checkCompliance(const Tool& tool) {
  const Compliance& c = tool.compliance;
  const std::string at = "tool '" + tool.name + "' compliance: ";
  if (!(c.axis_T.norm() > 1e-9)) throw InputError(at + "the axis is zero");
  if (!(c.stroke_m > 0.0)) throw InputError(at + "expected a positive stroke");
  if (!(c.stiffness_n_per_m > 0.0)) throw InputError(at + "expected a positive stiffness");
  if (!(c.preload_n >= 0.0) || !(c.damping_n_s_per_m >= 0.0))
    throw InputError(at + "expected a preload and a damping >= 0");
  if (!(tool.tip_radius_m > 0.0)) throw InputError(at + "expected a positive tip radius");
}

}  // namespace

void PhysicsCell::Impl::build(const RobotModel& robot, const Workcell& cell,
                              const TriangleMesh& die_W) {
  const KinematicChain& chain = robot.chain;
  n_arm = chain.dof();
  X_WB = cell.robot.X_WB;
  const Tool& tool = cell.tool;

  // Lump each chain joint's links into one body at their centre of mass.
  lumpLinks(robot);
  // The tool's holder and spindle ride on the flange: a box of the body's bounds.
  const Iso3 X_BT0 = chain.X_BT0 * tool.X_FT;
  if (n_arm > 0 && options.tool_body_mass_kg > 0.0 && !tool.body_T.empty())
    addToolBody(tool, X_BT0);
  finishBodies();

  const TipFrame tip_frame = tipFrame(tool, X_BT0);
  buildMultiBody(chain, tool, tip_frame);
  placeLinks(robot);
  addColliders(robot, tool, X_BT0);
  addStrokeLimit();
  addServos(chain);

  // The die and the static parts.
  if (!die_W.triangles.empty()) addDie(die_W);
  for (const CellPart& part : cell.parts) {
    if (part.shape_P.empty()) continue;
    addStatic(hulls(part.shape_P, Iso3::Identity()), btPose(part.X_WP), kStaticGroup, kTipGroup);
  }

  // The ball meets the die's exact surface (see ExactTipAlgorithm); a disc tip meets the mesh.
  if (exact && tool.tip_shape == TipShape::kSphere && !die_W.triangles.empty()) useExactSurface();

  world.setGravity(btVector3(0, 0, btScalar(-options.gravity_m_s2)));
  world.getSolverInfo().m_numIterations = options.solver_iterations;
}

// Each chain joint's links, lumped into one body at their centre of mass.
void PhysicsCell::Impl::lumpLinks(const RobotModel& robot) {
  bodies.assign(n_arm, BodyFrame{});
  for (const RobotLink& link : robot.links) {
    if (link.moved_by < 0) continue;
    addMass(bodies[link.moved_by], link.mass_kg, link.X_BL0 * link.p_LCm,
            link.X_BL0.linear() * link.I_Cm_L * link.X_BL0.linear().transpose());
  }
}

// The tool's holder and spindle, a box of the body's bounds, added to the flange's body.
void PhysicsCell::Impl::addToolBody(const Tool& tool, const Iso3& X_BT0) {
  Eigen::AlignedBox3d box;
  for (const auto& piece : tool.body_T.pieces) box.extend(piece.bounds());
  const Vec3 s = box.sizes();
  const double m = options.tool_body_mass_kg;
  const Vec3 I_diag = m / 12.0 *
                      Vec3(s.y() * s.y() + s.z() * s.z(), s.x() * s.x() + s.z() * s.z(),
                           s.x() * s.x() + s.y() * s.y());
  addMass(bodies[n_arm - 1], m, X_BT0 * box.center(),
          X_BT0.linear() * I_diag.asDiagonal() * X_BT0.linear().transpose());
}

// A massless body gets the default link mass (Bullet needs one); every body its principal frame.
void PhysicsCell::Impl::finishBodies() {
  for (BodyFrame& b : bodies) {
    if (!(b.mass > 0.0)) {
      b.mass = 0.0;
      b.I_B.setZero();
      addMass(b, options.default_link_mass_kg, b.c_B,
              Mat3::Identity() * 0.01 * options.default_link_mass_kg);
    }
    principalFrame(b);
  }
}

// The tip body's frame, which the slide's joint and the tip's mass hang on.
TipFrame PhysicsCell::Impl::tipFrame(const Tool& tool, const Iso3& X_BT0) {
  // The tip body: its centre on the tool axis behind the TCP, its z along the axis.
  const Iso3 X_BC0 = X_BT0 * tool.X_TC;
  const Vec3 axis_B = (X_BT0.linear() * compliance.axis_T).normalized();
  const double tip_offset =
      tool.tip_shape == TipShape::kSphere ? tool.tip_radius_m : 0.5 * options.disc_thickness_m;
  Iso3 X_B_tip = Iso3::Identity();
  X_B_tip.linear() =
      Quat::FromTwoVectors(X_BC0.linear() * Vec3::UnitZ(), axis_B).toRotationMatrix() *
      X_BC0.linear();
  X_B_tip.translation() = X_BC0.translation() - tip_offset * axis_B;
  tip_c_B0 = X_B_tip.translation();
  return TipFrame{X_B_tip, axis_B};
}

// Multibody link i on its parent, from their frames in the base frame and the joint's axis.
void PhysicsCell::Impl::setupLink(int i, int parent, const Iso3& X_BP, const Iso3& X_BF,
                                  double mass, const Vec3& inertia, JointType type, const Vec3& u_B,
                                  const Vec3& b_B) {
  const Mat3 R_FP = X_BF.linear().transpose() * X_BP.linear();  // parent -> this
  const Vec3 axis_F = X_BF.linear().transpose() * u_B;
  const Vec3 parent_to_pivot_P = X_BP.linear().transpose() * (b_B - X_BP.translation());
  const Vec3 pivot_to_com_F = X_BF.linear().transpose() * (X_BF.translation() - b_B);
  if (type == JointType::kRevolute) {
    mb->setupRevolute(i, btScalar(mass), bt(inertia), parent, btQuat(R_FP), bt(axis_F),
                      bt(parent_to_pivot_P), bt(pivot_to_com_F), true);
  } else {
    mb->setupPrismatic(i, btScalar(mass), bt(inertia), parent, btQuat(R_FP), bt(axis_F),
                       bt(parent_to_pivot_P), bt(pivot_to_com_F), true);
  }
}

// The arm and its tool's slide as one Bullet multibody, added to the world.
void PhysicsCell::Impl::buildMultiBody(const KinematicChain& chain, const Tool& tool,
                                       const TipFrame& tip_frame) {
  const Iso3& X_B_tip = tip_frame.X_B_tip;
  const Vec3& axis_B = tip_frame.axis_B;
  // The multibody: fixed base in the robot's base frame, one revolute or prismatic link per
  // chain joint, then the tool's prismatic joint (compression along -axis).
  mb = std::make_unique<btMultiBody>(n_arm + 1, btScalar(1), btVector3(1, 1, 1), true, false);
  mb->setBaseWorldTransform(btPose(X_WB));
  Iso3 X_B_parent = Iso3::Identity();
  for (int k = 0; k < n_arm; ++k) {
    const ZrpJoint& j = chain.joints[k];
    setupLink(k, k - 1, X_B_parent, bodies[k].X_BF, bodies[k].mass, bodies[k].inertia, j.type,
              j.u_B, j.b_B);
    X_B_parent = bodies[k].X_BF;
  }
  const double m_tip = options.tip_mass_kg;
  const double r = tool.tip_radius_m;
  const double h = options.disc_thickness_m;
  const Vec3 tip_inertia = tool.tip_shape == TipShape::kSphere
                               ? Vec3::Constant(0.4 * m_tip * r * r)
                               : Vec3(m_tip * (3 * r * r + h * h) / 12,
                                      m_tip * (3 * r * r + h * h) / 12, 0.5 * m_tip * r * r);
  setupLink(n_arm, n_arm - 1, X_B_parent, X_B_tip, m_tip, tip_inertia, JointType::kPrismatic,
            -axis_B, X_B_tip.translation());
  axis_tipframe = Vec3::UnitZ();
  mb->finalizeMultiDof();
  mb->setHasSelfCollision(false);
  mb->setCanSleep(false);
  mb->setLinearDamping(0);
  mb->setAngularDamping(0);
  mb->setUseGyroTerm(true);
  world.addMultiBody(mb.get(), kArmGroup, 0);
}

// Where each robot link sits in its body, so that its pose can be read back from the bodies'.
void PhysicsCell::Impl::placeLinks(const RobotModel& robot) {
  // Where each robot link sits in its body.
  for (const RobotLink& link : robot.links) {
    body_of_link.push_back(link.moved_by);
    X_F_L.push_back(link.moved_by < 0 ? link.X_BL0
                                      : bodies[link.moved_by].X_BF.inverse() * link.X_BL0);
  }
  X_Flast_F = n_arm > 0 ? bodies[n_arm - 1].X_BF.inverse() * robot.chain.X_BT0 : robot.chain.X_BT0;
}

// The multibody's collision shapes: only the tip's meets anything.
void PhysicsCell::Impl::addColliders(const RobotModel& robot, const Tool& tool, const Iso3& X_BT0) {
  // Colliders: the arm's pieces (colliding with nothing), the tool body, the tip.
  for (int k = -1; k < n_arm; ++k) {
    ConvexUnion u;
    for (std::size_t l = 0; l < robot.links.size(); ++l) {
      if (body_of_link[l] != k) continue;
      for (const auto& piece : robot.links[l].collision_L.pieces)
        u.pieces.push_back(piece.transformed(X_F_L[l]));
    }
    if (k == n_arm - 1) {
      const Iso3 X_F_T = (n_arm > 0 ? bodies[k].X_BF.inverse() : Iso3::Identity()) * X_BT0;
      for (const auto& piece : tool.body_T.pieces) u.pieces.push_back(piece.transformed(X_F_T));
    }
    if (u.empty()) continue;
    addCollider(k, hulls(u, Iso3::Identity()), kArmGroup, 0, 1.0);
  }
  const double r = tool.tip_radius_m;
  const double h = options.disc_thickness_m;
  btCollisionShape* tip_shape = nullptr;
  if (tool.tip_shape == TipShape::kSphere) {
    tip_shape = own(new btSphereShape(btScalar(r)));
  } else {
    // A cylinder's default margin (4 cm) is larger than a disc: keep it well inside.
    tip_shape = own(new btCylinderShapeZ(btVector3(btScalar(r), btScalar(r), btScalar(0.5 * h))));
    tip_shape->setMargin(btScalar(std::min(0.0005, 0.2 * h)));
  }
  addCollider(n_arm, tip_shape, kTipGroup, kDieGroup | kStaticGroup, 1.0);
}

// The slide's travel ends at the tool's stroke.
void PhysicsCell::Impl::addStrokeLimit() {
  // Stroke limits of the tool's slide.
  auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(mb.get(), n_arm, btScalar(0),
                                                                 btScalar(compliance.stroke_m));
  world.addMultiBodyConstraint(limit.get());
  constraints.push_back(std::move(limit));
}

// The joint motors that track the command, and what their feedforward needs.
void PhysicsCell::Impl::addServos(const KinematicChain& chain) {
  // The arm's servos, each limited to its joint's effort.
  joints = chain.joints;
  gravity_B = X_WB.linear().transpose() * Vec3(0, 0, -options.gravity_m_s2);
  tip_mass_on_flange = options.tip_mass_kg;
  feedforward = Eigen::VectorXd::Zero(n_arm);
  for (int k = 0; k < n_arm; ++k) {
    const double effort = chain.joints[k].limits.effort > 0 ? chain.joints[k].limits.effort : 1e4;
    efforts.push_back(effort);
    auto motor =
        std::make_unique<btMultiBodyJointMotor>(mb.get(), k, btScalar(0), btScalar(effort * dt));
    motors.push_back(motor.get());
    world.addMultiBodyConstraint(motor.get());
    constraints.push_back(std::move(motor));
  }
}

// The die's mesh as a static body the tip meets.
void PhysicsCell::Impl::addDie(const TriangleMesh& die_W) {
  die_mesh = std::make_unique<btTriangleMesh>(true, false);
  for (const auto& t : die_W.triangles) {
    die_mesh->addTriangle(bt(die_W.vertices[t[0]]), bt(die_W.vertices[t[1]]),
                          bt(die_W.vertices[t[2]]), false);
  }
  auto* shape = new btBvhTriangleMeshShape(die_mesh.get(), true);
  own(shape);
  btTransform identity;
  identity.setIdentity();
  addStatic(shape, identity, kDieGroup, kTipGroup);
  if (options.smooth_internal_edges) smoothDieEdges(shape, die_W);
}

// Internal-edge information for the die's mesh, so that the tip does not catch on the seams
// between its triangles (see adjustInternalEdges).
void PhysicsCell::Impl::smoothDieEdges(btBvhTriangleMeshShape* shape, const TriangleMesh& die_W) {
  die_edges = std::make_unique<btTriangleInfoMap>();
  // Bullet's defaults are for metre-sized triangles: its connectivity test skips triangles
  // whose |e1 x e2|^2 is below m_equalVertexThreshold (1e-8: legs under about 10 mm), and
  // with those a die mesh gets an empty map. The edge distance is a tenth of the mean edge.
  double edge_sum = 0.0;
  for (const auto& t : die_W.triangles) {
    for (int k = 0; k < 3; ++k)
      edge_sum += (die_W.vertices[t[(k + 1) % 3]] - die_W.vertices[t[k]]).norm();
  }
  if (!options.bullet_edge_thresholds) {
    die_edges->m_equalVertexThreshold = btScalar(1e-20);
    die_edges->m_zeroAreaThreshold = btScalar(1e-20);
    die_edges->m_edgeDistanceThreshold =
        btScalar(0.1 * edge_sum / (3.0 * static_cast<double>(die_W.triangles.size())));
  }
  btGenerateInternalEdgeInfo(shape, die_edges.get());
  statics.back()->setCollisionFlags(statics.back()->getCollisionFlags() |
                                    btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
  gContactAddedCallback = adjustInternalEdges;
}

// The ball against the die's mesh goes through ExactTipAlgorithm, either way round.
void PhysicsCell::Impl::useExactSurface() {
  for (auto* f : {&exact_func, &exact_func_swapped}) {
    f->surface = exact;
    f->counters = &counters;
  }
  exact_func.mesh =
      config.getCollisionAlgorithmCreateFunc(SPHERE_SHAPE_PROXYTYPE, TRIANGLE_MESH_SHAPE_PROXYTYPE);
  exact_func_swapped.mesh =
      config.getCollisionAlgorithmCreateFunc(TRIANGLE_MESH_SHAPE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE);
  exact_func_swapped.m_swapped = true;
  dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, TRIANGLE_MESH_SHAPE_PROXYTYPE,
                                         &exact_func);
  dispatcher.registerCollisionCreateFunc(TRIANGLE_MESH_SHAPE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE,
                                         &exact_func_swapped);
}

// The recursive Newton-Euler algorithm on the lumped bodies (each chain joint's links, the tool
// body and, for the flange, the slide's mass), in the robot's base frame: the joint torques that
// give the accelerations qdd at (q, qd) under gravity. Joint k's axis and a point on it move
// with the product of the screws before it; body k's centre and inertia with those up to it.
void PhysicsCell::Impl::inverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                        const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) const {
  const int n = n_arm;
  tau.setZero(n);
  if (n == 0) return;
  for (auto* v : {&id_u, &id_o, &id_c, &id_F, &id_N}) v->resize(static_cast<std::size_t>(n));
  std::vector<Vec3>&u = id_u, &o = id_o, &c = id_c, &F = id_F, &N = id_N;
  Iso3 X = Iso3::Identity();  // the screws before joint k
  Vec3 w = Vec3::Zero(), alpha = Vec3::Zero();
  Vec3 a_o = -gravity_B, o_prev = Vec3::Zero();  // the base "accelerates" up against gravity
  for (int k = 0; k < n; ++k) {
    const ZrpJoint& j = joints[k];
    u[k] = X.linear() * j.u_B;
    o[k] = X * j.b_B;
    a_o += alpha.cross(o[k] - o_prev) + w.cross(w.cross(o[k] - o_prev));
    if (j.type == JointType::kRevolute) {
      alpha += u[k] * qdd[k] + w.cross(u[k] * qd[k]);
      w += u[k] * qd[k];
    } else {
      a_o += u[k] * qdd[k] + 2.0 * w.cross(u[k] * qd[k]);
    }
    X = X * jointScrew(j, q[k]);
    const BodyFrame& b = bodies[k];
    double m = b.mass;
    Vec3 c_B = b.c_B;
    if (k == n - 1 && tip_mass_on_flange > 0.0) {  // the slide, at the tip's centre
      m += tip_mass_on_flange;
      c_B = (b.mass * b.c_B + tip_mass_on_flange * tip_c_B0) / m;
    }
    c[k] = X * c_B;
    const Mat3 I = X.linear() * b.I_B * X.linear().transpose();
    const Vec3 a_c = a_o + alpha.cross(c[k] - o[k]) + w.cross(w.cross(c[k] - o[k]));
    F[k] = m * a_c;
    N[k] = I * alpha + w.cross(I * w);
    o_prev = o[k];
  }
  Vec3 f = Vec3::Zero(), moment = Vec3::Zero();
  for (int k = n - 1; k >= 0; --k) {
    const Vec3 next_o = k + 1 < n ? o[k + 1] : o[k];
    moment = N[k] + (c[k] - o[k]).cross(F[k]) + moment + (next_o - o[k]).cross(f);
    f = F[k] + f;
    tau[k] = joints[k].type == JointType::kRevolute ? u[k].dot(moment) : u[k].dot(f);
  }
}

Iso3 PhysicsCell::Impl::bodyPose(int link) const {
  if (link < 0) return X_WB;
  const btVector3 o = mb->localPosToWorld(link, btVector3(0, 0, 0));
  Iso3 X = Iso3::Identity();
  for (int c = 0; c < 3; ++c) {
    btVector3 e(0, 0, 0);
    e[c] = 1;
    X.linear().col(c) = ei(mb->localDirToWorld(link, e));
  }
  X.translation() = ei(o);
  return X;
}

PhysicsCell::PhysicsCell(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W,
                         const PhysicsOptions& options, ContactSurface* exact)
    : impl_(std::make_unique<Impl>()) {
  checkCompliance(cell.tool);
  if (!(options.substep_hz > 0.0))
    throw InputError("physics: expected a positive substep rate, got " +
                     std::to_string(options.substep_hz) + " Hz");
  impl_->options = options;
  impl_->compliance = cell.tool.compliance;
  impl_->dt = 1.0 / options.substep_hz;
  impl_->dispatcher.setThreshold(options.contact_distance_m);
  impl_->exact = exact;
  impl_->build(robot, cell, die_W);
  reset(Eigen::VectorXd::Zero(robot.chain.dof()));
}

PhysicsCell::~PhysicsCell() = default;

double PhysicsCell::substep_s() const {
  return impl_->dt;
}

void PhysicsCell::reset(const Eigen::VectorXd& q) {
  Impl& m = *impl_;
  PROPS_DEMAND(q.size() == m.n_arm);
  for (int k = 0; k < m.n_arm; ++k) {
    m.mb->setJointPos(k, btScalar(q[k]));
    m.mb->setJointVel(k, 0);
  }
  m.mb->setJointPos(m.n_arm, 0);
  m.mb->setJointVel(m.n_arm, 0);
  m.mb->clearForcesAndTorques();
  m.mb->forwardKinematics(m.scratch_q, m.scratch_m);
  m.mb->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_m);
}

void PhysicsCell::setCompression(double x_m) {
  Impl& m = *impl_;
  m.mb->setJointPos(m.n_arm, btScalar(x_m));
  m.mb->forwardKinematics(m.scratch_q, m.scratch_m);
  m.mb->updateCollisionObjectWorldTransforms(m.scratch_q, m.scratch_m);
}

void PhysicsCell::step(const Eigen::VectorXd& q_target, const Eigen::VectorXd& qd_target) {
  step(q_target, qd_target, Eigen::VectorXd());
}

void PhysicsCell::step(const Eigen::VectorXd& q_target, const Eigen::VectorXd& qd_target,
                       const Eigen::VectorXd& qdd_target) {
  Impl& m = *impl_;
  // Feedforward: the inverse dynamics of the commanded motion at the commanded state, each
  // joint's torque within its effort; the servo corrects what is left with the effort that
  // remains.
  if (m.options.feedforward && !getenv("PROPS_NOFF")) {
    const Eigen::VectorXd qdd =
        qdd_target.size() == m.n_arm ? qdd_target : Eigen::VectorXd::Zero(m.n_arm);
    m.inverseDynamics(q_target + m.dt * qd_target, qd_target, qdd, m.feedforward);
  } else {
    m.feedforward.setZero(m.n_arm);
  }
  for (int k = 0; k < m.n_arm; ++k) {
    const double e = m.efforts[k];
    m.feedforward[k] = std::clamp(m.feedforward[k], -e, e);
    m.motors[k]->setPositionTarget(btScalar(q_target[k]), 1);
    m.motors[k]->setVelocityTarget(btScalar(qd_target[k]), 1);
    m.motors[k]->setMaxAppliedImpulse(
        btScalar(std::max(0.0, e - std::abs(m.feedforward[k])) * m.dt));
  }
  // The spring, preload and damping push the tip out (against +q, the compression); the
  // actuator also carries the slide's weight when the tool compensates it.
  const Compliance& c = m.compliance;
  const double x = m.mb->getJointPos(m.n_arm);
  const double xd = m.mb->getJointVel(m.n_arm);
  double f = -(c.preload_n + c.stiffness_n_per_m * x + c.damping_n_s_per_m * xd);
  if (m.options.tip_weight_compensated) {
    const Vec3 plus_q_W = -ei(m.mb->localDirToWorld(m.n_arm, btVector3(0, 0, 1)));
    f -= m.options.tip_mass_kg * Vec3(0, 0, -m.options.gravity_m_s2).dot(plus_q_W);
  }
  m.mb->clearForcesAndTorques();
  for (int k = 0; k < m.n_arm; ++k) m.mb->addJointTorque(k, btScalar(m.feedforward[k]));
  m.mb->addJointTorque(m.n_arm, btScalar(f));
  m.world.stepSimulation(btScalar(m.dt), 0, btScalar(m.dt));
}

void PhysicsCell::read(PhysicsState& s) const {
  const Impl& m = *impl_;
  s.q.resize(m.n_arm);
  for (int k = 0; k < m.n_arm; ++k) s.q[k] = m.mb->getJointPos(k);
  s.compression_m = m.mb->getJointPos(m.n_arm);
  s.compression_rate_m_s = m.mb->getJointVel(m.n_arm);
  s.X_WF = m.bodyPose(m.n_arm - 1) * m.X_Flast_F;
  s.axis_W = ei(m.mb->localDirToWorld(m.n_arm, btVector3(0, 0, 1)));
  // The substep's contact impulses on the tip, from every manifold it is in.
  Vec3 f_tip = Vec3::Zero(), p_sum = Vec3::Zero(), n_sum = Vec3::Zero();
  double weight = 0.0;
  int count = 0;
  const int manifolds = m.dispatcher.getNumManifolds();
  const btCollisionDispatcher& dispatcher = m.dispatcher;
  for (int i = 0; i < manifolds; ++i) {
    const btPersistentManifold* pm = dispatcher.getManifoldByIndexInternal(i);
    const bool tip0 = pm->getBody0() == m.tip;
    if (!tip0 && pm->getBody1() != m.tip) continue;
    const double sign = tip0 ? 1.0 : -1.0;  // the normal points from body 1 to body 0
    for (int j = 0; j < pm->getNumContacts(); ++j) {
      const btManifoldPoint& pt = pm->getContactPoint(j);
      const double impulse = pt.getAppliedImpulse();
      if (!(impulse > 0.0)) continue;
      const Vec3 J = impulse * ei(pt.m_normalWorldOnB) +
                     double(pt.m_appliedImpulseLateral1) * ei(pt.m_lateralFrictionDir1) +
                     double(pt.m_appliedImpulseLateral2) * ei(pt.m_lateralFrictionDir2);
      f_tip += sign * J / m.dt;
      p_sum += impulse * ei(tip0 ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
      n_sum += sign * impulse * ei(pt.m_normalWorldOnB);
      weight += impulse;
      ++count;
    }
  }
  s.f_W_die = -f_tip;
  s.contacts = count;
  s.p_W_contact = weight > 0.0 ? Vec3(p_sum / weight) : Vec3::Zero();
  s.n_W_contact = n_sum.norm() > 0.0 ? Vec3(n_sum.normalized()) : Vec3::Zero();
}

void PhysicsCell::linkPoses(std::vector<Iso3>& X_WL) const {
  const Impl& m = *impl_;
  X_WL.resize(m.body_of_link.size());
  for (std::size_t l = 0; l < X_WL.size(); ++l)
    X_WL[l] = m.bodyPose(m.body_of_link[l]) * m.X_F_L[l];
}

Eigen::VectorXd PhysicsCell::feedforwardTorques() const {
  return impl_->feedforward;
}

Eigen::VectorXd PhysicsCell::servoTorques() const {
  const Impl& m = *impl_;
  Eigen::VectorXd t(m.n_arm);
  for (int k = 0; k < m.n_arm; ++k) t[k] = double(m.motors[k]->getAppliedImpulse(0)) / m.dt;
  return t;
}

Eigen::VectorXd PhysicsCell::inverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd) const {
  Eigen::VectorXd tau;
  impl_->inverseDynamics(q, qd, qdd, tau);
  return tau;
}

bool PhysicsCell::exactContact() const {
  return impl_->exact_func.surface != nullptr;
}

long PhysicsCell::exactContactSubsteps() const {
  return impl_->counters.exact;
}

long PhysicsCell::meshContactSubsteps() const {
  return impl_->counters.mesh;
}

Vec3 PhysicsCell::tipCentre() const {
  return impl_->bodyPose(impl_->n_arm).translation();
}

}  // namespace props
