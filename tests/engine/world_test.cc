#include "engine/world.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>

#include "control/robot_model.h"
#include "description/input_error.h"
#include "test_support.h"

namespace seabed {
namespace {

ObstacleSpec table_spec() {
  ObstacleSpec table;
  table.name = "table";
  table.box_size_m = Eigen::Vector3d(0.8, 1.2, 0.05);
  table.pose.translation() = Eigen::Vector3d(0.6, 0.0, 0.175);  // top at z = 0.2 m
  return table;
}

double summed_normal_force_on(const World& world, BodyId body) {
  double total = 0.0;
  for (const ContactPoint& c : world.contacts()) {
    if (c.body_a == body) total += c.normal_force_N;
    if (c.body_b == body) total -= c.normal_force_N;
  }
  return total;
}

class WorldTest : public ::testing::Test {
 protected:
  RobotDescription robot_ = load_robot_description(testing::biorob_urdf());
  WorldConfig config_;
};

TEST_F(WorldTest, BoxRestingOnTheTableIsCarriedByContactForcesEqualToItsWeight) {
  World world(robot_, config_);
  world.add_obstacle(table_spec());
  ObstacleSpec box;
  box.name = "box";
  box.box_size_m = Eigen::Vector3d(0.1, 0.08, 0.06);
  box.mass_kg = 1.3;
  box.pose.translation() = Eigen::Vector3d(0.6, 0.3, 0.2 + 0.03 + 0.002);
  const BodyId id = world.add_obstacle(box);
  double mean = 0.0;
  const int settle = 4000, average = 800;  // 1 s to settle, then 0.2 s averaged, at 4 kHz
  for (int k = 0; k < settle + average; ++k) {
    world.step(2.5e-4);
    // The table is body B or A; the force on the box is counted with its sign.
    if (k >= settle) mean += std::abs(summed_normal_force_on(world, id)) / average;
  }
  const double weight = 1.3 * 9.81;
  EXPECT_NEAR(mean, weight, 0.02 * weight);
  // At rest on the top face (compliant contact: sinks by m g / k = 0.06 mm).
  EXPECT_NEAR(world.body_pose(id).translation().z(), 0.23, 1e-3);
}

TEST_F(WorldTest, EveryObstacleShapeComesToRestOnTheTableAtItsOwnHeight) {
  // A name of this process's own: the release and the sanitizer suites may run at once.
  const std::filesystem::path mesh =
      std::filesystem::temp_directory_path() / ("seabed_cube_" + std::to_string(::getpid()) + ".obj");
  {
    std::ofstream out(mesh);
    out << "v -0.05 -0.05 -0.05\nv 0.05 -0.05 -0.05\nv 0.05 0.05 -0.05\nv -0.05 0.05 -0.05\n"
           "v -0.05 -0.05 0.05\nv 0.05 -0.05 0.05\nv 0.05 0.05 0.05\nv -0.05 0.05 0.05\n"
           "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
           "f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  }
  World world(robot_, config_);
  world.add_obstacle(table_spec());
  struct Case {
    ObstacleSpec spec;
    double rest_z;  // centre height at rest on the top at z = 0.2
  };
  std::vector<Case> cases(4);
  cases[0].spec.shape = ObstacleSpec::Shape::kBox;
  cases[0].spec.box_size_m = Eigen::Vector3d(0.1, 0.1, 0.04);
  cases[0].rest_z = 0.22;
  cases[1].spec.shape = ObstacleSpec::Shape::kSphere;
  cases[1].spec.radius_m = 0.03;
  cases[1].rest_z = 0.23;
  cases[2].spec.shape = ObstacleSpec::Shape::kCylinder;  // standing on its end
  cases[2].spec.radius_m = 0.03;
  cases[2].spec.length_m = 0.12;
  cases[2].rest_z = 0.26;
  cases[3].spec.shape = ObstacleSpec::Shape::kMesh;
  cases[3].spec.mesh_path = mesh;
  cases[3].rest_z = 0.25;
  std::vector<BodyId> ids;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    cases[i].spec.name = "shape" + std::to_string(i);
    cases[i].spec.mass_kg = 0.5;
    cases[i].spec.pose.translation() = Eigen::Vector3d(0.4 + 0.15 * static_cast<double>(i), -0.3, cases[i].rest_z + 0.01);
    ids.push_back(world.add_obstacle(cases[i].spec));
  }
  std::filesystem::remove(mesh);  // loaded
  for (int k = 0; k < 8000; ++k) world.step(2.5e-4);  // 2 s
  for (std::size_t i = 0; i < cases.size(); ++i) {
    // Within 1.5 mm: compliance (0.03 mm) plus the hull's collision margin (1 mm).
    EXPECT_NEAR(world.body_pose(ids[i]).translation().z(), cases[i].rest_z, 1.5e-3) << "shape " << i;
    // At rest: below 3 mm/s (the convex hull's contact points keep a jitter of
    // about 1.5 mm/s that the primitives do not have).
    EXPECT_LT(world.body_linear_velocity(ids[i]).norm(), 3e-3) << "shape " << i;
  }
}

TEST_F(WorldTest, BulletArmMatchesTheKdlModelsKinematicsAndGravity) {
  // Two independent builds of the same URDF: Bullet's multibody (link poses,
  // gravity from the poses by hand) and KDL's chain (control/robot_model).
  World world(robot_, config_);
  RobotModel model(robot_);
  const JointVector zero = JointVector::Zero(4);
  for (const auto& values : {std::array{0.0, 0.0, 0.0, 0.0}, std::array{0.3, 0.8, -0.6, 1.1},
                             std::array{-1.2, -0.4, 1.5, -0.7}}) {
    const JointVector q = Eigen::Map<const Eigen::Vector4d>(values.data());
    world.set_arm_state(q, zero);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Isometry3d a = world.link_pose(i), b = model.link_pose(q, i);
      EXPECT_LT((a.translation() - b.translation()).norm(), 1e-12);
      EXPECT_LT((a.linear() - b.linear()).norm(), 1e-12);
    }
    EXPECT_LT((world.tool_pose().translation() - model.tool_pose(q).translation()).norm(), 1e-12);
    JointVector g_world, g_model;
    world.gravity_torques(&g_world);
    model.gravity(q, &g_model);
    EXPECT_LT((g_world - g_model).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + g_model.norm()));
  }
}

