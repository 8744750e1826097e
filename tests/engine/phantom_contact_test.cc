// The body model of ISO/TS 15066 in the Bullet world: a phantom is a body of
// the region's effective mass whose contact spring is the region's spring
// constant (Bullet's compliant contact), without gravity when free. These
// tests check that realisation against the analytic laws it stands for.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "control/robot_model.h"
#include "engine/world.h"
#include "test_support.h"

namespace seabed {
namespace {

double normal_force_on(const World& world, BodyId body) {
  double total = 0.0;
  for (const ContactPoint& c : world.contacts())
    if (c.body_a == body || c.body_b == body) total += c.normal_force_N;
  return total;
}

ObstacleSpec sphere(const std::string& name, double radius_m, double mass_kg,
                    const Eigen::Vector3d& at, double stiffness_N_per_m) {
  ObstacleSpec s;
  s.name = name;
  s.shape = ObstacleSpec::Shape::kSphere;
  s.radius_m = radius_m;
  s.mass_kg = mass_kg;
  s.gravity = false;
  s.pose.translation() = at;
  s.material.friction = 0.0;
  s.material.stiffness_N_per_m = stiffness_N_per_m;  // 0: rigid (the striker)
  s.material.damping_Ns_per_m = 0.0;
  return s;
}

class PhantomContactTest : public ::testing::Test {
 protected:
  RobotDescription robot_ = load_robot_description(testing::biorob_urdf());
  WorldConfig config_;
  // Far from the arm: nothing else touches these bodies.
  const Eigen::Vector3d origin_ = Eigen::Vector3d(0.0, 3.0, 1.0);
};

// Two bodies meeting at v on an undamped spring k: the spring compresses
// until the relative kinetic energy mu v^2 / 2 is stored, F = v sqrt(k mu),
// mu = m1 m2 / (m1 + m2) (ISO/TS 15066 A.3's transient contact model).
TEST_F(PhantomContactTest, AMassHittingAFreePhantomPeaksAtVTimesTheRootOfKMu) {
  struct Case { double striker_kg, phantom_kg, k_N_per_m, v_m_per_s; };
  for (const Case& c : {Case{1.0, 0.6, 75e3, 0.5},    // a 1 kg tool on the hand
                        Case{2.0, 2.0, 40e3, 0.25},   // on the forearm
                        Case{1.5, 4.4, 150e3, 0.3}}) {  // on the head
    SCOPED_TRACE(c.phantom_kg);
    World world(robot_, config_);
    const BodyId striker = world.add_obstacle(
        sphere("striker", 0.03, c.striker_kg, origin_ - Eigen::Vector3d(0.0605, 0, 0), 0.0));
    const BodyId phantom =
        world.add_obstacle(sphere("phantom", 0.03, c.phantom_kg, origin_, c.k_N_per_m));
    world.set_body_linear_velocity(striker, Eigen::Vector3d(c.v_m_per_s, 0, 0));
    double peak = 0.0;
    const double dt = 1.25e-4;  // the plant's physics step (1 kHz x 8 substeps)
    for (int k = 0; k < 800; ++k) {
      world.step(dt);
      peak = std::max(peak, normal_force_on(world, phantom));
    }
    const double mu = c.striker_kg * c.phantom_kg / (c.striker_kg + c.phantom_kg);
    const double expected = c.v_m_per_s * std::sqrt(c.k_N_per_m * mu);
    std::printf("  striker %.1f kg -> phantom %.1f kg, k %.0f N/mm, v %.2f m/s: peak %.1f N, "
                "v sqrt(k mu) %.1f N\n", c.striker_kg, c.phantom_kg, c.k_N_per_m / 1e3,
                c.v_m_per_s, peak, expected);
    EXPECT_NEAR(peak, expected, 0.10 * expected);  // the 10 %
    // Momentum goes to the phantom: it moves off in the striker's direction.
    EXPECT_GT(world.body_linear_velocity(phantom).x(), 0.0);
  }
}

// A quasi-static press on a phantom backed by a fixed surface (here: the
// phantom itself fixed): the tissue spring carries F at a compression of F/k,
// storing F^2 / (2k), which is what the safety metric reports as energy.
TEST_F(PhantomContactTest, AQuasiStaticPressCompressesThePhantomByFOverK) {
  const double k = 75e3, F = 40.0, r = 0.03;
  World world(robot_, config_);
  const BodyId phantom = world.add_obstacle(sphere("hand", r, 0.0, origin_, k));
  ObstacleSpec plate;
  plate.name = "plate";
  plate.box_size_m = Eigen::Vector3d(0.1, 0.1, 0.02);
  plate.mass_kg = 0.5;
  plate.gravity = false;
  plate.material.stiffness_N_per_m = 0.0;
  plate.pose.translation() = origin_ + Eigen::Vector3d(0, 0, r + 0.01 + 1e-4);
  const BodyId press = world.add_obstacle(plate);
  double mean_force = 0.0, mean_depth = 0.0;
  const int settle = 8000, average = 800;
  for (int k_step = 0; k_step < settle + average; ++k_step) {
    world.add_body_force(press, Eigen::Vector3d(0, 0, -F), Eigen::Vector3d::Zero());
    // The plate's own contact damping is zero: damp it like a hand would, by viscosity.
    const Eigen::Vector3d v = world.body_linear_velocity(press);
    world.add_body_force(press, -20.0 * v, Eigen::Vector3d::Zero());
    world.step(1.25e-4);
    if (k_step < settle) continue;
    mean_force += normal_force_on(world, phantom) / average;
    mean_depth += (origin_.z() + r + 0.01 - world.body_pose(press).translation().z()) / average;
  }
  std::printf("  press %.1f N: contact force %.2f N, compression %.4f mm (F/k %.4f mm)\n", F,
              mean_force, 1e3 * mean_depth, 1e3 * F / k);
  EXPECT_NEAR(mean_force, F, 0.01 * F);
  EXPECT_NEAR(mean_depth, F / k, 0.05 * F / k);
  // Energy in the spring two ways: 1/2 k x^2 from Bullet's penetration and F^2/(2k).
  EXPECT_NEAR(0.5 * k * mean_depth * mean_depth, F * F / (2.0 * k), 0.10 * F * F / (2.0 * k));
}

TEST_F(PhantomContactTest, AFreePhantomWithoutGravityStaysWhereItIs) {
  World world(robot_, config_);
  const BodyId phantom = world.add_obstacle(sphere("head", 0.08, 4.4, origin_, 150e3));
  for (int k = 0; k < 8000; ++k) world.step(1.25e-4);
  EXPECT_LT((world.body_pose(phantom).translation() - origin_).norm(), 1e-9);
}

}  // namespace
}  // namespace seabed

