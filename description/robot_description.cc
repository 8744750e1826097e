#include "description/robot_description.h"

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "description/input_error.h"
#include "description/json_input.h"
#include "description/user_file.h"

namespace seabed {
namespace {

using nlohmann::json;

// Physical lower bounds of the description's positive quantities, not just
// "> 0": a link of 1e-300 kg validated and then diverged in the first period.
// 1 g next to links of about 1 kg; 1e-9 kg m^2, a 1 g bead of 1 mm radius;
// 0.1 mm for a collision shape; 1e-3 rad/s for a velocity limit (0.06 deg/s).
constexpr double kMinLinkMass_kg = 1e-3;
constexpr double kMinPrincipalInertia_kgm2 = 1e-9;
constexpr double kMinShapeLength_m = 1e-4;
constexpr double kMinVelocityLimit_rad_per_s = 1e-3;
constexpr double kMinSpringConstant_N_per_m = 1.0;

// Finite and not subnormal (1e-320 is a typo or a unit error, never a value).
bool normal_or_zero(double x) { return std::isfinite(x) && std::fpclassify(x) != FP_SUBNORMAL; }

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  iso.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                    pose.rotation.z)
                     .normalized()
                     .toRotationMatrix();
  return iso;
}

class UrdfReader {
 public:
  explicit UrdfReader(std::filesystem::path urdf_path) : path_(std::move(urdf_path)) {}

  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw InputError(path_.string(), element, problem);
  }

  void check_pose(const urdf::Pose& pose, const std::string& element) const {
    const double values[] = {pose.position.x, pose.position.y, pose.position.z,
                             pose.rotation.x, pose.rotation.y, pose.rotation.z, pose.rotation.w};
    for (const double v : values)
      if (!normal_or_zero(v)) fail(element + "/origin", "expected finite numbers, 0 or at least 2.2e-308 in magnitude");
  }

  Geometry geometry(const urdf::GeometrySharedPtr& geometry, const urdf::Pose& origin,
                    const std::string& element) const {
    if (!geometry) fail(element, "has no <geometry>");
    Geometry out;
    out.origin = to_isometry(origin);
    switch (geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& box = dynamic_cast<const urdf::Box&>(*geometry);
        out.kind = Geometry::Kind::kBox;
        out.box_size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
        if ((out.box_size_m.array() < kMinShapeLength_m).any() || !out.box_size_m.allFinite())
          fail(element + "/box", "size must be three lengths of at least 0.0001 m");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = dynamic_cast<const urdf::Cylinder&>(*geometry);
        out.kind = Geometry::Kind::kCylinder;
        out.radius_m = cylinder.radius;
        out.length_m = cylinder.length;
        if (!(out.radius_m >= kMinShapeLength_m) || !(out.length_m >= kMinShapeLength_m) ||
            !std::isfinite(out.radius_m + out.length_m))
          fail(element + "/cylinder", "radius and length must be at least 0.0001 m");
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sphere = dynamic_cast<const urdf::Sphere&>(*geometry);
        out.kind = Geometry::Kind::kSphere;
        out.radius_m = sphere.radius;
        if (!(out.radius_m >= kMinShapeLength_m) || !std::isfinite(out.radius_m))
          fail(element + "/sphere", "radius must be at least 0.0001 m");
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& mesh = dynamic_cast<const urdf::Mesh&>(*geometry);
        out.kind = Geometry::Kind::kMesh;
        std::string name = mesh.filename;
        if (name.rfind("package://", 0) == 0 || name.rfind("file://", 0) == 0)
          fail(element + "/mesh", "filename '" + name +
                                      "' must be a path relative to the URDF's folder");
        out.mesh_path = path_.parent_path() / name;
        if (const std::string problem = user_file_problem(out.mesh_path); !problem.empty())
          fail(element + "/mesh", "mesh file '" + out.mesh_path.string() + "' " +
                                      (user_file_missing(out.mesh_path) ? "does not exist" : problem));
        out.mesh_scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
        if ((out.mesh_scale.array() < 1e-3).any() || !out.mesh_scale.allFinite())
          fail(element + "/mesh", "scale must be at least 0.001 (a metre mesh down to a millimetre one)");
        break;
      }
      default:
        fail(element, "unsupported geometry type");
    }
    return out;
  }

  LinkDescription link(const urdf::Link& link, bool needs_mass) const {
    const std::string element = "link '" + link.name + "'";
    LinkDescription out;
    out.name = link.name;
    if (link.inertial) {
      const urdf::Inertial& inertial = *link.inertial;
      out.mass_kg = inertial.mass;
      if (!std::isfinite(out.mass_kg) || out.mass_kg < kMinLinkMass_kg) {
        std::ostringstream got;
        got << out.mass_kg;
        fail(element + "/inertial/mass", "mass must be at least 0.001 kg, got " + got.str() + " kg");
      }
      check_pose(inertial.origin, element + "/inertial");
      const Eigen::Isometry3d origin = to_isometry(inertial.origin);
      Eigen::Matrix3d inertia;
      inertia << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy,
          inertial.iyz, inertial.ixz, inertial.iyz, inertial.izz;
      if (!inertia.unaryExpr([](double v) { return normal_or_zero(v) ? 0.0 : 1.0; }).isZero())
        fail(element + "/inertial/inertia", "values must be finite, 0 or at least 2.2e-308 in magnitude (not subnormal)");
      const Eigen::Vector3d principal =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
              .eigenvalues();
      if (principal.minCoeff() < kMinPrincipalInertia_kgm2)
        fail(element + "/inertial/inertia",
             "inertia must be positive definite with principal moments of at least 1e-9 kg m^2 (principal moments " +
                 std::to_string(principal(0)) + ", " + std::to_string(principal(1)) + ", " +
                 std::to_string(principal(2)) + " kg m^2)");
      // Any real body satisfies the triangle inequality on its principal moments.
      const double slack = 1e-9 * principal.sum();
      if (principal(0) + principal(1) < principal(2) - slack)
        fail(element + "/inertial/inertia",
             "principal moments violate the triangle inequality I1 + I2 >= I3: no rigid body "
             "has this inertia");
      out.com_m = origin.translation();
      const Eigen::Matrix3d rotation = origin.linear();
      out.inertia_kgm2 = rotation * inertia * rotation.transpose();
      // Bullet's multibody takes a link's inertia as three moments about the
      // link's own axes (engine/world.cc), so the tensor must be diagonal in
      // them; taking only the diagonal of another would be another body.
      const Eigen::Matrix3d& in_link = out.inertia_kgm2;
      const double off_diagonal = (in_link - Eigen::Matrix3d(in_link.diagonal().asDiagonal())).norm();
      if (off_diagonal > 1e-9 * in_link.norm())
        fail(element + "/inertial/inertia",
             "the inertia in the link's axes (after the inertial origin's rpy) must be diagonal: the plant "
             "takes principal moments about the link frame; off-diagonal part " +
                 std::to_string(off_diagonal) + " kg m^2. Give ixy = ixz = iyz = 0 with axes along the link's");
    } else if (needs_mass) {
      fail(element, "a link moved by a joint needs an <inertial> with a positive mass");
    }
    for (std::size_t i = 0; i < link.collision_array.size(); ++i) {
      const auto& collision = link.collision_array[i];
      out.collisions.push_back(geometry(collision->geometry, collision->origin,
                                        element + "/collision[" + std::to_string(i) + "]"));
    }
    for (std::size_t i = 0; i < link.visual_array.size(); ++i) {
      const auto& visual = link.visual_array[i];
      out.visuals.push_back(geometry(visual->geometry, visual->origin,
                                     element + "/visual[" + std::to_string(i) + "]"));
    }
    return out;
  }

 private:
  std::filesystem::path path_;
};

