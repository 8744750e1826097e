#pragma once
// The contact-mode supervisor (paper section IV.F, docs/safety.md): the
// last stage before the drives. When the estimated external force at the tool
// exceeds the threshold, it holds the state-feedback and gravity part of the
// controller's torque (tau_c) at the value it commands on entry (while the
// command still blends out of an earlier hold, the blend, not the
// controller's own torque), so the arm neither drills into a table nor crushes
// a hand. By default it holds the friction compensation too (hold_friction;
// see there why); otherwise that goes on. After the minimum dwell it leaves
// contact mode when the force estimate falls below threshold - hysteresis, or
// when the reference has moved away from the contact (further than
// release_distance_m along the estimated force, which points from the obstacle
// into the arm); after that second kind of exit it enters again only once the
// force has fallen below the release level (the contact being left is not a
// new one). Torque limits are applied last.
//
// Invariant: while in contact mode the held torque is constant (with
// hold_friction, so is the whole command but for the damping, which is zero
// at rest).

#include <string>

#include "control/controller.h"
#include "description/joint_vector.h"

namespace seabed {

struct SupervisorParams {
  bool enabled = true;               // the basic controller of the paper runs without
  double contact_threshold_N = 10.0;
  double hysteresis_N = 3.0;         // release level = threshold - hysteresis
  double min_dwell_s = 0.05;
  double release_distance_m = 0.005;
  // After leaving contact mode the command goes from the held torque to the
  // controller's over this time (linearly), not in one step.
  double release_blend_s = 0.2;
  // Hold the friction compensation at its value on entry as well. Fed back,
  // the friction observer integrates the difference of the held torque and
  // the spring torques (with tau_el_hat it "acts like an integrational term",
  // paper section VI): under a held tau_c it moves the motors until the
  // springs carry the held torque, and the arm drifts where the contact does
  // not hold it (table contact: force -3.6 %/s, joint torque +2.9 %/s;
  // held: -0.2 %/s, +0.1 %/s; docs/controllers.md). false: the friction
  // compensation goes on in contact mode (the paper holds only the state
  // feedback and gravity parts).
  bool hold_friction = true;

  // Empty when valid, else what is wrong (field named).
  std::string validate() const;
};

// What the supervisor is doing this period. Armed: it watches the estimate
// and enters contact mode on a detection. Contact: it reacts. Disarmed: it
// would not react to a contact now, and says why (docs/safety.md).
enum class SupervisorMode { kArmed, kContact, kDisarmed };
enum class DisarmReason {
  kNone,              // armed or in contact mode
  kSwitchedOff,       // control.contact_mode is false
  kLeavingContact,    // left a contact the reference moved away from; waits for the release level
  kStartedInContact,  // the estimate was over the threshold from the run's start
  kBiasedEstimate,    // the estimate stays over the release level with no contact to explain it
  kIllConditioned,    // the Cartesian estimate is invalid (near a singular pose) and no fallback runs
};
// "armed", "contact", "disarmed"; "", "switched_off", "leaving_contact",
// "started_in_contact", "biased_estimate", "ill_conditioned".
const char* to_string(SupervisorMode mode);
const char* to_string(DisarmReason reason);

struct SupervisorState {
  SupervisorMode mode = SupervisorMode::kArmed;
  DisarmReason disarm_reason = DisarmReason::kNone;
  bool contact_mode = false;        // mode == kContact
  double entered_s = -1.0;           // last entry time; -1: never
  int entries = 0;
  JointVector held_tau_c_Nm;         // valid in contact mode, and while blending out
  JointVector held_tau_friction_Nm;  // likewise, with hold_friction
  double left_s = -1.0;              // last exit time; -1: never
  // False from an exit with the force still above the release level until it
  // falls below: no re-entry into the contact being left.
  bool armed = true;
  JointVector tau_m_Nm;              // the command after hold and limits (reflected)
  bool saturated = false;            // a limit cut the command this period
};

class ContactSupervisor {
 public:
  ContactSupervisor(const SupervisorParams& params, const JointVector& torque_limits_Nm);

  const SupervisorParams& params() const { return params_; }
  // Replaces the parameters if they validate; else leaves them and returns why.
  std::string set_params(const SupervisorParams& params);

  // One control period; no allocation.
  const SupervisorState& apply(double time_s, const ControlOutput& control,
                               const Reference& reference);
  const SupervisorState& state() const { return state_; }

 private:
  // Share of the held torque in the command at time_s: 1 in contact mode,
  // falling linearly to 0 over the release blend after an exit.
  double held_share(double time_s) const;

  SupervisorParams params_;
  JointVector limits_;
  SupervisorState state_;
};

}  // namespace seabed
