#include "control/controller.h"

#include <cmath>

#include "control/force_estimate.h"
#include "description/check.h"
#include "description/sea_transmission.h"

namespace seabed {
namespace {

// One step of a first-order low-pass with time constant t_s (0: pass through).
double low_pass(double previous, double input, double dt_s, double t_s) {
  if (t_s <= 0.0) return input;
  return previous + (dt_s / (t_s + dt_s)) * (input - previous);
}

// The model's gravity carries the gravity model error: G_hat = scale x G.
RobotModelParams model_params(const ModelErrors& errors) {
  RobotModelParams params;
  params.gravity_m_per_s2 *= errors.gravity_scale;
  return params;
}

}  // namespace

const char* to_string(FrictionCompensation compensation) {
  return compensation == FrictionCompensation::kBreakaway ? "breakaway" : "paper";
}

bool friction_compensation_from_string(const std::string& name, FrictionCompensation* compensation) {
  for (FrictionCompensation c : {FrictionCompensation::kPaper, FrictionCompensation::kBreakaway})
    if (name == to_string(c)) {
      *compensation = c;
      return true;
    }
  return false;
}

Controller::Controller(const RobotDescription& description, const ControllerConfig& config)
    : config_(config),
      model_(description, model_params(config.model_errors)),
      n_(description.dof()) {
  const ModelErrors& e = config_.model_errors;
  SEABED_CHECK(e.motor_offset_deg.size() == 1 || e.motor_offset_deg.size() == n_);
  k_hat_.resize(n_);
  reduction_hat_.resize(n_);
  offset_rad_.resize(n_);
  inertia_hat_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const DriveDescription& d = description.drives[i];
    k_hat_(i) = e.stiffness_scale * d.stiffness_Nm_per_rad;
    reduction_hat_(i) = d.gear_ratio * d.tendon_ratio * e.transmission_scale;
    offset_rad_(i) = e.motor_offset_rad(i);
    // The rotor inertia is known at the motor shaft; reflected through the
    // model's (wrong) reduction.
    inertia_hat_(i) = d.rotor_inertia_reflected_kgm2 * e.transmission_scale * e.transmission_scale;
    FrictionParams f = d.friction;
    f.coulomb_Nm *= e.friction_scale;
    f.static_Nm *= e.friction_scale;
    f.viscous_Nms_per_rad *= e.friction_scale;
    f.load_coefficient *= e.friction_scale;
    friction_hat_.push_back(f);
  }
  coupling_ = description.tendon_coupling;
  for (JointVector* v : {&q_prev_, &theta_prev_, &q_dot_, &theta_dot_, &tau_el_raw_, &tau_el_filt_, &tau_el_slow_,
                         &theta_d_prev_, &theta_d_dot_, &integral_, &g_, &scratch_,
                         &scratch2_, &tau_m_hat_, &tau_joint_hat_}) {
    v->setZero(n_);
  }
  mass_.setZero(n_, n_);
  friction_observer_ = FrictionObserver(inertia_hat_, config_.gains.friction_observer_L_per_s);
  momentum_observer_ = MomentumObserver(n_, config_.gains.momentum_observer_gain_per_s);
  for (JointVector* v : {&out_.tau_feedback_Nm, &out_.tau_gravity_Nm, &out_.tau_c_Nm,
                         &out_.tau_damping_Nm,
                         &out_.tau_friction_Nm, &out_.tau_m_Nm, &out_.theta_d_rad,
                         &out_.theta_j_hat_rad, &out_.q_hat_rad, &out_.q_dot_hat_rad_per_s,
                         &out_.tau_el_hat_Nm, &out_.tau_ext_hat_Nm}) {
    v->setZero(n_);
  }
  out_.tool_jacobian.setZero(3, n_);
}

void Controller::to_motor_command(const JointVector& tau_reflected_Nm,
                                  MotorCommand* command) const {
  command->motor_torque_Nm = tau_reflected_Nm.cwiseQuotient(reduction_hat_);
}