// The adaptive substeps' nearness test: a free ball at known gaps above the
// table (sphere on box), the arm's tool point inside a fixed ball (arm link on
// an obstacle), and two fixed bodies touching, which never count (Bullet does
// not collide them either).
TEST_F(WorldTest, AnyPairWithinTheMarginIsFoundAtTheDistanceBulletsClosestPointsGive) {
  World world(robot_, config_);
  world.add_obstacle(table_spec());  // top at z = 0.2 m, far below the arm at q = 0
  ObstacleSpec ball;
  ball.name = "ball";
  ball.shape = ObstacleSpec::Shape::kSphere;
  ball.radius_m = 0.03;
  ball.mass_kg = 0.5;
  ball.pose.translation() = Eigen::Vector3d(0.8, 0.4, 0.2 + 0.03 + 0.005);  // 5 mm above the top
  world.add_obstacle(ball);
  EXPECT_TRUE(world.any_pair_within(0.01));
  EXPECT_TRUE(world.any_pair_within(0.0051));
  EXPECT_FALSE(world.any_pair_within(0.0049));
  EXPECT_FALSE(world.any_pair_within(0.003));
  for (int k = 0; k < 4000; ++k) world.step(2.5e-4);  // falls 5 mm and comes to rest on the top in 1 s
  ASSERT_FALSE(world.contacts().empty());
  EXPECT_TRUE(world.any_pair_within(1e-4));

  World arm_world(robot_, config_);
  EXPECT_FALSE(arm_world.any_pair_within(0.05)) << "the arm alone: its links never collide with each other";
  ObstacleSpec marker;
  marker.name = "marker";
  marker.shape = ObstacleSpec::Shape::kSphere;
  marker.radius_m = 0.01;
  marker.pose.translation() = arm_world.tool_pose().translation() + Eigen::Vector3d(0.3, 0.0, 0.0);
  arm_world.add_obstacle(marker);
  EXPECT_FALSE(arm_world.any_pair_within(0.05));
  ObstacleSpec at_tool = marker;
  at_tool.name = "at_tool";
  at_tool.pose.translation() = arm_world.tool_pose().translation();
  arm_world.add_obstacle(at_tool);
  EXPECT_TRUE(arm_world.any_pair_within(1e-4)) << "a fixed ball around the tool point touches the gripper";

  World fixed_world(robot_, config_);
  ObstacleSpec a = table_spec(), b = table_spec();
  b.name = "second_table";
  b.pose.translation().z() += 0.05;  // resting on the first, both fixed
  fixed_world.add_obstacle(a);
  fixed_world.add_obstacle(b);
  EXPECT_FALSE(fixed_world.any_pair_within(0.01));
}

// The speed bound of the adaptive substeps: at or above the speed of the tool
// and of every link origin, and for the BioRob at its 3 rad/s joint limits
// (each joint at once) at most the 7.65 m/s PlantConfig::adaptive_margin_m is
// argued from (the tool itself moves at most 2.5 m/s in these poses).
TEST_F(WorldTest, ArmPointSpeedBoundIsAtLeastTheSpeedOfTheToolAndOfEveryLinkOrigin) {
  World world(robot_, config_);
  double largest = 0.0, tool_fastest = 0.0;
  for (const auto& values : {std::array{0.0, 0.0, 0.0, 0.0}, std::array{0.3, 0.8, -0.6, 1.1},
                             std::array{-1.2, -0.4, 1.5, -0.7}, std::array{0.0, 1.2, 0.3, 0.2}}) {
    const JointVector q = Eigen::Map<const Eigen::Vector4d>(values.data());
    for (const auto& rates : {std::array{3.0, 3.0, 3.0, 3.0}, std::array{3.0, -3.0, 3.0, -3.0},
                              std::array{0.0, 0.5, -1.0, 0.0}}) {
      const JointVector q_dot = Eigen::Map<const Eigen::Vector4d>(rates.data());
      world.set_arm_state(q, q_dot);
      const double bound = world.arm_point_speed_bound();
      const double tool = world.point_velocity(world.link_body(3), world.tool_pose().translation()).norm();
      EXPECT_GE(bound, tool);
      tool_fastest = std::max(tool_fastest, tool);
      for (int i = 0; i < 4; ++i)
        EXPECT_GE(bound, world.body_linear_velocity(world.link_body(i)).norm());
      largest = std::max(largest, bound);
    }
  }
  std::printf("largest bound at the 3 rad/s limits: %.2f m/s (the tool: %.2f m/s)\n", largest, tool_fastest);
  EXPECT_LT(largest, 7.7) << "PlantConfig::adaptive_margin_m's 1 cm is argued from 7.65 m/s";
  world.set_arm_state(JointVector::Zero(4), JointVector::Zero(4));
  EXPECT_EQ(world.arm_point_speed_bound(), 0.0);
  EXPECT_EQ(world.obstacle_point_speed_bound(), 0.0);
}

TEST_F(WorldTest, DuplicateObstacleNameIsRefused) {
  World world(robot_, config_);
  world.add_obstacle(table_spec());
  EXPECT_THROW(world.add_obstacle(table_spec()), InputError);
}

}  // namespace
}  // namespace seabed