namespace seabed {
namespace {

// The arm itself (links only: the world has no drives) swinging its gripper
// into a free phantom: the peak follows v sqrt(k mu) with the arm's effective
// mass at the contact point, 1 / (n^T J_p M^-1 J_p^T n), from the KDL model.
TEST_F(PhantomContactTest, TheArmsLinksHittingAFreePhantomPeakAtVTimesTheRootOfKMu) {
  WorldConfig config = config_;
  config.gravity_m_per_s2.setZero();
  World world(robot_, config);
  JointVector q(4);
  q << 0.0, 0.3, 1.6, 1.24;
  JointVector q_dot = JointVector::Zero(4);
  world.set_arm_state(q, q_dot);
  const Eigen::Vector3d tool = world.tool_pose().translation();
  const double r = 0.08, m_head = 4.4, k = 150e3;
  const BodyId head = world.add_obstacle(
      sphere("head", r, m_head, tool + Eigen::Vector3d(0.0, 0.035 + r, 0.02), k));
  q_dot(0) = 2.0;  // yaw: the gripper moves sideways into the head
  world.set_arm_state(q, q_dot);
  double peak = 0.0, speed = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  JointVector q_contact = q;
  for (int step = 0; step < 1600; ++step) {
    const JointVector q_before = [&] { JointVector a, b; world.arm_state(&a, &b); return a; }();
    world.step(1.25e-4);
    for (const ContactPoint& c : world.contacts()) {
      if (c.body_a != head && c.body_b != head) continue;
      if (speed == 0.0) {
        point = c.position_m;
        normal = c.normal;
        q_contact = q_before;
        const BodyId link = c.body_a == head ? c.body_b : c.body_a;
        speed = std::abs(world.point_velocity(link, point).dot(normal));
      }
    }
    peak = std::max(peak, normal_force_on(world, head));
  }
  ASSERT_GT(speed, 0.0);
  const RobotModel model(robot_);
  JointMatrix M;
  model.mass_matrix(q_contact, &M);
  ToolJacobian J;
  model.tool_jacobian(q_contact, &J);
  const Eigen::Vector3d lever = point - model.tool_pose(q_contact).translation();
  Eigen::Matrix3d skew;
  skew << 0, -lever.z(), lever.y(), lever.z(), 0, -lever.x(), -lever.y(), lever.x(), 0;
  const Eigen::MatrixXd Jp = J.topRows(3) - skew * J.bottomRows(3);
  const double m_arm = 1.0 / normal.dot(Jp * M.inverse() * Jp.transpose() * normal);
  const double mu = m_arm * m_head / (m_arm + m_head);
  const double expected = speed * std::sqrt(k * mu);
  std::printf("  arm (links only) at %.3f m/s normal speed, effective mass %.3f kg, mu %.3f kg: "
              "peak %.1f N, v sqrt(k mu) %.1f N\n", speed, m_arm, mu, peak, expected);
  EXPECT_NEAR(peak, expected, 0.10 * expected);
}

}  // namespace
}  // namespace seabed

