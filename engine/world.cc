#include "engine/world.h"

#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <LinearMath/btDefaultMotionState.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <LinearMath/btAabbUtil2.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "description/check.h"
#include "description/input_error.h"
#include "engine/mesh_loader.h"

namespace seabed {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

Eigen::Matrix3d eig(const btMatrix3x3& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[r][c];
  return out;
}

btTransform bt(const Eigen::Isometry3d& iso) {
  const Eigen::Quaterniond q(iso.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(iso.translation()));
}

Eigen::Isometry3d eig(const btTransform& t) {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  const btQuaternion q = t.getRotation();
  iso.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  iso.translation() = eig(t.getOrigin());
  return iso;
}

void apply_material(btCollisionObject* object, const ContactMaterial& material) {
  object->setFriction(material.friction);
  object->setRestitution(material.restitution);
  if (material.stiffness_N_per_m > 0.0)
    object->setContactStiffnessAndDamping(material.stiffness_N_per_m, material.damping_Ns_per_m);
}

// Records whether a closest-point query found a pair nearer than the margin.
struct NearerThan : btCollisionWorld::ContactResultCallback {
  explicit NearerThan(double margin_m) { m_closestDistanceThreshold = margin_m; }
  bool found = false;
  btScalar addSingleResult(btManifoldPoint& point, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    if (point.getDistance() < m_closestDistanceThreshold) found = true;
    return 0;
  }
};

}  // namespace

// Bullet's default pools hold 4096 manifolds and 4096 collision algorithms,
// megabytes written through at construction (a page fault per 4 KiB) for a
// world of tens of bodies; past a pool's end Bullet allocates from the heap.
static btDefaultCollisionConstructionInfo collision_construction() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 256;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 256;
  return info;
}

struct World::Impl {
  btDefaultCollisionConfiguration collision_config{collision_construction()};
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};

  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btMultiBody> arm;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  // [0] base, [1 + i] link i
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<std::unique_ptr<btRigidBody>> rigid;                  // obstacles, by BodyId order
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states;
  std::map<BodyId, std::unique_ptr<btMultiBodyFixedConstraint>> grasps;
  std::vector<Eigen::Vector3d> com_in_link;  // per link: COM in its URDF frame
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  std::vector<btCollisionObject*> near_candidates;  // scratch of any_pair_within

  // Bullet's frame of link i (at its COM, with the link's axes), from the
  // current joint positions.
  btTransform com_frame(int i) const {
    btTransform t;
    t.setBasis(arm->localFrameToWorld(i, btMatrix3x3::getIdentity()));
    t.setOrigin(arm->localPosToWorld(i, btVector3(0, 0, 0)));
    return t;
  }

  btCollisionShape* own(std::unique_ptr<btCollisionShape> shape) {
    shapes.push_back(std::move(shape));
    return shapes.back().get();
  }

  btCollisionShape* primitive(const Geometry& g) {
    switch (g.kind) {
      case Geometry::Kind::kBox:
        return own(std::make_unique<btBoxShape>(bt(0.5 * g.box_size_m)));
      case Geometry::Kind::kCylinder:
        return own(std::make_unique<btCylinderShapeZ>(
            btVector3(g.radius_m, g.radius_m, 0.5 * g.length_m)));
      case Geometry::Kind::kSphere:
        return own(std::make_unique<btSphereShape>(g.radius_m));
      case Geometry::Kind::kMesh: {
        const TriangleMesh mesh = load_triangle_mesh(g.mesh_path, g.mesh_scale);
        auto hull = std::make_unique<btConvexHullShape>();
        for (const Eigen::Vector3d& v : mesh.vertices_m) hull->addPoint(bt(v), false);
        hull->recalcLocalAabb();
        hull->optimizeConvexHull();
        hull->setMargin(0.001);
        return own(std::move(hull));
      }
    }
    return nullptr;
  }

  // A compound of the link's collision geometries, in Bullet's COM frame.
  btCollisionShape* link_shape(const LinkDescription& link, const Eigen::Vector3d& com) {
    auto compound = std::make_unique<btCompoundShape>();
    for (const Geometry& g : link.collisions) {
      Eigen::Isometry3d local = g.origin;
      local.translation() -= com;
      compound->addChildShape(bt(local), primitive(g));
    }
    return own(std::move(compound));
  }
};

