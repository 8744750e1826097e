#include "control/robot_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "description/robot_description.h"

#include "support/allocation_counter.h"

namespace seabed {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;  // m/s^2, the model's default gravity magnitude

RobotDescription load_two_link() {
  return load_robot_description(std::filesystem::path(SEABED_SOURCE_ROOT) /
                                "tests/data/two_link/two_link.urdf");
}

// The shipped BioRob description. The model reads only its kinematic and
// inertial data; the visual meshes it names are build products of tools/meshgen
// that may not exist yet, so the URDF and the drive data are copied, unchanged,
// beside minimal stand-in meshes (a single triangle) for the loader.
const RobotDescription& biorob() {
  static const RobotDescription description = [] {
    const std::filesystem::path shipped =
        std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/biorob_x5.urdf";
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("seabed_robot_model_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::filesystem::copy_file(shipped, dir / shipped.filename(),
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::copy_file(drives_path_for(shipped), drives_path_for(dir / shipped.filename()),
                               std::filesystem::copy_options::overwrite_existing);
    std::ifstream in(shipped);
    std::stringstream text;
    text << in.rdbuf();
    const std::string urdf = text.str();
    const std::regex mesh_name("filename=\"([^\"]+)\"");
    for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), mesh_name);
         it != std::sregex_iterator(); ++it) {
      const std::filesystem::path mesh = dir / (*it)[1].str();
      std::filesystem::create_directories(mesh.parent_path());
      std::ofstream(mesh) << "v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 1 2 3\n";
    }
    RobotDescription loaded = load_robot_description(dir / shipped.filename());
    std::filesystem::remove_all(dir);
    return loaded;
  }();
  return description;
}

JointVector joints(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) q(i++) = v;
  return q;
}

// Uniform within the joint limits; fixed seeds keep every run identical.
JointVector random_pose(const RobotDescription& description, std::mt19937* rng) {
  JointVector q(description.dof());
  for (int i = 0; i < description.dof(); ++i) {
    std::uniform_real_distribution<double> in_limits(description.joints[i].lower_rad,
                                                     description.joints[i].upper_rad);
    q(i) = in_limits(*rng);
  }
  return q;
}

JointVector random_velocity(const RobotDescription& description, std::mt19937* rng) {
  JointVector q_dot(description.dof());
  for (int i = 0; i < description.dof(); ++i) {
    const double limit = description.joints[i].velocity_limit_rad_per_s;
    q_dot(i) = std::uniform_real_distribution<double>(-limit, limit)(*rng);
  }
  return q_dot;
}

Eigen::Vector3d joint_axis_in_base(const RobotModel& model, const RobotDescription& description,
                                   const JointVector& q, int i) {
  return model.link_pose(q, i).linear() * description.joints[i].axis;
}

Eigen::Vector3d com_in_base(const RobotModel& model, const RobotDescription& description,
                            const JointVector& q, int j) {
  return model.link_pose(q, j) * description.links[j].com_m;
}

double potential_energy(const RobotModel& model, const RobotDescription& description,
                        const JointVector& q) {
  double v = 0.0;
  for (int j = 0; j < description.dof(); ++j)
    v -= description.links[j].mass_kg *
         model.params().gravity_m_per_s2.dot(com_in_base(model, description, q, j));
  return v;
}

// dM/dq_k by a central difference; see kFiniteDifferenceStepMass_rad below.
JointMatrix mass_matrix_derivative(const RobotModel& model, const JointVector& q, int k,
                                   double h) {
  JointVector q_plus = q, q_minus = q;
  q_plus(k) += h;
  q_minus(k) -= h;
  JointMatrix m_plus, m_minus;
  model.mass_matrix(q_plus, &m_plus);
  model.mass_matrix(q_minus, &m_minus);
  return (m_plus - m_minus) / (2.0 * h);
}

