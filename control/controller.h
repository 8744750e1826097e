#pragma once
// The paper's trajectory-tracking controllers (section IV), all quantities
// reflected to the joint side through the controller's own (perturbed) model.
//
// Both see only SensorReadings: motor and joint encoder angles and the motor
// torque the amplifiers delivered. Estimates common to both:
//   q_dot, theta_dot      filtered numerical differences (time constant
//                         velocity_filter_s);
//   tau_el_hat            eq. (2) with the model's k_e, n_t, J_t and the
//                         offset-corrupted motor positions, low-passed
//                         (time constant tau_el_filter_s).
//
// Basic state-space controller (Fig. 3):
//   theta_d = q_d + asin(J_t^-T g_hat(q_d) / k_e)   (reduced model, eq. 1 with g only)
//   tau_c   = K_theta (theta_d - theta_j) + D_theta (theta_d_dot - theta_j_dot)
//           + J_t^-T [K_q (q_d - q) + D_q (q_dot_d - q_dot) + K_i int(q_d - q)]
//           + J_t^-T g_hat(q)                        (model gravity)
//   tau_m   = tau_c + model friction feed-forward
// with the integral switched on once the tool is within integral_zone_m of the
// reference.
//
// Extended state-space controller (Fig. 4) differs in:
//   theta_d = q_d + asin(tau_el_hat / k_e)           (equilibrium-controlled stiffness)
//   gravity part = tau_el_hat instead of J_t^-T g_hat(q)
//   tau_m   = tau_c + tau_f_hat                       (friction observer, eqs. 4-7)
// and runs the generalised-momentum external-torque observer (De Luca 2006)
// driven by J_t^T tau_el_hat, giving tau_ext_hat and F_ext_hat = pinv(J_v^T) tau_ext_hat
// (damped near singular poses and flagged invalid there: control/force_estimate.h).
//
// The output keeps the parts apart so that the contact-mode supervisor (in
// safety/) can hold the state-feedback and gravity part. estimate() and
// update() never allocate and never throw.

#include <Eigen/Core>
#include <string>

#include "control/model_errors.h"
#include "control/observers.h"
#include "control/robot_model.h"
#include "control/trajectory.h"
#include "description/robot_description.h"
#include "description/signals.h"

namespace seabed {

enum class ControllerKind { kBasic, kExtended };

// The friction compensation (docs/controllers.md, "Settling").
//   kPaper: the paper's, the default of the reproduction. Basic: the model's
//     Coulomb friction in the direction of the desired rotor velocity.
//     Extended: the friction observer alone.
//   kBreakaway: both controllers add the model's breakaway friction (static
//     friction plus its load part) in the direction of the net torque the
//     controller asks of the rotor, smoothed over kBreakawayWidth of it. The
//     rotor then follows small commands it would otherwise stick against, so
//     the state feedback reaches the link and damps it. The basic
//     controller's Coulomb feed-forward gives way to it; the extended
//     controller's observer estimates what is left.
enum class FrictionCompensation { kPaper, kBreakaway };
inline constexpr double kBreakawayWidth = 0.1;  // share of the breakaway torque
// Its names in scenarios and params ("paper", "breakaway").
const char* to_string(FrictionCompensation compensation);
bool friction_compensation_from_string(const std::string& name, FrictionCompensation* compensation);

// Gains per joint (size dof) and filter constants. Defaults: see
// controller_gains.cc, and docs/controllers.md ("Gains and why") says why.
struct ControllerGains {
  JointVector k_theta_Nm_per_rad;      // motor-side P
  JointVector d_theta_Nms_per_rad;     // motor-side D
  JointVector k_q_Nm_per_rad;          // joint-side P
  JointVector d_q_Nms_per_rad;         // joint-side D
  JointVector k_i_Nm_per_rad_s;        // joint-side I (basic controller)
  double integral_zone_m = 0.01;       // tool error under which the integral runs
  double integral_limit_Nm = 3.0;      // anti-windup bound of each integral torque
  double velocity_filter_s = 0.003;    // q_dot, theta_dot
  double tau_el_filter_s = 1.0;        // tau_el_hat (gravity part of the extended controller)
  double equilibrium_filter_s = 1.0;   // tau_el_hat fed into theta_d (extended controller)
  double theta_d_dot_filter_s = 0.01;  // theta_d_dot
  double friction_observer_L_per_s = 20.0;  // L = 1/T of the friction observer
  double momentum_observer_gain_per_s = 50.0;  // K_O
  double friction_ff_velocity_rad_per_s = 0.02;  // smoothing of the basic controller's friction feed-forward