World::World(const RobotDescription& description, const WorldConfig& config)
    : description_(description), config_(config), impl_(std::make_unique<Impl>()) {
  btMultiBodyDynamicsWorld& w = impl_->world;
  w.setGravity(bt(config_.gravity_m_per_s2));
  w.getSolverInfo().m_numIterations = config_.solver_iterations;
  w.getSolverInfo().m_leastSquaresResidualThreshold = config_.solver_residual_threshold_N2s2;
  w.getDispatchInfo().m_deterministicOverlappingPairs = true;

  const int n = description_.dof();
  bodies_.push_back({description_.base.name, BodyInfo::Kind::kBase, -1, false});
  for (int i = 0; i < n; ++i)
    bodies_.push_back({description_.links[i].name, BodyInfo::Kind::kLink, i, false});

  // Fixed base: Bullet's base frame is the URDF base frame (its mass is irrelevant).
  impl_->arm = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), true, false);
  btMultiBody& arm = *impl_->arm;
  arm.setBaseWorldTransform(bt(config_.base_pose));
  Eigen::Vector3d parent_com = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const LinkDescription& link = description_.links[i];
    const JointDescription& joint = description_.joints[i];
    // Bullet wants the inertia diagonal in the link's COM frame, which keeps the
    // link's orientation: the description's inertia must be diagonal there.
    const Eigen::Matrix3d& inertia = link.inertia_kgm2;
    SEABED_CHECK((inertia - Eigen::Matrix3d(inertia.diagonal().asDiagonal())).norm() <=
           1e-12 * inertia.norm());
    const Eigen::Quaterniond rot_child_in_parent(joint.origin.linear());
    // Bullet: rotParentToThis maps parent-frame vectors into this frame.
    const Eigen::Quaterniond parent_to_this = rot_child_in_parent.conjugate();
    arm.setupRevolute(i, link.mass_kg, bt(Eigen::Vector3d(inertia.diagonal())), i - 1,
                      btQuaternion(parent_to_this.x(), parent_to_this.y(), parent_to_this.z(),
                                   parent_to_this.w()),
                      bt(joint.axis), bt(joint.origin.translation() - parent_com), bt(link.com_m),
                      true);
    impl_->com_in_link.push_back(link.com_m);
    parent_com = link.com_m;
  }
  arm.finalizeMultiDof();
  // No artificial damping or clamping: the drives and contacts are the physics.
  arm.setLinearDamping(0.0);
  arm.setAngularDamping(0.0);
  arm.setUseGyroTerm(true);
  arm.setMaxCoordinateVelocity(1.0e4);
  arm.setMaxAppliedImpulse(1.0e6);
  arm.setHasSelfCollision(false);
  arm.setCanSleep(false);
  w.addMultiBody(&arm);

  const auto add_collider = [&](int link, const LinkDescription& description_link,
                                const Eigen::Vector3d& com) {
    if (description_link.collisions.empty()) {
      impl_->colliders.push_back(nullptr);
      return;
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(&arm, link);
    collider->setCollisionShape(impl_->link_shape(description_link, com));
    apply_material(collider.get(), config_.arm_material);
    collider->setUserIndex(link + 1);
    // The base is static; links collide with everything but the base.
    const int group = link < 0 ? btBroadphaseProxy::StaticFilter : btBroadphaseProxy::DefaultFilter;
    const int mask = link < 0 ? (btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
                              : btBroadphaseProxy::AllFilter;
    w.addCollisionObject(collider.get(), group, mask);
    if (link < 0)
      arm.setBaseCollider(collider.get());
    else
      arm.getLink(link).m_collider = collider.get();
    impl_->colliders.push_back(std::move(collider));
  };
  add_collider(-1, description_.base, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i) add_collider(i, description_.links[i], description_.links[i].com_m);

  for (int i = 0; i < n; ++i) {
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(
        &arm, i, description_.joints[i].lower_rad, description_.joints[i].upper_rad);
    w.addMultiBodyConstraint(limit.get());
    impl_->limits.push_back(std::move(limit));
  }
  JointVector zero = JointVector::Zero(n);
  set_arm_state(zero, zero);
  contacts_.reserve(64 * bodies_.size());  // grown again by add_obstacle
}

World::~World() {
  btMultiBodyDynamicsWorld& w = impl_->world;
  for (auto& [body, constraint] : impl_->grasps) w.removeMultiBodyConstraint(constraint.get());
  for (auto& limit : impl_->limits) w.removeMultiBodyConstraint(limit.get());
  for (auto& body : impl_->rigid) w.removeRigidBody(body.get());
  for (auto& collider : impl_->colliders)
    if (collider) w.removeCollisionObject(collider.get());
  w.removeMultiBody(impl_->arm.get());
}

BodyId World::add_obstacle(const ObstacleSpec& spec) {
  if (find_body(spec.name) >= 0)
    throw InputError("", "world/" + spec.name, "a body of that name exists already");
  Geometry g;
  switch (spec.shape) {
    case ObstacleSpec::Shape::kBox:
      g.kind = Geometry::Kind::kBox;
      g.box_size_m = spec.box_size_m;
      break;
    case ObstacleSpec::Shape::kSphere:
      g.kind = Geometry::Kind::kSphere;
      g.radius_m = spec.radius_m;
      break;
    case ObstacleSpec::Shape::kCylinder:
      g.kind = Geometry::Kind::kCylinder;
      g.radius_m = spec.radius_m;
      g.length_m = spec.length_m;
      break;
    case ObstacleSpec::Shape::kMesh:
      g.kind = Geometry::Kind::kMesh;
      g.mesh_path = spec.mesh_path;
      g.mesh_scale = spec.mesh_scale;
      break;
  }
  btCollisionShape* shape = impl_->primitive(g);
  btVector3 inertia(0, 0, 0);
  if (spec.mass_kg > 0.0) shape->calculateLocalInertia(spec.mass_kg, inertia);
  auto state = std::make_unique<btDefaultMotionState>(bt(spec.pose));
  btRigidBody::btRigidBodyConstructionInfo info(spec.mass_kg, state.get(), shape, inertia);
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  auto body = std::make_unique<btRigidBody>(info);
  apply_material(body.get(), spec.material);
  body->setActivationState(DISABLE_DEACTIVATION);
  if (!spec.gravity) body->setFlags(body->getFlags() | BT_DISABLE_WORLD_GRAVITY);
  const BodyId id = static_cast<BodyId>(bodies_.size());
  body->setUserIndex(id);
  impl_->world.addRigidBody(body.get());
  if (!spec.gravity) body->setGravity(btVector3(0, 0, 0));
  impl_->rigid.push_back(std::move(body));
  impl_->motion_states.push_back(std::move(state));
  bodies_.push_back({spec.name, BodyInfo::Kind::kObstacle, -1, spec.mass_kg > 0.0});
  contacts_.reserve(64 * bodies_.size());
  return id;
}

BodyId World::find_body(const std::string& name) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == name) return static_cast<BodyId>(i);
  return -1;
}

