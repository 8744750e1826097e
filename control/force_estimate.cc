#include "control/force_estimate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace seabed {

ForceEstimate estimate_tool_force(const PointJacobian& jacobian, const JointVector& tau_ext_Nm,
                                  const ForceEstimateParams& params) {
  ForceEstimate out;
  const Eigen::Matrix3d jjt = jacobian * jacobian.transpose();
  // Eigenvalues of the symmetric 3x3 J J^T are the squared singular values.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(jjt, Eigen::EigenvaluesOnly);
  out.sigma_min_m = std::sqrt(std::max(0.0, eigen.eigenvalues()(0)));
  double lambda2 = params.lambda0_m * params.lambda0_m;
  if (out.sigma_min_m < params.epsilon_m) {
    const double ratio = out.sigma_min_m / params.epsilon_m;
    lambda2 += params.lambda_max_m * params.lambda_max_m * (1.0 - ratio * ratio);
  }
  out.force_N = (jjt + lambda2 * Eigen::Matrix3d::Identity()).ldlt().solve(jacobian * tau_ext_Nm);
  out.valid = out.sigma_min_m >= params.valid_sigma_m;
  return out;
}

}  // namespace seabed
