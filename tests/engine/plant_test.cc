#include "engine/plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "control/robot_model.h"
#include "description/sea_transmission.h"
#include "test_support.h"

namespace seabed {
namespace {

JointVector pose(double q1, double q2, double q3, double q4) {
  return (JointVector(4) << q1, q2, q3, q4).finished();
}

const MotorCommand kNoTorque{JointVector::Zero(4)};

class PlantTest : public ::testing::Test {
 protected:
  RobotDescription robot_ = load_robot_description(testing::biorob_urdf());
  RobotModel model_{robot_};

  // The drives of the description with 20x the spring damping: the same
  // equilibria, reached in a fraction of the time.
  DriveParams settling_drives() const {
    DriveParams drives = DriveParams::from(robot_);
    drives.damping_Nms_per_rad *= 20.0;
    return drives;
  }
};

TEST_F(PlantTest, StaticDeflectionUnderGravityIsTheInverseSpringLawOfTheKdlGravity) {
  // Motors braked with the springs relaxed; the arm sags until the springs hold
  // it: J_t^T tau_el = g(q), so each spring deflects by asin((J_t^-T g)_i / k_i),
  // with g from KDL (independent of Bullet).
  for (const JointVector& q0 : {pose(0.0, 0.6, 0.5, 0.3), pose(0.5, -0.8, 1.0, -0.4),
                                pose(0.0, 1.2, 0.0, 0.0)}) {
    PlantConfig config;
    config.initial_q_rad = q0;
    config.start_in_equilibrium = false;
    config.drive_mode = DriveMode::kLocked;
    Plant plant(robot_, config, settling_drives());
    for (int k = 0; k < 6000; ++k) ASSERT_TRUE(plant.step(kNoTorque));
    const GroundTruth& truth = plant.truth();
    ASSERT_LT(truth.q_dot_rad_per_s.cwiseAbs().maxCoeff(), 1e-4) << "not settled";
    JointVector g;
    model_.gravity(truth.q_rad, &g);
    const JointVector tau_el =
        robot_.tendon_coupling.transpose().triangularView<Eigen::Upper>().solve(g);
    for (int i = 1; i < 4; ++i) {  // joint 1 (yaw) carries no gravity
      const double expected = deflection_for_torque(robot_.drives[i].stiffness_Nm_per_rad, tau_el(i));
      const double measured = truth.q_rad(i) - truth.theta_j_rad(i);
      EXPECT_NEAR(measured, expected, 0.005 * std::abs(expected)) << "joint " << i + 1;
    }
  }
}

// Largest drift of the total energy (links, rotors, springs, gravity) from its
// start over `periods` control periods, and the largest kinetic energy reached.
struct EnergyRun {
  double drift_J = 0.0;          // mean over the last second minus mean over the first
  double max_deviation_J = 0.0;  // largest |E(t) - E(0)|
  double max_kinetic_J = 0.0;
};

EnergyRun run_conserving(Plant* plant, int periods) {
  const auto energy = [&] {
    return plant->world().kinetic_energy_J() + plant->world().potential_energy_J() +
           plant->drives().rotor_kinetic_energy_J() +
           plant->drives().spring_energy_J(plant->truth().q_rad);
  };
  const double e0 = energy();
  EnergyRun run;
  const MotorCommand none{JointVector::Zero(plant->dof())};
  const int window = static_cast<int>(1.0 / plant->config().control_period_s);
  double first = 0.0, last = 0.0;
  for (int k = 0; k < periods; ++k) {
    EXPECT_TRUE(plant->step(none));
    const double e = energy();
    if (k < window) first += e / window;
    if (k >= periods - window) last += e / window;
    run.max_kinetic_J = std::max(run.max_kinetic_J, plant->world().kinetic_energy_J() +
                                                        plant->drives().rotor_kinetic_energy_J());
    run.max_deviation_J = std::max(run.max_deviation_J, std::abs(e - e0));
  }
  run.drift_J = std::abs(last - first);
  std::printf("energy: drift %.2e J, largest excursion %.2e J, largest kinetic energy %.3f J\n",
              run.drift_J, run.max_deviation_J, run.max_kinetic_J);
  return run;
}

// Both energy tests: damping and friction off, 10 s. The drift (the mean
// energy of the last second against the first) stays below 0.5 % of the
// largest kinetic energy (a stricter scale than the total, whose gravity part
// depends on where the datum is). Symplectic Euler does not drift but
// oscillates by O(omega dt) about the true energy: that excursion stays below 2 %.
TEST_F(PlantTest, EnergyOfLinksSpringsAndGravityIsConservedWithBrakedMotors) {
  DriveParams drives = DriveParams::from(robot_);
  drives.disable_damping_and_friction();
  PlantConfig config;
  config.initial_q_rad = pose(0.3, 0.4, 0.5, 0.3);
  config.start_in_equilibrium = false;  // springs relaxed: the arm sags and swings
  config.drive_mode = DriveMode::kLocked;
  Plant plant(robot_, config, drives);
  plant.world().set_arm_state(config.initial_q_rad, pose(0.5, 0.0, 0.0, 0.0));  // yaw too
  const EnergyRun run = run_conserving(&plant, 10000);
  ASSERT_GT(run.max_kinetic_J, 0.05) << "the arm hardly moved: the test would prove nothing";
  EXPECT_LT(run.drift_J, 0.005 * run.max_kinetic_J) << "max kinetic " << run.max_kinetic_J;
  EXPECT_LT(run.max_deviation_J, 0.02 * run.max_kinetic_J) << "max kinetic " << run.max_kinetic_J;
}

TEST_F(PlantTest, EnergyOfLinksRotorsAndSpringsIsConservedWithFreeMotors) {
  // Without gravity (free, unpowered rotors could not hold the arm up), links
  // and rotors swing against each other through the springs.
  // Nothing holds the arm's rigid motion here: it wanders, and the joint-limit
  // stops (inelastic) would take energy out, so this run has none.
  RobotDescription unlimited = robot_;
  for (JointDescription& joint : unlimited.joints) {
    joint.lower_rad = -100.0;
    joint.upper_rad = 100.0;
  }
  DriveParams drives = DriveParams::from(unlimited);
  drives.disable_damping_and_friction();
  PlantConfig config;
  config.world.gravity_m_per_s2.setZero();
  config.initial_q_rad = pose(0.3, 0.4, 0.5, 0.3);
  Plant plant(unlimited, config, drives);
  // Deflect every spring; start at rest, so that the yaw joint and its rotor,
  // whose summed momentum is conserved, stay away from the joint limits.
  plant.drives().reset(plant.drives().state().phi_rad + pose(0.2, -0.2, 0.2, -0.2));
  const EnergyRun run = run_conserving(&plant, 10000);
  ASSERT_GT(run.max_kinetic_J, 0.05) << "nothing moved: the test would prove nothing";
  EXPECT_LT(run.drift_J, 0.005 * run.max_kinetic_J) << "max kinetic " << run.max_kinetic_J;
  EXPECT_LT(run.max_deviation_J, 0.02 * run.max_kinetic_J) << "max kinetic " << run.max_kinetic_J;
}

// The adaptive substeps' free step (PlantConfig::free_substeps): with nothing
// to touch, every period runs free_substeps physics steps, however fast the
// arm swings (the speed grows the margin, it does not switch the step), and
// the springs' symplectic Euler at that step (1 ms at 1 substep: omega_max dt
// = 0.16, far inside its stability bound of 2) is stable and conserves the
// energy: braked rotors with gravity within the energy tests' bounds above;
// free rotors without gravity (rotor against link through the spring, the
// stiffer case) within 2 % drift and 5 % excursion of the largest kinetic
// energy, where the energy error is first order in the step (measured at a
// fixed 8, 4, 2, 1 substeps: drift 0.33, 0.59, 0.96, 1.30 %, excursion 0.75,
// 1.46, 2.5, 4.2 %).
TEST_F(PlantTest, AdaptiveSubstepsRunFreeMotionAtTheFreeCountAndKeepItsEnergy) {
  RobotDescription unlimited = robot_;
  for (JointDescription& joint : unlimited.joints) {
    joint.lower_rad = -100.0;
    joint.upper_rad = 100.0;
  }
  for (const int free_substeps : {1, 2}) {
    SCOPED_TRACE(free_substeps);
    DriveParams drives = DriveParams::from(robot_);
    drives.disable_damping_and_friction();
    PlantConfig config;
    config.adaptive_substeps = true;
    config.free_substeps = free_substeps;
    config.initial_q_rad = pose(0.3, 0.4, 0.5, 0.3);
    config.start_in_equilibrium = false;
    config.drive_mode = DriveMode::kLocked;
    Plant braked(robot_, config, drives);
    braked.world().set_arm_state(config.initial_q_rad, pose(0.5, 0.0, 0.0, 0.0));
    const EnergyRun run = run_conserving(&braked, 10000);
    EXPECT_EQ(braked.periods(), 10000);
    EXPECT_EQ(braked.free_periods(), 10000);
    EXPECT_EQ(braked.last_period_substeps(), free_substeps);
    EXPECT_DOUBLE_EQ(braked.time_s(), 10.0);
    ASSERT_GT(run.max_kinetic_J, 0.05);
    EXPECT_LT(run.drift_J, 0.005 * run.max_kinetic_J) << "max kinetic " << run.max_kinetic_J;
    EXPECT_LT(run.max_deviation_J, 0.02 * run.max_kinetic_J) << "max kinetic " << run.max_kinetic_J;

    DriveParams free_drives = DriveParams::from(unlimited);
    free_drives.disable_damping_and_friction();
    PlantConfig free_config;
    free_config.adaptive_substeps = true;
    free_config.free_substeps = free_substeps;
    free_config.world.gravity_m_per_s2.setZero();
    free_config.initial_q_rad = pose(0.3, 0.4, 0.5, 0.3);
    Plant free_rotors(unlimited, free_config, free_drives);
    free_rotors.drives().reset(free_rotors.drives().state().phi_rad + pose(0.2, -0.2, 0.2, -0.2));
    const EnergyRun swing = run_conserving(&free_rotors, 10000);
    EXPECT_EQ(free_rotors.free_periods(), 10000);
    ASSERT_GT(swing.max_kinetic_J, 0.05);
    EXPECT_LT(swing.drift_J, 0.02 * swing.max_kinetic_J) << "max kinetic " << swing.max_kinetic_J;
    EXPECT_LT(swing.max_deviation_J, 0.05 * swing.max_kinetic_J) << "max kinetic " << swing.max_kinetic_J;
  }
}

// The margin grows with the speed: a fixed ball 1-2 cm from the gripper is
// beyond the 1 cm margin of an arm at rest (a free period), within the margin
// of an arm whose points may cover more than 1 cm in a period (full substeps).
TEST_F(PlantTest, AdaptiveSubstepsRunTheFullCountWhenTheArmCouldReachAnObstacleWithinThePeriod) {
  PlantConfig config;
  config.adaptive_substeps = true;
  config.initial_q_rad = pose(0.0, 0.9, 1.2, 0.9);
  config.drive_mode = DriveMode::kLocked;
  const Eigen::Vector3d tool = model_.tool_pose(config.initial_q_rad).translation();
  // The ball moved up towards the gripper from below in millimetre steps
  // until it is within 2 cm (Bullet's closest points), beyond 1 cm.
  ObstacleSpec ball;
  ball.name = "ball";
  ball.shape = ObstacleSpec::Shape::kSphere;
  ball.radius_m = 0.02;
  double gap = 0.1;
  for (; gap > 0.0; gap -= 0.001) {
    World world(robot_, config.world);
    world.set_arm_state(config.initial_q_rad, JointVector::Zero(4));
    ball.pose.translation() = tool - Eigen::Vector3d(0.0, 0.0, gap + ball.radius_m);
    world.add_obstacle(ball);
    if (world.any_pair_within(0.02)) break;
  }
  ASSERT_GT(gap, 0.0);
  config.obstacles.push_back(ball);
  Plant plant(robot_, config);
  ASSERT_FALSE(plant.world().any_pair_within(0.01));
  ASSERT_TRUE(plant.step(kNoTorque));
  EXPECT_EQ(plant.last_period_substeps(), config.free_substeps) << "at rest, 1-2 cm away";
  // 12 rad/s in the shoulder and elbow: the bound is above 10 m/s, 2 cm in two periods.
  plant.world().set_arm_state(plant.truth().q_rad, pose(0.0, 12.0, 12.0, 0.0));
  ASSERT_GT(plant.world().arm_point_speed_bound(), 10.0);
  ASSERT_TRUE(plant.step(kNoTorque));
  EXPECT_EQ(plant.last_period_substeps(), config.substeps) << "fast, 1-2 cm away";
  EXPECT_EQ(plant.free_periods(), 1);
}

// Off (the default), every period runs the configured substeps.
TEST_F(PlantTest, WithoutAdaptiveSubstepsEveryPeriodRunsTheConfiguredCount) {
  PlantConfig config;
  config.initial_q_rad = pose(0.3, 0.4, 0.5, 0.3);
  Plant plant(robot_, config);
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(plant.step(kNoTorque));
  EXPECT_EQ(plant.periods(), 50);
  EXPECT_EQ(plant.free_periods(), 0);
  EXPECT_EQ(plant.last_period_substeps(), config.substeps);
}

TEST_F(PlantTest, ArmPressingOnTheTableFeelsTheForceItsJointTorquesImply) {
  // Rotors braked where they would hold the tool 2 cm below the table top: the
  // arm presses on the table. At rest, J_c^T F = g(q) - tau_joint: the force
  // implied by the joint torques through the contact Jacobian (KDL gravity,
  // Jacobian from the link poses) must equal the contact force Bullet reports.
  const JointVector q_target = pose(0.0, 0.9, 1.2, 0.9);  // gripper pointing down
  RobotModel& model = model_;
  const double top = model.tool_pose(q_target).translation().z() + 0.02;
  PlantConfig config;
  ObstacleSpec table;
  table.name = "table";
  table.box_size_m = Eigen::Vector3d(0.6, 0.8, 0.04);
  table.pose.translation() = Eigen::Vector3d(0.55, 0.0, top - 0.02);
  config.obstacles.push_back(table);
  config.initial_q_rad = q_target;
  config.drive_mode = DriveMode::kLocked;
  Plant plant(robot_, config, settling_drives());
  for (int k = 0; k < 5000; ++k) ASSERT_TRUE(plant.step(kNoTorque));
  const GroundTruth& truth = plant.truth();
  ASSERT_LT(truth.q_dot_rad_per_s.cwiseAbs().maxCoeff(), 1e-4) << "not settled";

  // The force on the arm and the joint torques it produces, from Bullet's contacts.
  const BodyId table_id = plant.world().find_body("table");
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
  JointVector tau_contact = JointVector::Zero(4);
  double weight = 0.0;
  for (const ContactPoint& c : truth.contacts) {
    const bool arm_is_a = c.body_b == table_id;
    const Eigen::Vector3d f = arm_is_a ? c.force_on_a_N : -c.force_on_a_N;
    const BodyId link_body = arm_is_a ? c.body_a : c.body_b;
    const int link = plant.world().bodies()[link_body].link_index;
    ASSERT_GE(link, 0);
    for (int i = 0; i <= link; ++i) {
      const Eigen::Isometry3d joint = plant.world().link_pose(i);
      const Eigen::Vector3d axis = joint.linear() * robot_.joints[i].axis;
      tau_contact(i) += axis.cross(c.position_m - joint.translation()).dot(f);
    }
    force += f;
    centroid += std::abs(c.normal_force_N) * c.position_m;
    weight += std::abs(c.normal_force_N);
  }
  ASSERT_GT(force.norm(), 2.0) << "the arm does not press on the table";
  centroid /= weight;

  JointVector g;
  model.gravity(truth.q_rad, &g);
  const JointVector implied_tau = g - truth.tau_joint_Nm;
  // Joint torques: within 5 % of the largest.
  EXPECT_LT((implied_tau - tau_contact).cwiseAbs().maxCoeff(),
            0.05 * implied_tau.cwiseAbs().maxCoeff())
      << "implied " << implied_tau.transpose() << " contact " << tau_contact.transpose();
  // Force: the least-squares solution of J_c^T F = g - tau_joint at the centroid.
  Eigen::Matrix<double, 3, 4> jc;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Isometry3d joint = plant.world().link_pose(i);
    jc.col(i) = (joint.linear() * robot_.joints[i].axis).cross(centroid - joint.translation());
  }
  const Eigen::Vector3d implied_force =
      jc.transpose().completeOrthogonalDecomposition().solve(Eigen::Vector4d(implied_tau));
  EXPECT_NEAR(implied_force.z(), force.z(), 0.05 * std::abs(force.z()))
      << "implied " << implied_force.transpose() << " contact " << force.transpose();
}

TEST_F(PlantTest, GraspAndReleaseOfThePayloadChangeTheGravityLoadByItsWeight) {
  PlantConfig config;
  config.initial_q_rad = pose(0.0, 0.7, 0.9, 0.6);
  config.drive_mode = DriveMode::kLocked;
  RobotModel model(robot_);
  const Eigen::Isometry3d tool = model.tool_pose(config.initial_q_rad);
  ObstacleSpec payload;
  payload.name = "payload";
  payload.box_size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
  payload.mass_kg = 0.5;
  payload.pose = tool;
  payload.pose.translation() = tool * Eigen::Vector3d(0, 0, 0.025);  // just beyond the fingertips
  config.obstacles.push_back(payload);
  Plant plant(robot_, config, settling_drives());
  const BodyId id = plant.world().find_body("payload");
  ASSERT_TRUE(plant.world().grasp(id));
  EXPECT_FALSE(plant.world().grasp(id));  // already held
  for (int k = 0; k < 5000; ++k) ASSERT_TRUE(plant.step(kNoTorque));
  // Held: the springs carry the arm (KDL) plus the payload's weight at its
  // centre, m g through the payload's point Jacobian.
  const auto payload_torque = [&](const JointVector& q) {
    JointVector tau = JointVector::Zero(4);
    const Eigen::Vector3d c = plant.world().body_pose(id).translation();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Isometry3d joint = model.link_pose(q, i);
      const Eigen::Vector3d axis = joint.linear() * robot_.joints[i].axis;
      tau(i) = -axis.cross(c - joint.translation()).dot(0.5 * Eigen::Vector3d(0, 0, -9.81));
    }
    return tau;
  };
  JointVector g;
  model.gravity(plant.truth().q_rad, &g);
  const JointVector expected = payload_torque(plant.truth().q_rad);
  const JointVector carried = plant.truth().tau_joint_Nm - g;
  ASSERT_GT(expected.cwiseAbs().maxCoeff(), 1.0);
  // Within 1 % of the largest payload torque (settled to 1e-4 rad/s).
  EXPECT_LT((carried - expected).cwiseAbs().maxCoeff(), 0.01 * expected.cwiseAbs().maxCoeff())
      << "carried " << carried.transpose() << " expected " << expected.transpose();