void World::set_arm_state(const JointVector& q, const JointVector& q_dot) {
  btMultiBody& arm = *impl_->arm;
  for (int i = 0; i < dof(); ++i) {
    arm.setJointPos(i, q(i));
    arm.setJointVel(i, q_dot(i));
  }
  arm.forwardKinematics(impl_->scratch_q, impl_->scratch_m);
  arm.updateCollisionObjectWorldTransforms(impl_->scratch_q, impl_->scratch_m);
}

void World::arm_state(JointVector* q, JointVector* q_dot) const {
  const btMultiBody& arm = *impl_->arm;
  q->resize(dof());
  q_dot->resize(dof());
  for (int i = 0; i < dof(); ++i) {
    (*q)(i) = arm.getJointPos(i);
    (*q_dot)(i) = arm.getJointVel(i);
  }
}

void World::add_joint_torques(const JointVector& tau_Nm) {
  for (int i = 0; i < dof(); ++i) impl_->arm->addJointTorque(i, tau_Nm(i));
}

void World::add_body_force(BodyId body, const Eigen::Vector3d& force_world_N,
                           const Eigen::Vector3d& point_in_body_m) {
  SEABED_CHECK(body >= 0 && body < static_cast<BodyId>(bodies_.size()));
  const BodyInfo& info = bodies_[body];
  if (info.kind == BodyInfo::Kind::kLink) {
    btMultiBody& arm = *impl_->arm;
    const int i = info.link_index;
    const Eigen::Isometry3d com_pose = eig(impl_->com_frame(i));
    const Eigen::Vector3d arm_lever =
        com_pose.linear() * (point_in_body_m - impl_->com_in_link[i]);
    arm.addLinkForce(i, bt(force_world_N));
    arm.addLinkTorque(i, bt(arm_lever.cross(force_world_N)));
  } else if (info.kind == BodyInfo::Kind::kObstacle && info.dynamic) {
    btRigidBody& rigid = *impl_->rigid[body - 1 - dof()];
    const Eigen::Vector3d lever =
        eig(rigid.getWorldTransform().getBasis()) * point_in_body_m;
    rigid.applyForce(bt(force_world_N), bt(lever));
  }
}

