#pragma once
// The metrics of a run (docs/scenarios.md, metrics.json), computed from the
// recorded samples and the ground truth, and the expectations checked on them.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.h"
#include "control/trajectory.h"
#include "description/robot_description.h"
#include "safety/collision_metrics.h"

namespace seabed {

struct Sample;

struct ContactMetrics {
  double mode_entered_s = -1.0;           // first entry into contact mode; -1: never
  double time_in_contact_mode_s = 0.0;
  double first_true_contact_s = -1.0;     // first contact of the arm with an obstacle
  double max_true_force_N = 0.0;          // largest summed contact force on the arm
  double max_estimated_force_N = 0.0;     // largest |F_ext_hat|
  // Least-squares slopes over the first contact episode, from 1 s after it
  // began (past the impact) to its end or until the reference moves more than
  // 1 mm (the release), absolute and relative to the mean over
  // that window; 0 when there was no contact. Control torque: |tau_c| as the
  // supervisor passed it on (held in contact mode); joint torque: the true
  // spring torques |tau_el|; force: the true contact force.
  double control_torque_drift_Nm_per_s = 0.0;
  double control_torque_drift_per_s = 0.0;
  double joint_torque_drift_Nm_per_s = 0.0;
  double joint_torque_drift_per_s = 0.0;
  double contact_force_drift_N_per_s = 0.0;     // the same for the true contact force
  double contact_force_drift_per_s = 0.0;
  double mean_contact_force_N = 0.0;            // over that window
};

// How the contact-mode supervisor met the run's first true contact (a link or
// a grasped body touching anything else), from the ground truth.
struct DetectionMetrics {
  double first_true_contact_s = -1.0;     // -1: no contact
  double contact_mode_entered_s = -1.0;   // first entry at or after it; -1: never
  double detection_delay_s = -1.0;        // entered - first contact; -1: not detected
  double peak_force_before_detection_N = 0.0;  // true force, from first contact to entry
  // The largest true force after that entry, to the end of the run: what
  // the reaction let happen (a held clamp, a slide, a strike again).
  double peak_force_after_detection_N = 0.0;
  int contact_mode_entries = 0;
  // Entries with no true contact in the kFalseTriggerLookback_s before them.
  int false_triggers = 0;
  double first_false_trigger_s = -1.0;
  // A hold that gave way and became a protective stop (docs/safety.md, "When
  // a hold gives way"): when (-1: never) and how far the tool had gone into
  // the contact since the dwell ended [m].
  double hold_gave_way_s = -1.0;
  double hold_gave_way_depth_m = 0.0;
  // |F_ext_hat| - |F_true| over the periods with a true contact of a link.
  double force_error_rms_N = 0.0;
  double force_error_max_N = 0.0;
};

// The speed limit (safety.speed_limit) over the run.
struct SpeedLimitMetrics {
  bool enabled = false;
  std::vector<std::string> zones;         // the zones it watched
  std::vector<double> segment_rates;      // planned ahead, per waypoint (control/speed_limit.h)
  double time_limited_s = 0.0;            // time the trajectory ran slower than planned (before its end)
  double min_rate = 1.0;                  // the lowest time rate
  double lowest_allowed_m_per_s = -1.0;   // the lowest normal speed it allowed; -1: never near a zone
};

// The contact-mode supervisor's modes over the run (safety/contact_supervisor.h),
// from the samples, against the true contact of the arm with an obstacle or a
// phantom (Sample::obstacle_contact).
struct SupervisorMetrics {
  double time_armed_s = 0.0;
  double time_in_contact_mode_s = 0.0;
  double time_disarmed_s = 0.0;
  // Keyed by to_string(DisarmReason): every reason but "" (zero if it never happened).
  std::map<std::string, double> time_disarmed_by_reason_s;
  // Time with a true contact while disarmed, keyed likewise; but for the
  // contact it is leaving (below).
  std::map<std::string, double> time_contact_while_disarmed_s;
  // Disarmed as leaving_contact while the contact it held in contact mode goes
  // on unbroken (the reference has moved away; the arm is still lifting off):
  // the contact it reacted to, not an unsupervised one.
  double time_leaving_held_contact_s = 0.0;
  bool true_contact_while_disarmed = false;
  double first_contact_while_disarmed_s = -1.0;   // -1: none
  std::string disarm_reason_at_first_contact;     // why it was disarmed then; "" none
};

// The arm against the robot description's limits, per joint, from the true
// joint state and the command the supervisor passed on (docs/scenarios.md).
struct LimitMetrics {
  std::vector<double> torque_limit_Nm;            // reflected (RobotDescription::torque_limits)
  std::vector<double> velocity_limit_rad_per_s;   // the URDF's
  std::vector<double> time_at_torque_limit_s;     // the command at its limit (within kTorqueLimitTolerance)
  std::vector<double> longest_at_torque_limit_s;  // the longest unbroken stretch of it
  std::vector<int> joint_limit_hits;              // entries within kJointLimitTolerance_rad of a position limit
  std::vector<int> velocity_limit_exceedances;    // entries over kVelocityLimitMargin x the limit
  std::vector<double> max_velocity_ratio;         // largest |q_dot| / limit
  std::vector<double> first_velocity_exceedance_s;  // -1: none
};

// A command saturates when |tau_m| is within this share of its limit (the
// supervisor clamps it to exactly the limit; the share only absorbs rounding).
inline constexpr double kTorqueLimitTolerance = 1e-6;
// A joint hits its position limit when it comes within this of it [rad]
// (0.29 deg: Bullet's limit constraint lets the joint in by less than that
// before it pushes back, a planned pose keeps far more).
inline constexpr double kJointLimitTolerance_rad = 0.005;

// The run's verdict rules beyond the expectations (docs/safety.md, "The
// verdict"). A velocity exceeds the URDF limit when over it by this margin
// (10 %: the margin of a joint-speed monitor; the drives' own velocity limit
// is not modelled, so a short overshoot in an impact is allowed for).
inline constexpr double kVelocityLimitMargin = 1.1;
// A joint may sit at its torque limit this long without a break [s]: an
// impact or a fast segment saturates a drive for tens of ms; a command held
// at its limit for half a second means the controller has lost authority
// (pressing on against a contact, or fighting a push).
inline constexpr double kTorqueLimitTimeMargin_s = 0.5;

// One verdict rule checked on a run: its JUnit testcase name, and why it failed.
// The errors over the run's last kSteadyWindow_s (the whole run if shorter):
// a limit cycle or a ringing link that the final error samples at one phase.
struct SteadyStateMetrics {
  double window_s = 0.0;                 // the window's length
  double from_s = 0.0;                   // its start
  bool trajectory_finished = false;      // the trajectory had ended before the window began
  std::vector<double> joint_error_pp_rad;  // peak-to-peak of q_d - q, per joint
  // The largest peak-to-peak of the three components of x_d - x.
  double cartesian_error_pp_m = 0.0;
};
inline constexpr double kSteadyWindow_s = 1.0;
// Over this after the trajectory ended, the run gets the warning "still
// oscillating" (the stop points' 1 mm gates).
inline constexpr double kSteadyOscillationWarning_m = 1.0e-3;

struct VerdictCheck {
  std::string name;
  bool pass = true;
  std::string reason;   // empty when it passed
};

struct Metrics {
  std::string scenario;
  std::string controller;
  bool complete = true;
  std::string diverged;                   // the reason; empty: did not diverge
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
  std::vector<double> joint_error_rms_rad, joint_error_max_rad, joint_error_final_rad;
  double cartesian_error_max_m = 0.0;
  double cartesian_error_final_m = 0.0;
  double planned_time_s = 0.0;
  double execution_time_s = -1.0;         // when the trajectory's last segment ended; -1: never
  std::vector<StopPointRecord> stop_points;
  SteadyStateMetrics steady_state;
  ContactMetrics contact;
  std::vector<PhantomContact> safety;     // one per phantom, in scenario order
  DetectionMetrics detection;
  SpeedLimitMetrics speed_limit;
  SupervisorMetrics supervisor;
  LimitMetrics limits;
  // The verdict rules (apply_verdict_rules), in order, and what a person
  // would want to know that does not fail the run.
  std::vector<VerdictCheck> checks;
  std::vector<std::string> warnings;
  bool pass = true;
  // The divergence, the failed verdict rules and the failed expectations, in that order.
  std::vector<std::string> failed_expectations;

