#pragma once
// The Bullet world of the plant (double precision, btMultiBodyDynamicsWorld):
// the arm as a fixed-base btMultiBody built from the robot description,
// obstacles (box, sphere, cylinder, mesh; fixed or free), payloads that a grasp
// (a fixed constraint at the last link) takes and a release lets go, and the
// contacts read back from Bullet's manifolds. This is the truth: only ground
// truth consumers (metrics, recorder, viewer, tests) read it.
//
// Frames: world z up; the robot's base frame sits at `WorldConfig::base_pose`.
// Link poses are URDF link frames (at the joint), not Bullet's COM frames.

#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "description/robot_description.h"

class btMultiBody;
class btMultiBodyDynamicsWorld;

namespace seabed {

struct ContactMaterial {
  double friction = 0.8;
  double restitution = 0.0;
  // Compliance of the contact (a spring-damper in the normal direction, Bullet's
  // contact stiffness and damping). Zero stiffness: Bullet's rigid contact.
  double stiffness_N_per_m = 1.0e5;
  double damping_Ns_per_m = 50.0;
};

struct ObstacleSpec {
  enum class Shape { kBox, kSphere, kCylinder, kMesh };
  std::string name;
  Shape shape = Shape::kBox;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // shape centre in world
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();    // full edge lengths
  double radius_m = 0.0;                                   // sphere, cylinder
  double length_m = 0.0;                                   // cylinder, along its z
  std::filesystem::path mesh_path;                         // convex hull of the mesh
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  double mass_kg = 0.0;                                    // 0: fixed in the world
  bool gravity = true;                                     // false: a free body that floats
  ContactMaterial material;
};

struct WorldConfig {
  Eigen::Vector3d gravity_m_per_s2 = Eigen::Vector3d(0.0, 0.0, -9.81);
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();
  ContactMaterial arm_material{0.8, 0.0, 0.0, 0.0};  // rigid; obstacles carry the compliance
  int solver_iterations = 50;
  // Bullet's early exit (btContactSolverInfo::m_leastSquaresResidualThreshold):
  // the solver stops before solver_iterations once the sum of the squared
  // impulse changes of an iteration is at most this [(N s)^2]. 0: never early
  // (Bullet's default; every iteration runs unless the residual is exactly 0).
  // 1e-18: an impulse change of 1e-9 N s, 8 uN over a 1/8000 s substep. A held
  // contact costs half the time, and every impact peak is the one of all 50
  // iterations (docs/performance.md, "Bullet's solver", has the scan it was
  // chosen from).
  double solver_residual_threshold_N2s2 = 1e-18;
};

using BodyId = int;

struct BodyInfo {
  enum class Kind { kBase, kLink, kObstacle };
  std::string name;
  Kind kind = Kind::kObstacle;
  int link_index = -1;   // for kLink: the joint index that moves it
  bool dynamic = false;  // free obstacles and payloads
};

// One contact point of the last step. The force is what body A receives
// (body B receives its opposite), from the impulses Bullet applied.
struct ContactPoint {
  BodyId body_a = -1;
  BodyId body_b = -1;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();     // on body B, world
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();         // world, from B towards A
  Eigen::Vector3d force_on_a_N = Eigen::Vector3d::Zero();   // world, normal + friction
  double normal_force_N = 0.0;
  double penetration_m = 0.0;                               // >= 0 when overlapping
};

class World {
 public:
  World(const RobotDescription& description, const WorldConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const RobotDescription& description() const { return description_; }
  const WorldConfig& config() const { return config_; }
  int dof() const { return description_.dof(); }

  BodyId add_obstacle(const ObstacleSpec& spec);
  const std::vector<BodyInfo>& bodies() const { return bodies_; }
  // -1 when no body has that name.
  BodyId find_body(const std::string& name) const;
  BodyId link_body(int link_index) const { return 1 + link_index; }

  // Puts the arm at q with velocity q_dot (and updates its collision shapes).
  void set_arm_state(const JointVector& q, const JointVector& q_dot);
  void arm_state(JointVector* q, JointVector* q_dot) const;

  // Torques on the arm's joints for the next step only [Nm].
  void add_joint_torques(const JointVector& tau_Nm);
  // A force [N] at a point fixed in a body (in that body's link/shape frame),
  // for the next step only.
  void add_body_force(BodyId body, const Eigen::Vector3d& force_world_N,
                      const Eigen::Vector3d& point_in_body_m);

  // Advances the world by dt and reads the contacts back.
  void step(double dt_s);
  const std::vector<ContactPoint>& contacts() const { return contacts_; }

  // Whether some pair of bodies that can collide is nearer than margin_m now
  // (touching or overlapping included): the pairs Bullet's own filters would
  // collide (broadphase group and mask, the dispatcher's needsCollision: no
  // link against its own arm, no grasped body against the hand, no fixed body
  // against a fixed one) whose bounding boxes grown by the margin overlap, then
  // Bullet's closest-point query (btCollisionWorld::contactPairTest with
  // margin_m as its distance threshold). The adaptive substeps' test
  // (PlantConfig::adaptive_substeps). The list of candidates is reused; the
  // query's collision algorithm and manifold come from Bullet's pools.
  bool any_pair_within(double margin_m);
  // An upper bound on the speed of any material point of the arm (grasped
  // bodies included) from the joint velocities now [m/s]: sum over the joints
  // of |q_dot_i| times the distance from joint i's axis point to the farthest
  // point of the bodies it moves (their bounding spheres).
  double arm_point_speed_bound() const;
  // The same for the dynamic obstacles: the largest |v| + |omega| r over them,
  // r their bounding sphere's radius [m/s]; 0 with none.
  double obstacle_point_speed_bound() const;

  // Grasp: fixes a dynamic body to the last link where it is now. Returns false
  // when the body is not dynamic or already grasped.
  bool grasp(BodyId body);
  bool release(BodyId body);
  bool is_grasped(BodyId body) const;

  Eigen::Isometry3d body_pose(BodyId body) const;
  Eigen::Vector3d body_linear_velocity(BodyId body) const;
  // Velocity of the material point of a body now at `point_world_m` [m/s].
  Eigen::Vector3d point_velocity(BodyId body, const Eigen::Vector3d& point_world_m) const;
  // Sets a dynamic obstacle's linear velocity (tests, scripted launches).
  void set_body_linear_velocity(BodyId body, const Eigen::Vector3d& v_m_per_s);
  Eigen::Isometry3d link_pose(int link_index) const;       // URDF link frame
  Eigen::Isometry3d tool_pose() const;
  double body_mass_kg(BodyId body) const;
  // Rotational inertia of an obstacle about its centre of mass (its pose's
  // origin), in world axes [kg m^2]; zero for a fixed one.
  Eigen::Matrix3d body_inertia_kgm2(BodyId body) const;

  // Energies of the rigid bodies (arm links and dynamic obstacles) [J];
  // potential energy relative to the world origin.
  double kinetic_energy_J() const;
  double potential_energy_J() const;

  // Generalised gravity torque on the arm's joints at the current pose,
  // including grasped bodies: g_i = -sum_j m_j g . (a_i x (c_j - p_i)), so that
  // holding the arm still takes joint torques equal to g. From the link poses
  // (not from any dynamics library).
  void gravity_torques(JointVector* g) const;

  btMultiBody& arm();
  btMultiBodyDynamicsWorld& bullet();

 private:
  struct Impl;
  RobotDescription description_;
  WorldConfig config_;
  std::vector<BodyInfo> bodies_;
  std::vector<ContactPoint> contacts_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seabed