  ASSERT_TRUE(plant.world().release(id));
  EXPECT_FALSE(plant.world().is_grasped(id));
  for (int k = 0; k < 5000; ++k) ASSERT_TRUE(plant.step(kNoTorque));
  model.gravity(plant.truth().q_rad, &g);
  EXPECT_LT((plant.truth().tau_joint_Nm - g).cwiseAbs().maxCoeff(),
            0.01 * expected.cwiseAbs().maxCoeff());
  EXPECT_LT(plant.world().body_pose(id).translation().z(), tool.translation().z() - 0.5)
      << "the released payload did not fall";
  // The ground truth carries the same pose.
  EXPECT_TRUE(plant.truth().body_poses[id].isApprox(plant.world().body_pose(id)));
}

TEST_F(PlantTest, NonFiniteCommandStopsThePlantNamingTheTimeAndJoint) {
  Plant plant(robot_, PlantConfig{});
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(plant.step(kNoTorque));
  MotorCommand bad{JointVector::Zero(4)};
  bad.motor_torque_Nm(2) = std::nan("");
  EXPECT_FALSE(plant.step(bad));
  EXPECT_TRUE(plant.status().diverged);
  EXPECT_EQ(plant.status().joint, 2);
  EXPECT_NE(plant.status().reason.find("in joint 3"), std::string::npos) << plant.status().reason;
  EXPECT_NE(plant.status().reason.find("t = 0.01"), std::string::npos) << plant.status().reason;
  const double t = plant.time_s();
  EXPECT_FALSE(plant.step(kNoTorque));  // refuses to go on, keeps what it had
  EXPECT_EQ(plant.time_s(), t);
}

