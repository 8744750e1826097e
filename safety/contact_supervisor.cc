#include "safety/contact_supervisor.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "control/force_estimate.h"

namespace seabed {

const char* to_string(SupervisorMode mode) {
  switch (mode) {
    case SupervisorMode::kArmed: return "armed";
    case SupervisorMode::kContact: return "contact";
    case SupervisorMode::kDisarmed: return "disarmed";
  }
  return "?";
}

const char* to_string(DisarmReason reason) {
  switch (reason) {
    case DisarmReason::kNone: return "";
    case DisarmReason::kSwitchedOff: return "switched_off";
    case DisarmReason::kLeavingContact: return "leaving_contact";
    case DisarmReason::kStartedInContact: return "started_in_contact";
    case DisarmReason::kBiasedEstimate: return "biased_estimate";
    case DisarmReason::kIllConditioned: return "ill_conditioned";
  }
  return "?";
}

const char* to_string(DetectorKind kind) {
  switch (kind) {
    case DetectorKind::kCartesian: return "cartesian";
    case DetectorKind::kJoint: return "joint";
    case DetectorKind::kHighpass: return "highpass";
    case DetectorKind::kAdaptive: return "adaptive";
  }
  return "?";
}

const char* to_string(ReactionKind kind) {
  switch (kind) {
    case ReactionKind::kHold: return "hold";
    case ReactionKind::kStop: return "stop";
    case ReactionKind::kRetreat: return "retreat";
  }
  return "?";
}

bool detector_from_string(const std::string& name, DetectorKind* kind) {
  for (DetectorKind k : {DetectorKind::kCartesian, DetectorKind::kJoint, DetectorKind::kHighpass,
                         DetectorKind::kAdaptive})
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  return false;
}

bool reaction_from_string(const std::string& name, ReactionKind* kind) {
  for (ReactionKind k : {ReactionKind::kHold, ReactionKind::kStop, ReactionKind::kRetreat})
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  return false;
}

namespace {

// Fills in the joint-space levels a caller left empty (defaults for dof joints).
SupervisorParams completed(SupervisorParams p, int dof) {
  if (p.joint_contact_threshold_Nm.size() == 0)
    p.joint_contact_threshold_Nm = SupervisorParams::default_joint_contact_Nm(dof);
  if (p.joint_collision_threshold_Nm.size() == 0)
    p.joint_collision_threshold_Nm = 3.0 * p.joint_contact_threshold_Nm;
  return p;
}

}  // namespace

JointVector SupervisorParams::default_joint_contact_Nm(int dof) {
  JointVector v = JointVector::Constant(dof, 1.0);
  const double levels[] = {4.0, 4.0, 2.0, 1.0};
  for (int i = 0; i < dof && i < 4; ++i) v(i) = levels[i];
  return v;
}

std::string SupervisorParams::validate(int dof) const {
  // Empty joint-space levels are the defaults.
  if (joint_contact_threshold_Nm.size() == 0 || joint_collision_threshold_Nm.size() == 0)
    return completed(*this, dof).validate(dof);
  std::ostringstream why;
  // Physical lower bounds, not just "> 0" (a threshold of 1e-300 N is a
  // contact at every period's noise): 0.01 Nm and 0.1 N are below the
  // estimates' noise on the BioRob (docs/safety.md) yet no denormal passes;
  // 0.1 mm and 1 mm are below any release or retreat that moves the arm.
  const auto positive_levels = [dof](const JointVector& v) {
    if (v.size() != dof) return false;
    for (int i = 0; i < dof; ++i)
      if (!std::isfinite(v(i)) || v(i) < 0.01 || v(i) > 1000.0) return false;
    return true;
  };
  if (!std::isfinite(contact_threshold_N) || contact_threshold_N < 0.1 ||
      contact_threshold_N > 1000.0)
    why << "contact_threshold_N: expected a force in [0.1, 1000] N, got " << contact_threshold_N;
  else if (!std::isfinite(hysteresis_N) || hysteresis_N < 0.0 ||
           hysteresis_N >= contact_threshold_N)
    why << "contact_hysteresis_N: expected a force in [0, contact_threshold_N), got "
        << hysteresis_N;
  else if (!std::isfinite(min_dwell_s) || min_dwell_s < 0.0 || min_dwell_s > 60.0)
    why << "contact_min_dwell_s: expected a time in [0, 60] s, got " << min_dwell_s;
  else if (!std::isfinite(release_distance_m) || release_distance_m < 1e-4 ||
           release_distance_m > 1.0)
    why << "contact_release_distance_m: expected a distance in [0.0001, 1] m, got "
        << release_distance_m;
  else if (!std::isfinite(release_blend_s) || release_blend_s < 0.0 || release_blend_s > 10.0)
    why << "contact_release_blend_s: expected a time in [0, 10] s, got " << release_blend_s;
  else if (!positive_levels(joint_contact_threshold_Nm))
    why << "detector.joint_contact_threshold_Nm: expected " << dof
        << " torques in [0.01, 1000] Nm, one per joint";
  else if (!positive_levels(joint_collision_threshold_Nm))
    why << "detector.joint_collision_threshold_Nm: expected " << dof
        << " torques in [0.01, 1000] Nm, one per joint";
  else if ((joint_collision_threshold_Nm - joint_contact_threshold_Nm).minCoeff() < 0.0)
    why << "detector.joint_collision_threshold_Nm: expected each at least the joint's contact level";
  else if (!std::isfinite(highpass_time_constant_s) || highpass_time_constant_s < 0.01 ||
           highpass_time_constant_s > 100.0)
    why << "detector.highpass_time_constant_s: expected a time in [0.01, 100] s, got "
        << highpass_time_constant_s;
  else if (!std::isfinite(adaptive_speed_gain_Ns_per_m) || adaptive_speed_gain_Ns_per_m < 0.0 ||
           adaptive_speed_gain_Ns_per_m > 10000.0)
    why << "detector.adaptive_speed_gain_Ns_per_m: expected a gain in [0, 10000] N s/m, got "
        << adaptive_speed_gain_Ns_per_m;
  else if (!std::isfinite(startup_window_s) || startup_window_s < 0.0 || startup_window_s > 10.0)
    why << "detector.startup_window_s: expected a time in [0, 10] s, got " << startup_window_s;
  else if (!std::isfinite(rearm_timeout_s) || rearm_timeout_s < 0.01 || rearm_timeout_s > 60.0)
    why << "detector.rearm_timeout_s: expected a time in [0.01, 60] s, got " << rearm_timeout_s;
  else if (!std::isfinite(tare_settle_s) || tare_settle_s < 0.0 || tare_settle_s > 60.0)
    why << "detector.tare_settle_s: expected a time in [0, 60] s, got " << tare_settle_s;
  else if (!std::isfinite(retreat_distance_m) || retreat_distance_m < 1e-3 ||
           retreat_distance_m > 0.3)
    why << "reaction.retreat_distance_m: expected a distance in [0.001, 0.3] m, got "
        << retreat_distance_m;
  else if (!std::isfinite(retreat_time_s) || retreat_time_s < 0.01 || retreat_time_s > 10.0)
    why << "reaction.retreat_time_s: expected a time in [0.01, 10] s, got " << retreat_time_s;
  else if (!std::isfinite(hold_give_way_m) || hold_give_way_m < 1e-3 || hold_give_way_m > 1.0)
    why << "reaction.hold_give_way_m: expected a distance in [0.001, 1] m, got " << hold_give_way_m;
  return why.str();
}

namespace {

// A smooth 0 -> 1 over u in [0, 1] with zero slope at both ends, and its slope.
double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
double smoothstep_slope(double u) { return (u <= 0.0 || u >= 1.0) ? 0.0 : 6.0 * u * (1.0 - u); }

}  // namespace

ContactSupervisor::ContactSupervisor(const SupervisorParams& params,
                                     const JointVector& torque_limits_Nm)
    : params_(completed(params, static_cast<int>(torque_limits_Nm.size()))), limits_(torque_limits_Nm) {
  const Eigen::Index n = limits_.size();
  // Checked in release builds too: a supervisor running with invalid levels
  // would silently protect nobody.
  const std::string why = params_.validate(static_cast<int>(n));
  if (!why.empty()) throw std::invalid_argument("ContactSupervisor: " + why);
  state_.held_tau_c_Nm.setZero(n);
  state_.held_tau_friction_Nm.setZero(n);
  state_.tau_m_Nm.setZero(n);
  bias_.setZero(n);
  residual_.setZero(n);
  entry_q_rad_.setZero(n);
  retreat_dq_rad_.setZero(n);
  stop_dq_rad_per_s_.setZero(n);
}

std::string ContactSupervisor::set_params(const SupervisorParams& params) {
  const SupervisorParams p = completed(params, static_cast<int>(limits_.size()));
  std::string why = p.validate(static_cast<int>(limits_.size()));
  if (!why.empty()) return why;
  // A new detector starts from a clean bias: the old one's tare or slow part
  // belongs to another signal.
  if (p.detector != params_.detector) {
    bias_.setZero();
    bias_started_ = false;
    bias_tracking_ = false;
  }
  params_ = p;
  return why;
}

double ContactSupervisor::held_share(double time_s) const {
  if (state_.contact_mode && state_.reaction == ReactionKind::kHold) return 1.0;
  if (state_.contact_mode) {
    // A stop that a hold gave way to blends out of the held torque as a
    // release does; a stop or retreat entered from armed has nothing held.
    if (state_.hold_gave_way_s < 0.0 || params_.release_blend_s <= 0.0) return 0.0;
    return std::max(0.0, 1.0 - (time_s - state_.hold_gave_way_s) / params_.release_blend_s);
  }
  if (state_.left_s < 0.0 || params_.release_blend_s <= 0.0) return 0.0;
  return std::max(0.0, 1.0 - (time_s - state_.left_s) / params_.release_blend_s);
}

ContactSupervisor::Detection ContactSupervisor::detect(const ControlOutput& control) {
  Detection d;
  const Eigen::Index n = limits_.size();
  residual_ = control.tau_ext_hat_Nm - bias_;
  const bool joint = params_.detector == DetectorKind::kJoint ||
                     (!control.f_ext_valid && params_.joint_fallback);
  state_.joint_space = joint;
  if (!joint && control.f_ext_valid) {
    // The controller's estimate is this very residual's when there is no
    // bias (the paper's detector on its own: unchanged).
    d.force_N = bias_.isZero(0.0) ? control.f_ext_hat_N
                                  : estimate_tool_force(control.tool_jacobian, residual_).force_N;
    d.cartesian = true;
    double threshold = params_.contact_threshold_N;
    if (params_.detector == DetectorKind::kAdaptive)
      threshold += params_.adaptive_speed_gain_Ns_per_m *
                   (control.tool_jacobian * control.q_dot_hat_rad_per_s).norm();
    const double force = d.force_N.norm();
    d.over = force > threshold;
    d.released = force < threshold - params_.hysteresis_N * threshold / params_.contact_threshold_N;
    state_.detector_force_N = force;
    state_.detector_threshold_N = threshold;
    return d;
  }
  state_.detector_force_N = -1.0;
  state_.detector_threshold_N = params_.contact_threshold_N;
  if (!joint) return d;  // invalid estimate, no fallback: nothing is detected (disarmed)
  const double release_share =
      (params_.contact_threshold_N - params_.hysteresis_N) / params_.contact_threshold_N;
  d.released = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = std::abs(residual_(i));
    d.over = d.over || r > params_.joint_contact_threshold_Nm(i);
    d.collision = d.collision || (params_.detector == DetectorKind::kJoint &&
                                  r > params_.joint_collision_threshold_Nm(i));
    d.released = d.released && r < release_share * params_.joint_contact_threshold_Nm(i);
  }
  return d;
}

