#pragma once
// The series-elastic drives of the plant, all quantities
// reflected to the joint side through n_g n_t.
//
// Per drive i: rotor position phi_i, rotor dynamics
//   B_i phi_i'' = tau_m,i - tau_el,i - tau_f,i           (paper eq. 4)
// with the spring law of description/sea_transmission.h on the deflection
//   delta = J_t q - phi,  tau_el = -k_e sin(delta) - d delta',
// and the links driven by tau_joint = J_t^T tau_el.
//
// Integration (per physics substep dt, in lockstep with Bullet): the spring
// torque is evaluated once from the state at the start of the substep and
// applied to both sides; the rotor velocity is updated first (friction
// implicitly, see friction.h), then its position with the new velocity; Bullet
// does the same for the links. The whole is symplectic Euler, stable for
// omega_max dt < 2 (omega_max about 160 rad/s for this arm: dt < 12 ms).

#include "description/robot_description.h"

namespace seabed {

enum class DriveMode {
  kTorque,  // the rotor follows the motor torque command
  kLocked,  // the rotor is held by a brake: phi stays where it is
};

struct DriveState {
  JointVector phi_rad;              // rotor positions, reflected
  JointVector phi_dot_rad_per_s;
  // Of the last substep:
  JointVector tau_el_Nm;            // spring torques, per pulley
  JointVector tau_joint_Nm;         // J_t^T tau_el, on the link joints
  JointVector tau_f_Nm;             // friction torques on the rotors
  JointVector tau_m_Nm;             // applied motor torques after saturation, reflected
};

// The drive parameters of the plant. Defaults from the description; tests may
// switch damping and friction off for analytic checks.
struct DriveParams {
  JointVector stiffness_Nm_per_rad;
  JointVector damping_Nms_per_rad;
  JointVector inertia_kgm2;
  JointVector torque_limit_Nm;
  JointVector reduction;            // n_g n_t
  JointMatrix coupling;             // J_t
  std::vector<FrictionParams> friction;

  static DriveParams from(const RobotDescription& description);
  void disable_damping_and_friction();
};

class SeaDrives {
 public:
  explicit SeaDrives(DriveParams params);

  const DriveParams& params() const { return params_; }
  const DriveState& state() const { return state_; }
  DriveMode mode() const { return mode_; }
  void set_mode(DriveMode mode);

  // Puts the rotors at phi with zero velocity.
  void reset(const JointVector& phi_rad);
  // The motors hold the rotors where they are: the applied torque becomes
  // the spring torque of the last update_springs (within the torque limits),
  // as if they had held them before; none while the brakes are locked. What
  // a controller reads as the torque delivered before its first period.
  void hold_rotors();

  // Spring torques from the link state and the current rotor state; stores
  // them in state() and returns J_t^T tau_el for the links. No allocation.
  const JointVector& update_springs(const JointVector& q, const JointVector& q_dot);

  // Advances the rotors by dt under the reflected motor torque command,
  // against the spring torques of the last update_springs(). No allocation.
  void step_rotors(double dt_s, const JointVector& tau_m_command_Nm);

  // Rotor positions that hold the links still at q against the generalised
  // gravity torque g (with J_t^T tau_el = g): phi = J_t q + asin(J_t^-T g / k).
  JointVector equilibrium_rotor_positions(const JointVector& q, const JointVector& g) const;

  // Energy stored in the springs and the rotors' kinetic energy [J].
  double spring_energy_J(const JointVector& q) const;
  double rotor_kinetic_energy_J() const;

 private:
  DriveParams params_;
  DriveState state_;
  DriveMode mode_ = DriveMode::kTorque;
};

}  // namespace seabed