void World::step(double dt_s) {
  btMultiBodyDynamicsWorld& w = impl_->world;
  // maxSubSteps = 0: exactly one step of dt, no interpolation.
  w.stepSimulation(dt_s, 0, dt_s);
  contacts_.clear();
  const int manifolds = impl_->dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = impl_->dispatcher.getManifoldByIndexInternal(m);
    const BodyId a = manifold->getBody0()->getUserIndex();
    const BodyId b = manifold->getBody1()->getUserIndex();
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& point = manifold->getContactPoint(p);
      if (point.getDistance() > 0.0 && point.getAppliedImpulse() == 0.0) continue;
      ContactPoint c;
      c.body_a = a;
      c.body_b = b;
      c.position_m = eig(point.getPositionWorldOnB());
      c.normal = eig(point.m_normalWorldOnB);
      c.normal_force_N = point.getAppliedImpulse() / dt_s;
      c.force_on_a_N = c.normal * c.normal_force_N +
                       eig(point.m_lateralFrictionDir1) * (point.m_appliedImpulseLateral1 / dt_s) +
                       eig(point.m_lateralFrictionDir2) * (point.m_appliedImpulseLateral2 / dt_s);
      c.penetration_m = -point.getDistance();
      if (contacts_.size() < contacts_.capacity()) contacts_.push_back(c);
    }
  }
}

bool World::any_pair_within(double margin_m) {
  std::vector<btCollisionObject*>& objects = impl_->near_candidates;
  objects.clear();
  for (const auto& collider : impl_->colliders)
    if (collider) objects.push_back(collider.get());
  for (const auto& body : impl_->rigid) objects.push_back(body.get());
  const btVector3 grow(margin_m, margin_m, margin_m);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    btCollisionObject* a = objects[i];
    const btBroadphaseProxy* pa = a->getBroadphaseHandle();
    btVector3 a_min, a_max;
    a->getCollisionShape()->getAabb(a->getWorldTransform(), a_min, a_max);
    a_min -= grow;
    a_max += grow;
    for (std::size_t j = i + 1; j < objects.size(); ++j) {
      btCollisionObject* b = objects[j];
      const btBroadphaseProxy* pb = b->getBroadphaseHandle();
      if ((pa->m_collisionFilterGroup & pb->m_collisionFilterMask) == 0 ||
          (pb->m_collisionFilterGroup & pa->m_collisionFilterMask) == 0)
        continue;
      if (a->isStaticOrKinematicObject() && b->isStaticOrKinematicObject()) continue;
      if (!impl_->dispatcher.needsCollision(a, b)) continue;
      btVector3 b_min, b_max;
      b->getCollisionShape()->getAabb(b->getWorldTransform(), b_min, b_max);
      if (!TestAabbAgainstAabb2(a_min, a_max, b_min, b_max)) continue;
      NearerThan nearer(margin_m);
      impl_->world.contactPairTest(a, b, nearer);
      if (nearer.found) return true;
    }
  }
  return false;
}