  static ControllerGains defaults(int dof);
  // The joint-side D that goes with FrictionCompensation::kBreakaway (its default there).
  static JointVector breakaway_d_q(int dof);
};

struct ControllerConfig {
  ControllerKind kind = ControllerKind::kExtended;
  ControllerGains gains = ControllerGains::defaults(4);
  ModelErrors model_errors;
  double period_s = 1.0e-3;
  FrictionCompensation friction_compensation = FrictionCompensation::kPaper;
  // The extended controller's friction estimate starts where its first
  // command equals the torque delivered before the start (the plant's holding
  // torque), not at zero as in the paper: no step of k delta from a model
  // error in tau_el_hat. Off in the reproduction.
  bool bumpless_start = false;
};

// Everything the controller computed in one period (reflected, joint side).
struct ControlOutput {
  // State feedback on the errors: motor-side P, joint-side PI and the
  // desired-velocity parts of both D terms.
  JointVector tau_feedback_Nm;
  JointVector tau_gravity_Nm;    // gravity part (model or tau_el_hat)
  JointVector tau_c_Nm;          // feedback + gravity: what contact mode holds
  // The D terms' parts on the measured velocities, -D_theta theta_dot -
  // J_t^-T D_q q_dot: zero at rest, so contact mode keeps them (it holds the
  // torque without taking the damping out of the drive).
  JointVector tau_damping_Nm;
  JointVector tau_friction_Nm;   // friction observer output / model feed-forward
  JointVector tau_m_Nm;          // tau_c + damping + friction, before the supervisor
  JointVector theta_d_rad;       // desired joint-side motor position
  JointVector theta_j_hat_rad;   // estimated joint-side motor position
  JointVector q_hat_rad, q_dot_hat_rad_per_s;
  JointVector tau_el_hat_Nm;     // filtered elastic torque estimate, per spring
  JointVector tau_ext_hat_Nm;    // momentum observer residual (joint space)
  Eigen::Vector3d f_ext_hat_N = Eigen::Vector3d::Zero();  // at the tool point, base frame
  // False near a singular pose, where f_ext_hat_N is not to be trusted
  // (tau_ext_hat_Nm still is); the smallest singular value of the tool's
  // translational Jacobian [m/rad] says how near.
  bool f_ext_valid = true;
  double jacobian_sigma_min_m = 0.0;
  // The tool point's translational Jacobian at q_hat (base frame), for the
  // supervisor's own force estimates (control/force_estimate.h).
  PointJacobian tool_jacobian;
  Eigen::Vector3d tool_position_m = Eigen::Vector3d::Zero();  // from the joint encoders
  bool integral_active = false;
};

class Controller {
 public:
  Controller(const RobotDescription& description, const ControllerConfig& config);

  const ControllerConfig& config() const { return config_; }
  // The controller's own model: the description, its gravity scaled by
  // model_errors.gravity_scale.
  const RobotModel& model() const { return model_; }
  ControllerKind kind() const { return config_.kind; }

  // Initialises the estimators from the first readings (arm at rest).
  void reset(const SensorReadings& readings);

  // The first half of a control period: the estimates from this period's
  // readings (q_hat, q_dot_hat, tau_el_hat, the tool point from the joint
  // encoders), for a caller that needs them before it has the reference (the
  // trajectory's stop-point gates take the tool point). Then call update()
  // with the same readings; it does not estimate again.
  const ControlOutput& estimate(const SensorReadings& readings);

  // One control period (estimating first, unless estimate() was called for
  // these readings). Returns the controller's output (reflected torques).
  const ControlOutput& update(const SensorReadings& readings, const Reference& reference);

  // Converts reflected torques to motor shaft torques with the model's reduction.
  void to_motor_command(const JointVector& tau_reflected_Nm, MotorCommand* command) const;

  // Gains may change while running (validated by the caller).
  ControllerGains& gains() { return config_.gains; }

 private:
  void run_estimators(const SensorReadings& readings);
  void run_momentum_observer();

  ControllerConfig config_;
  RobotModel model_;
  int n_ = 0;
  // The model's drive train (perturbed).
  JointVector k_hat_, reduction_hat_, offset_rad_, inertia_hat_;
  JointMatrix coupling_;
  std::vector<FrictionParams> friction_hat_;
  // Estimator state.
  bool initialised_ = false;
  bool first_update_ = true;      // the next update is the first since reset (bumpless start)
  bool estimated_ = false;        // estimate() ran for this period, update() has not
  double estimated_at_s_ = 0.0;   // the readings' time it ran for
  JointVector q_prev_, theta_prev_, q_dot_, theta_dot_, tau_el_raw_, tau_el_filt_, tau_el_slow_;
  JointVector theta_d_prev_, theta_d_dot_, integral_;
  FrictionObserver friction_observer_;
  MomentumObserver momentum_observer_;
  // Scratch.
  JointVector g_, scratch_, scratch2_, tau_m_hat_, tau_joint_hat_;
  JointMatrix mass_, mass_prev_;
  ToolJacobian jacobian_;
  ControlOutput out_;
};

}  // namespace seabed
