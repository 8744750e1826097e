#pragma once
// The metrics of a run (docs/scenarios.md, metrics.json), computed from the
// recorded samples and the ground truth, and the expectations checked on them.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.h"
#include "control/trajectory.h"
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
  ContactMetrics contact;
  std::vector<PhantomContact> safety;     // one per phantom, in scenario order
  DetectionMetrics detection;
  SpeedLimitMetrics speed_limit;
  bool pass = true;
  std::vector<std::string> failed_expectations;

  nlohmann::json to_json() const;
};

// Fills the metrics that come from the samples.
void compute_sample_metrics(const std::vector<Sample>& samples, double period_s, Metrics* metrics);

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