// Merges a point mass at `point_in_link` into a link: the combined mass, COM and
// inertia about the new COM (parallel-axis theorem for both parts).
void add_point_mass(double mass_kg, const Eigen::Vector3d& point_in_link, LinkDescription* link) {
  const double total = link->mass_kg + mass_kg;
  const Eigen::Vector3d com = (link->mass_kg * link->com_m + mass_kg * point_in_link) / total;
  const auto shifted = [](double m, const Eigen::Vector3d& d) -> Eigen::Matrix3d {
    return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  link->inertia_kgm2 +=
      shifted(link->mass_kg, link->com_m - com) + shifted(mass_kg, point_in_link - com);
  link->com_m = com;
  link->mass_kg = total;
}

// A two-link planar arm against the textbook closed forms (the planar elbow
// manipulator of Spong, Hutchinson and Vidyasagar, "Robot Modeling and
// Control"; there the angles are measured from the horizontal, here about +y
// from the upward vertical, so the COMs sit at heights lc1 cos q1 and
// l1 cos q1 + lc2 cos(q1 + q2) and gravity enters through the sines).
// The data: tests/data/two_link/two_link.urdf.

struct TwoLink {
  double l1 = 0.5, lc1 = 0.2, m1 = 1.5, i1 = 2e-3;
  double l2 = 0.45, lc2 = 0.25, m2 = 0.8, i2 = 1e-3;

  Eigen::Vector2d gravity(double q1, double q2) const {
    // G = dV/dq, V = g (m1 lc1 cos q1 + m2 (l1 cos q1 + lc2 cos(q1 + q2))).
    const double s1 = std::sin(q1), s12 = std::sin(q1 + q2);
    return {-kG * (m1 * lc1 * s1 + m2 * (l1 * s1 + lc2 * s12)), -kG * m2 * lc2 * s12};
  }
  Eigen::Matrix2d mass(double q2) const {
    const double c2 = std::cos(q2);
    Eigen::Matrix2d m;
    m(0, 0) = m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i2;
    m(0, 1) = m(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    m(1, 1) = m2 * lc2 * lc2 + i2;
    return m;
  }
  Eigen::Vector2d coriolis(double q2, double q1_dot, double q2_dot) const {
    const double h = -m2 * l1 * lc2 * std::sin(q2);
    return {h * (2.0 * q1_dot * q2_dot + q2_dot * q2_dot), -h * q1_dot * q1_dot};
  }
};

// The closed forms and KDL's recursions are each a few dozen floating-point
// operations on O(1) numbers, so they agree to ~1e-15 relative. 1e-9 relative
// to the largest value a term can take leaves a wide margin, yet any modelling
// slip (a missing inertia, a COM in the wrong frame, a sign) changes the terms
// by more than 1e-3 of that scale.
constexpr double kClosedFormRelTol = 1e-9;

TEST(TwoLinkArm, GravityMatchesTheClosedForm) {
  const RobotModel model(load_two_link());
  const TwoLink arm;
  const double scale = kG * (arm.m1 * arm.lc1 + arm.m2 * (arm.l1 + arm.lc2));  // max |G1|
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = joints({angle(rng), angle(rng)});
    JointVector g;
    model.gravity(q, &g);
    ASSERT_EQ(g.size(), 2);
    const Eigen::Vector2d expected = arm.gravity(q(0), q(1));
    EXPECT_NEAR(g(0), expected(0), kClosedFormRelTol * scale) << "q = " << q.transpose();
    EXPECT_NEAR(g(1), expected(1), kClosedFormRelTol * scale) << "q = " << q.transpose();
  }
}

TEST(TwoLinkArm, MassMatrixMatchesTheClosedForm) {
  const RobotModel model(load_two_link());
  const TwoLink arm;
  const double scale = arm.mass(0.0)(0, 0);  // the largest entry
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = joints({angle(rng), angle(rng)});
    JointMatrix m;
    model.mass_matrix(q, &m);
    ASSERT_EQ(m.rows(), 2);
    ASSERT_EQ(m.cols(), 2);
    const Eigen::Matrix2d expected = arm.mass(q(1));
    EXPECT_LE((m - expected).cwiseAbs().maxCoeff(), kClosedFormRelTol * scale)
        << "q = " << q.transpose() << "\nM =\n" << m << "\nexpected\n" << expected;
  }
}

TEST(TwoLinkArm, CoriolisMatchesTheClosedForm) {
  const RobotModel model(load_two_link());
  const TwoLink arm;
  constexpr double kSpeed = 5.0;  // rad/s, the joints' velocity limit
  const double scale = 3.0 * arm.m2 * arm.l1 * arm.lc2 * kSpeed * kSpeed;  // max |c1|
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-kSpeed, kSpeed);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = joints({angle(rng), angle(rng)});
    const JointVector q_dot = joints({rate(rng), rate(rng)});
    JointVector c;
    model.coriolis(q, q_dot, &c);
    ASSERT_EQ(c.size(), 2);
    const Eigen::Vector2d expected = arm.coriolis(q(1), q_dot(0), q_dot(1));
    EXPECT_NEAR(c(0), expected(0), kClosedFormRelTol * scale) << "q = " << q.transpose();
    EXPECT_NEAR(c(1), expected(1), kClosedFormRelTol * scale) << "q = " << q.transpose();
  }
}

TEST(TwoLinkArm, ToolPoseAndJacobianMatchTheClosedForm) {
  const RobotModel model(load_two_link());
  const TwoLink arm;
  const JointVector q = joints({0.7, -1.1});
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
  const Eigen::Vector3d tip(arm.l1 * s1 + arm.l2 * s12, 0.0, arm.l1 * c1 + arm.l2 * c12);
  // Reach ~1 m: 1e-9 m is still far above rounding (~1e-16 m).
  EXPECT_LE((model.tool_pose(q).translation() - tip).norm(), 1e-9 * (arm.l1 + arm.l2));
  EXPECT_LE((model.tool_pose(q).linear() -
             Eigen::AngleAxisd(q(0) + q(1), Eigen::Vector3d::UnitY()).toRotationMatrix())
                .norm(),
            1e-9);

  ToolJacobian jacobian;
  model.tool_jacobian(q, &jacobian);
  ToolJacobian expected(6, 2);
  expected << arm.l1 * c1 + arm.l2 * c12, arm.l2 * c12,  //
      0.0, 0.0,                                          //
      -arm.l1 * s1 - arm.l2 * s12, -arm.l2 * s12,        //
      0.0, 0.0,                                          //
      1.0, 1.0,                                          //
      0.0, 0.0;
  EXPECT_LE((jacobian - expected).cwiseAbs().maxCoeff(), 1e-9 * (arm.l1 + arm.l2))
      << "J =\n" << jacobian << "\nexpected\n" << expected;
}

