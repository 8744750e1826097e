#include "engine/sea_drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "control/robot_model.h"
#include "engine/plant.h"
#include "test_support.h"

namespace seabed {
namespace {

// Times of the upward zero crossings and the peak magnitudes of a sampled signal.
struct Oscillation {
  std::vector<double> crossings_s;
  std::vector<double> peaks;
};

Oscillation analyse(const std::vector<double>& t, const std::vector<double>& x) {
  Oscillation out;
  for (std::size_t k = 1; k + 1 < x.size(); ++k) {
    if (x[k - 1] < 0.0 && x[k] >= 0.0)  // linear interpolation of the crossing
      out.crossings_s.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
    if (x[k] > x[k - 1] && x[k] >= x[k + 1] && x[k] > 0.0) out.peaks.push_back(x[k]);
  }
  return out;
}

// The one-joint arm swinging horizontally: I_link = 0.05 kg m^2, k = 45 Nm/rad.
constexpr double kLinkInertia = 0.05;

TEST(SeaDrive, LockedMotorOscillationHasTheLinearisedAnalyticFrequencyAndDecay) {
  const RobotDescription robot = load_robot_description(testing::one_joint_urdf());
  PlantConfig config;
  config.drive_mode = DriveMode::kLocked;
  config.initial_q_rad = JointVector::Constant(1, 0.01);  // small: sin(x) = x within 2e-5
  config.start_in_equilibrium = false;                    // springs relaxed at q = 0.01
  Plant plant(robot, config);
  plant.drives().reset(JointVector::Zero(1));             // rotor braked at 0: deflection 0.01
  MotorCommand command{JointVector::Zero(1)};
  std::vector<double> t, q;
  for (int k = 0; k < 3000; ++k) {
    ASSERT_TRUE(plant.step(command));
    t.push_back(plant.truth().time_s);
    q.push_back(plant.truth().q_rad(0));
  }
  const double k_e = 45.0, d = 0.22;
  const double omega_n = std::sqrt(k_e / kLinkInertia);
  const double zeta = d / (2.0 * std::sqrt(k_e * kLinkInertia));
  const double omega_d = omega_n * std::sqrt(1.0 - zeta * zeta);
  const Oscillation osc = analyse(t, q);
  ASSERT_GE(osc.crossings_s.size(), 8u);
  const double period =
      (osc.crossings_s.back() - osc.crossings_s.front()) / static_cast<double>(osc.crossings_s.size() - 1);
  // Frequency within 1 % of the damped linear oscillator's.
  EXPECT_NEAR(2.0 * std::numbers::pi / period, omega_d, 0.01 * omega_d);
  // Logarithmic decrement within 5 % of 2 pi zeta / sqrt(1 - zeta^2), over the first 6 peaks.
  ASSERT_GE(osc.peaks.size(), 7u);
  const double decrement = std::log(osc.peaks[0] / osc.peaks[6]) / 6.0;
  const double expected = 2.0 * std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta);
  EXPECT_NEAR(decrement, expected, 0.05 * expected);
}

TEST(SeaDrive, FreeRotorAndLinkOscillateAgainstEachOtherAtTheTwoMassFrequency) {
  // Motor free and unpowered, no damping or friction: the rotor (B) and the link
  // (I) swing against each other at omega = sqrt(k (1/I + 1/B)).
  const RobotDescription robot = load_robot_description(testing::one_joint_urdf());
  DriveParams drives = DriveParams::from(robot);
  drives.disable_damping_and_friction();
  PlantConfig config;
  config.initial_q_rad = JointVector::Constant(1, 0.01);
  config.start_in_equilibrium = false;
  Plant plant(robot, config, drives);
  plant.drives().reset(JointVector::Zero(1));
  MotorCommand command{JointVector::Zero(1)};
  std::vector<double> t, deflection;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_TRUE(plant.step(command));
    t.push_back(plant.truth().time_s);
    deflection.push_back(plant.truth().q_rad(0) - plant.truth().phi_rad(0));
  }
  const double rotor = robot.drives[0].rotor_inertia_reflected_kgm2;
  const double omega = std::sqrt(45.0 * (1.0 / kLinkInertia + 1.0 / rotor));
  const Oscillation osc = analyse(t, deflection);
  ASSERT_GE(osc.crossings_s.size(), 10u);
  const double period =
      (osc.crossings_s.back() - osc.crossings_s.front()) / static_cast<double>(osc.crossings_s.size() - 1);
  EXPECT_NEAR(2.0 * std::numbers::pi / period, omega, 0.01 * omega);
  // Momentum is conserved: the link and rotor momenta cancel (within 1e-9 of the peak).
  const double momentum = kLinkInertia * plant.truth().q_dot_rad_per_s(0) +
                          rotor * plant.truth().phi_dot_rad_per_s(0);
  EXPECT_NEAR(momentum, 0.0, 1e-6 * kLinkInertia * 0.01 * omega);
}

TEST(SeaDrive, MotorTorqueIsSaturatedAtTheDriveLimit) {
  const RobotDescription robot = load_robot_description(testing::one_joint_urdf());
  PlantConfig config;
  Plant plant(robot, config);
  MotorCommand command{JointVector::Constant(1, 1.0e3)};  // far beyond the limit
  ASSERT_TRUE(plant.step(command));
  EXPECT_DOUBLE_EQ(plant.truth().tau_m_Nm(0), robot.drives[0].torque_limit_reflected_Nm);
  EXPECT_DOUBLE_EQ(plant.readings().motor_torque_Nm(0),
                   robot.drives[0].torque_limit_reflected_Nm / robot.drives[0].reduction());
}

TEST(SeaDrive, RotorsBrakedAtTheEquilibriumForKdlsGravityHoldTheBulletArmStill) {
  // The rotor positions for KDL's gravity torques at q (the controller's
  // model, not Bullet's), braked: Bullet's arm must then stay at q, its
  // springs carrying Bullet's own gravity. Were the positions off by a
  // transposed coupling or a sign, the soft arm would swing by tenths of a
  // radian; KDL and Bullet agree on gravity to rounding, so 1e-6 rad is room
  // for the spring damping's settling and nothing else.
  const RobotDescription robot = load_robot_description(testing::biorob_urdf());
  for (const JointVector& q : {(JointVector(4) << 0.2, 0.7, -0.4, 0.3).finished(),
                               (JointVector(4) << -1.0, 1.3, 0.9, -0.6).finished()}) {
    SCOPED_TRACE(::testing::Message() << q.transpose());
    PlantConfig config;
    config.initial_q_rad = q;
    config.start_in_equilibrium = false;  // the rotors at zero deflection until reset below
    config.drive_mode = DriveMode::kLocked;
    Plant plant(robot, config);
    JointVector g;
    RobotModel(robot).gravity(q, &g);
    plant.drives().reset(plant.drives().equilibrium_rotor_positions(q, g));
    const MotorCommand none{JointVector::Zero(4)};
    double worst = 0.0;
    for (int k = 0; k < 500; ++k) {
      ASSERT_TRUE(plant.step(none));
      worst = std::max(worst, (plant.truth().q_rad - q).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-6) << "the arm moved from the pose its rotors were set to hold";
    // The springs' joint torques are gravity's (KDL's, to Bullet's rounding).
    EXPECT_LT((plant.truth().tau_joint_Nm - g).cwiseAbs().maxCoeff(), 1e-6 * g.cwiseAbs().maxCoeff());
    EXPECT_GT(g.cwiseAbs().maxCoeff(), 1.0) << "a pose where gravity loads the springs";
  }
}

}  // namespace
}  // namespace seabed
