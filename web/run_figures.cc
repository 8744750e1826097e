// RunFigures (web/sim_runner.h): what one world did since its run
// (re)started, kept by the simulation thread over every control period.

#include <algorithm>

#include "app/safety_recorder.h"
#include "web/sim_runner.h"

namespace seabed::web {

void RunFigures::reset(std::size_t phantoms, bool supervisor_on) {
  first_true_contact_s = contact_mode_entered_s = last_touching_s = last_entry_s = last_exit_s = -1.0;
  last_entry_false = false;
  entries = false_entries = 0;
  contact_mode = false;
  phantom_peak_N.assign(phantoms, 0.0);
  phantom_peak_s.assign(phantoms, -1.0);
  phantom_first_over_s.assign(phantoms, -1.0);
  phantom_last_over_s.assign(phantoms, -1.0);
  phantom_over_excursions.assign(phantoms, 0);
  phantom_over.assign(phantoms, 0);
  limit_exceeded_s = -1.0;
  limit_exceeded_phantom = -1;
  limit_excursions = 0;
  supervisor_mode = supervisor_on ? SupervisorMode::kArmed : SupervisorMode::kDisarmed;
  disarm_reason = supervisor_on ? DisarmReason::kNone : DisarmReason::kSwitchedOff;
  mode_since_s = 0.0;
  disarmed_total_s = 0.0;
  contact_while_disarmed_s = -1.0;
  contacts_while_disarmed = 0;
  supervised_touch_s = -1.0;
  contact_held = contact_counted = false;
}

void RunFigures::supervise(double t_s, double period_s, bool touching, SupervisorMode m, DisarmReason why) {
  if (m != supervisor_mode) mode_since_s = t_s;
  supervisor_mode = m;
  disarm_reason = why;
  if (m == SupervisorMode::kDisarmed) disarmed_total_s += period_s;
  if (!touching) return;
  // A new contact after the lookback without touch (tolerance as in add()).
  if (supervised_touch_s < 0.0 || t_s - supervised_touch_s > kFalseTriggerLookback_s + 1e-6)
    contact_held = contact_counted = false;
  supervised_touch_s = t_s;
  if (m == SupervisorMode::kContact) contact_held = true;
  if (m != SupervisorMode::kDisarmed || why == DisarmReason::kSwitchedOff || contact_held) return;
  if (contact_while_disarmed_s < 0.0) contact_while_disarmed_s = t_s;
  if (!contact_counted) {
    contact_counted = true;
    ++contacts_while_disarmed;
  }
}

void RunFigures::add(double t_s, bool touching, bool mode, const std::vector<double>& force_by_body_N,
                     const std::vector<PhantomInfo>& phantoms) {
  const bool entry = mode && !contact_mode;
  if (!mode && contact_mode) last_exit_s = t_s;
  contact_mode = mode;
  if (touching && first_true_contact_s < 0.0) {
    first_true_contact_s = t_s;
    // Already holding when the contact comes: detected at once.
    if (mode) contact_mode_entered_s = t_s;
  }
  if (touching) last_touching_s = t_s;
  if (entry) {
    ++entries;
    // Within the lookback, as metrics.json counts periods (times are
    // multiples of the period: the tolerance only absorbs rounding).
    last_entry_s = t_s;
    last_entry_false = last_touching_s < 0.0 || t_s - last_touching_s > kFalseTriggerLookback_s + 1e-6;
    if (last_entry_false) ++false_entries;
    if (first_true_contact_s >= 0.0 && contact_mode_entered_s < 0.0) contact_mode_entered_s = t_s;
  }
  for (std::size_t k = 0; k < phantoms.size() && k < phantom_peak_N.size(); ++k) {
    const int id = phantoms[k].body;
    const double f = id >= 0 && id < static_cast<int>(force_by_body_N.size()) ? force_by_body_N[id] : 0.0;
    if (f > phantom_peak_N[k]) {
      phantom_peak_N[k] = f;
      phantom_peak_s[k] = t_s;
    }
    // The stream's over_limit, latched (messages.cc).
    const bool over = f > phantoms[k].limit_N;
    if (over) {
      if (phantom_first_over_s[k] < 0.0) phantom_first_over_s[k] = t_s;
      phantom_last_over_s[k] = t_s;
      if (limit_exceeded_s < 0.0) {
        limit_exceeded_s = t_s;
        limit_exceeded_phantom = static_cast<int>(k);
      }
      if (!phantom_over[k]) {
        ++phantom_over_excursions[k];
        ++limit_excursions;
      }
    }
    phantom_over[k] = over ? 1 : 0;
  }
}

}  // namespace seabed::web
