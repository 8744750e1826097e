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

#include "control/trajectory.h"

#include "control/controller.h"
#include "description/joint_vector.h"

namespace seabed {

// Which residual the supervisor watches and how (docs/safety.md, "Detectors").
// All work on the momentum observer's external joint torques tau_ext_hat less
// a bias b (the tare of the re-arm policy; for kHighpass, a low-pass of the
// residual itself); the Cartesian ones map that onto the tool point
// (control/force_estimate.h) and, where that estimate is invalid (near a
// singular pose), fall back to the joint-space thresholds.
enum class DetectorKind {
  kCartesian,  // |F_ext_hat| > contact_threshold_N (the paper's)
  kJoint,      // |tau_ext_hat_i| > joint contact level of any joint; over the collision level: stop
  kHighpass,   // |F_ext_hat - slow part| > contact_threshold_N: the quasi-static part removed
  kAdaptive,   // |F_ext_hat| > contact_threshold_N + speed gain x tool speed
};
// What contact mode does on a detection (docs/safety.md, "Reactions").
enum class ReactionKind {
  kHold,     // hold the torque commanded on entry (the paper's)
  kStop,     // hold the pose measured on entry (a protective stop; latched until the run resets)
  kRetreat,  // move the tool along the estimated force (away from the contact), then hold; latched
};
// "cartesian", "joint", "highpass", "adaptive"; "hold", "stop", "retreat".
const char* to_string(DetectorKind kind);
const char* to_string(ReactionKind kind);
// false when the name is none of those.
bool detector_from_string(const std::string& name, DetectorKind* kind);
bool reaction_from_string(const std::string& name, ReactionKind* kind);

struct SupervisorParams {
  bool enabled = true;               // the basic controller of the paper runs without
  DetectorKind detector = DetectorKind::kCartesian;
  ReactionKind reaction = ReactionKind::kHold;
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

  // Joint space (kJoint, and the fallback of the others where the Cartesian
  // estimate is invalid): per joint [Nm], size dof. Contact level: a
  // detection; collision level (kJoint only): a protective stop whatever the
  // reaction. The release level of a joint is its contact level scaled by
  // (threshold - hysteresis) / threshold.
  JointVector joint_contact_threshold_Nm;
  JointVector joint_collision_threshold_Nm;
  // Where the Cartesian estimate is invalid: false disarms the supervisor
  // (reason ill_conditioned) instead of watching joint space.
  bool joint_fallback = true;
  // kHighpass (and any detector once tared): time constant of the slow part
  // [s], frozen while not armed.
  double highpass_time_constant_s = 0.5;
  // kAdaptive: threshold growth with the tool's estimated speed [N s/m].
  double adaptive_speed_gain_Ns_per_m = 20.0;

  // Re-arm policy (docs/safety.md): a detection within startup_window_s of
  // the first period is a start-up fault, not a contact (disarmed,
  // started_in_contact); a supervisor still waiting for the release level
  // rearm_timeout_s after leaving a contact has a biased estimate (disarmed,
  // biased_estimate). Either way, tare_settle_s later it tares: the residual
  // then becomes the bias b, which from then on follows the residual as
  // kHighpass's slow part does (time constant highpass_time_constant_s,
  // frozen while not armed), and the supervisor is armed again: it watches
  // the estimate's change instead of its level.
  double startup_window_s = 0.1;
  double rearm_timeout_s = 0.5;
  double tare_settle_s = 0.05;

  // kRetreat: how far and in what time the tool moves away.
  double retreat_distance_m = 0.03;
  double retreat_time_s = 0.3;

  // A hold that gives way (docs/safety.md, "When a hold gives way"): the
  // held torque protects only while the contact holds the arm. Once the tool
  // has gone further than this into the contact (against the force estimated
  // on entry, measured from where it was when the dwell ended), nothing holds
  // it there - a false entry in free air, a surface it slides off - or the
  // body it presses yields beyond the standard's quasi-static limits. The
  // supervisor then stops the arm where it is (a latched protective stop, as
  // kStop). The default is the deepest compression of ISO/TS 15066's body
  // model at its quasi-static force limit, F/k: the abdomen's 110 N at
  // 10 N/mm, 11 mm (assets/safety/iso_ts_15066.json; a test checks it against
  // the table). Applies to kHold; needs the tool-force direction on entry (no
  // check where the Cartesian estimate is invalid).
  double hold_give_way_m = 0.011;

