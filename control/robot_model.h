#pragma once
// The controller's rigid-body model of the arm, through orocos-kdl: the terms of
// the joint-space dynamics
//   M(q) q_dd + C(q, q_dot) q_dot + G(q) = tau          (paper eq. 1 uses M, C, g)
// plus the forward kinematics and the tool Jacobian. It is built from a robot
// description, which the controller may have perturbed (model errors); it
// never sees the plant.
//
// Sign convention: tau is the torque the actuators apply to the links, so G(q)
// is the torque the actuators must supply to hold the arm still at q (KDL's
// ChainDynParam::JntToGravity returns exactly this: inverse dynamics at zero
// velocity and acceleration, with the base accelerating at -gravity). For the
// arm tipped forward about +y, gravity pulls it further about +y and G < 0.
//
// Preconditions: the description was validated by load_robot_description; every
// q and q_dot has dof() entries.
//
// The control-rate methods never allocate: KDL's solvers and all their scratch
// arrays are made in the constructor. They are logically const, but KDL's
// solvers (and even KDL::Joint::pose, which caches its last angle) write to
// internal scratch, so a RobotModel is NOT thread-safe: one model per thread.

#include <Eigen/Geometry>

#include <memory>

#include "description/joint_vector.h"
#include "description/robot_description.h"

namespace seabed {

struct RobotModelParams {
  Eigen::Vector3d gravity_m_per_s2 = {0.0, 0.0, -9.81};  // in the base frame
};

// 6 x dof: rows linear (m/s), then angular (rad/s) velocity, per unit joint rate.
using ToolJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;
// 3 x dof: the linear velocity (m/s) of a point, per unit joint rate.
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof>;

class RobotModel;

// The arm's effective mass at a point along a unit direction u [kg]:
//   m_u = (u^T J M^-1 J^T u)^-1       (Khatib 1995; ISO/TS 15066 Annex A's m_R)
// with M the joint-space inertia and J the point's linear Jacobian. A
// direction the point cannot move in (u^T J M^-1 J^T u = 0) has infinite mass.
// Preconditions: M symmetric positive definite, |u| = 1. Does not allocate.
double effective_mass_kg(const JointMatrix& mass, const PointJacobian& jacobian,
                         const Eigen::Vector3d& direction);

class RobotModel {
 public:
  // One KDL segment per revolute joint (a RotAxis joint at the joint origin with
  // the description's axis; the link's mass, COM and rotational inertia about
  // the COM in link axes), then a fixed segment to the tool frame. The base
  // link's inertia is irrelevant: it is fixed to the world.
  explicit RobotModel(const RobotDescription& description, const RobotModelParams& params = {});
  ~RobotModel();
  // KDL's solvers hold references to the chain, so both live behind one pointer:
  // a model can be moved (a moved-from model may only be destroyed or assigned),
  // not copied (build another from the description).
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  int dof() const { return dof_; }
  const RobotModelParams& params() const { return params_; }

  // Generalised gravity force G(q) [Nm], the holding torque (see above).
  void gravity(const JointVector& q, JointVector* g) const;

  // Joint-space inertia matrix M(q) [kg m^2], symmetric positive definite.
  void mass_matrix(const JointVector& q, JointMatrix* m) const;

  // Coriolis and centrifugal torque C(q, q_dot) q_dot [Nm].
  void coriolis(const JointVector& q, const JointVector& q_dot, JointVector* c) const;

  // C(q, q_dot) q_dot + G(q) [Nm] in one pass: the inverse dynamics at zero
  // acceleration (one recursive Newton-Euler pass instead of the two of
  // coriolis() and gravity(); equal to their sum up to rounding).
  void bias_torque(const JointVector& q, const JointVector& q_dot, JointVector* n) const;

  // C(q, q_dot)^T q_dot [Nm], for the momentum observer (docs/controllers.md),
  // with C from the Christoffel symbols of M, for which Mdot = C + C^T:
  //   C^T q_dot = Mdot(q, q_dot) q_dot - C(q, q_dot) q_dot.
  // Mdot is the derivative of M along q_dot, by a central difference over a
  // joint-space step of kMassDerivativeStep_rad in the direction of q_dot:
  //   Mdot ~ |q_dot| (M(q + h u) - M(q - h u)) / (2 h),  u = q_dot / |q_dot|.
  // With h = kMassDerivativeStep_rad, the truncation error h^2/6 |d^3M/ds^3| and
  // the rounding error eps |M| / h are each ~1e-11 |M| (M is trigonometric in
  // q), so the result is off by ~1e-10 |M| |q_dot|^2: ~1e-9 Nm for the BioRob
  // with every joint at its 3 rad/s limit (2e-10 Nm measured). Costs two extra
  // mass matrices and one Coriolis vector.
  void coriolis_transpose_times_velocity(const JointVector& q, const JointVector& q_dot,
                                         JointVector* out) const;
  static constexpr double kMassDerivativeStep_rad = 1e-5;

  // The tool frame in the base frame.
  Eigen::Isometry3d tool_pose(const JointVector& q) const;

  // Geometric Jacobian of the tool point: linear rows (m/s), then angular rows
  // (rad/s), both in base frame axes, reference point the tool point.
  void tool_jacobian(const JointVector& q, ToolJacobian* jacobian) const;

  // Both of the above from one forward pass over the chain (KDL's position
  // kinematics, keeping every segment's frame): column i is the revolute
  // joint's twist, [z_i x (p_tool - o_i); z_i], with the axis z_i and a point
  // o_i on it in the base frame. The pose is bitwise tool_pose()'s; the
  // Jacobian equals tool_jacobian()'s up to rounding (tested).
  void tool_kinematics(const JointVector& q, Eigen::Isometry3d* pose, ToolJacobian* jacobian) const;

  // Frame of links[link_index] (the child frame of joints[link_index], whose
  // origin lies on that joint's axis) in the base frame; 0 <= link_index < dof().
  Eigen::Isometry3d link_pose(const JointVector& q, int link_index) const;

  // Linear Jacobian of a point fixed to links[link_index], given where it is
  // at q [m, base frame]: column i is z_i x (p - o_i) for the joints that move
  // the link (i <= link_index), zero for the others. KDL's Jacobian of the
  // link frame with its reference point moved to p.
  void point_jacobian(const JointVector& q, int link_index, const Eigen::Vector3d& point_m,
                      PointJacobian* jacobian) const;

 private:
  struct Kdl;  // chain, solvers and preallocated scratch

  int dof_ = 0;
  RobotModelParams params_;
  std::unique_ptr<Kdl> kdl_;
};

}  // namespace seabed
