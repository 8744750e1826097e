#pragma once
// The robot description: the rigid-body chain from a URDF (parsed by urdfdom)
// and the series-elastic drive train from the data file beside it
// (`<urdf stem>.drives.json`). Immutable once loaded; both the plant and the
// controller's model are built from it (the controller then perturbs its copy).
//
// Supported structure: a serial chain from the root link through revolute
// joints, optionally ending in fixed joints to massless frames (the tool
// frame). Every revolute joint is series-elastic and must have drive data.

#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <vector>

#include "description/joint_vector.h"

namespace seabed {

// A collision or visual shape, in the frame of the link that owns it.
struct Geometry {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  Kind kind = Kind::kBox;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // shape frame in link frame
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();      // full edge lengths
  double radius_m = 0.0;                                     // cylinder, sphere
  double length_m = 0.0;                                     // cylinder, along shape z
  std::filesystem::path mesh_path;                           // absolute, resolved
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
};

struct LinkDescription {
  std::string name;
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();               // in link frame
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();        // about the COM, link axes
  std::vector<Geometry> collisions;
  std::vector<Geometry> visuals;
};

// Static friction of a drive, reflected to the joint side:
//   tau_f = sign(v) [F_c + (F_s - F_c) exp(-(v/v_s)^2) + mu |tau_el|] + F_v v.
struct FrictionParams {
  double coulomb_Nm = 0.0;
  double static_Nm = 0.0;               // breakaway torque, >= coulomb_Nm
  double viscous_Nms_per_rad = 0.0;
  double stribeck_velocity_rad_per_s = 0.05;
  double load_coefficient = 0.0;        // load-dependent part per Nm of |tau_el|
};

// One series-elastic drive: motor, gear n_g, tendon n_t = R/r, pulley springs
// k1 = k2 at radius R_s (k_e = R_s^2 (k1 + k2), paper eq. 3). Inertia, friction
// and torque limit are reflected to the joint side through n_g n_t.
struct DriveDescription {
  std::string joint;
  double spring_k1_N_per_m = 0.0;
  double spring_k2_N_per_m = 0.0;
  double spring_radius_m = 0.0;
  double stiffness_Nm_per_rad = 0.0;    // k_e, derived from k1, k2, R_s
  double damping_Nms_per_rad = 0.0;     // d of the spring law
  double gear_ratio = 1.0;              // n_g
  double tendon_ratio = 1.0;            // n_t
  double rotor_inertia_reflected_kgm2 = 0.0;
  FrictionParams friction;
  double torque_limit_reflected_Nm = 0.0;
  int motor_encoder_counts_per_rev = 0; // at the motor shaft, after quadrature
  int joint_encoder_counts_per_rev = 0; // absolute, at the joint

  // Motor shaft to joint side: theta_reflected = theta_motor / reduction().
  double reduction() const { return gear_ratio * tendon_ratio; }
};

struct JointDescription {
  std::string name;
  std::string parent_link;
  std::string child_link;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in parent frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in child frame
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double velocity_limit_rad_per_s = 0.0;
};

struct RobotDescription {
  std::filesystem::path urdf_path;
  std::filesystem::path drives_path;
  std::string name;
  LinkDescription base;                 // fixed to the world
  std::vector<LinkDescription> links;   // links[i] is moved by joints[i]
  std::vector<JointDescription> joints; // revolute, root to tip
  std::vector<DriveDescription> drives; // drives[i] actuates joints[i]
  // Tendon coupling: spring deflections are
  // delta = J_t q - phi, phi the motor positions reflected through n_g n_t.
  // Unit lower triangular: distal tendons run over proximal pulleys.
  JointMatrix tendon_coupling;
  // The tool centre point: a point fixed in the last link.
  std::string tool_frame;
  Eigen::Isometry3d tool_in_last_link = Eigen::Isometry3d::Identity();

  int dof() const { return static_cast<int>(joints.size()); }
  JointVector stiffness() const;       // k_e per drive
  JointVector damping() const;         // d per drive
  JointVector reduction() const;       // n_g n_t per drive
  JointVector torque_limits() const;   // reflected, per drive
};

// Parses and validates `urdf_path` and `<stem>.drives.json` beside it. Throws
// InputError naming the file, the element and the problem for a missing or
// malformed file, a missing link, a non-positive mass, an inertia that is not
// symmetric positive definite or violates the triangle inequality, an
// unsupported joint type or topology, drive data for an unknown joint or a
// joint without drive data, and out-of-range drive parameters.
RobotDescription load_robot_description(const std::filesystem::path& urdf_path);

// Path of the drive data file that belongs to a URDF.
std::filesystem::path drives_path_for(const std::filesystem::path& urdf_path);

}  // namespace seabed