double World::arm_point_speed_bound() const {
  const btMultiBody& arm = *impl_->arm;
  // Bounding spheres (world centre, radius) of the bodies the arm moves, by link.
  const auto sphere = [](const btCollisionObject& object, btVector3* centre, btScalar* radius) {
    btVector3 local;
    object.getCollisionShape()->getBoundingSphere(local, *radius);
    *centre = object.getWorldTransform() * local;
  };
  double bound = 0.0;
  for (int i = 0; i < dof(); ++i) {
    const double speed = std::abs(arm.getJointVel(i));
    if (speed == 0.0) continue;
    const btVector3 axis_point = bt(link_pose(i).translation());
    double reach = 0.0;
    for (int j = i; j < dof(); ++j) {
      const btMultiBodyLinkCollider* collider = impl_->colliders[1 + j].get();
      if (collider == nullptr) continue;
      btVector3 centre;
      btScalar radius;
      sphere(*collider, &centre, &radius);
      reach = std::max(reach, static_cast<double>((centre - axis_point).length() + radius));
    }
    for (const auto& [body, constraint] : impl_->grasps) {
      btVector3 centre;
      btScalar radius;
      sphere(*impl_->rigid[body - 1 - dof()], &centre, &radius);
      reach = std::max(reach, static_cast<double>((centre - axis_point).length() + radius));
    }
    bound += speed * reach;
  }
  return bound;
}

double World::obstacle_point_speed_bound() const {
  double bound = 0.0;
  for (const auto& body : impl_->rigid) {
    if (body->getInvMass() == 0.0) continue;
    btVector3 centre;
    btScalar radius;
    body->getCollisionShape()->getBoundingSphere(centre, radius);
    bound = std::max(bound, static_cast<double>(body->getLinearVelocity().length() +
                                                body->getAngularVelocity().length() *
                                                    (centre.length() + radius)));
  }
  return bound;
}

bool World::grasp(BodyId body) {
  if (body <= dof() || body >= static_cast<BodyId>(bodies_.size())) return false;
  if (!bodies_[body].dynamic || impl_->grasps.contains(body)) return false;
  btMultiBody& arm = *impl_->arm;
  btRigidBody& rigid = *impl_->rigid[body - 1 - dof()];
  const int last = dof() - 1;
  const btTransform link_com = impl_->com_frame(last);
  const btTransform object = rigid.getWorldTransform();
  // Pivot at the object's centre, frames that keep the present relative pose.
  const btTransform object_in_link = link_com.inverse() * object;
  auto constraint = std::make_unique<btMultiBodyFixedConstraint>(
      &arm, last, &rigid, object_in_link.getOrigin(), btVector3(0, 0, 0),
      object_in_link.getBasis(), btMatrix3x3::getIdentity());
  constraint->setMaxAppliedImpulse(1.0e6);
  impl_->world.addMultiBodyConstraint(constraint.get());
  // Held in the gripper: no contacts between the object and the hand.
  if (btMultiBodyLinkCollider* hand = arm.getLink(last).m_collider) {
    rigid.setIgnoreCollisionCheck(hand, true);
    hand->setIgnoreCollisionCheck(&rigid, true);
  }
  impl_->grasps[body] = std::move(constraint);
  return true;
}