class DrivesReader {
 public:
  explicit DrivesReader(std::filesystem::path path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& pointer, const std::string& problem) const {
    throw InputError(path_.string(), pointer, problem);
  }

  json parse() const {
    const std::string text = read_user_text_file(path_, "drive data");
    try {
      return parse_json_input<json>(text);
    } catch (const JsonInputError& error) {
      fail(error.field(), "malformed JSON: " + error.problem());
    }
  }

  void only_keys(const json& object, const std::string& pointer,
                 const std::set<std::string>& allowed) const {
    if (!object.is_object()) fail(pointer, "expected an object");
    for (const auto& [key, value] : object.items()) {
      if (!allowed.contains(key)) fail(pointer + "/" + key, "unknown key");
    }
  }

  const json& member(const json& object, const std::string& pointer,
                     const std::string& key) const {
    auto it = object.find(key);
    if (it == object.end()) fail(pointer + "/" + key, "missing");
    return *it;
  }

  double number(const json& object, const std::string& pointer, const std::string& key,
                double min, double max) const {
    const json& value = member(object, pointer, key);
    if (!value.is_number()) fail(pointer + "/" + key, "expected a number");
    const double x = value.get<double>();
    if (!std::isfinite(x) || x < min || x > max) {
      std::ostringstream range;
      range << "expected a number in [" << min << ", " << max << "], got " << x;
      fail(pointer + "/" + key, range.str());
    }
    return x;
  }