void ContactSupervisor::disarm(DisarmReason reason) {
  if (state_.disarm_reason != reason) tare_due_s_ = -1.0;  // the tare starts over
  state_.disarm_reason = reason;
  state_.armed = false;
}

void ContactSupervisor::run_tare(double time_s, const ControlOutput& control) {
  if (tare_due_s_ < 0.0) tare_due_s_ = time_s + params_.tare_settle_s;
  if (time_s < tare_due_s_) return;
  // From now on the detector watches the residual's change: the bias starts
  // at today's residual and follows it slowly (the high-pass of kHighpass).
  bias_ = control.tau_ext_hat_Nm;
  bias_started_ = true;
  bias_tracking_ = true;
  ++state_.tares;
  state_.armed = true;
  state_.disarm_reason = DisarmReason::kNone;
  tare_due_s_ = -1.0;
}

void ContactSupervisor::enter(double time_s, const ControlOutput& control, const Detection& d) {
  // Hold what is commanded now: within the blend out of an earlier hold
  // that is the blend, not the controller's torque (which may have wound
  // up against the contact meanwhile).
  const double share = held_share(time_s);
  state_.held_tau_c_Nm = share * state_.held_tau_c_Nm + (1.0 - share) * control.tau_c_Nm;
  state_.held_tau_friction_Nm = params_.hold_friction
                                    ? share * state_.held_tau_friction_Nm +
                                          (1.0 - share) * control.tau_friction_Nm
                                    : control.tau_friction_Nm;
  state_.contact_mode = true;
  state_.entered_s = time_s;
  ++state_.entries;
  state_.collision = d.collision;
  state_.reaction = d.collision ? ReactionKind::kStop : params_.reaction;
  entry_q_rad_ = control.q_hat_rad;
  entry_tool_m_ = control.tool_position_m;
  retreat_dir_.setZero();
  retreat_dq_rad_.setZero();
  // Into the contact: against the force estimated on entry (which points
  // from the obstacle into the arm). Unknown without a valid Cartesian estimate.
  into_contact_.setZero();
  dwell_ended_ = false;
  if (control.f_ext_valid) {
    const Eigen::Vector3d f =
        d.cartesian ? d.force_N : estimate_tool_force(control.tool_jacobian, residual_).force_N;
    if (f.norm() > 1e-9) into_contact_ = -f.normalized();
  }
  if (state_.reaction == ReactionKind::kRetreat) {
    // Away from the contact: along the estimated force; in joint space
    // through the Jacobian's damped least squares (the same damping as the
    // force estimate). Without a direction the arm stops instead.
    if (!into_contact_.isZero(0.0)) {
      retreat_dir_ = -into_contact_;
      retreat_dq_rad_ =
          joint_motion_for(control.tool_jacobian, params_.retreat_distance_m * retreat_dir_);
    } else {
      state_.reaction = ReactionKind::kStop;
    }
  }
}