void Controller::run_estimators(const SensorReadings& readings) {
  const double dt = config_.period_s;
  const ControllerGains& g = config_.gains;
  const JointVector& q = readings.joint_position_rad;
  // Joint-side motor positions as the model sees them (offset, reduction).
  JointVector& theta = out_.theta_j_hat_rad;
  joint_side_motor_position(reduction_hat_, coupling_, readings.motor_position_rad, q, &theta, &offset_rad_);
  if (!initialised_) {
    q_prev_ = q;
    theta_prev_ = theta;
  }
  for (int i = 0; i < n_; ++i) {
    q_dot_(i) = low_pass(q_dot_(i), (q(i) - q_prev_(i)) / dt, dt, g.velocity_filter_s);
    theta_dot_(i) = low_pass(theta_dot_(i), (theta(i) - theta_prev_(i)) / dt, dt, g.velocity_filter_s);
    tau_el_raw_(i) = elastic_torque(k_hat_(i), 0.0, q(i) - theta(i), 0.0);  // eq. (2)
    tau_el_filt_(i) = initialised_ ? low_pass(tau_el_filt_(i), tau_el_raw_(i), dt, g.tau_el_filter_s)
                                   : tau_el_raw_(i);
    tau_el_slow_(i) = initialised_
                          ? low_pass(tau_el_slow_(i), tau_el_raw_(i), dt, g.equilibrium_filter_s)
                          : tau_el_raw_(i);
  }
  q_prev_ = q;
  theta_prev_ = theta;
  out_.q_hat_rad = q;
  out_.q_dot_hat_rad_per_s = q_dot_;
  out_.tau_el_hat_Nm = tau_el_filt_;
  // The Jacobian for the momentum observer's F_ext comes from the same pass.
  Eigen::Isometry3d tool_pose;
  model_.tool_kinematics(q, &tool_pose, &jacobian_);
  out_.tool_position_m = tool_pose.translation();
}

void Controller::reset(const SensorReadings& readings) {
  initialised_ = false;
  estimated_ = false;
  q_dot_.setZero();
  theta_dot_.setZero();
  integral_.setZero();
  theta_d_dot_.setZero();
  run_estimators(readings);
  initialised_ = true;
  // The arm starts at rest: zero velocities, zero momentum. The friction
  // estimate starts at zero too until the first update sets it bumplessly.
  friction_observer_.reset(JointVector::Zero(n_));
  first_update_ = true;
  momentum_observer_.reset(JointVector::Zero(n_));
  mass_prev_.resize(0, 0);
  theta_d_prev_.resize(0);
}

void Controller::run_momentum_observer() {
  // r = K_O (M q_dot - int(tau - beta + r) dt - p(0)), driven by the spring
  // torques on the links tau = J_t^T tau_el_hat (De Luca 2006).
  const double dt = config_.period_s;
  const JointVector& q = out_.q_hat_rad;
  // beta = g - C^T q_dot = (C q_dot + g) - Mdot q_dot (Mdot = C + C^T), the
  // bracket in one Newton-Euler pass, Mdot from the mass matrices of this and
  // the last period (a backward difference along the estimated path;
  // RobotModel::coriolis_transpose_times_velocity would cost two more).
  model_.mass_matrix(q, &mass_);
  if (mass_prev_.rows() != n_) mass_prev_ = mass_;
  model_.bias_torque(q, q_dot_, &scratch_);
  scratch_ -= ((mass_ - mass_prev_) / dt) * q_dot_;
  mass_prev_ = mass_;
  tau_joint_hat_.noalias() = coupling_.transpose() * tau_el_raw_;
  scratch2_.noalias() = mass_ * q_dot_;
  momentum_observer_.set_gain(config_.gains.momentum_observer_gain_per_s);
  const JointVector& residual = momentum_observer_.update(dt, scratch2_, tau_joint_hat_, scratch_);
  out_.tau_ext_hat_Nm = residual;
  // F_ext from tau_ext = J_v^T F by damped least squares (jacobian_ at q:
  // from run_estimators), flagged invalid near a singular pose.
  out_.tool_jacobian = jacobian_.topRows<3>();
  const ForceEstimate f = estimate_tool_force(out_.tool_jacobian, residual);
  out_.f_ext_hat_N = f.force_N;
  out_.f_ext_valid = f.valid;
  out_.jacobian_sigma_min_m = f.sigma_min_m;
}

const ControlOutput& Controller::estimate(const SensorReadings& readings) {
  SEABED_CHECK(initialised_ && !estimated_);
  run_estimators(readings);
  estimated_ = true;
  estimated_at_s_ = readings.time_s;
  return out_;
}