TEST(BioRobModel, ToolPointIsStraightAboveTheBaseAtTheZeroPose) {
  const RobotModel model(biorob());
  ASSERT_EQ(model.dof(), 4);
  const JointVector zero = JointVector::Zero(4);
  // Base joint at z = 0.08, then links of 0.28, 0.31, 0.31 and the tool 0.17 m
  // beyond the wrist joint. The chain of origins is exact in binary to ~1e-16 m;
  // 1e-12 m is a margin, not a physical tolerance.
  const Eigen::Isometry3d tool = model.tool_pose(zero);
  EXPECT_LE((tool.translation() - Eigen::Vector3d(0.0, 0.0, 0.08 + 0.28 + 0.31 + 0.31 + 0.17))
                .norm(),
            1e-12);
  EXPECT_LE((tool.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const double joint_heights[] = {0.08, 0.36, 0.67, 0.98};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE((model.link_pose(zero, i).translation() -
               Eigen::Vector3d(0.0, 0.0, joint_heights[i]))
                  .norm(),
              1e-12)
        << "link " << i;
  }
}

// G_i = -sum_{j >= i} m_j g . (a_i x (c_j - p_i)): minus the moment of the link
// weights about joint axis i (a_i through p_i), i.e. the holding torque.
JointVector direct_gravity(const RobotModel& model, const RobotDescription& description,
                           const JointVector& q) {
  const Eigen::Vector3d& g = model.params().gravity_m_per_s2;
  JointVector expected = JointVector::Zero(description.dof());
  for (int i = 0; i < description.dof(); ++i) {
    const Eigen::Vector3d a = joint_axis_in_base(model, description, q, i);
    const Eigen::Vector3d p = model.link_pose(q, i).translation();
    for (int j = i; j < description.dof(); ++j)
      expected(i) -= description.links[j].mass_kg *
                     g.dot(a.cross(com_in_base(model, description, q, j) - p));
  }
  return expected;
}

TEST(BioRobModel, GravityMatchesTheDirectSumOfLinkWeightMoments) {
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  // Torques ~10 Nm from a few dozen operations: rounding ~1e-14 Nm. 1e-10 Nm.
  constexpr double kTolerance_Nm = 1e-10;
  std::mt19937 rng(21);
  std::vector<JointVector> poses = {joints({0, kPi / 2, 0, 0}), joints({0, kPi / 4, kPi / 4, 0}),
                                    joints({0.3, -1.2, 2.0, -0.7})};
  for (int trial = 0; trial < 10; ++trial) poses.push_back(random_pose(description, &rng));
  for (const JointVector& q : poses) {
    JointVector g;
    model.gravity(q, &g);
    ASSERT_EQ(g.size(), 4);
    const JointVector expected = direct_gravity(model, description, q);
    EXPECT_LE((g - expected).cwiseAbs().maxCoeff(), kTolerance_Nm)
        << "q = " << q.transpose() << "\nG = " << g.transpose()
        << "\nexpected " << expected.transpose();
  }
}

TEST(BioRobModel, GravityIsTheGradientOfThePotentialEnergy) {
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  // Central difference of V = -sum m_j g . c_j with h = 1e-5 rad: truncation
  // h^2/6 |V'''| ~ 1e-10 * 30 J / 6 ~ 5e-10 Nm, rounding eps |V| / h ~ 1e-9 Nm
  // (|V| <= 4.84 kg * 9.81 m/s^2 * 1.2 m ~ 57 J). Tolerance 1e-8 Nm.
  constexpr double kStep_rad = 1e-5;
  constexpr double kTolerance_Nm = 1e-8;
  std::mt19937 rng(22);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    JointVector g;
    model.gravity(q, &g);
    for (int k = 0; k < 4; ++k) {
      JointVector q_plus = q, q_minus = q;
      q_plus(k) += kStep_rad;
      q_minus(k) -= kStep_rad;
      const double dv_dq = (potential_energy(model, description, q_plus) -
                            potential_energy(model, description, q_minus)) /
                           (2.0 * kStep_rad);
      EXPECT_NEAR(g(k), dv_dq, kTolerance_Nm) << "joint " << k << ", q = " << q.transpose();
    }
  }
}

// Stretched forward, q = (0, pi/2, 0, 0): the arm is tipped about +y (the
// shoulder axis), so its links lie along +x. The weight of a link at x > 0 has
// a moment r x F = (x, 0, 0) x (0, 0, -m g) = (0, +m g x, 0) about the shoulder:
// gravity pulls the arm further about +y. Holding it takes the opposite torque,
// so G_2 < 0, and so does every pitch joint beyond it. Hand values from the URDF
// COMs along the link axes (x and y COM offsets become vertical or lie along
// the axis, and give no moment):
//   G_2 = -g (m2 zc2 + m3 (l2 + zc3) + m4 (l2 + l3 + zc4))
//       = -9.81 (1.42 * 0.30176 + 0.66 * 0.50994 + 0.18 * 0.67251) = -8.6928 Nm,
//   G_3 = -9.81 (0.66 * 0.19994 + 0.18 * 0.36251) = -1.9346 Nm,
//   G_4 = -9.81 * 0.18 * 0.05251 = -0.0927 Nm,
//   G_1 = 0 (a vertical axis: weights have no moment about it).
// At q = (0, pi/4, pi/4, 0) the model gives G = (0, -6.6290, -1.9347, -0.0927) Nm
// (the forearm is horizontal again, so G_3 and G_4 are unchanged).
TEST(BioRobModel, GravityHoldsTheStretchedArmAgainstTipping) {
  const RobotModel model(biorob());
  // The hand formulas are evaluated below from the URDF's decimals, unrounded,
  // so the two sides differ by rounding only (~1e-15 Nm); 1e-12 Nm is a margin.
  constexpr double kTolerance_Nm = 1e-12;
  JointVector g;
  model.gravity(joints({0, kPi / 2, 0, 0}), &g);
  EXPECT_NEAR(g(0), 0.0, kTolerance_Nm);
  EXPECT_NEAR(g(1), -kG * (1.42 * 0.30176 + 0.66 * (0.31 + 0.19994) + 0.18 * (0.62 + 0.05251)),
              kTolerance_Nm);
  EXPECT_NEAR(g(2), -kG * (0.66 * 0.19994 + 0.18 * (0.31 + 0.05251)), kTolerance_Nm);
  EXPECT_NEAR(g(3), -kG * 0.18 * 0.05251, kTolerance_Nm);
  EXPECT_LT(g(1), -8.0);

  // Tipped a little forward, the holding torque already opposes the tipping;
  // tipped backwards, it changes sign.
  model.gravity(joints({0, 0.1, 0, 0}), &g);
  EXPECT_LT(g(1), 0.0);
  model.gravity(joints({0, -kPi / 2, 0, 0}), &g);
  EXPECT_GT(g(1), 8.0);
}