namespace seabed {
namespace {

// The effective mass of ISO/TS 15066's energy model, m_u = (u^T J M^-1 J^T u)^-1,
// checked against Bullet's own response: the arm at rest without gravity and
// drives, a 10 N push along u for one 10 us step at a point of a link; the
// point's velocity along u changes by F dt / m_u. At rest the step is exact
// but for the body's tiny motion (1e-9 m): 0.5 % is generous for rounding
// and Bullet's default link damping over 10 us, yet a missing link or a wrong
// lever changes m_u by tens of percent.
TEST_F(PhantomContactTest, BulletsArmGivesWayToAPushAsTheModelsEffectiveMassSays) {
  WorldConfig config = config_;
  config.gravity_m_per_s2.setZero();
  const RobotModel model(robot_);
  JointVector q(4);
  q << 0.3, 0.4, 1.2, 0.9;
  const JointVector rest = JointVector::Zero(4);
  JointMatrix M;
  model.mass_matrix(q, &M);
  const Eigen::Vector3d directions[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                        Eigen::Vector3d::UnitZ(),
                                        Eigen::Vector3d(0.3, -0.8, 0.5).normalized()};
  for (int link = 1; link < 4; ++link) {
    for (const Eigen::Vector3d& u : directions) {
      World world(robot_, config);
      world.set_arm_state(q, rest);
      const Eigen::Vector3d local(0.02, -0.01, 0.12);
      const Eigen::Vector3d point = world.link_pose(link) * local;
      PointJacobian J;
      model.point_jacobian(q, link, point, &J);
      const double m_model = effective_mass_kg(M, J, u);
      const double force = 10.0, dt = 1e-5;
      world.add_body_force(world.link_body(link), force * u, local);
      world.step(dt);
      const double dv = world.point_velocity(world.link_body(link), world.link_pose(link) * local).dot(u);
      const double m_bullet = force * dt / dv;
      std::printf("  link %d, u (%.2f %.2f %.2f): Bullet %.4f kg, model %.4f kg\n", link + 1, u.x(),
                  u.y(), u.z(), m_bullet, m_model);
      EXPECT_NEAR(m_bullet, m_model, 0.005 * m_model);
    }
  }
}

}  // namespace
}  // namespace seabed

namespace seabed {
namespace {

// Bullet's compliant contact integrates the spring implicitly: an undamped
// collision peaks low by about (pi/4) omega dt (omega = sqrt(k / mu); the
// implicit step shrinks the amplitude by 1/sqrt(1 + omega^2 dt^2) per step
// over the quarter period to the peak). docs/safety.md and the metrics'
// step_deficit rest on this; measured here on free bodies at the plant's
// 125 us step and at a quarter of it, over the body regions' range of
// omega dt (0.007-0.06). Within 15 % of the law (measured 0.95-1.01 of it).
TEST_F(PhantomContactTest, BulletsContactSpringPeaksLowByAQuarterPiOmegaDt) {
  struct Case { double striker_kg, phantom_kg, k_N_per_m, v_m_per_s; };
  for (const Case& c : {Case{1.0, 0.6, 75e3, 0.5}, Case{1.17, 4.4, 150e3, 0.35}, Case{1.17, 2.0, 40e3, 1.0},
                        Case{1.17, 40.0, 25e3, 1.0}}) {
    for (const double dt : {1.25e-4, 3.125e-5}) {
      SCOPED_TRACE(std::to_string(c.phantom_kg) + " kg, dt " + std::to_string(dt));
      World world(robot_, config_);
      const BodyId striker = world.add_obstacle(
          sphere("striker", 0.03, c.striker_kg, origin_ - Eigen::Vector3d(0.0605, 0, 0), 0.0));
      const BodyId phantom = world.add_obstacle(sphere("phantom", 0.03, c.phantom_kg, origin_, c.k_N_per_m));
      world.set_body_linear_velocity(striker, Eigen::Vector3d(c.v_m_per_s, 0, 0));
      double peak = 0.0;
      for (int k = 0; k < static_cast<int>(0.05 / dt); ++k) {
        world.step(dt);
        peak = std::max(peak, normal_force_on(world, phantom));
      }
      const double mu = c.striker_kg * c.phantom_kg / (c.striker_kg + c.phantom_kg);
      const double law = c.v_m_per_s * std::sqrt(c.k_N_per_m * mu);
      const double deficit = 1.0 - peak / law;
      const double predicted = 0.25 * std::numbers::pi * std::sqrt(c.k_N_per_m / mu) * dt;
      std::printf("  mu %.3f kg, k %.0f N/mm, dt %.2f us: peak %.2f%% low, (pi/4) omega dt %.2f%%\n", mu,
                  c.k_N_per_m / 1e3, 1e6 * dt, 100.0 * deficit, 100.0 * predicted);
      EXPECT_NEAR(deficit, predicted, 0.15 * predicted);
    }
  }
}

}  // namespace
}  // namespace seabed
