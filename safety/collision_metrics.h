#pragma once
// Safety figures of a contact between the arm and a body-region phantom
// (ISO/TS 15066 Annex A), computed after a run from the recorded contact force
// on the phantom and its velocity; never on the control path.
//
// Definitions (docs/safety.md):
// - peak force: the largest normal force on the phantom (the peak over the
//   physics steps of each control period);
// - quasi-static force: the median force over the periods in contact from
//   kQuasiStaticAfter_s after the first contact on (past the impact and any
//   bounce); 0 when they add up to less than kQuasiStaticMinimum_s;
// - pressure: force / contact area;
// - energy transferred: the energy of the tissue spring at the peak force,
//   E = F^2 / (2 k) (= mu v^2 / 2 for an undamped free collision);
// - kind: quasi_static for a clamped phantom (backed by a fixed surface),
//   transient for a free one. Limits: transient = 2 x quasi-static where the
//   region allows it. A transient contact passes when peak force and peak
//   pressure are within the transient limits; a quasi-static one when, in
//   addition, the quasi-static force and pressure are within the quasi-static
//   limits. Limits are inclusive (a force equal to the limit passes).
// - HIC15 = max over windows [t1, t2] of at most 15 ms of
//   (t2 - t1) (mean resultant acceleration over the window / g)^2.5.
// - contact events: a contact starts when the force rises above zero after at
//   least kRecontactGap_s without any (or at the first touch); the first event
//   is the first impact, every later one a re-contact. The verdict is judged on
//   every event; each carries its own impact figures.
// - ISO/TS 15066 Annex A energy model, per event: the reduced mass
//   mu = (1/m_H + 1/m_R)^-1 (m_H the region's effective mass; a clamped
//   phantom cannot move away: m_H -> infinity, mu = m_R), the predicted peak
//   F = v sqrt(mu k) with v the normal approach speed just before the contact,
//   and the permissible speed v_max = F_limit / sqrt(mu k) (F_limit the
//   transient force limit, or the transient pressure limit times the contact
//   area when that is lower).

#include <string>
#include <vector>

#include "safety/body_regions.h"