// The payload check of the drive data (torque_limit_reflected_Nm): the 500 g
// nominal payload at the tool point, arm stretched out horizontally. The model
// gives G = (0, -12.5677, -4.2891, -0.9266) Nm, against limits of 16, 8, 3 Nm:
// the payload adds -9.81 * 0.5 * (0.62 + 0.17) = -3.8750 Nm to the shoulder,
// -9.81 * 0.5 * 0.48 = -2.3544 Nm to the elbow, -9.81 * 0.5 * 0.17 = -0.8339 Nm
// to the wrist. (Without the payload the shoulder needs -8.6928 Nm.)
TEST(BioRobModel, HoldsTheNominalPayloadStretchedOutWithinTheTorqueLimits) {
  RobotDescription with_payload = biorob();
  constexpr double kPayload_kg = 0.5;
  add_point_mass(kPayload_kg, with_payload.tool_in_last_link.translation(),
                 &with_payload.links.back());
  const RobotModel model(with_payload);
  JointVector g;
  model.gravity(joints({0, kPi / 2, 0, 0}), &g);
  // Sums of products of the URDF's decimals: rounding only; 1e-12 Nm margin.
  constexpr double kTolerance_Nm = 1e-12;
  EXPECT_NEAR(g(1),
              -kG * (1.42 * 0.30176 + 0.66 * 0.50994 + 0.18 * 0.67251 + kPayload_kg * 0.79),
              kTolerance_Nm);
  EXPECT_NEAR(g(2), -kG * (0.66 * 0.19994 + 0.18 * 0.36251 + kPayload_kg * 0.48), kTolerance_Nm);
  EXPECT_NEAR(g(3), -kG * (0.18 * 0.05251 + kPayload_kg * 0.17), kTolerance_Nm);
  const JointVector limits = with_payload.torque_limits();
  for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(g(i)), limits(i)) << "joint " << i;
}