bool ContactSupervisor::hold_gives_way(double time_s, const ControlOutput& control) {
  if (state_.reaction != ReactionKind::kHold || into_contact_.isZero(0.0)) return false;
  if (!dwell_ended_) {
    dwell_end_tool_m_ = control.tool_position_m;
    dwell_ended_ = true;
    return false;
  }
  const double depth_m = (control.tool_position_m - dwell_end_tool_m_).dot(into_contact_);
  if (depth_m <= params_.hold_give_way_m) return false;
  // Nothing holds the arm where contact mode holds its torque: stop it
  // where it is now (the held torque blends out over the release blend).
  state_.reaction = ReactionKind::kStop;
  state_.hold_gave_way_s = time_s;
  state_.hold_gave_way_depth_m = depth_m;
  entry_q_rad_ = control.q_hat_rad;
  entry_tool_m_ = control.tool_position_m;
  // The arm is moving: the stop's reference starts at its pose and velocity
  // and decelerates to rest over kGiveWayStop_s (a controlled stop), so the
  // controller takes over without a jolt.
  stop_dq_rad_per_s_ = control.q_dot_hat_rad_per_s;
  stop_tool_v_m_per_s_ = control.tool_jacobian * control.q_dot_hat_rad_per_s;
  return true;
}

bool ContactSupervisor::override_reference(double time_s, Reference* reference) const {
  if (!state_.contact_mode || state_.reaction == ReactionKind::kHold) return false;
  reference->q_d_rad = entry_q_rad_;
  reference->q_dot_d_rad_per_s.setZero();
  reference->q_ddot_d_rad_per_s2.setZero();
  reference->x_d_m = entry_tool_m_;
  if (state_.hold_gave_way_s >= 0.0) {
    const double u = std::clamp(time_s - state_.hold_gave_way_s, 0.0, kGiveWayStop_s);
    const double travelled = u - 0.5 * u * u / kGiveWayStop_s;  // of the initial velocity's
    reference->q_d_rad += travelled * stop_dq_rad_per_s_;
    reference->q_dot_d_rad_per_s = (1.0 - u / kGiveWayStop_s) * stop_dq_rad_per_s_;
    reference->x_d_m += travelled * stop_tool_v_m_per_s_;
  }
  if (state_.reaction == ReactionKind::kRetreat) {
    const double u = (time_s - state_.entered_s) / params_.retreat_time_s;
    reference->q_d_rad += smoothstep(u) * retreat_dq_rad_;
    reference->q_dot_d_rad_per_s = (smoothstep_slope(u) / params_.retreat_time_s) * retreat_dq_rad_;
    reference->x_d_m += smoothstep(u) * params_.retreat_distance_m * retreat_dir_;
  }
  return true;
}