  int counts(const json& object, const std::string& pointer, const std::string& key) const {
    const json& value = member(object, pointer, key);
    if (!value.is_number_integer() || value.get<long long>() < 4 ||
        value.get<long long>() > (1LL << 30))
      fail(pointer + "/" + key, "expected an integer count per revolution in [4, 2^30]");
    return value.get<int>();
  }

 private:
  std::filesystem::path path_;
};

DriveDescription read_drive(const DrivesReader& reader, const json& entry,
                            const std::string& pointer) {
  reader.only_keys(entry, pointer,
                   {"joint", "spring_stiffness_N_per_m", "spring_radius_m",
                    "spring_damping_Nms_per_rad", "gear_ratio", "tendon_ratio",
                    "rotor_inertia_reflected_kgm2", "friction", "torque_limit_reflected_Nm",
                    "motor_encoder_counts_per_rev", "joint_encoder_counts_per_rev", "source"});
  DriveDescription drive;
  const json& joint = reader.member(entry, pointer, "joint");
  if (!joint.is_string()) reader.fail(pointer + "/joint", "expected a joint name");
  drive.joint = joint.get<std::string>();

  const json& springs = reader.member(entry, pointer, "spring_stiffness_N_per_m");
  if (!springs.is_array() || springs.size() != 2 || !springs[0].is_number() ||
      !springs[1].is_number())
    reader.fail(pointer + "/spring_stiffness_N_per_m", "expected [k1, k2] in N/m");
  drive.spring_k1_N_per_m = springs[0].get<double>();
  drive.spring_k2_N_per_m = springs[1].get<double>();
  if (!(drive.spring_k1_N_per_m >= kMinSpringConstant_N_per_m) ||
      !(drive.spring_k2_N_per_m >= kMinSpringConstant_N_per_m) ||
      !std::isfinite(drive.spring_k1_N_per_m + drive.spring_k2_N_per_m))
    reader.fail(pointer + "/spring_stiffness_N_per_m", "spring constants must be at least 1 N/m");
  drive.spring_radius_m = reader.number(entry, pointer, "spring_radius_m", 1e-4, 1.0);
  drive.stiffness_Nm_per_rad = drive.spring_radius_m * drive.spring_radius_m *
                               (drive.spring_k1_N_per_m + drive.spring_k2_N_per_m);
  drive.damping_Nms_per_rad = reader.number(entry, pointer, "spring_damping_Nms_per_rad", 0.0, 1e3);
  drive.gear_ratio = reader.number(entry, pointer, "gear_ratio", 1e-3, 1e4);
  drive.tendon_ratio = reader.number(entry, pointer, "tendon_ratio", 1e-3, 1e3);
  drive.rotor_inertia_reflected_kgm2 =
      reader.number(entry, pointer, "rotor_inertia_reflected_kgm2", 1e-9, 1e3);
  if (drive.rotor_inertia_reflected_kgm2 <= 0.0)
    reader.fail(pointer + "/rotor_inertia_reflected_kgm2", "must be positive");

  const std::string fp = pointer + "/friction";
  const json& friction = reader.member(entry, pointer, "friction");
  reader.only_keys(friction, fp,
                   {"coulomb_Nm", "static_Nm", "viscous_Nms_per_rad",
                    "stribeck_velocity_rad_per_s", "load_coefficient"});
  drive.friction.coulomb_Nm = reader.number(friction, fp, "coulomb_Nm", 0.0, 1e3);
  drive.friction.static_Nm = reader.number(friction, fp, "static_Nm", 0.0, 1e3);
  if (drive.friction.static_Nm < drive.friction.coulomb_Nm)
    reader.fail(fp + "/static_Nm", "the breakaway torque must not be below coulomb_Nm");
  drive.friction.viscous_Nms_per_rad = reader.number(friction, fp, "viscous_Nms_per_rad", 0.0, 1e3);
  drive.friction.stribeck_velocity_rad_per_s =
      reader.number(friction, fp, "stribeck_velocity_rad_per_s", 1e-6, 1e3);
  drive.friction.load_coefficient = reader.number(friction, fp, "load_coefficient", 0.0, 1.0);

  drive.torque_limit_reflected_Nm =
      reader.number(entry, pointer, "torque_limit_reflected_Nm", 1e-6, 1e4);
  drive.motor_encoder_counts_per_rev = reader.counts(entry, pointer, "motor_encoder_counts_per_rev");
  drive.joint_encoder_counts_per_rev = reader.counts(entry, pointer, "joint_encoder_counts_per_rev");
  return drive;
}