  nlohmann::json to_json() const;
};

// The Euclidean norm over the joints of a per-joint figure (joint_error_rms_rad,
// ...): the sweep's *_norm_rad columns, and the RMS the paper's claims compare.
double joint_norm(const std::vector<double>& per_joint);

// Fills the metrics that come from the samples.
void compute_sample_metrics(const std::vector<Sample>& samples, double period_s, Metrics* metrics);

// The supervisor's modes and the arm against its limits (`robot`'s), from the samples.
void compute_supervisor_metrics(const std::vector<Sample>& samples, double period_s, Metrics* metrics);
void compute_limit_metrics(const std::vector<Sample>& samples, const RobotDescription& robot, double period_s,
                           Metrics* metrics);

// The verdict rules of docs/safety.md, after check_expectations: the run fails
// when a phantom exceeds its ISO/TS 15066 limit, a true contact happened while
// the supervisor was disarmed (for any reason but switched_off: a warning
// then), a joint exceeded its URDF velocity limit by more than
// kVelocityLimitMargin or sat at its torque limit longer than
// kTorqueLimitTimeMargin_s, or the run diverged. Fills checks and warnings;
// each failed rule's reason goes into failed_expectations (after the
// divergence, before the expectations) and clears pass.
void apply_verdict_rules(Metrics* metrics);

// Checks the expectations against the metrics' JSON; fills pass and failed_expectations.
// An expectation naming a metric that does not exist fails with that reason.
// Booleans compare as 1 (true) and 0 (false): "safety.0.pass": {"ge": 1}.
void check_expectations(const std::vector<Expectation>& expectations, Metrics* metrics);

// One expectation checked against metrics.json, for reports (JUnit, report.html).
struct ExpectationResult {
  Expectation expectation;
  bool found = false;     // the metric exists and is a number
  double measured = 0.0;  // its value, when found
  bool pass = false;
};

// "<", "<=", ">", ">=" for lt, le, gt, ge.
std::string comparison_symbol(const std::string& op);

// Each expectation against `metrics_json` (Metrics::to_json()), in order.
// check_expectations() is this, summarised.
std::vector<ExpectationResult> evaluate_expectations(const std::vector<Expectation>& expectations,
                                                     const nlohmann::json& metrics_json);

}  // namespace seabed
