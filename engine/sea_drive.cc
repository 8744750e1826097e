#include "engine/sea_drive.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "description/check.h"
#include "description/sea_transmission.h"
#include "engine/friction.h"

namespace seabed {

DriveParams DriveParams::from(const RobotDescription& description) {
  DriveParams p;
  const int n = description.dof();
  p.stiffness_Nm_per_rad = description.stiffness();
  p.damping_Nms_per_rad = description.damping();
  p.torque_limit_Nm = description.torque_limits();
  p.reduction = description.reduction();
  p.coupling = description.tendon_coupling;
  p.inertia_kgm2.resize(n);
  for (int i = 0; i < n; ++i) {
    p.inertia_kgm2(i) = description.drives[i].rotor_inertia_reflected_kgm2;
    p.friction.push_back(description.drives[i].friction);
  }
  return p;
}

void DriveParams::disable_damping_and_friction() {
  damping_Nms_per_rad.setZero();
  for (FrictionParams& f : friction) f = FrictionParams{0.0, 0.0, 0.0, 1.0, 0.0};
}

SeaDrives::SeaDrives(DriveParams params) : params_(std::move(params)) {
  const Eigen::Index n = params_.stiffness_Nm_per_rad.size();
  SEABED_CHECK(params_.coupling.rows() == n && params_.coupling.cols() == n);
  SEABED_CHECK(static_cast<Eigen::Index>(params_.friction.size()) == n);
  for (JointVector* v : {&state_.phi_rad, &state_.phi_dot_rad_per_s, &state_.tau_el_Nm,
                         &state_.tau_joint_Nm, &state_.tau_f_Nm, &state_.tau_m_Nm}) {
    v->setZero(n);
  }
}

void SeaDrives::set_mode(DriveMode mode) {
  mode_ = mode;
  if (mode_ == DriveMode::kLocked) state_.phi_dot_rad_per_s.setZero();
}

void SeaDrives::reset(const JointVector& phi_rad) {
  SEABED_CHECK(phi_rad.size() == state_.phi_rad.size());
  state_.phi_rad = phi_rad;
  state_.phi_dot_rad_per_s.setZero();
  state_.tau_f_Nm.setZero();
  state_.tau_m_Nm.setZero();
}

void SeaDrives::hold_rotors() {
  for (Eigen::Index i = 0; i < state_.tau_m_Nm.size(); ++i) {
    const double limit = params_.torque_limit_Nm(i);
    state_.tau_m_Nm(i) = mode_ == DriveMode::kLocked ? 0.0 : std::clamp(state_.tau_el_Nm(i), -limit, limit);
  }
}

const JointVector& SeaDrives::update_springs(const JointVector& q, const JointVector& q_dot) {
  const Eigen::Index n = q.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    double deflection = q(i) - state_.phi_rad(i);
    double rate = q_dot(i) - state_.phi_dot_rad_per_s(i);
    for (Eigen::Index k = 0; k < i; ++k) {
      deflection += params_.coupling(i, k) * q(k);
      rate += params_.coupling(i, k) * q_dot(k);
    }
    state_.tau_el_Nm(i) = elastic_torque(params_.stiffness_Nm_per_rad(i),
                                         params_.damping_Nms_per_rad(i), deflection, rate);
  }
  state_.tau_joint_Nm.noalias() = params_.coupling.transpose() * state_.tau_el_Nm;
  return state_.tau_joint_Nm;
}

void SeaDrives::step_rotors(double dt_s, const JointVector& tau_m_command_Nm) {
  const Eigen::Index n = state_.phi_rad.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double limit = params_.torque_limit_Nm(i);
    const double tau_m = std::clamp(tau_m_command_Nm(i), -limit, limit);
    const double tau_el = state_.tau_el_Nm(i);
    if (mode_ == DriveMode::kLocked) {
      // The brake takes the spring load; the motor is not powered.
      state_.tau_m_Nm(i) = 0.0;
      state_.tau_f_Nm(i) = -tau_el;
      continue;
    }
    const double inertia = params_.inertia_kgm2(i);
    const double v_old = state_.phi_dot_rad_per_s(i);
    const double v_free = v_old + dt_s * (tau_m - tau_el) / inertia;
    const FrictionStep step = step_friction(params_.friction[i], inertia, dt_s, v_old, v_free,
                                            std::abs(tau_el));
    state_.phi_dot_rad_per_s(i) = step.velocity_rad_per_s;
    state_.phi_rad(i) += dt_s * step.velocity_rad_per_s;
    state_.tau_m_Nm(i) = tau_m;
    state_.tau_f_Nm(i) = step.torque_Nm;
  }
}

JointVector SeaDrives::equilibrium_rotor_positions(const JointVector& q,
                                                   const JointVector& g) const {
  JointVector tau_el;
  spring_torques_for(params_.coupling, g, &tau_el);
  JointVector phi = params_.coupling * q;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    phi(i) -= deflection_for_torque(params_.stiffness_Nm_per_rad(i), tau_el(i));
  return phi;
}

double SeaDrives::spring_energy_J(const JointVector& q) const {
  const JointVector deflection = params_.coupling * q - state_.phi_rad;
  double energy = 0.0;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    energy += params_.stiffness_Nm_per_rad(i) * (1.0 - std::cos(deflection(i)));
  return energy;
}

double SeaDrives::rotor_kinetic_energy_J() const {
  return 0.5 * (params_.inertia_kgm2.array() * state_.phi_dot_rad_per_s.array().square()).sum();
}

}  // namespace seabed