const SupervisorState& ContactSupervisor::apply(double time_s, const ControlOutput& control,
                                                const Reference& reference) {
  if (first_time_s_ < 0.0) first_time_s_ = time_s;
  // kHighpass, and any detector once tared: the slow part follows the
  // residual while armed (first-order low-pass), frozen otherwise, so a
  // contact is not learnt away while it lasts.
  if ((params_.detector == DetectorKind::kHighpass || bias_tracking_) && params_.enabled) {
    if (!bias_started_) {
      bias_ = control.tau_ext_hat_Nm;
      bias_started_ = true;
    } else if (!state_.contact_mode && state_.armed) {
      const double dt = std::max(0.0, time_s - state_.last_time_s);
      bias_ += (dt / (params_.highpass_time_constant_s + dt)) * (control.tau_ext_hat_Nm - bias_);
    }
  }
  state_.last_time_s = time_s;
  const Detection d = detect(control);
  const bool latched = state_.contact_mode && state_.reaction != ReactionKind::kHold;
  if (!params_.enabled) {
    state_.contact_mode = false;
    state_.armed = true;
    state_.disarm_reason = DisarmReason::kSwitchedOff;
  } else if (latched) {
    // A stop or retreat holds until the run resets (a protective stop).
  } else if (!state_.contact_mode) {
    if (state_.disarm_reason == DisarmReason::kSwitchedOff) state_.disarm_reason = DisarmReason::kNone;
    const bool ill = !d.cartesian && !state_.joint_space;
    if (ill) {
      if (state_.armed) disarm(DisarmReason::kIllConditioned);
    } else if (state_.disarm_reason == DisarmReason::kIllConditioned) {
      state_.armed = true;
      state_.disarm_reason = DisarmReason::kNone;
    }
    if (!ill) {
      if (state_.armed && d.over && state_.entries == 0 && state_.tares == 0 &&
          time_s - first_time_s_ < params_.startup_window_s) {
        // Over the threshold before anything can have touched: the estimate,
        // not a contact (an arm starting in contact is not supervised either).
        disarm(DisarmReason::kStartedInContact);
      } else if (state_.armed && d.over) {
        enter(time_s, control, d);
      } else if (!state_.armed) {
        if (state_.disarm_reason == DisarmReason::kLeavingContact) {
          if (d.released) {
            state_.armed = true;
            state_.disarm_reason = DisarmReason::kNone;
          } else if (time_s - state_.left_s >= params_.rearm_timeout_s) {
            disarm(DisarmReason::kBiasedEstimate);
          }
        }
        if (state_.disarm_reason == DisarmReason::kStartedInContact ||
            state_.disarm_reason == DisarmReason::kBiasedEstimate)
          run_tare(time_s, control);
      }
    }
  } else if (time_s - state_.entered_s >= params_.min_dwell_s && hold_gives_way(time_s, control)) {
    // Latched from now on: a protective stop where the arm is.
  } else if (time_s - state_.entered_s >= params_.min_dwell_s) {
    // The estimated force points from the obstacle into the arm: a reference
    // that lies that way, off the tool, has been moved away from the contact.
    bool moved_away = false;
    const double force = d.force_N.norm();
    if (d.cartesian && force > 1e-9) {
      const Eigen::Vector3d away = d.force_N / force;
      moved_away = (reference.x_d_m - control.tool_position_m).dot(away) >
                   params_.release_distance_m;
    }
    if (d.released || moved_away) {
      state_.contact_mode = false;
      state_.left_s = time_s;
      // A contact is left only once: after a release with the force still up
      // (the reference moved away and the arm is pulling off), a new entry
      // waits until the force has fallen to the release level. Otherwise the
      // next period would re-enter and hold a torque caught mid-pull.
      if (d.released) {
        state_.armed = true;
        state_.disarm_reason = DisarmReason::kNone;
      } else {
        disarm(DisarmReason::kLeavingContact);
      }
    }
  }
  // The mode this period.
  const SupervisorMode before = state_.mode;
  if (!params_.enabled) {
    state_.mode = SupervisorMode::kDisarmed;
  } else if (state_.contact_mode) {
    state_.mode = SupervisorMode::kContact;
    state_.disarm_reason = DisarmReason::kNone;
  } else if (!state_.armed || state_.disarm_reason == DisarmReason::kIllConditioned) {
    state_.mode = SupervisorMode::kDisarmed;
  } else {
    state_.mode = SupervisorMode::kArmed;
    state_.disarm_reason = DisarmReason::kNone;
  }
  if (state_.mode != SupervisorMode::kDisarmed)
    state_.disarmed_since_s = -1.0;
  else if (before != SupervisorMode::kDisarmed || state_.disarmed_since_s < 0.0)
    state_.disarmed_since_s = time_s;
  const double share = held_share(time_s);
  const double friction_share = params_.hold_friction ? share : 0.0;
  const Eigen::Index n = limits_.size();
  state_.saturated = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double tau_c =
        share * state_.held_tau_c_Nm(i) + (1.0 - share) * control.tau_c_Nm(i);
    const double tau_f = friction_share * state_.held_tau_friction_Nm(i) +
                         (1.0 - friction_share) * control.tau_friction_Nm(i);
    const double wanted = tau_c + control.tau_damping_Nm(i) + tau_f;
    const double limited = std::clamp(wanted, -limits_(i), limits_(i));
    state_.saturated = state_.saturated || limited != wanted;
    state_.tau_m_Nm(i) = limited;
  }
  return state_;
}

}  // namespace seabed
