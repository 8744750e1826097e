// The tool force from the external joint torques (control/force_estimate.cc):
// the undamped solution away from singular poses, its damping and the
// validity flag near them, and the retreat's joint motion.

#include "control/force_estimate.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>

namespace seabed {
namespace {

// A well-conditioned 3x4 Jacobian [m/rad] (sigma_min well above 0.05 m).
PointJacobian regular() {
  PointJacobian j(3, 4);
  j << 0.4, 0.0, 0.1, 0.0,
       0.0, 0.3, 0.0, 0.1,
       0.1, 0.0, 0.3, 0.05;
  return j;
}

double sigma_min(const PointJacobian& j) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(j)).singularValues().minCoeff();
}

TEST(ForceEstimate, RecoversTheForceOfItsJointTorquesAwayFromASingularPose) {
  const PointJacobian j = regular();
  ASSERT_GT(sigma_min(j), 0.1);
  const Eigen::Vector3d force(5.0, -2.0, 10.0);
  const JointVector tau = j.transpose() * force;  // tau_ext = J_v^T F
  const ForceEstimate e = estimate_tool_force(j, tau);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.sigma_min_m, sigma_min(j), 1e-9);
  // Only lambda_0 = 1 mm damps it: a relative error of about (lambda_0 / sigma)^2.
  EXPECT_LT((e.force_N - force).norm(), 1e-3 * force.norm());
}

TEST(ForceEstimate, IsInvalidAndDampedAtASingularPose) {
  PointJacobian j = regular();
  j.row(2).setZero();  // no joint moves the tool along z
  const JointVector tau = JointVector::Constant(4, 0.5);
  const ForceEstimate e = estimate_tool_force(j, tau);
  EXPECT_FALSE(e.valid);
  EXPECT_NEAR(e.sigma_min_m, 0.0, 1e-6);
  EXPECT_TRUE(e.force_N.allFinite());
  EXPECT_NEAR(e.force_N.z(), 0.0, 1e-9);
  // Stricter validity: the same regular pose is invalid once valid_sigma_m is above its sigma_min.
  ForceEstimateParams strict;
  strict.valid_sigma_m = 1.0;
  EXPECT_FALSE(estimate_tool_force(regular(), tau, strict).valid);
}

TEST(ForceEstimate, TheRetreatsJointMotionMovesTheToolByTheGivenStep) {
  const PointJacobian j = regular();
  const Eigen::Vector3d dx(0.0, 0.0, 0.01);
  const JointVector dq = joint_motion_for(j, dx);
  ASSERT_EQ(dq.size(), 4);
  EXPECT_LT((j * dq - dx).norm(), 1e-3 * dx.norm());
}

}  // namespace
}  // namespace seabed
