#pragma once
// The parts of tools/safety_figures.cc that judge and print a run without
// running one: the table cells of docs/safety.md, the feasibility of a contact
// threshold and of a detector on a clamp, and the shading of the feasible
// threshold window. tests/tools/safety_figures_test.cc checks them on
// hand-built metrics.

#include <algorithm>
#include <string>
#include <vector>

#include "app/metrics.h"
#include "app/text_format.h"
#include "safety/collision_metrics.h"
#include "svg_plot.h"

namespace seabed::safety_figures {

// "12 ms", or "never" for a time of -1 (not detected).
inline std::string ms_or_never(double s) { return s < 0.0 ? "never" : printf_string("%.0f ms", 1e3 * s); }

// A model error's override as a table shows it: "model_errors.gravity_scale=1.3"
// as "gravity_scale 1.3"; no override as "none".
inline std::string error_label(const std::string& e) {
  if (e.empty()) return "none";
  std::string s = e.substr(e.find('.') + 1);
  const auto eq = s.find('=');
  return s.substr(0, eq) + " " + s.substr(eq + 1);
}

// The cells of a contact event against the energy model (ISO/TS 15066 Annex
// A): start | normal speed | m_R | predicted | measured | error |; without a
// known arm mass only the start and the measured peak.
inline std::string event_cells(const ContactEvent& e) {
  if (e.arm_effective_mass_kg <= 0.0) return printf_string("%.3f s | - | - | - | %.1f N | - |", e.start_s, e.peak_force_N);
  return printf_string("%.3f s | %.3f m/s | %.3f kg | %.1f N | %.1f N | %+.1f %% |", e.start_s, e.normal_speed_m_per_s,
                       e.arm_effective_mass_kg, e.predicted_force_N, e.peak_force_N, 100.0 * e.prediction_error);
}

// A contact threshold is feasible when it never triggers without contact in
// the payload lift and, on the hand, engages at the impact (within 20 ms),
// the verdict passes, and the held clamp stays below the one without contact
// mode (`unheld_clamp_N`).
inline bool threshold_feasible(const DetectionMetrics& lift, const DetectionMetrics& hand, const PhantomContact& clamp,
                               double unheld_clamp_N) {
  return lift.false_triggers == 0 && hand.detection_delay_s >= 0.0 && hand.detection_delay_s <= 0.02 && clamp.pass &&
         clamp.quasi_static_force_N < unheld_clamp_N;
}

// Shaded windows over the threshold grid: neighbouring feasible grid values
// shade as one band, 0.4 either side of its ends.
inline std::vector<PlotBand> feasible_bands(const std::vector<double>& grid, const std::vector<double>& feasible) {
  std::vector<PlotBand> bands;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (std::find(feasible.begin(), feasible.end(), grid[i]) == feasible.end()) continue;
    std::size_t j = i;
    while (j + 1 < grid.size() &&
           std::find(feasible.begin(), feasible.end(), grid[j + 1]) != feasible.end())
      ++j;
    bands.push_back({grid[i] - 0.4, grid[j] + 0.4, "rgba(44,160,44,0.25)"});
    i = j;
  }
  return bands;
}

// The safety chain's goal on a clamp: detected within 20 ms, the held
// (quasi-static) force under 30 % of its limit, and the verdict passes.
inline bool clamp_meets_goal(const DetectionMetrics& d, const PhantomContact& c) {
  const double share = c.quasi_static_force_N / c.quasi_static_limit_N;
  return d.detection_delay_s >= 0.0 && d.detection_delay_s <= 0.02 && share < 0.3 && c.pass;
}

// A clamp's cells of the chain table: detected after | peak before | held (share
// of the limit). Clears *ok when the clamp misses the goal (clamp_meets_goal).
inline std::string clamp_cells(const Metrics& m, bool* ok) {
  const DetectionMetrics& d = m.detection;
  const PhantomContact& c = m.safety.at(0);
  const double share = c.quasi_static_force_N / c.quasi_static_limit_N;
  *ok = *ok && clamp_meets_goal(d, c);
  return printf_string("%s | %.1f N | %.1f N (%.0f %%)", ms_or_never(d.detection_delay_s).c_str(),
                       d.peak_force_before_detection_N, c.quasi_static_force_N, 100.0 * share);
}

}  // namespace seabed::safety_figures
