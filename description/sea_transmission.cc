#include "description/sea_transmission.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "description/check.h"

namespace seabed {

double deflection_for_torque(double stiffness_Nm_per_rad, double tau_el_Nm) {
  SEABED_CHECK(stiffness_Nm_per_rad > 0.0);
  const double ratio = std::clamp(tau_el_Nm / stiffness_Nm_per_rad, -1.0, 1.0);
  return -std::asin(ratio);
}

void joint_side_motor_position(const JointVector& reduction, const JointMatrix& coupling,
                               const JointVector& theta_motor, const JointVector& q,
                               JointVector* theta_j, const JointVector* offset_rad) {
  SEABED_CHECK(theta_j != nullptr);
  const Eigen::Index n = q.size();
  SEABED_CHECK(offset_rad == nullptr || offset_rad->size() == n);
  theta_j->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double carried = 0.0;  // what proximal joints take up of tendon i
    for (Eigen::Index k = 0; k < i; ++k) carried += coupling(i, k) * q(k);
    // The offset is added before `carried` is taken off, in this order (the
    // controller's results stay the same to the last bit).
    (*theta_j)(i) = offset_rad != nullptr ? theta_motor(i) / reduction(i) + (*offset_rad)(i) - carried
                                          : theta_motor(i) / reduction(i) - carried;
  }
}

void motor_position_for(const JointVector& reduction, const JointMatrix& coupling,
                        const JointVector& theta_j, const JointVector& q,
                        JointVector* theta_motor) {
  SEABED_CHECK(theta_motor != nullptr);
  const Eigen::Index n = q.size();
  theta_motor->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double carried = 0.0;
    for (Eigen::Index k = 0; k < i; ++k) carried += coupling(i, k) * q(k);
    (*theta_motor)(i) = reduction(i) * (theta_j(i) + carried);
  }
}

void spring_torques_for(const JointMatrix& coupling, const JointVector& tau_joint,
                        JointVector* tau_el) {
  SEABED_CHECK(tau_el != nullptr);
  *tau_el = coupling.transpose().triangularView<Eigen::Upper>().solve(tau_joint);
}

}  // namespace seabed
