// The convergence test that picks PlantConfig::substeps: an arm-on-table
// impact, whose peak contact force must change by less than 5 % when the
// physics step is halved from the default.

#include <gtest/gtest.h>

#include <cstdio>

#include "control/robot_model.h"
#include "engine/plant.h"
#include "test_support.h"

namespace seabed {
namespace {

// Peak summed normal force of the gripper striking the table, at a given
// number of physics substeps per 1 ms control period.
double impact_peak_force_N(const RobotDescription& robot, int substeps) {
  const JointVector above = (JointVector(4) << 0.0, 0.9, 1.2, 0.9).finished();
  RobotModel model(robot);
  const double top = model.tool_pose(above).translation().z() - 0.01;  // 1 cm below the tool
  PlantConfig config;
  config.substeps = substeps;
  config.initial_q_rad = above;
  config.drive_mode = DriveMode::kLocked;
  ObstacleSpec table;
  table.name = "table";
  table.box_size_m = Eigen::Vector3d(0.6, 0.8, 0.04);
  table.pose.translation() = Eigen::Vector3d(0.55, 0.0, top - 0.02);
  config.obstacles.push_back(table);
  Plant plant(robot, config);
  // Step the braked rotors to where they would hold the arm 4 cm lower: the
  // springs throw the gripper onto the table.
  JointVector below = above;
  below(1) += 0.06;
  below(2) += 0.06;
  JointVector g;
  model.gravity(below, &g);
  plant.drives().reset(plant.drives().equilibrium_rotor_positions(below, g));
  const MotorCommand none{JointVector::Zero(4)};
  const BodyId table_id = plant.world().find_body("table");
  double peak = 0.0;
  for (int k = 0; k < 400; ++k) {
    EXPECT_TRUE(plant.step(none));
    peak = std::max(peak, plant.truth().peak_normal_force_N[table_id]);
  }
  return peak;
}

TEST(PlantConvergence, HalvingTheDefaultPhysicsStepChangesTheImpactPeakForceByUnderFivePercent) {
  const RobotDescription robot = load_robot_description(testing::biorob_urdf());
  const int substeps = PlantConfig{}.substeps;
  for (int n : {1, 2, 16, 32})
    std::printf("impact peak force: %.2f N at %d substeps\n", impact_peak_force_N(robot, n), n);
  const double at_default = impact_peak_force_N(robot, substeps);
  const double halved = impact_peak_force_N(robot, 2 * substeps);
  std::printf("impact peak force: %.2f N at %d substeps, %.2f N at %d\n", at_default, substeps,
              halved, 2 * substeps);
  ASSERT_GT(halved, 5.0) << "no impact happened: the test would prove nothing";
  EXPECT_LT(std::abs(at_default - halved), 0.05 * halved);
}

}  // namespace
}  // namespace seabed
