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
  // nearest one. Poses on every branch: turned either way (|q1| up to pi, the
  // arm leaning forward or back) and the elbow bent either way. From the pose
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
    q << 3.0 * u(rng), 1.2 * u(rng), elbow * (0.2 + 1.3 * std::abs(u(rng))), 1.5 * u(rng);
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

}  // namespace
}  // namespace seabed
