#include "control/force_estimate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace seabed {

namespace {

// J_v J_v^T, its smallest singular value and the damping lambda^2 for it.
struct Damped {
  Eigen::Matrix3d jjt;
  double sigma_min_m = 0.0;
  double lambda2 = 0.0;
};

Damped damped(const PointJacobian& jacobian, const ForceEstimateParams& params) {
  Damped d;
  d.jjt = jacobian * jacobian.transpose();
  // Eigenvalues of the symmetric 3x3 J J^T are the squared singular values.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(d.jjt, Eigen::EigenvaluesOnly);
  d.sigma_min_m = std::sqrt(std::max(0.0, eigen.eigenvalues()(0)));
  d.lambda2 = params.lambda0_m * params.lambda0_m;
  if (d.sigma_min_m < params.epsilon_m) {
    const double ratio = d.sigma_min_m / params.epsilon_m;
    d.lambda2 += params.lambda_max_m * params.lambda_max_m * (1.0 - ratio * ratio);
  }
  return d;
}

}  // namespace

ForceEstimate estimate_tool_force(const PointJacobian& jacobian, const JointVector& tau_ext_Nm,
                                  const ForceEstimateParams& params) {
  ForceEstimate out;
  const Damped d = damped(jacobian, params);
  out.sigma_min_m = d.sigma_min_m;
  out.force_N = (d.jjt + d.lambda2 * Eigen::Matrix3d::Identity()).ldlt().solve(jacobian * tau_ext_Nm);
  out.valid = out.sigma_min_m >= params.valid_sigma_m;
  return out;
}

JointVector joint_motion_for(const PointJacobian& jacobian, const Eigen::Vector3d& dx_m,
                             const ForceEstimateParams& params) {
  const Damped d = damped(jacobian, params);
  return jacobian.transpose() * (d.jjt + d.lambda2 * Eigen::Matrix3d::Identity()).ldlt().solve(dx_m);
}

}  // namespace seabed