TEST_F(PlantTest, RunawayStateIsReportedAsDivergence) {
  PlantConfig config;
  config.divergence_velocity_margin = 50.0 / 3.0;  // 50 rad/s for the 3 rad/s of the URDF
  Plant plant(robot_, config);
  // Sideways at the tool: spins the base yaw joint far past 50 rad/s within its range.
  plant.set_push(plant.world().link_body(3), Eigen::Vector3d(0, 5000.0, 0), Eigen::Vector3d(0, 0, 0.17));
  bool running = true;
  for (int k = 0; k < 1000 && running; ++k) running = plant.step(kNoTorque);
  EXPECT_FALSE(running);
  EXPECT_NE(plant.status().reason.find("beyond the divergence limit"), std::string::npos);
  EXPECT_NE(plant.status().reason.find("limit 50.0 rad/s"), std::string::npos) << plant.status().reason;
}

// The divergence limits are the URDF's velocity limits times the stated
// margin, per joint (not one number for every robot).
TEST_F(PlantTest, DivergenceLimitsAreTheUrdfVelocityLimitsTimesTheMargin) {
  EXPECT_EQ(kDivergenceVelocityMargin, 30.0);
  for (const std::filesystem::path& urdf :
       {testing::biorob_urdf(), testing::source_path("tests/data/two_link/two_link.urdf")}) {
    const RobotDescription robot = load_robot_description(urdf);
    Plant plant(robot, PlantConfig{});
    ASSERT_EQ(plant.divergence_velocity_limits().size(), robot.dof());
    for (int i = 0; i < robot.dof(); ++i)
      EXPECT_DOUBLE_EQ(plant.divergence_velocity_limits()(i),
                       kDivergenceVelocityMargin * robot.joints[i].velocity_limit_rad_per_s)
          << urdf << " joint " << i + 1;
  }
  // The BioRob's 3 rad/s: the run stops once a joint passes 90 rad/s, far
  // below the 500 rad/s it once took. The push spins joint 1 up by about
  // 40 rad/s per control period here, so it stops within one period of 90.
  Plant plant(robot_, PlantConfig{});
  plant.set_push(plant.world().link_body(3), Eigen::Vector3d(0, 5000.0, 0), Eigen::Vector3d(0, 0, 0.17));
  double fastest = 0.0;
  while (plant.step(kNoTorque)) fastest = std::max(fastest, plant.truth().q_dot_rad_per_s.cwiseAbs().maxCoeff());
  EXPECT_LE(fastest, 90.0);
  EXPECT_NE(plant.status().reason.find("limit 90.0 rad/s"), std::string::npos) << plant.status().reason;
}