namespace seabed {

inline constexpr double kStandardGravity_m_per_s2 = 9.80665;
inline constexpr double kQuasiStaticAfter_s = 0.5;
inline constexpr double kQuasiStaticMinimum_s = 0.1;
// A re-contact needs this long without any force on the phantom first: one
// whole control period (with the force the peak over its physics steps, a
// zero means no contact at any step of it).
inline constexpr double kRecontactGap_s = 1.0e-3;

// Where contact events start in a force series (per control period of
// `period_s`): the indices where the force rises above zero for the first
// time or after at least kRecontactGap_s of zeros.
std::vector<std::size_t> contact_event_starts(const std::vector<double>& force_N, double period_s);

// The energy model of ISO/TS 15066 Annex A (see above). `human_mass_kg`
// infinite for a clamped body part.
double reduced_mass_kg(double arm_mass_kg, double human_mass_kg);
double energy_model_force_N(double normal_speed_m_per_s, double reduced_mass_kg,
                            double stiffness_N_per_m);
double permissible_speed_m_per_s(double force_limit_N, double reduced_mass_kg,
                                 double stiffness_N_per_m);
// The arm's effective mass that a measured peak at a normal speed implies
// (the energy model solved for m_R); -1 when it implies none (F/v at or above
// what an infinite arm mass gives).
double implied_arm_mass_kg(double peak_force_N, double normal_speed_m_per_s,
                           double human_mass_kg, double stiffness_N_per_m);
// The permissible speed of a region for an arm of effective mass m_R, with
// the transient force limit or, when lower, the transient pressure limit times
// the contact area (contact_area_cm2 <= 0: force only). Clamped: m_H -> infinity.
struct PermissibleSpeed {
  double force_limit_N = 0.0;           // the limit that binds
  bool pressure_binds = false;          // the pressure limit times the area is the lower one
  double reduced_mass_kg = 0.0;
  double v_max_m_per_s = 0.0;           // with the force limit that binds
  double v_max_force_m_per_s = 0.0;     // with the force limit alone
  double v_max_pressure_m_per_s = -1.0; // with the pressure limit times the area; -1: no area
};
PermissibleSpeed permissible_speed(const BodyRegion& region, bool clamped, double arm_mass_kg,
                                   double contact_area_cm2);

// HIC over windows of at most `max_window_s`, from the mean resultant
// accelerations over consecutive intervals of `dt_s` (window ends fall on
// interval boundaries). 0 for an empty series.
double head_injury_criterion(const std::vector<double>& acceleration_m_per_s2, double dt_s,
                             double max_window_s = 0.015);

// The impact figures of one contact event, from the ground truth at its
// start (the arm just before it touched, the point and normal where it did).
struct ContactEventInput {
  std::size_t start = 0;                  // index of its first period in contact
  double speed_m_per_s = 0.0;             // |v| of the arm's point relative to the phantom
  double normal_speed_m_per_s = 0.0;      // its approach component along the normal
  double arm_effective_mass_kg = 0.0;     // m_R along the normal at the point (link side)
};

struct PhantomContactInput {
  std::string name;                     // the phantom's obstacle name
  const BodyRegion* region = nullptr;
  bool clamped = false;
  double contact_area_cm2 = 1.0;
  double stiffness_N_per_m = 0.0;       // the tissue spring used in the world
  double period_s = 1.0e-3;
  double physics_step_s = 0.0;          // Bullet's step (0: not known; no step_deficit)
  std::vector<double> t_s;              // per control period
  std::vector<double> force_N;          // normal force on the phantom (peak of the period)
  std::vector<double> acceleration_m_per_s2;  // resultant mean of the period; empty: no HIC
  double impact_speed_m_per_s = 0.0;    // of the arm's contacting point at first contact
  double impact_normal_speed_m_per_s = 0.0;  // its component along the contact normal
  // One per contact event, in time order, starting where
  // contact_event_starts() says. Empty: the events are found from the force
  // alone, without impact figures (speeds and masses 0, no prediction).
  std::vector<ContactEventInput> events;
};

// One contact event as judged.
struct ContactEvent {
  double start_s = 0.0;
  double end_s = 0.0;                   // its last period with force
  double peak_force_N = 0.0;
  double peak_time_s = 0.0;
  double peak_pressure_N_per_cm2 = 0.0;
  double energy_J = 0.0;                // F^2 / (2 k) at its peak
  double speed_m_per_s = 0.0;           // relative speed just before it
  double normal_speed_m_per_s = 0.0;    // approach speed along the normal, just before it
  double arm_effective_mass_kg = 0.0;   // m_R (0: not known)
  double reduced_mass_kg = 0.0;         // mu
  double predicted_force_N = 0.0;       // v sqrt(mu k); 0 when m_R is not known
  double prediction_error = 0.0;        // (peak - predicted) / predicted; 0 without a prediction
  double implied_arm_mass_kg = -1.0;    // m_R implied by peak / normal speed; -1: none
  double permissible_speed_m_per_s = 0.0;  // v_max for this m_R; 0 when m_R is not known
  // How much lower than the undamped spring's the simulated peak comes out
  // at the physics step: Bullet integrates the contact spring implicitly,
  // which costs (pi/4) omega dt of the peak, omega = sqrt(k / mu)
  // (docs/safety.md). 0 when m_R or the step is not known.
  double step_deficit = 0.0;
  bool pass = true;                     // peak, pressure and prediction within the transient limits
};

struct PhantomContact {
  std::string name;
  std::string body_region;
  std::string kind;                     // "transient" or "quasi_static"
  bool contact = false;
  double first_contact_s = -1.0;
  double peak_force_N = 0.0;
  double peak_time_s = -1.0;
  double quasi_static_force_N = 0.0;
  double peak_pressure_N_per_cm2 = 0.0;
  double quasi_static_pressure_N_per_cm2 = 0.0;
  double limit_N = 0.0;                 // transient limit (free) or quasi-static limit (clamped)
  double transient_limit_N = 0.0;
  double quasi_static_limit_N = 0.0;
  double pressure_limit_N_per_cm2 = 0.0;  // same kind as limit_N
  double energy_J = 0.0;
  double impact_speed_m_per_s = 0.0;
  double impact_normal_speed_m_per_s = 0.0;
  double hic15 = -1.0;                  // -1: not computed (clamped phantom)
  // Per contact event (above). The peak force, pressure and energy of the
  // phantom are the largest over all of them.
  ContactEvent first_impact;            // meaningful when `contact`
  std::vector<ContactEvent> recontacts; // every later event, in time order
  int worst_recontact = -1;             // index of the largest re-contact peak; -1: none
  int unrecorded_events = 0;            // events beyond the recorder's capacity: no impact figures
  // The permissible speed for the arm's effective mass at the first impact
  // (0 without contact or without m_R), and which limit binds.
  PermissibleSpeed permissible;
  // False for a free phantom of a region where ISO/TS 15066 permits no
  // transient contact (skull/forehead, face): seabed judges such a contact
  // against the quasi-static limits and says so in the verdict.
  bool transient_contact_permitted = true;
  bool pass = true;
  std::string verdict;                  // why it failed, or "within the limits"
};

PhantomContact evaluate_phantom_contact(const PhantomContactInput& input);

}  // namespace seabed