TEST(BioRobModel, DoesNotDependOnHowALinkFrameIsChosen) {
  // The shipped joints have no rotation in their origins, so the axis and the
  // inertia could sit in the wrong frame unnoticed. Re-express the upper arm
  // (links[1]) in a frame rotated by R: joint origin * R, axis R^T a, COM R^T c,
  // inertia R^T I R, and the elbow's origin R^T (...). The physics is unchanged,
  // and so must be every output.
  const RobotDescription& nominal = biorob();
  RobotDescription rotated = nominal;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  Eigen::Isometry3d r_pose = Eigen::Isometry3d::Identity();
  r_pose.linear() = r;
  rotated.joints[1].origin = nominal.joints[1].origin * r_pose;
  rotated.joints[1].axis = r.transpose() * nominal.joints[1].axis;
  rotated.links[1].com_m = r.transpose() * nominal.links[1].com_m;
  rotated.links[1].inertia_kgm2 = r.transpose() * nominal.links[1].inertia_kgm2 * r;
  rotated.joints[2].origin = r_pose.inverse() * nominal.joints[2].origin;

  const RobotModel a(nominal), b(rotated);
  // Rounding on O(1) quantities through one more rotation: 1e-12.
  constexpr double kTolerance = 1e-12;
  std::mt19937 rng(61);
  for (int trial = 0; trial < 5; ++trial) {
    const JointVector q = random_pose(nominal, &rng);
    const JointVector q_dot = random_velocity(nominal, &rng);
    JointVector g_a, g_b, c_a, c_b;
    JointMatrix m_a, m_b;
    ToolJacobian j_a, j_b;
    a.gravity(q, &g_a);
    b.gravity(q, &g_b);
    a.mass_matrix(q, &m_a);
    b.mass_matrix(q, &m_b);
    a.coriolis(q, q_dot, &c_a);
    b.coriolis(q, q_dot, &c_b);
    a.tool_jacobian(q, &j_a);
    b.tool_jacobian(q, &j_b);
    EXPECT_LE((g_a - g_b).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LE((m_a - m_b).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LE((c_a - c_b).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LE((j_a - j_b).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LE((a.tool_pose(q).matrix() - b.tool_pose(q).matrix()).cwiseAbs().maxCoeff(),
              kTolerance);
  }
}

TEST(BioRobModel, FollowsTheConfiguredGravityVector) {
  // A model error of +20 % gravity scales G by 1.2 (G is linear in gravity).
  const RobotModel nominal(biorob());
  RobotModelParams heavier;
  heavier.gravity_m_per_s2 = {0.0, 0.0, -1.2 * kG};
  const RobotModel scaled(biorob(), heavier);
  const JointVector q = joints({0.4, 0.9, -0.6, 1.1});
  JointVector g, g_scaled;
  nominal.gravity(q, &g);
  scaled.gravity(q, &g_scaled);
  // Rounding only: 1e-12 Nm on torques of ~10 Nm.
  EXPECT_LE((g_scaled - 1.2 * g).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(g.cwiseAbs().maxCoeff(), 1.0);  // not trivially zero
}

TEST(BioRobModel, MassMatrixIsSymmetricPositiveDefinite) {
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    JointMatrix m;
    model.mass_matrix(q, &m);
    ASSERT_EQ(m.rows(), 4);
    ASSERT_EQ(m.cols(), 4);
    // KDL fills one triangle and mirrors it: symmetric up to rounding; 1e-14
    // relative is a margin over the ~1e-16 that mirroring would leave.
    EXPECT_LE((m - m.transpose()).cwiseAbs().maxCoeff(), 1e-14 * m.cwiseAbs().maxCoeff());
    const Eigen::Matrix4d m4 = m;
    EXPECT_EQ(Eigen::LLT<Eigen::Matrix4d>(m4).info(), Eigen::Success) << "q = " << q.transpose();
    // Well clear of singular: over 1e4 random poses the smallest eigenvalue is
    // 4.1e-4 kg m^2 (it cannot exceed the wrist's M_44 = Iyy + m zc^2
    // = 6.3e-4 kg m^2). 1e-5 kg m^2 would flag a link that lost its inertia.
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(m4).eigenvalues()(0);
    EXPECT_GT(smallest, 1e-5) << "q = " << q.transpose();
  }
}

TEST(BioRobModel, MassMatrixMatchesTheSumOfLinkJacobianInertias) {
  // M = sum_j m_j Jv_j^T Jv_j + Jw_j^T R_j I_j R_j^T Jw_j, with Jv_j column i
  // = a_i x (c_j - p_i) and Jw_j column i = a_i for i <= j: built from link_pose
  // alone, independent of KDL's composite-inertia recursion.
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  // Entries <= ~1 kg m^2 from a few dozen operations: 1e-12 kg m^2 is margin.
  constexpr double kTolerance_kgm2 = 1e-12;
  std::mt19937 rng(32);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    Eigen::Matrix4d expected = Eigen::Matrix4d::Zero();
    for (int j = 0; j < 4; ++j) {
      Eigen::Matrix<double, 3, 4> jv = Eigen::Matrix<double, 3, 4>::Zero();
      Eigen::Matrix<double, 3, 4> jw = Eigen::Matrix<double, 3, 4>::Zero();
      const Eigen::Vector3d c = com_in_base(model, description, q, j);
      for (int i = 0; i <= j; ++i) {
        const Eigen::Vector3d a = joint_axis_in_base(model, description, q, i);
        jv.col(i) = a.cross(c - model.link_pose(q, i).translation());
        jw.col(i) = a;
      }
      const Eigen::Matrix3d r = model.link_pose(q, j).linear();
      const LinkDescription& link = description.links[j];
      expected += link.mass_kg * jv.transpose() * jv +
                  jw.transpose() * r * link.inertia_kgm2 * r.transpose() * jw;
    }
    JointMatrix m;
    model.mass_matrix(q, &m);
    EXPECT_LE((m - expected).cwiseAbs().maxCoeff(), kTolerance_kgm2)
        << "q = " << q.transpose() << "\nM =\n" << m << "\nexpected\n" << expected;
  }
}

TEST(BioRobModel, ToolJacobianMatchesFiniteDifferencesOfToolPose) {
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  // Central differences with h = 1e-6 rad: truncation h^2/6 |p'''| ~ 2e-13 m/rad
  // (|p'''| ~ reach 1.15 m), rounding eps |p| / h ~ 3e-10 m/rad. The angular
  // rate from log(R(q + h) R(q - h)^T) / 2h has the same orders. 1e-8.
  constexpr double kStep_rad = 1e-6;
  constexpr double kTolerance = 1e-8;  // m/rad and rad/rad
  std::mt19937 rng(41);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    ToolJacobian jacobian;
    model.tool_jacobian(q, &jacobian);
    ASSERT_EQ(jacobian.rows(), 6);
    ASSERT_EQ(jacobian.cols(), 4);
    for (int k = 0; k < 4; ++k) {
      JointVector q_plus = q, q_minus = q;
      q_plus(k) += kStep_rad;
      q_minus(k) -= kStep_rad;
      const Eigen::Isometry3d plus = model.tool_pose(q_plus), minus = model.tool_pose(q_minus);
      const Eigen::Vector3d linear =
          (plus.translation() - minus.translation()) / (2.0 * kStep_rad);
      const Eigen::AngleAxisd turn(plus.linear() * minus.linear().transpose());
      const Eigen::Vector3d angular = turn.angle() * turn.axis() / (2.0 * kStep_rad);
      EXPECT_LE((jacobian.col(k).head<3>() - linear).norm(), kTolerance)
          << "joint " << k << ", q = " << q.transpose();
      EXPECT_LE((jacobian.col(k).tail<3>() - angular).norm(), kTolerance)
          << "joint " << k << ", q = " << q.transpose();
    }
  }
}

TEST(BioRobModel, ToolJacobianColumnsAreJointAxesAndTheirLeverArms) {
  // Column i of a revolute chain's geometric Jacobian: (a_i x (p_tool - p_i), a_i).
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  constexpr double kTolerance = 1e-12;  // rounding on O(1) m/rad entries
  std::mt19937 rng(42);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    ToolJacobian jacobian;
    model.tool_jacobian(q, &jacobian);
    const Eigen::Vector3d tool = model.tool_pose(q).translation();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d a = joint_axis_in_base(model, description, q, i);
      const Eigen::Vector3d lever = tool - model.link_pose(q, i).translation();
      EXPECT_LE((jacobian.col(i).head<3>() - a.cross(lever)).norm(), kTolerance) << "joint " << i;
      EXPECT_LE((jacobian.col(i).tail<3>() - a).norm(), kTolerance) << "joint " << i;
    }
  }
}