void read_drives(const std::filesystem::path& path, RobotDescription* robot) {
  DrivesReader reader(path);
  const json root = reader.parse();
  reader.only_keys(root, "", {"format", "units", "sources", "tendon_coupling", "drives"});
  const json& format = reader.member(root, "", "format");
  if (format != "seabed-drives/1") reader.fail("/format", "expected \"seabed-drives/1\"");

  const int n = robot->dof();
  std::map<std::string, int> joint_index;
  for (int i = 0; i < n; ++i) joint_index[robot->joints[i].name] = i;

  const json& drives = reader.member(root, "", "drives");
  if (!drives.is_array()) reader.fail("/drives", "expected an array of drives");
  robot->drives.assign(n, DriveDescription{});
  std::vector<bool> seen(n, false);
  for (std::size_t k = 0; k < drives.size(); ++k) {
    const std::string pointer = "/drives/" + std::to_string(k);
    DriveDescription drive = read_drive(reader, drives[k], pointer);
    auto it = joint_index.find(drive.joint);
    if (it == joint_index.end())
      reader.fail(pointer + "/joint", "joint '" + drive.joint +
                                          "' is not a revolute joint of " +
                                          robot->urdf_path.string());
    if (seen[it->second]) reader.fail(pointer + "/joint", "joint '" + drive.joint + "' has two drives");
    seen[it->second] = true;
    robot->drives[it->second] = drive;
  }
  for (int i = 0; i < n; ++i) {
    if (!seen[i]) reader.fail("/drives", "no drive for joint '" + robot->joints[i].name + "'");
  }

  const json& coupling = reader.member(root, "", "tendon_coupling");
  const auto bad_coupling = [&] {
    reader.fail("/tendon_coupling", "expected a " + std::to_string(n) + "x" + std::to_string(n) +
                                        " unit lower triangular matrix (rows of numbers)");
  };
  if (!coupling.is_array() || static_cast<int>(coupling.size()) != n) bad_coupling();
  robot->tendon_coupling.resize(n, n);
  for (int i = 0; i < n; ++i) {
    if (!coupling[i].is_array() || static_cast<int>(coupling[i].size()) != n) bad_coupling();
    for (int j = 0; j < n; ++j) {
      if (!coupling[i][j].is_number()) bad_coupling();
      const double c = coupling[i][j].get<double>();
      if (!std::isfinite(c) || (j == i && c != 1.0) || (j > i && c != 0.0)) bad_coupling();
      robot->tendon_coupling(i, j) = c;
    }
  }
}

}  // namespace

std::filesystem::path drives_path_for(const std::filesystem::path& urdf_path) {
  std::filesystem::path drives = urdf_path;
  drives.replace_extension(".drives.json");
  return drives;
}

