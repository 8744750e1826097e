#include "control/inverse_kinematics.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace seabed {
namespace {

const std::filesystem::path kUrdf =
    std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/biorob_x5.urdf";

TEST(ArmInverseKinematics, ForwardKinematicsOfTheSolutionGivesBackTheTarget) {
  const RobotDescription robot = load_robot_description(kUrdf);
  const RobotModel model(robot);
  const ArmInverseKinematics ik(model, robot);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int solved = 0;
  for (int k = 0; k < 200; ++k) {
    // A reachable target: FK of a random pose, then solved from a far hint.
    JointVector q(4);
    q << 1.5 * u(rng), 1.2 * u(rng), 0.2 + 1.3 * std::abs(u(rng)), 1.5 * u(rng);
    const Eigen::Vector3d x = model.tool_pose(q).translation();
    const double pitch = q(1) + q(2) + q(3);
    JointVector solution;
    ASSERT_TRUE(ik.solve(x, pitch, JointVector::Zero(4), &solution));
    EXPECT_LT((model.tool_pose(solution).translation() - x).norm(), 1e-9);
    EXPECT_NEAR(solution(1) + solution(2) + solution(3), pitch, 1e-9);
    // From the pose itself as hint, the same branch comes back.
    ASSERT_TRUE(ik.solve(x, pitch, q, &solution));
    EXPECT_LT((solution - q).cwiseAbs().maxCoeff(), 1e-8);
    ++solved;
  }
  EXPECT_EQ(solved, 200);
}

TEST(ArmInverseKinematics, EachOfTheFourBranchesComesBackFromItsOwnPoseAsHint) {
  // solve() gives up a branch early once the joints known so far are already
  // farther from the hint than the best branch; it must still return the
  // nearest one. Poses on every branch: turned either way (|q1| up to 2.9
  // rad, inside joint 1's limit of 2.967; the arm leaning forward or back) and the elbow bent either way. From the pose
  // itself as hint, its own branch is at distance ~0 and must come back; from
  // a hint a little off, too (the other branches are at least 0.4 rad away).
  const RobotDescription robot = load_robot_description(kUrdf);
  const RobotModel model(robot);
  const ArmInverseKinematics ik(model, robot);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int elbow_back = 0, leaning_back = 0;
  for (int k = 0; k < 400; ++k) {
    JointVector q(4);
    const double elbow = u(rng) > 0.0 ? 1.0 : -1.0;
    q << 2.9 * u(rng), 1.2 * u(rng), elbow * (0.2 + 1.3 * std::abs(u(rng))), 1.5 * u(rng);
    const Eigen::Vector3d x = model.tool_pose(q).translation();
    const double pitch = q(1) + q(2) + q(3);
    JointVector hint = q, solution;
    ASSERT_TRUE(ik.solve(x, pitch, hint, &solution));
    EXPECT_LT((solution - q).cwiseAbs().maxCoeff(), 1e-8) << "q = " << q.transpose();
    hint += JointVector::Constant(4, 0.02);
    ASSERT_TRUE(ik.solve(x, pitch, hint, &solution));
    EXPECT_LT((solution - q).cwiseAbs().maxCoeff(), 1e-8) << "q = " << q.transpose();
    elbow_back += q(2) < 0.0;
    // The tool behind the base (as seen along the base yaw q1) is the branch
    // turned away from the target.
    const Eigen::Vector2d forward(std::cos(q(0)), std::sin(q(0)));
    leaning_back += forward.dot(x.head<2>()) < 0.0;
  }
  // Not vacuous: each kind of branch occurs often.
  EXPECT_GT(elbow_back, 100);
  EXPECT_GT(leaning_back, 50);
}

TEST(ArmInverseKinematics, TargetBeyondReachIsRefused) {
  const RobotDescription robot = load_robot_description(kUrdf);
  const RobotModel model(robot);
  const ArmInverseKinematics ik(model, robot);
  JointVector q;
  EXPECT_FALSE(ik.solve(Eigen::Vector3d(1.2, 0.0, 0.3), std::numbers::pi / 2, JointVector(), &q));
}

// Every solution lies within the URDF's limits (biorob_x5: +-2.967, +-1.92,
// +-2.5, +-2.0 rad), from poses across twice the joints' ranges; a pose within
// them always finds a solution (itself at least).
TEST(ArmInverseKinematics, SolutionsStayWithinTheUrdfJointLimits) {
  const RobotDescription robot = load_robot_description(kUrdf);
  const RobotModel model(robot);
  const ArmInverseKinematics ik(model, robot);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int inside = 0, refused = 0;
  for (int k = 0; k < 1000; ++k) {
    JointVector q(4);
    bool within = true;
    for (int i = 0; i < 4; ++i) {
      const JointDescription& joint = robot.joints[static_cast<std::size_t>(i)];
      q(i) = u(rng) * joint.upper_rad;
      within = within && q(i) >= joint.lower_rad && q(i) <= joint.upper_rad;
    }
    const Eigen::Vector3d x = model.tool_pose(q).translation();
    const double pitch = q(1) + q(2) + q(3);
    JointVector solution;
    const bool solved = ik.solve(x, pitch, JointVector::Zero(4), &solution);
    if (within) {
      ++inside;
      EXPECT_TRUE(solved) << "q = " << q.transpose();
    }
    if (!solved) {
      ++refused;
      EXPECT_FALSE(ik.why_unreachable(x, pitch, JointVector::Zero(4)).empty());
      continue;
    }
    EXPECT_LT((model.tool_pose(solution).translation() - x).norm(), 1e-9);
    for (int i = 0; i < 4; ++i) {
      const JointDescription& joint = robot.joints[static_cast<std::size_t>(i)];
      EXPECT_GE(solution(i), joint.lower_rad) << "joint " << i + 1 << ", q = " << q.transpose();
      EXPECT_LE(solution(i), joint.upper_rad) << "joint " << i + 1 << ", q = " << q.transpose();
    }
  }
  // Not vacuous: many poses inside the limits, and many targets refused.
  EXPECT_GT(inside, 30);
  EXPECT_GT(refused, 100);
}

// The tool 0.65 m up above the base, pointing down: the arm reaches it, but
// every branch needs joint 4 beyond its limit of 2 rad; the nearest one at
// 123.2 deg (q2 + q3 = 56.8 deg of a pitch of 180). With the limits widened, the
// same IK finds it: the limit, not the reach, refuses it.
TEST(ArmInverseKinematics, ATargetThatNeedsAJointBeyondItsLimitIsRefusedNamingTheJointAndLimit) {
  const RobotDescription robot = load_robot_description(kUrdf);
  const RobotModel model(robot);
  const ArmInverseKinematics ik(model, robot);
  const Eigen::Vector3d x(0.15, 0.0, 0.65);
  const double pitch = std::numbers::pi;
  JointVector q;
  EXPECT_FALSE(ik.solve(x, pitch, JointVector::Zero(4), &q));
  EXPECT_EQ(ik.why_unreachable(x, pitch, JointVector::Zero(4)),
            "needs joint 4 (joint4) at 123.2 deg, beyond its upper limit 114.6 deg (URDF)");

  RobotDescription wide = robot;
  for (JointDescription& joint : wide.joints) {
    joint.lower_rad = -2.0 * std::numbers::pi;
    joint.upper_rad = 2.0 * std::numbers::pi;
  }
  const ArmInverseKinematics unlimited(model, wide);
  ASSERT_TRUE(unlimited.solve(x, pitch, JointVector::Zero(4), &q));
  EXPECT_LT((model.tool_pose(q).translation() - x).norm(), 1e-9);
  // 0.05 deg: the rounding of the message.
  EXPECT_NEAR(q(3) * 180.0 / std::numbers::pi, 123.2, 0.05);
  EXPECT_EQ(unlimited.why_unreachable(x, pitch, JointVector::Zero(4)), "");
}

// A joint angle a turn off its limits is the same pose: a pitch given a turn
// up gives the solution of the pitch itself.
TEST(ArmInverseKinematics, AnAngleATurnOutsideItsLimitsIsTurnedBackIn) {
  const RobotDescription robot = load_robot_description(kUrdf);
  const RobotModel model(robot);
  const ArmInverseKinematics ik(model, robot);
  JointVector q(4);
  q << 0.3, 0.8, 1.4, 0.9;
  const Eigen::Vector3d x = model.tool_pose(q).translation();
  const double pitch = q(1) + q(2) + q(3);
  JointVector turned;
  ASSERT_TRUE(ik.solve(x, pitch + 2.0 * std::numbers::pi, q, &turned));
  EXPECT_LT((turned - q).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace seabed
