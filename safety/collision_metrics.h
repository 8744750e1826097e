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

#include <string>
#include <vector>

#include "safety/body_regions.h"

namespace seabed {

inline constexpr double kStandardGravity_m_per_s2 = 9.80665;
inline constexpr double kQuasiStaticAfter_s = 0.5;
inline constexpr double kQuasiStaticMinimum_s = 0.1;

// HIC over windows of at most `max_window_s`, from the mean resultant
// accelerations over consecutive intervals of `dt_s` (window ends fall on
// interval boundaries). 0 for an empty series.
double head_injury_criterion(const std::vector<double>& acceleration_m_per_s2, double dt_s,
                             double max_window_s = 0.015);

struct PhantomContactInput {
  std::string name;                     // the phantom's obstacle name
  const BodyRegion* region = nullptr;
  bool clamped = false;
  double contact_area_cm2 = 1.0;
  double stiffness_N_per_m = 0.0;       // the tissue spring used in the world
  double period_s = 1.0e-3;
  std::vector<double> t_s;              // per control period
  std::vector<double> force_N;          // normal force on the phantom (peak of the period)
  std::vector<double> acceleration_m_per_s2;  // resultant mean of the period; empty: no HIC
  double impact_speed_m_per_s = 0.0;    // of the arm's contacting point at first contact
  double impact_normal_speed_m_per_s = 0.0;  // its component along the contact normal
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
  bool pass = true;
  std::string verdict;                  // why it failed, or "within the limits"
};

PhantomContact evaluate_phantom_contact(const PhantomContactInput& input);

}  // namespace seabed
