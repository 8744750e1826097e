#pragma once
// The external force at the tool point from the external joint torques of the
// momentum observer: tau_ext = J_v^T F, solved by damped least squares
//   F = (J_v J_v^T + lambda^2 I)^-1 J_v tau_ext
// with the damping growing near a singular pose (Nakamura and Hanafusa 1986;
// Maciejewski and Klein 1988):
//   lambda^2 = lambda_0^2                                   sigma_min >= epsilon
//   lambda^2 = lambda_0^2 + lambda_max^2 (1 - (sigma_min / epsilon)^2)  otherwise
// where sigma_min is J_v's smallest singular value [m/rad]. Away from
// singular poses (sigma_min >= epsilon) this is the undamped solution the
// paper uses (lambda_0 = 1e-3 m only keeps the solve regular).
//
// Validity: a joint-torque error of e Nm reads as up to e / sigma_min N at the
// tool, so below valid_sigma_m the estimate is flagged invalid: with the
// defaults (0.05 m) a 0.5 Nm residual error (the size of the observer's
// residual in free motion on the nominal model) would read as more than the
// paper's 10 N threshold. The detectors then fall back to joint space
// (safety/contact_supervisor.h). Never allocates.

#include <Eigen/Core>

#include "control/robot_model.h"
#include "description/joint_vector.h"

namespace seabed {

struct ForceEstimateParams {
  double lambda0_m = 1.0e-3;      // damping everywhere (regularises the solve)
  double epsilon_m = 0.05;        // below this sigma_min the damping grows
  double lambda_max_m = 0.05;     // damping at sigma_min = 0
  double valid_sigma_m = 0.05;    // below this sigma_min the estimate is invalid
};

struct ForceEstimate {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();
  double sigma_min_m = 0.0;
  bool valid = true;
};

// Preconditions: jacobian has tau's size of columns (dof >= 1).
ForceEstimate estimate_tool_force(const PointJacobian& jacobian, const JointVector& tau_ext_Nm,
                                  const ForceEstimateParams& params = {});

// The joint motion that moves the tool point by dx [m], by the same damped
// least squares: dq = J_v^T (J_v J_v^T + lambda^2 I)^-1 dx (for a retreat).
JointVector joint_motion_for(const PointJacobian& jacobian, const Eigen::Vector3d& dx_m,
                             const ForceEstimateParams& params = {});

}  // namespace seabed