  // The joint-space thresholds for an arm of `dof` joints when a scenario
  // gives none: contact 4, 4, 2, 1 Nm (then 1 Nm for any further joint),
  // collision three times that (docs/safety.md says where these come from).
  static JointVector default_joint_contact_Nm(int dof);

  // Empty when valid for an arm of `dof` joints, else what is wrong (field named).
  std::string validate(int dof = 4) const;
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
  // What the detector saw this period: the force [N] it compared (Cartesian
  // detectors with a valid estimate), else -1, and whether it watched joint
  // space (kJoint, or the fallback).
  double detector_force_N = -1.0;
  double detector_threshold_N = 0.0;  // the threshold it used (grows with speed for kAdaptive)
  bool joint_space = false;
  bool collision = false;             // the last entry passed a collision level
  ReactionKind reaction = ReactionKind::kHold;  // of the last entry
  int tares = 0;                      // how often the re-arm policy tared
  // A hold gave way (SupervisorParams::hold_give_way_m) and became a
  // protective stop: when (-1: never), and how far the tool had gone into
  // the contact then [m].
  double hold_gave_way_s = -1.0;
  double hold_gave_way_depth_m = 0.0;
  double disarmed_since_s = -1.0;     // start of the current disarmed spell; -1: not disarmed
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
  double last_time_s = 0.0;          // of the last apply()
};

class ContactSupervisor {
 public:
  // Preconditions: params.validate(torque_limits_Nm.size()) is empty.
  ContactSupervisor(const SupervisorParams& params, const JointVector& torque_limits_Nm);

  const SupervisorParams& params() const { return params_; }
  // Replaces the parameters if they validate; else leaves them and returns why.
  std::string set_params(const SupervisorParams& params);

  // One control period; no allocation.
  const SupervisorState& apply(double time_s, const ControlOutput& control,
                               const Reference& reference);
  const SupervisorState& state() const { return state_; }

  // While a stop or retreat reaction runs (latched), the reference the
  // controller is to track instead of the trajectory's: writes it into
  // *reference and returns true; else leaves it and returns false. Call
  // before the controller's update, with this period's estimates.
  bool override_reference(double time_s, Reference* reference) const;
  // The residual's bias the detector subtracts (the tare, or the high-pass's slow part).
  const JointVector& bias_Nm() const { return bias_; }

 private:
  // The detector's verdict on this period's residual.
  struct Detection {
    bool over = false;        // over the contact level
    bool collision = false;   // over a collision level (kJoint)
    bool released = false;    // below the release level
    Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // Cartesian, when valid
    bool cartesian = false;
  };
  Detection detect(const ControlOutput& control);
  void enter(double time_s, const ControlOutput& control, const Detection& d);
  void disarm(DisarmReason reason);
  void run_tare(double time_s, const ControlOutput& control);
  // In a hold past its dwell: whether the hold gives way this period (the
  // tool has gone hold_give_way_m into the contact since the dwell ended);
  // if so it has become a latched stop at the current pose.
  bool hold_gives_way(double time_s, const ControlOutput& control);
  // Share of the held torque in the command at time_s: 1 in contact mode,
  // falling linearly to 0 over the release blend after an exit.
  double held_share(double time_s) const;

  SupervisorParams params_;
  JointVector limits_;
  SupervisorState state_;
  double first_time_s_ = -1.0;        // time of the first period
  JointVector bias_, residual_;
  bool bias_started_ = false;         // kHighpass: the slow part has its first value
  bool bias_tracking_ = false;        // the bias follows the residual (kHighpass, or tared)
  double tare_due_s_ = -1.0;          // when the pending tare happens; -1: none pending
  // Stop / retreat: the pose and direction on entry.
  JointVector entry_q_rad_;
  Eigen::Vector3d entry_tool_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d retreat_dir_ = Eigen::Vector3d::Zero();
  // kHold: the direction into the contact (against the force on entry; zero
  // when unknown) and where the tool was when the dwell ended.
  Eigen::Vector3d into_contact_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dwell_end_tool_m_ = Eigen::Vector3d::Zero();
  bool dwell_ended_ = false;
  // The stop a hold gave way to: the velocity it decelerates from to rest
  // over kGiveWayStop_s.
  static constexpr double kGiveWayStop_s = 0.1;
  JointVector stop_dq_rad_per_s_;
  Eigen::Vector3d stop_tool_v_m_per_s_ = Eigen::Vector3d::Zero();
  JointVector retreat_dq_rad_;        // joint motion for the whole retreat (DLS of the Jacobian)
};

}  // namespace seabed