RobotDescription load_robot_description(const std::filesystem::path& urdf_path) {
  RobotDescription robot;
  std::error_code error;  // no working folder: the path as given
  const std::filesystem::path absolute = std::filesystem::absolute(urdf_path, error);
  robot.urdf_path = (error ? urdf_path : absolute).lexically_normal();
  robot.drives_path = drives_path_for(robot.urdf_path);
  UrdfReader reader(robot.urdf_path);

  const std::string text = read_user_text_file(robot.urdf_path, "URDF");
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model)
    reader.fail("<robot>", "urdfdom could not parse the URDF (malformed XML, a missing "
                           "link named by a joint, or a missing required attribute)");
  robot.name = model->getName();

  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) reader.fail("<robot>", "no root link");
  robot.base = reader.link(*root, false);

  std::shared_ptr<const urdf::Link> current = root;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed joints since last revolute
  while (!current->child_joints.empty()) {
    if (current->child_joints.size() > 1)
      reader.fail("link '" + current->name + "'",
                  "has " + std::to_string(current->child_joints.size()) +
                      " child joints; only a serial chain is supported");
    const urdf::Joint& joint = *current->child_joints.front();
    const std::string element = "joint '" + joint.name + "'";
    urdf::LinkConstSharedPtr child = model->getLink(joint.child_link_name);
    if (!child) reader.fail(element, "child link '" + joint.child_link_name + "' is missing");
    const Eigen::Isometry3d origin =
        to_isometry(joint.parent_to_joint_origin_transform);
    if (joint.type == urdf::Joint::REVOLUTE) {
      if (!robot.tool_frame.empty())
        reader.fail(element, "a revolute joint after the fixed tool frame is not supported");
      if (!joint.limits) reader.fail(element, "a revolute joint needs <limit>");
      JointDescription out;
      out.name = joint.name;
      out.parent_link = joint.parent_link_name;
      out.child_link = joint.child_link_name;
      out.origin = pending * origin;
      out.axis = Eigen::Vector3d(joint.axis.x, joint.axis.y, joint.axis.z);
      if (!(out.axis.norm() > 0.5))
        reader.fail(element + "/axis", "axis must be a unit vector");
      out.axis.normalize();
      out.lower_rad = joint.limits->lower;
      out.upper_rad = joint.limits->upper;
      if (!(out.lower_rad < out.upper_rad))
        reader.fail(element + "/limit", "lower must be below upper");
      if (!normal_or_zero(out.lower_rad) || !normal_or_zero(out.upper_rad) || !normal_or_zero(joint.limits->effort))
        reader.fail(element + "/limit", "lower, upper and effort must be finite, 0 or at least 2.2e-308 in magnitude");
      out.velocity_limit_rad_per_s = joint.limits->velocity;
      if (!(out.velocity_limit_rad_per_s >= kMinVelocityLimit_rad_per_s) ||
          !std::isfinite(out.velocity_limit_rad_per_s))
        reader.fail(element + "/limit", "velocity must be at least 0.001 rad/s");
      reader.check_pose(joint.parent_to_joint_origin_transform, element);
      robot.joints.push_back(out);
      robot.links.push_back(reader.link(*child, true));
      pending = Eigen::Isometry3d::Identity();
      if (static_cast<int>(robot.joints.size()) > kMaxDof)
        reader.fail(element, "more than " + std::to_string(kMaxDof) + " joints");
    } else if (joint.type == urdf::Joint::FIXED) {
      reader.check_pose(joint.parent_to_joint_origin_transform, element);
      if (child->inertial && child->inertial->mass > 0.0)
        reader.fail(element, "a fixed joint may only lead to a massless frame (merge link '" +
                                 child->name + "' into its parent)");
      pending = pending * origin;
      robot.tool_frame = child->name;
      robot.tool_in_last_link = pending;
    } else {
      reader.fail(element, "joint type not supported (revolute and fixed only)");
    }
    current = child;
  }
  if (robot.joints.empty()) reader.fail("<robot>", "no revolute joint");
  if (robot.tool_frame.empty()) robot.tool_frame = robot.links.back().name;

  read_drives(robot.drives_path, &robot);

  // The URDF's effort limit and the drive data must not disagree.
  for (int i = 0; i < robot.dof(); ++i) {
    const urdf::JointConstSharedPtr joint = model->getJoint(robot.joints[i].name);
    const double effort = joint->limits->effort;
    if (std::abs(effort - robot.drives[i].torque_limit_reflected_Nm) > 1e-9)
      reader.fail("joint '" + joint->name + "'/limit/effort",
                  "effort " + std::to_string(effort) +
                      " Nm disagrees with torque_limit_reflected_Nm " +
                      std::to_string(robot.drives[i].torque_limit_reflected_Nm) + " in " +
                      robot.drives_path.string());
  }
  return robot;
}

JointVector RobotDescription::stiffness() const {
  JointVector k(dof());
  for (int i = 0; i < dof(); ++i) k(i) = drives[i].stiffness_Nm_per_rad;
  return k;
}

JointVector RobotDescription::damping() const {
  JointVector d(dof());
  for (int i = 0; i < dof(); ++i) d(i) = drives[i].damping_Nms_per_rad;
  return d;
}

JointVector RobotDescription::reduction() const {
  JointVector r(dof());
  for (int i = 0; i < dof(); ++i) r(i) = drives[i].reduction();
  return r;
}

JointVector RobotDescription::torque_limits() const {
  JointVector t(dof());
  for (int i = 0; i < dof(); ++i) t(i) = drives[i].torque_limit_reflected_Nm;
  return t;
}

}  // namespace seabed