TEST(BioRobModel, ToolKinematicsInOnePassMatchesKdlsForwardKinematicsAndJacobianSolver) {
  // tool_kinematics builds the Jacobian from the segment frames of one forward
  // pass; tool_jacobian is KDL's ChainJntToJacSolver. Also on the description
  // with the upper arm in a rotated frame, whose joint axis then is not a
  // coordinate axis of its parent (as in DoesNotDependOnHowALinkFrameIsChosen).
  RobotDescription rotated = biorob();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  Eigen::Isometry3d r_pose = Eigen::Isometry3d::Identity();
  r_pose.linear() = r;
  rotated.joints[1].origin = biorob().joints[1].origin * r_pose;
  rotated.joints[1].axis = r.transpose() * biorob().joints[1].axis;
  rotated.joints[2].origin = r_pose.inverse() * biorob().joints[2].origin;
  // Rounding on O(1) m/rad entries, summed differently: 1e-12.
  constexpr double kTolerance = 1e-12;
  std::mt19937 rng(43);
  const RobotDescription* descriptions[] = {&biorob(), &rotated};
  for (const RobotDescription* description : descriptions) {
    const RobotModel model(*description);
    for (int trial = 0; trial < 10; ++trial) {
      const JointVector q = random_pose(*description, &rng);
      ToolJacobian expected, jacobian;
      Eigen::Isometry3d pose;
      model.tool_jacobian(q, &expected);
      model.tool_kinematics(q, &pose, &jacobian);
      ASSERT_EQ(jacobian.rows(), 6);
      ASSERT_EQ(jacobian.cols(), 4);
      EXPECT_LE((jacobian - expected).cwiseAbs().maxCoeff(), kTolerance) << "q = " << q.transpose();
      // The same KDL pass as tool_pose, composed in the same order: equal bits.
      EXPECT_EQ(pose.matrix(), model.tool_pose(q).matrix()) << "q = " << q.transpose();
    }
  }
}

// The finite-difference error of Mdot (RobotModel::kMassDerivativeStep_rad, and
// the same step for dM/dq_k below) is ~1e-10 |M| |q_dot|^2; with |M| <= 0.43
// kg m^2 and |q_dot| <= 6 rad/s (four joints at their 3 rad/s limit) that is
// <= 2e-9 Nm (2e-10 Nm measured over 1e3 random states). Tolerance 1e-7 Nm,
// and for the power q_dot^T (...) (one more factor |q_dot|, four terms) 1e-6 W.
// Coriolis torques are ~1 Nm here, so an error of 1e-6 of them would show.
constexpr double kFiniteDifferenceStepMass_rad = 1e-5;
constexpr double kCoriolisTolerance_Nm = 1e-7;
constexpr double kPowerTolerance_W = 1e-6;

// A point fixed to link i moves with the link: its Jacobian is the central
// difference of link_pose(q, i) * p along each joint. With h = 1e-6 rad the
// truncation error is ~h^2 |p| ~ 1e-12 m and the rounding error ~1e-16 / h
// ~1e-10 m per rad: 1e-7 is far below any slip (a column of the wrong joint
// is O(0.1) m per rad).
TEST(BioRobModel, PointJacobianMatchesFiniteDifferencesOfTheLinksMotion) {
  const RobotModel model(biorob());
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> offset(-0.05, 0.05);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(biorob(), &rng);
    for (int link = 0; link < model.dof(); ++link) {
      const Eigen::Vector3d local(offset(rng), offset(rng), 0.1 + offset(rng));
      const Eigen::Vector3d point = model.link_pose(q, link) * local;
      PointJacobian jacobian;
      model.point_jacobian(q, link, point, &jacobian);
      ASSERT_EQ(jacobian.cols(), model.dof());
      constexpr double h = 1e-6;
      for (int i = 0; i < model.dof(); ++i) {
        JointVector plus = q, minus = q;
        plus(i) += h;
        minus(i) -= h;
        const Eigen::Vector3d column =
            (model.link_pose(plus, link) * local - model.link_pose(minus, link) * local) / (2.0 * h);
        EXPECT_LE((jacobian.col(i) - column).norm(), 1e-7)
            << "link " << link << ", joint " << i << "\n" << jacobian.col(i).transpose() << "\n"
            << column.transpose();
      }
    }
  }
}

