#pragma once
// The comparison of a run's metrics.json with its golden file
// (tests/data/golden/NAME.json): per-metric tolerances chosen from what each
// metric means, decided by the metric's key (its unit suffix and its name), so
// that a metric added later gets a rule from its name alone.
//
// A number passes when |actual - golden| <= max(relative * |golden|, absolute).
// The rules, first match wins (the key is the leaf's own key; an array's
// elements use the array's key; a member of an object whose own key matches
// no rule, a map keyed by names such as supervisor.time_disarmed_by_reason_s,
// uses the object's key):
//
//   key                       relative  absolute   meaning
//   hic*                      2 %       1e-6       HIC ~ a^2.5: 2 % is 0.8 % of the acceleration (the
//                                                  40 kg chest's HIC is 0.002)
//   *_m_per_s                 2 %       0.5 mm/s   a speed (a graze of a re-contact is ~8 mm/s)
//   *_N_per_s                 5 %       1e-4 N/s   a drift (slope) of a force
//   *_Nm_per_s                5 %       1e-5 Nm/s  a drift of a torque
//   *_rad_per_s               2 %       1e-4 rad/s a joint velocity (a URDF limit)
//   other *_per_s             5 %       1e-5 /s    a relative drift (0.001 %/s; the paper's claim
//                                                  is < 2 %/s)
//   *delay_s                  -         0.25 ms    a delay between two events: exact to the 1 ms period
//   *at_torque_limit_s        2 %       0.25 ms    a time at a torque limit, whole periods (as short as 5 ms)
//   time_*_s, *duration_s     2 %       0.5 ms     an accumulated duration, whole periods
//   other *_s                 -         1.5 ms     the time of an event: one period of slack
//   *_N_per_cm2               3 %       0.01 N/cm2 a pressure (force / contact area)
//   *_N                       3 %       0.05 N     a force
//   *_Nm                      3 %       0.005 Nm   a torque
//   *_J                       3 %       1e-6 J     an energy (a graze of a re-contact is ~2e-5 J)
//   *_kg                      2 %       1e-3 kg    an (effective) mass
//   *_Hz                      2 %       0.01 Hz    a frequency
//   *_m                       5 %       1e-6 m     a length or a position error (1 um)
//   *_rad                     5 %       1e-6 rad   an angle or a joint error (1 urad)
//   *_deg                     5 %       5e-5 deg   the same in degrees
//   *_error, *_deficit        5 %       1e-4       a relative error or deficit (a peak against
//                                                  the energy model, the physics step's share)
//   *rate*                    2 %       1e-3       a time rate (the speed limit's)
//   *_ratio                   2 %       1e-5       a ratio (a joint's velocity to its limit; 1e-3 on
//                                                  pick's unmoving joint 1)
//   anything else             -         1e-9       counts, flags, indices: exact
//
// Why these. The safety figures (peak forces and pressures, impact speeds,
// HIC, the times of the first contact and of detection) come from the first
// contact: changing the start pose by 1e-9 deg (a rounding-level change, like
// reordering two additions) moves them by less than 1.5 %, so 2-3 % absorbs
// that and a 10 % change fails; the comparator's self-test
// (golden_metrics_test.cc) bumps every golden value by 10 % and requires a
// failure for every safety figure. Relative parts stay below 10 %, floors
// below a tenth of the values the shipped scenarios produce; a floor exists so
// that a value that is zero in substance (a held torque's drift of 1e-28) does
// not demand bit-exact agreement. The end states after stick-slip (final joint
// and Cartesian errors, when a stop point is reached, drifts of near-zero
// slopes, table_contact's contact-mode entries) are chaotic: the same 1e-9 deg
// moves them by 5 % to 100-fold in pick, payload_lift, table_contact and
// inch_foot_inch. No tolerance absorbs that and still sees a regression, so
// they are held to what they mean too: a change that moves them, even by
// rounding, regenerates the golden files and says so in its commit message.
//
// Strings, booleans and null must be equal. A key on one side only fails, so
// a new metric comes with regenerated golden files.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace seabed::testing {

struct GoldenTolerance {
  double relative = 0.0;
  double absolute = 1e-9;
  std::string rule;     // the matching pattern, e.g. "*_N"
  std::string meaning;  // "a force"

  double allowed(double golden) const;
};

// The rule for a leaf key ("peak_force_N").
GoldenTolerance golden_tolerance_for(const std::string& key);

// What the golden comparison ignores: the machine's own figures.
bool golden_ignores(const std::string& key);

// Every difference between `actual` and `golden`, one line each, naming the
// JSON pointer, both values, by how much it moved and what was allowed, e.g.
// "/safety/0/peak_force_N: 468.0 (golden 425.4): moved +42.6 (+10.0 %),
//  allowed +-12.8 (rule *_N, a force: 3 % or 0.05)".
std::vector<std::string> compare_with_golden(const nlohmann::json& actual, const nlohmann::json& golden);

// True for the figures a safety engineer reads: everything in the safety,
// detection, contact, supervisor and limits objects, and any force, pressure,
// energy, speed or HIC wherever it is.
bool safety_relevant(const std::string& pointer, const std::string& key);

}  // namespace seabed::testing