bool World::release(BodyId body) {
  auto it = impl_->grasps.find(body);
  if (it == impl_->grasps.end()) return false;
  impl_->world.removeMultiBodyConstraint(it->second.get());
  impl_->grasps.erase(it);
  btRigidBody& rigid = *impl_->rigid[body - 1 - dof()];
  if (btMultiBodyLinkCollider* hand = impl_->arm->getLink(dof() - 1).m_collider) {
    rigid.setIgnoreCollisionCheck(hand, false);
    hand->setIgnoreCollisionCheck(&rigid, false);
  }
  return true;
}

bool World::is_grasped(BodyId body) const { return impl_->grasps.contains(body); }

Eigen::Isometry3d World::link_pose(int link_index) const {
  Eigen::Isometry3d pose = eig(impl_->com_frame(link_index));
  pose.translation() -= pose.linear() * impl_->com_in_link[link_index];
  return pose;
}

Eigen::Isometry3d World::tool_pose() const {
  return link_pose(dof() - 1) * description_.tool_in_last_link;
}

Eigen::Isometry3d World::body_pose(BodyId body) const {
  const BodyInfo& info = bodies_.at(body);
  switch (info.kind) {
    case BodyInfo::Kind::kBase:
      return config_.base_pose;
    case BodyInfo::Kind::kLink:
      return link_pose(info.link_index);
    case BodyInfo::Kind::kObstacle:
      return eig(impl_->rigid[body - 1 - dof()]->getWorldTransform());
  }
  return Eigen::Isometry3d::Identity();
}

Eigen::Vector3d World::body_linear_velocity(BodyId body) const {
  const BodyInfo& info = bodies_.at(body);
  if (info.kind == BodyInfo::Kind::kObstacle)
    return eig(impl_->rigid[body - 1 - dof()]->getLinearVelocity());
  if (info.kind == BodyInfo::Kind::kLink) {
    // Velocity of the link origin, from the joint velocities.
    const btMultiBody& arm = *impl_->arm;
    const Eigen::Vector3d origin = link_pose(info.link_index).translation();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 0; i <= info.link_index; ++i) {
      const Eigen::Isometry3d joint = link_pose(i);
      const Eigen::Vector3d axis = joint.linear() * description_.joints[i].axis;
      v += arm.getJointVel(i) * axis.cross(origin - joint.translation());
    }
    return v;
  }
  return Eigen::Vector3d::Zero();
}

