#include "safety/contact_supervisor.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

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

std::string SupervisorParams::validate() const {
  std::ostringstream why;
  if (!std::isfinite(contact_threshold_N) || contact_threshold_N <= 0.0 ||
      contact_threshold_N > 1000.0)
    why << "contact_threshold_N: expected a force in (0, 1000] N, got " << contact_threshold_N;
  else if (!std::isfinite(hysteresis_N) || hysteresis_N < 0.0 ||
           hysteresis_N >= contact_threshold_N)
    why << "contact_hysteresis_N: expected a force in [0, contact_threshold_N), got "
        << hysteresis_N;
  else if (!std::isfinite(min_dwell_s) || min_dwell_s < 0.0 || min_dwell_s > 60.0)
    why << "contact_min_dwell_s: expected a time in [0, 60] s, got " << min_dwell_s;
  else if (!std::isfinite(release_distance_m) || release_distance_m <= 0.0 ||
           release_distance_m > 1.0)
    why << "contact_release_distance_m: expected a distance in (0, 1] m, got "
        << release_distance_m;
  else if (!std::isfinite(release_blend_s) || release_blend_s < 0.0 || release_blend_s > 10.0)
    why << "contact_release_blend_s: expected a time in [0, 10] s, got " << release_blend_s;
  return why.str();
}

ContactSupervisor::ContactSupervisor(const SupervisorParams& params,
                                     const JointVector& torque_limits_Nm)
    : params_(params), limits_(torque_limits_Nm) {
  assert(params_.validate().empty());
  state_.held_tau_c_Nm.setZero(limits_.size());
  state_.held_tau_friction_Nm.setZero(limits_.size());
  state_.tau_m_Nm.setZero(limits_.size());
}

std::string ContactSupervisor::set_params(const SupervisorParams& params) {
  std::string why = params.validate();
  if (why.empty()) params_ = params;
  return why;
}

double ContactSupervisor::held_share(double time_s) const {
  if (state_.contact_mode) return 1.0;
  if (state_.left_s < 0.0 || params_.release_blend_s <= 0.0) return 0.0;
  return std::max(0.0, 1.0 - (time_s - state_.left_s) / params_.release_blend_s);
}

const SupervisorState& ContactSupervisor::apply(double time_s, const ControlOutput& control,
                                                const Reference& reference) {
  const double force = control.f_ext_hat_N.norm();
  const double release_N = params_.contact_threshold_N - params_.hysteresis_N;
  // A contact is left only once: after a release with the force still up (the
  // reference moved away and the arm is pulling off), a new entry waits until
  // the force has fallen to the release level. Otherwise the next period
  // would re-enter and hold a torque caught mid-pull.
  if (force < release_N) state_.armed = true;
  if (!params_.enabled) {
    state_.contact_mode = false;
  } else if (!state_.contact_mode) {
    if (force > params_.contact_threshold_N && state_.armed) {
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
    }
  } else if (time_s - state_.entered_s >= params_.min_dwell_s) {
    const bool force_gone = force < release_N;
    // The estimated force points from the obstacle into the arm: a reference
    // that lies that way, off the tool, has been moved away from the contact.
    bool moved_away = false;
    if (force > 1e-9) {
      const Eigen::Vector3d away = control.f_ext_hat_N / force;
      moved_away = (reference.x_d_m - control.tool_position_m).dot(away) >
                   params_.release_distance_m;
    }
    if (force_gone || moved_away) {
      state_.contact_mode = false;
      state_.left_s = time_s;
      state_.armed = force_gone;
    }
  }
  if (!params_.enabled) {
    state_.mode = SupervisorMode::kDisarmed;
    state_.disarm_reason = DisarmReason::kSwitchedOff;
  } else if (state_.contact_mode) {
    state_.mode = SupervisorMode::kContact;
    state_.disarm_reason = DisarmReason::kNone;
  } else if (!state_.armed) {
    state_.mode = SupervisorMode::kDisarmed;
    state_.disarm_reason = DisarmReason::kLeavingContact;
  } else {
    state_.mode = SupervisorMode::kArmed;
    state_.disarm_reason = DisarmReason::kNone;
  }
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