const ControlOutput& Controller::update(const SensorReadings& readings,
                                        const Reference& reference) {
  SEABED_CHECK(initialised_);
  const double dt = config_.period_s;
  const ControllerGains& gains = config_.gains;
  const bool extended = config_.kind == ControllerKind::kExtended;
  if (estimated_) {
    SEABED_CHECK(readings.time_s == estimated_at_s_);
    estimated_ = false;
  } else {
    run_estimators(readings);
  }
  const JointVector& q = out_.q_hat_rad;
  const JointVector& theta = out_.theta_j_hat_rad;
  const JointMatrix& jt = coupling_;

  // Desired joint-side motor position.
  JointVector& theta_d = out_.theta_d_rad;
  if (extended) {
    for (int i = 0; i < n_; ++i)
      theta_d(i) = reference.q_d_rad(i) - deflection_for_torque(k_hat_(i), tau_el_slow_(i));
  } else {
    model_.gravity(reference.q_d_rad, &g_);
    spring_torques_for(jt, g_, &scratch_);
    for (int i = 0; i < n_; ++i)
      theta_d(i) = reference.q_d_rad(i) - deflection_for_torque(k_hat_(i), scratch_(i));
  }
  if (theta_d_prev_.size() != n_) theta_d_prev_ = theta_d;
  for (int i = 0; i < n_; ++i)
    theta_d_dot_(i) = low_pass(theta_d_dot_(i), (theta_d(i) - theta_d_prev_(i)) / dt, dt,
                               gains.theta_d_dot_filter_s);
  theta_d_prev_ = theta_d;

  // Joint-side PID, mapped onto the springs through J_t^-T.
  const double tool_error = (reference.x_d_m - out_.tool_position_m).norm();
  out_.integral_active = !extended && tool_error < gains.integral_zone_m;
  for (int i = 0; i < n_; ++i) {
    const double e = reference.q_d_rad(i) - q(i);
    if (out_.integral_active) {
      const double limit = gains.integral_limit_Nm;
      integral_(i) = std::clamp(integral_(i) + gains.k_i_Nm_per_rad_s(i) * e * dt, -limit, limit);
    }
    scratch_(i) = gains.k_q_Nm_per_rad(i) * e +
                  gains.d_q_Nms_per_rad(i) * reference.q_dot_d_rad_per_s(i) +
                  (extended ? 0.0 : integral_(i));
  }
  spring_torques_for(jt, scratch_, &scratch2_);
  for (int i = 0; i < n_; ++i) {
    out_.tau_feedback_Nm(i) = gains.k_theta_Nm_per_rad(i) * (theta_d(i) - theta(i)) +
                              gains.d_theta_Nms_per_rad(i) * theta_d_dot_(i) + scratch2_(i);
    scratch_(i) = gains.d_q_Nms_per_rad(i) * q_dot_(i);
  }
  spring_torques_for(jt, scratch_, &scratch2_);
  for (int i = 0; i < n_; ++i)
    out_.tau_damping_Nm(i) = -gains.d_theta_Nms_per_rad(i) * theta_dot_(i) - scratch2_(i);

  // Gravity part.
  if (extended) {
    out_.tau_gravity_Nm = tau_el_filt_;
  } else {
    model_.gravity(q, &g_);
    spring_torques_for(jt, g_, &out_.tau_gravity_Nm);
  }
  out_.tau_c_Nm = out_.tau_feedback_Nm + out_.tau_gravity_Nm;

  // Friction: observer (extended) or the model's Coulomb feed-forward
  // (basic), and the breakaway compensation when chosen.
  const bool breakaway = config_.friction_compensation == FrictionCompensation::kBreakaway;
  scratch_.setZero();
  if (breakaway) {
    for (int i = 0; i < n_; ++i) {
      // What the controller asks of the rotor beyond the spring's pull.
      const double net = out_.tau_c_Nm(i) + out_.tau_damping_Nm(i) - tau_el_raw_(i);
      // The model's friction at rest: static friction and its load part.
      const double breakaway_Nm =
          friction_hat_[i].static_Nm + friction_hat_[i].load_coefficient * std::abs(tau_el_raw_(i));
      scratch_(i) = breakaway_Nm > 0.0 ? breakaway_Nm * std::tanh(net / (kBreakawayWidth * breakaway_Nm)) : 0.0;
    }
  }
  if (extended) {
    // The torque the amplifiers delivered last period, through the model's reduction.
    tau_m_hat_ = readings.motor_torque_Nm.cwiseProduct(reduction_hat_);
    friction_observer_.set_gain(gains.friction_observer_L_per_s);
    if (first_update_ && config_.bumpless_start) {
      // Bumpless start: the estimate begins where this first command equals
      // the torque delivered before the start (what held the arm), so a
      // model error in tau_el_hat is not a step of the command.
      friction_observer_.reset(theta_dot_, tau_m_hat_ - out_.tau_c_Nm - out_.tau_damping_Nm - scratch_);
    }
    out_.tau_friction_Nm = friction_observer_.update(dt, tau_m_hat_, tau_el_raw_, theta_dot_) + scratch_;
  } else if (breakaway) {
    out_.tau_friction_Nm = scratch_;
  } else {
    for (int i = 0; i < n_; ++i)
      out_.tau_friction_Nm(i) = friction_hat_[i].coulomb_Nm *
                                std::tanh(theta_d_dot_(i) / gains.friction_ff_velocity_rad_per_s);
  }
  first_update_ = false;
  out_.tau_m_Nm = out_.tau_c_Nm + out_.tau_damping_Nm + out_.tau_friction_Nm;
  run_momentum_observer();
  return out_;
}

}  // namespace seabed