Eigen::Vector3d World::point_velocity(BodyId body, const Eigen::Vector3d& point_world_m) const {
  const BodyInfo& info = bodies_.at(body);
  if (info.kind == BodyInfo::Kind::kObstacle) {
    const btRigidBody& rigid = *impl_->rigid[body - 1 - dof()];
    return eig(rigid.getVelocityInLocalPoint(bt(point_world_m) - rigid.getCenterOfMassPosition()));
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (info.kind == BodyInfo::Kind::kLink) {
    const btMultiBody& arm = *impl_->arm;
    for (int i = 0; i <= info.link_index; ++i) {
      const Eigen::Isometry3d joint = link_pose(i);
      const Eigen::Vector3d axis = joint.linear() * description_.joints[i].axis;
      v += arm.getJointVel(i) * axis.cross(point_world_m - joint.translation());
    }
  }
  return v;
}

void World::set_body_linear_velocity(BodyId body, const Eigen::Vector3d& v_m_per_s) {
  const BodyInfo& info = bodies_.at(body);
  SEABED_CHECK(info.kind == BodyInfo::Kind::kObstacle && info.dynamic);
  impl_->rigid[body - 1 - dof()]->setLinearVelocity(bt(v_m_per_s));
}

double World::body_mass_kg(BodyId body) const {
  const BodyInfo& info = bodies_.at(body);
  if (info.kind == BodyInfo::Kind::kLink) return description_.links[info.link_index].mass_kg;
  if (info.kind == BodyInfo::Kind::kObstacle) {
    const btRigidBody& rigid = *impl_->rigid[body - 1 - dof()];
    return rigid.getInvMass() > 0.0 ? 1.0 / rigid.getInvMass() : 0.0;
  }
  return 0.0;
}

Eigen::Matrix3d World::body_inertia_kgm2(BodyId body) const {
  const BodyInfo& info = bodies_.at(body);
  SEABED_CHECK(info.kind == BodyInfo::Kind::kObstacle);
  const btRigidBody& rigid = *impl_->rigid[body - 1 - dof()];
  if (rigid.getInvMass() == 0.0) return Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d r = eig(rigid.getWorldTransform()).linear();
  const btVector3 local = rigid.getLocalInertia();
  return r * Eigen::Vector3d(local.x(), local.y(), local.z()).asDiagonal() * r.transpose();
}

double World::kinetic_energy_J() const {
  double energy = 0.0;
  const btMultiBody& arm = *impl_->arm;
  for (int j = 0; j < dof(); ++j) {
    const Eigen::Isometry3d com = eig(impl_->com_frame(j));
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
    for (int i = 0; i <= j; ++i) {
      const Eigen::Isometry3d joint = link_pose(i);
      const Eigen::Vector3d axis = joint.linear() * description_.joints[i].axis;
      omega += arm.getJointVel(i) * axis;
      v += arm.getJointVel(i) * axis.cross(com.translation() - joint.translation());
    }
    const LinkDescription& link = description_.links[j];
    const Eigen::Matrix3d inertia = com.linear() * link.inertia_kgm2 * com.linear().transpose();
    energy += 0.5 * link.mass_kg * v.squaredNorm() + 0.5 * omega.dot(inertia * omega);
  }
  for (const auto& body : impl_->rigid) {
    if (body->getInvMass() == 0.0) continue;
    const btVector3 v = body->getLinearVelocity();
    const btVector3 omega = body->getAngularVelocity();
    const btMatrix3x3 inertia_world = body->getWorldTransform().getBasis() *
                                      btMatrix3x3::getIdentity().scaled(
                                          body->getLocalInertia()) *
                                      body->getWorldTransform().getBasis().transpose();
    energy += 0.5 * v.dot(v) / body->getInvMass() + 0.5 * omega.dot(inertia_world * omega);
  }
  return energy;
}

double World::potential_energy_J() const {
  const Eigen::Vector3d g = config_.gravity_m_per_s2;
  double energy = 0.0;
  const btMultiBody& arm = *impl_->arm;
  for (int i = 0; i < dof(); ++i)
    energy -= arm.getLinkMass(i) * g.dot(eig(impl_->com_frame(i).getOrigin()));
  for (const auto& body : impl_->rigid) {
    if (body->getInvMass() == 0.0) continue;
    energy -= g.dot(eig(body->getCenterOfMassPosition())) / body->getInvMass();
  }
  return energy;
}

void World::gravity_torques(JointVector* g) const {
  const int n = dof();
  g->setZero(n);
  const btMultiBody& arm = *impl_->arm;
  const Eigen::Vector3d gravity = config_.gravity_m_per_s2;
  // Point masses the arm carries: link COMs and grasped bodies.
  const auto add_mass = [&](int link, double mass, const Eigen::Vector3d& com) {
    for (int i = 0; i <= link; ++i) {
      const Eigen::Isometry3d joint = link_pose(i);
      const Eigen::Vector3d axis = joint.linear() * description_.joints[i].axis;
      (*g)(i) -= (axis.cross(com - joint.translation())).dot(mass * gravity);
    }
  };
  for (int j = 0; j < n; ++j)
    add_mass(j, arm.getLinkMass(j), eig(impl_->com_frame(j).getOrigin()));
  for (const auto& [body, constraint] : impl_->grasps) {
    const btRigidBody& rigid = *impl_->rigid[body - 1 - n];
    add_mass(n - 1, 1.0 / rigid.getInvMass(), eig(rigid.getCenterOfMassPosition()));
  }
}

btMultiBody& World::arm() { return *impl_->arm; }
btMultiBodyDynamicsWorld& World::bullet() { return impl_->world; }

}  // namespace seabed
