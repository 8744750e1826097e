// The torque limits of the shipped drive data against the two requirements
// they were chosen for (assets/robots/biorob_x5/README.md): hold the 500 g
// payload at full reach; and the worst-case vertical clamping force of the
// gripper on a table they allow, which is about twice the 25 N published for
// the BioRob (Lens and von Stryk, IROS 2012): a limit that holds the payload
// cannot also cap the press, contact mode must.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "control/robot_model.h"

namespace seabed {
namespace {

const std::filesystem::path kUrdf =
    std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/biorob_x5.urdf";

TEST(TorqueLimits, HoldTheNominalPayloadAtFullReachWithMargin) {
  const RobotDescription robot = load_robot_description(kUrdf);
  RobotModel model(robot);
  const JointVector q = (JointVector(4) << 0.0, std::numbers::pi / 2, 0.0, 0.0).finished();
  JointVector g;
  model.gravity(q, &g);
  // The payload (0.5 kg at the tool point) adds m g times its lever to each pitch joint.
  const Eigen::Vector3d tool = model.tool_pose(q).translation();
  for (int i = 1; i < 4; ++i) {
    const double lever = tool.x() - model.link_pose(q, i).translation().x();
    const double needed = std::abs(g(i)) + 0.5 * 9.81 * lever;
    std::printf("joint %d holds %.2f Nm at full reach with the payload, limit %.1f Nm\n", i + 1,
                needed, robot.drives[i].torque_limit_reflected_Nm);
    // At least 20 % margin left for accelerating the arm.
    EXPECT_LT(needed, robot.drives[i].torque_limit_reflected_Nm / 1.2) << "joint " << i + 1;
  }
}

// The largest vertical force the gripper can press on a table with the tool
// `reach_min..reach_max` m out and 0 to 0.2 m above the base, pointing down
// (q2 + q3 + q4 = pi). At rest the table pushes the tool up with f, so the
// motors hold tau = g(q) - J^T (0, 0, f) = g(q) - f J_z^T (g: the torque that
// holds the arm against gravity, KDL's sign): the weight helps the press. The
// largest f with |tau_i| <= limit_i for every joint is that pose's clamping
// force; the worst case is the largest over the poses.
double worst_clamping_force_N(double reach_min, double reach_max) {
  const RobotDescription robot = load_robot_description(kUrdf);
  RobotModel model(robot);
  const JointVector limits = robot.torque_limits();
  double worst = 0.0;
  Eigen::Vector3d worst_at = Eigen::Vector3d::Zero();
  ToolJacobian jacobian;
  for (double q2 = 0.0; q2 <= 1.9; q2 += 0.01) {
    for (double q3 = 0.0; q3 <= 2.5; q3 += 0.01) {
      const double q4 = std::numbers::pi - q2 - q3;
      if (q4 < robot.joints[3].lower_rad || q4 > robot.joints[3].upper_rad) continue;
      const JointVector q = (JointVector(4) << 0.0, q2, q3, q4).finished();
      const Eigen::Vector3d tool = model.tool_pose(q).translation();
      if (tool.z() < 0.0 || tool.z() > 0.2 || tool.x() < reach_min || tool.x() > reach_max) continue;
      JointVector g;
      model.gravity(q, &g);
      model.tool_jacobian(q, &jacobian);
      double force = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 4; ++i) {
        const double lever = jacobian(2, i);  // d z_tool / d q_i
        if (std::abs(lever) < 1e-9) continue;
        // Pressing down with f: tau_i = g_i - f * lever (tool pushed up by the table).
        const double upper = (g(i) + limits(i)) / lever, lower = (g(i) - limits(i)) / lever;
        force = std::min(force, std::max(upper, lower));
      }
      if (std::isfinite(force) && force > worst) {
        worst = force;
        worst_at = tool;
      }
    }
  }
  std::printf("worst-case clamping force %.1f N at tool (%.3f, %.3f) m (reach %.2f..%.2f m)\n",
              worst, worst_at.x(), worst_at.z(), reach_min, reach_max);
  return worst;
}

TEST(TorqueLimits, WorstCaseClampingForceFromMidReachOutIsAboutTwiceThePublishedTwentyFiveNewtons) {
  // From 0.4 m out (the table region of the paper's experiments) gravity and
  // the limits together press about 50 N; the hand_clamp scenario measures
  // 46-53 N unheld in Bullet (docs/safety.md).
  const double worst = worst_clamping_force_N(0.40, 0.75);
  EXPECT_GT(worst, 40.0);
  EXPECT_LT(worst, 70.0);
}

TEST(TorqueLimits, ClampingForceGrowsTowardsTheBaseAsTheLeverShrinks) {
  // Closer in, the same shoulder torque presses harder: a torque limit that
  // still holds the payload at full reach cannot cap the force everywhere.
  // README.md beside the robot says so; contact mode must.
  EXPECT_GT(worst_clamping_force_N(0.25, 0.30), 1.5 * worst_clamping_force_N(0.40, 0.45));
}

}  // namespace
}  // namespace seabed