TEST(BioRobModel, PointJacobianAtTheToolPointIsTheToolJacobiansLinearPart) {
  const RobotModel model(biorob());
  std::mt19937 rng(32);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(biorob(), &rng);
    PointJacobian point;
    model.point_jacobian(q, model.dof() - 1, model.tool_pose(q).translation(), &point);
    ToolJacobian tool;
    model.tool_jacobian(q, &tool);
    EXPECT_LE((point - tool.topRows(3)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// One link turning about z (tests/data/one_joint: inertia about the axis
// 0.05 kg m^2): a point at radius r, pushed at an angle theta from the
// tangent, feels m = I / (r cos theta)^2; radially it cannot move at all.
TEST(EffectiveMass, OfAPointOnATurningLinkIsItsInertiaOverTheSquaredLeverArm) {
  const RobotModel model(load_robot_description(std::filesystem::path(SEABED_SOURCE_ROOT) /
                                                "tests/data/one_joint/one_joint.urdf"));
  const JointVector q = joints({0.4});
  JointMatrix mass;
  model.mass_matrix(q, &mass);
  ASSERT_NEAR(mass(0, 0), 0.05, 1e-12);
  const Eigen::Isometry3d link = model.link_pose(q, 0);
  for (const double r : {0.1, 0.3}) {
    const Eigen::Vector3d point = link * Eigen::Vector3d(r, 0.0, 0.02);
    PointJacobian jacobian;
    model.point_jacobian(q, 0, point, &jacobian);
    const Eigen::Vector3d radial = link.linear() * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d tangent = link.linear() * Eigen::Vector3d::UnitY();
    for (const double theta : {0.0, 0.5, 1.2}) {
      const Eigen::Vector3d u = std::cos(theta) * tangent + std::sin(theta) * radial;
      const double expected = 0.05 / std::pow(r * std::cos(theta), 2);
      EXPECT_NEAR(effective_mass_kg(mass, jacobian, u), expected, 1e-9 * expected) << r << " " << theta;
    }
    EXPECT_GT(effective_mass_kg(mass, jacobian, radial), 1e12);  // exactly infinite but for rounding
  }
}

TEST(BioRobModel, CoriolisAndMassMatrixSatisfyThePowerBalance) {
  // Mdot - 2C is skew-symmetric, so q_dot^T (Mdot q_dot - 2 C q_dot) = 0: the
  // Coriolis and centrifugal forces do no work. With out = C^T q_dot
  // = Mdot q_dot - C q_dot from the model, Mdot q_dot - 2 C q_dot = out - C q_dot.
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  std::mt19937 rng(51);
  double largest_coriolis_power_W = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    const JointVector q_dot = random_velocity(description, &rng);
    JointVector c, c_transpose_q_dot;
    model.coriolis(q, q_dot, &c);
    model.coriolis_transpose_times_velocity(q, q_dot, &c_transpose_q_dot);
    ASSERT_EQ(c_transpose_q_dot.size(), 4);
    const double power = q_dot.dot(c_transpose_q_dot - c);
    EXPECT_NEAR(power, 0.0, kPowerTolerance_W) << "q = " << q.transpose();
    largest_coriolis_power_W = std::max(largest_coriolis_power_W, std::abs(q_dot.dot(c)));
  }
  // Not vacuous: each half of the balance, q_dot^T C q_dot = q_dot^T Mdot q_dot / 2,
  // is far above the tolerance, so a C q_dot off by 0.1 % would fail.
  EXPECT_GT(largest_coriolis_power_W, 1e3 * kPowerTolerance_W);
}

TEST(BioRobModel, CoriolisMatchesTheChristoffelSymbolsOfTheMassMatrix) {
  // C_ij = sum_k Gamma_ijk q_dot_k with Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j
  // - dM_jk/dq_i) / 2, from finite differences of M: C q_dot against KDL's
  // Newton-Euler recursion, C^T q_dot against the model's Mdot q_dot - C q_dot.
  const RobotDescription& description = biorob();
  const RobotModel model(description);
  std::mt19937 rng(52);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = random_pose(description, &rng);
    const JointVector q_dot = random_velocity(description, &rng);
    JointMatrix dm[4];
    for (int k = 0; k < 4; ++k)
      dm[k] = mass_matrix_derivative(model, q, k, kFiniteDifferenceStepMass_rad);
    Eigen::Matrix4d c_matrix = Eigen::Matrix4d::Zero();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
          c_matrix(i, j) += 0.5 * (dm[k](i, j) + dm[j](i, k) - dm[i](j, k)) * q_dot(k);

    JointVector c, c_transpose_q_dot;
    model.coriolis(q, q_dot, &c);
    model.coriolis_transpose_times_velocity(q, q_dot, &c_transpose_q_dot);
    const Eigen::Vector4d expected_c = c_matrix * q_dot;
    const Eigen::Vector4d expected_c_transpose = c_matrix.transpose() * q_dot;
    EXPECT_LE((c - expected_c).cwiseAbs().maxCoeff(), kCoriolisTolerance_Nm)
        << "q = " << q.transpose() << "\nC q_dot = " << c.transpose()
        << "\nexpected " << expected_c.transpose();
    EXPECT_LE((c_transpose_q_dot - expected_c_transpose).cwiseAbs().maxCoeff(),
              kCoriolisTolerance_Nm)
        << "q = " << q.transpose() << "\nC^T q_dot = " << c_transpose_q_dot.transpose()
        << "\nexpected " << expected_c_transpose.transpose();
    // C is not symmetric in general, so the two products differ: the check of
    // the transpose is not the check of C q_dot again.
    EXPECT_GT((expected_c - expected_c_transpose).cwiseAbs().maxCoeff(), 1e-3);
  }
}

TEST(BioRobModel, BiasTorqueIsCoriolisPlusGravityInOnePass) {
  // One Newton-Euler pass with gravity and velocity against ChainDynParam's two
  // (velocity without gravity, gravity without velocity), also for a model
  // with a gravity error (the controller's). The recursion is linear in the
  // base acceleration and the two passes share everything else, so they differ
  // by rounding only: 1e-12 Nm on torques of up to ~50 Nm (eps x 50 = 1e-14,
  // times the few dozen operations of the 5-segment recursion).
  RobotModelParams heavier;
  heavier.gravity_m_per_s2 = {0.0, 0.0, -1.2 * kG};
  const RobotModel nominal(biorob()), scaled(biorob(), heavier);
  std::mt19937 rng(61);
  double largest_c_Nm = 0.0, largest_g_Nm = 0.0;
  for (const RobotModel* model : {&nominal, &scaled}) {
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = random_pose(biorob(), &rng);
      const JointVector q_dot = random_velocity(biorob(), &rng);
      JointVector c, g, n;
      model->coriolis(q, q_dot, &c);
      model->gravity(q, &g);
      model->bias_torque(q, q_dot, &n);
      ASSERT_EQ(n.size(), 4);
      EXPECT_LE((n - (c + g)).cwiseAbs().maxCoeff(), 1e-12) << "q = " << q.transpose();
      largest_c_Nm = std::max(largest_c_Nm, c.cwiseAbs().maxCoeff());
      largest_g_Nm = std::max(largest_g_Nm, g.cwiseAbs().maxCoeff());
    }
  }
  // Both parts are present, so neither is checked against zero.
  EXPECT_GT(largest_c_Nm, 0.1);
  EXPECT_GT(largest_g_Nm, 1.0);
}