TEST_F(PlantTest, SameConfigurationGivesTheSameTrajectoryBitForBit) {
  PlantConfig config;
  config.initial_q_rad = pose(0.2, 0.5, 0.6, 0.2);
  config.start_in_equilibrium = false;
  config.sensors.joint_noise_std_rad = 1e-4;
  Plant a(robot_, config), b(robot_, config);
  MotorCommand command{JointVector::Constant(4, 0.01)};
  for (int k = 0; k < 500; ++k) {
    a.step(command);
    b.step(command);
  }
  EXPECT_EQ(a.truth().q_rad, b.truth().q_rad);
  EXPECT_EQ(a.readings().joint_position_rad, b.readings().joint_position_rad);
  EXPECT_EQ(a.readings().motor_position_rad, b.readings().motor_position_rad);
}

// Issue 17: the engine's invariants are SEABED_CHECKs, which the release
// build keeps (assert was compiled out): a command of the wrong size stops the
// process instead of reading past the end of a vector.
TEST(PlantDeathTest, ACommandOfTheWrongSizeStopsWithTheBrokenInvariant) {
  const RobotDescription robot = load_robot_description(testing::biorob_urdf());
  Plant plant(robot, PlantConfig{});
  MotorCommand command;
  command.motor_torque_Nm = JointVector::Zero(robot.dof() - 1);
  EXPECT_DEATH(plant.step(command), "internal invariant failed: command.motor_torque_Nm.size\\(\\) == n");
}

TEST(SeaDrivesDeathTest, ACouplingOfAnotherSizeStopsWithTheBrokenInvariant) {
  const RobotDescription robot = load_robot_description(testing::biorob_urdf());
  DriveParams params = DriveParams::from(robot);
  params.coupling = JointMatrix::Identity(2, 2);
  EXPECT_DEATH(SeaDrives drives(params), "internal invariant failed: params_.coupling.rows\\(\\) == n");
}

}  // namespace
}  // namespace seabed
