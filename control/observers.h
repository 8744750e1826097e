#pragma once
// The two observers of the extended controller, per sample period dt.
//
// FrictionObserver (Le Tien et al., IROS 2008; paper eqs. 4-7), per drive: a
// nominal rotor I theta_hat_dd = tau_m - tau_el_hat - tau_f_hat whose velocity
// is pulled to the measured one by
//   tau_f_hat = L I (theta_hat_dot - theta_dot),
// so that d(tau_f_hat)/dt = L (tau_f - tau_f_hat): the estimate is the true
// friction through a first-order low-pass of time constant 1/L (eq. 10 with an
// error eps in tau_el_hat: tau_f_hat -> tau_f - eps). (The paper's eq. 6 has
// the opposite sign; with it the estimate would run away.)
//
// MomentumObserver (generalised-momentum residual, De Luca 2006): with
// p = M(q) q_dot and beta = g(q) - C(q, q_dot)^T q_dot,
//   r = K_O (p - int(tau - beta + r) dt - p(0)),
// r follows the external joint torque through a first-order low-pass of time
// constant 1/K_O. `tau` is the actuation on the links (here J_t^T tau_el_hat).
//
// Both: no allocation; preconditions dt > 0, gains > 0.

#include "description/joint_vector.h"

namespace seabed {

class FrictionObserver {
 public:
  FrictionObserver() = default;
  FrictionObserver(const JointVector& inertia_kgm2, double gain_L_per_s);

  void reset(const JointVector& theta_dot_rad_per_s);
  // Starts from the estimate tau_f_hat (bumpless: the first command equals
  // the torque delivered before the start).
  void reset(const JointVector& theta_dot_rad_per_s, const JointVector& tau_f_hat_Nm);
  // tau_m: motor torque delivered over the last period; tau_el: elastic torque
  // estimate; theta_dot: measured rotor velocity. Returns tau_f_hat.
  const JointVector& update(double dt_s, const JointVector& tau_m_Nm,
                            const JointVector& tau_el_Nm, const JointVector& theta_dot_rad_per_s);
  const JointVector& estimate() const { return tau_f_hat_; }
  void set_gain(double gain_L_per_s) { gain_ = gain_L_per_s; }

 private:
  JointVector inertia_;
  double gain_ = 0.0;
  JointVector velocity_hat_, tau_f_hat_;
};

class MomentumObserver {
 public:
  MomentumObserver() = default;
  MomentumObserver(int dof, double gain_per_s);

  // p0: the momentum at the start (zero at rest).
  void reset(const JointVector& p0);
  const JointVector& update(double dt_s, const JointVector& momentum, const JointVector& tau_Nm,
                            const JointVector& beta_Nm);
  const JointVector& residual() const { return residual_; }
  void set_gain(double gain_per_s) { gain_ = gain_per_s; }

 private:
  double gain_ = 0.0;
  JointVector integral_, p0_, residual_;
};

}  // namespace seabed