TEST(BioRobModel, CoriolisTermsVanishAtRest) {
  const RobotModel model(biorob());
  const JointVector q = joints({0.2, 0.5, -0.3, 0.8});
  const JointVector rest = JointVector::Zero(4);
  JointVector c, c_transpose_q_dot;
  model.coriolis(q, rest, &c);
  model.coriolis_transpose_times_velocity(q, rest, &c_transpose_q_dot);
  // Quadratic in q_dot: exactly zero at rest (no 0/0 in the difference step).
  ASSERT_EQ(c.size(), 4);
  ASSERT_EQ(c_transpose_q_dot.size(), 4);
  EXPECT_EQ(c.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(c_transpose_q_dot.cwiseAbs().maxCoeff(), 0.0);
}

TEST(BioRobModel, KeepsWorkingAfterAMove) {
  RobotModel original(biorob());
  const JointVector q = joints({0.1, 0.7, 0.4, -0.2});
  JointVector g_before, g_after;
  original.gravity(q, &g_before);
  const RobotModel moved(std::move(original));
  moved.gravity(q, &g_after);
  EXPECT_EQ(g_before, g_after);  // the same chain and solvers: bitwise equal
}

TEST(BioRobModel, EvaluatingTheModelDoesNotAllocate) {
  if (!testing::AllocationCounter::available())
    GTEST_SKIP() << "allocation counting needs glibc and no sanitizer";
  const RobotModel model(biorob());
  const JointVector q = joints({0.3, 0.8, -0.5, 0.6});
  const JointVector q_dot = joints({0.5, -1.0, 1.5, 2.0});
  JointVector g, c, n, c_transpose_q_dot;
  JointMatrix m;
  ToolJacobian jacobian;
  double sink = 0.0;
  testing::AllocationCounter counter;
  for (int repeat = 0; repeat < 3; ++repeat) {
    model.gravity(q, &g);
    model.bias_torque(q, q_dot, &n);
    model.mass_matrix(q, &m);
    model.coriolis(q, q_dot, &c);
    model.coriolis_transpose_times_velocity(q, q_dot, &c_transpose_q_dot);
    sink += model.tool_pose(q).translation().z();
    model.tool_jacobian(q, &jacobian);
    Eigen::Isometry3d pose;
    model.tool_kinematics(q, &pose, &jacobian);
    sink += pose.translation().z();
    for (int i = 0; i < model.dof(); ++i) sink += model.link_pose(q, i).translation().z();
    PointJacobian point;
    model.point_jacobian(q, 2, pose.translation(), &point);
    sink += effective_mass_kg(m, point, Eigen::Vector3d::UnitY());
  }
  EXPECT_EQ(counter.stop(), 0);
  EXPECT_GT(sink, 0.0);  // keeps the calls observable
}

TEST(AllocationCounter, SeesAHeapAllocationWhenThereIsOne) {
  if (!testing::AllocationCounter::available())
    GTEST_SKIP() << "allocation counting needs glibc and no sanitizer";
  // Called through a volatile pointer, so the compiler cannot elide it.
  void* (*volatile allocate)(std::size_t) = std::malloc;
  testing::AllocationCounter counter;
  void* block = allocate(64);
  EXPECT_GT(counter.stop(), 0);
  std::free(block);
}

}  // namespace
}  // namespace seabed
