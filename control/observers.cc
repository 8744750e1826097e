#include "control/observers.h"

#include "description/check.h"

namespace seabed {

FrictionObserver::FrictionObserver(const JointVector& inertia_kgm2, double gain_L_per_s)
    : inertia_(inertia_kgm2), gain_(gain_L_per_s) {
  velocity_hat_.setZero(inertia_.size());
  tau_f_hat_.setZero(inertia_.size());
}

void FrictionObserver::reset(const JointVector& theta_dot_rad_per_s) {
  velocity_hat_ = theta_dot_rad_per_s;
  tau_f_hat_.setZero(inertia_.size());
}

void FrictionObserver::reset(const JointVector& theta_dot_rad_per_s, const JointVector& tau_f_hat_Nm) {
  SEABED_CHECK(gain_ > 0.0 && tau_f_hat_Nm.size() == inertia_.size());
  // tau_f_hat = L I (v_hat - theta_dot): the state that gives that estimate.
  tau_f_hat_ = tau_f_hat_Nm;
  velocity_hat_ = theta_dot_rad_per_s + tau_f_hat_Nm.cwiseQuotient(gain_ * inertia_);
}

const JointVector& FrictionObserver::update(double dt_s, const JointVector& tau_m_Nm,
                                            const JointVector& tau_el_Nm,
                                            const JointVector& theta_dot_rad_per_s) {
  SEABED_CHECK(dt_s > 0.0 && gain_ > 0.0);
  for (Eigen::Index i = 0; i < inertia_.size(); ++i) {
    velocity_hat_(i) += dt_s / inertia_(i) * (tau_m_Nm(i) - tau_el_Nm(i) - tau_f_hat_(i));
    tau_f_hat_(i) = gain_ * inertia_(i) * (velocity_hat_(i) - theta_dot_rad_per_s(i));
  }
  return tau_f_hat_;
}

MomentumObserver::MomentumObserver(int dof, double gain_per_s) : gain_(gain_per_s) {
  integral_.setZero(dof);
  p0_.setZero(dof);
  residual_.setZero(dof);
}

void MomentumObserver::reset(const JointVector& p0) {
  p0_ = p0;
  integral_.setZero(p0.size());
  residual_.setZero(p0.size());
}

const JointVector& MomentumObserver::update(double dt_s, const JointVector& momentum,
                                            const JointVector& tau_Nm,
                                            const JointVector& beta_Nm) {
  SEABED_CHECK(dt_s > 0.0 && gain_ > 0.0);
  integral_ += dt_s * (tau_Nm - beta_Nm + residual_);
  residual_ = gain_ * (momentum - integral_ - p0_);
  return residual_;
}

}  // namespace seabed
