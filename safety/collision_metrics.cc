#include "safety/collision_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "description/check.h"

namespace seabed {

double head_injury_criterion(const std::vector<double>& a, double dt_s, double max_window_s) {
  const std::size_t n = a.size();
  if (n == 0) return 0.0;
  std::vector<double> integral(n + 1, 0.0);  // of |a| in g s
  for (std::size_t k = 0; k < n; ++k)
    integral[k + 1] = integral[k] + std::abs(a[k]) / kStandardGravity_m_per_s2 * dt_s;
  const std::size_t window = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::floor(max_window_s / dt_s + 1e-9)));
  double hic = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j <= std::min(n, i + window); ++j) {
      const double duration = static_cast<double>(j - i) * dt_s;
      const double mean_g = (integral[j] - integral[i]) / duration;
      hic = std::max(hic, duration * std::pow(mean_g, 2.5));
    }
  }
  return hic;
}

std::vector<std::size_t> contact_event_starts(const std::vector<double>& force_N, double period_s) {
  const auto gap = static_cast<std::size_t>(std::max(1.0, std::round(kRecontactGap_s / period_s)));
  std::vector<std::size_t> starts;
  std::size_t zeros = gap;  // before the run: apart from anything
  for (std::size_t k = 0; k < force_N.size(); ++k) {
    if (force_N[k] > 0.0) {
      if (zeros >= gap) starts.push_back(k);
      zeros = 0;
    } else {
      ++zeros;
    }
  }
  return starts;
}

double reduced_mass_kg(double arm_mass_kg, double human_mass_kg) {
  if (!std::isfinite(human_mass_kg)) return arm_mass_kg;
  if (!std::isfinite(arm_mass_kg)) return human_mass_kg;
  return arm_mass_kg * human_mass_kg / (arm_mass_kg + human_mass_kg);
}

double energy_model_force_N(double normal_speed_m_per_s, double reduced_mass_kg,
                            double stiffness_N_per_m) {
  return normal_speed_m_per_s * std::sqrt(reduced_mass_kg * stiffness_N_per_m);
}

double permissible_speed_m_per_s(double force_limit_N, double reduced_mass_kg,
                                 double stiffness_N_per_m) {
  return force_limit_N / std::sqrt(reduced_mass_kg * stiffness_N_per_m);
}

double implied_arm_mass_kg(double peak_force_N, double normal_speed_m_per_s, double human_mass_kg,
                           double stiffness_N_per_m) {
  if (!(normal_speed_m_per_s > 0.0) || !(stiffness_N_per_m > 0.0)) return -1.0;
  const double ratio = peak_force_N / normal_speed_m_per_s;
  const double mu = ratio * ratio / stiffness_N_per_m;
  if (!std::isfinite(human_mass_kg)) return mu;
  if (!(mu > 0.0) || mu >= human_mass_kg) return -1.0;
  return mu * human_mass_kg / (human_mass_kg - mu);
}

PermissibleSpeed permissible_speed(const BodyRegion& region, bool clamped, double arm_mass_kg,
                                   double contact_area_cm2) {
  PermissibleSpeed p;
  const double human = clamped ? std::numeric_limits<double>::infinity() : region.effective_mass_kg;
  p.reduced_mass_kg = reduced_mass_kg(arm_mass_kg, human);
  const double k = region.spring_constant_N_per_m;
  p.force_limit_N = region.transient_force_N();
  p.v_max_force_m_per_s = permissible_speed_m_per_s(p.force_limit_N, p.reduced_mass_kg, k);
  if (contact_area_cm2 > 0.0) {
    const double pressure_limit_N = region.transient_pressure_N_per_cm2() * contact_area_cm2;
    p.v_max_pressure_m_per_s = permissible_speed_m_per_s(pressure_limit_N, p.reduced_mass_kg, k);
    if (pressure_limit_N < p.force_limit_N) {
      p.force_limit_N = pressure_limit_N;
      p.pressure_binds = true;
    }
  }
  p.v_max_m_per_s = permissible_speed_m_per_s(p.force_limit_N, p.reduced_mass_kg, k);
  return p;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(v.begin(), mid);
  return 0.5 * (lower + upper);
}

std::string number(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

}  // namespace

PhantomContact evaluate_phantom_contact(const PhantomContactInput& in) {
  SEABED_CHECK(in.region != nullptr);
  SEABED_CHECK(in.t_s.size() == in.force_N.size());
  const BodyRegion& region = *in.region;
  PhantomContact c;
  c.name = in.name;
  c.body_region = region.name;
  c.kind = in.clamped ? "quasi_static" : "transient";
  c.transient_limit_N = region.transient_force_N();
  c.quasi_static_limit_N = region.quasi_static_force_N;
  c.limit_N = in.clamped ? c.quasi_static_limit_N : c.transient_limit_N;
  c.pressure_limit_N_per_cm2 = in.clamped ? region.quasi_static_pressure_N_per_cm2
                                          : region.transient_pressure_N_per_cm2();
  c.impact_speed_m_per_s = in.impact_speed_m_per_s;
  c.impact_normal_speed_m_per_s = in.impact_normal_speed_m_per_s;

  std::size_t first = in.force_N.size();
  for (std::size_t k = 0; k < in.force_N.size(); ++k) {
    if (in.force_N[k] > 0.0 && first == in.force_N.size()) first = k;
    if (in.force_N[k] > c.peak_force_N) {
      c.peak_force_N = in.force_N[k];
      c.peak_time_s = in.t_s[k];
    }
  }
  c.contact = first < in.force_N.size();
  if (c.contact) {
    c.first_contact_s = in.t_s[first];
    std::vector<double> held;
    for (std::size_t k = first; k < in.force_N.size(); ++k)
      if (in.force_N[k] > 0.0 && in.t_s[k] >= c.first_contact_s + kQuasiStaticAfter_s)
        held.push_back(in.force_N[k]);
    // A touch or two after a bounce is no clamp.
    if (static_cast<double>(held.size()) * in.period_s >= kQuasiStaticMinimum_s)
      c.quasi_static_force_N = median(held);
  }
  c.peak_pressure_N_per_cm2 = c.peak_force_N / in.contact_area_cm2;
  c.quasi_static_pressure_N_per_cm2 = c.quasi_static_force_N / in.contact_area_cm2;
  c.energy_J = in.stiffness_N_per_m > 0.0
                   ? c.peak_force_N * c.peak_force_N / (2.0 * in.stiffness_N_per_m)
                   : 0.0;
  if (!in.acceleration_m_per_s2.empty())
    c.hic15 = head_injury_criterion(in.acceleration_m_per_s2, in.period_s);
  c.transient_contact_permitted = in.clamped || region.transient_allowed;

  // The contact events, each judged against the transient limits (the impact
  // of a clamp included; its held force is judged below).
  std::vector<ContactEventInput> events = in.events;
  if (events.empty())
    for (std::size_t start : contact_event_starts(in.force_N, in.period_s)) events.push_back({start});
  const double human_mass =
      in.clamped ? std::numeric_limits<double>::infinity() : region.effective_mass_kg;
  const double transient_pressure = region.transient_pressure_N_per_cm2();
  std::vector<ContactEvent> judged;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const ContactEventInput& ev = events[e];
    SEABED_CHECK(ev.start < in.force_N.size() && (e == 0 || ev.start > events[e - 1].start));
    const std::size_t end = e + 1 < events.size() ? events[e + 1].start : in.force_N.size();
    ContactEvent j;
    j.start_s = in.t_s[ev.start];
    for (std::size_t k = ev.start; k < end; ++k) {
      if (in.force_N[k] > 0.0) j.end_s = in.t_s[k];
      if (in.force_N[k] > j.peak_force_N) {
        j.peak_force_N = in.force_N[k];
        j.peak_time_s = in.t_s[k];
      }
    }
    j.peak_pressure_N_per_cm2 = j.peak_force_N / in.contact_area_cm2;
    j.energy_J = in.stiffness_N_per_m > 0.0 ? j.peak_force_N * j.peak_force_N / (2.0 * in.stiffness_N_per_m)
                                            : 0.0;
    j.speed_m_per_s = ev.speed_m_per_s;
    j.normal_speed_m_per_s = ev.normal_speed_m_per_s;
    j.arm_effective_mass_kg = ev.arm_effective_mass_kg;
    j.implied_arm_mass_kg = implied_arm_mass_kg(j.peak_force_N, j.normal_speed_m_per_s, human_mass,
                                                in.stiffness_N_per_m);
    if (ev.arm_effective_mass_kg > 0.0) {
      j.reduced_mass_kg = reduced_mass_kg(ev.arm_effective_mass_kg, human_mass);
      j.predicted_force_N = energy_model_force_N(std::max(0.0, ev.normal_speed_m_per_s),
                                                 j.reduced_mass_kg, in.stiffness_N_per_m);
      if (j.predicted_force_N > 0.0)
        j.prediction_error = (j.peak_force_N - j.predicted_force_N) / j.predicted_force_N;
      j.permissible_speed_m_per_s =
          permissible_speed(region, in.clamped, ev.arm_effective_mass_kg, in.contact_area_cm2).v_max_m_per_s;
      if (in.physics_step_s > 0.0 && j.reduced_mass_kg > 0.0)
        j.step_deficit = 0.25 * std::numbers::pi * std::sqrt(in.stiffness_N_per_m / j.reduced_mass_kg) *
                         in.physics_step_s;
    }
    j.pass = j.peak_force_N <= c.transient_limit_N && j.peak_pressure_N_per_cm2 <= transient_pressure &&
             j.predicted_force_N <= c.transient_limit_N &&
             j.predicted_force_N / in.contact_area_cm2 <= transient_pressure;
    judged.push_back(j);
  }
  if (!judged.empty()) {
    c.first_impact = judged.front();
    c.recontacts.assign(judged.begin() + 1, judged.end());
    for (std::size_t r = 0; r < c.recontacts.size(); ++r)
      if (c.worst_recontact < 0 ||
          c.recontacts[r].peak_force_N > c.recontacts[static_cast<std::size_t>(c.worst_recontact)].peak_force_N)
        c.worst_recontact = static_cast<int>(r);
    if (c.first_impact.arm_effective_mass_kg > 0.0)
      c.permissible = permissible_speed(region, in.clamped, c.first_impact.arm_effective_mass_kg,
                                        in.contact_area_cm2);
  }

  std::vector<std::string> failures;
  if (c.peak_force_N > c.transient_limit_N)
    failures.push_back("peak force " + number(c.peak_force_N) + " N > " +
                       number(c.transient_limit_N) + " N");
  if (c.peak_pressure_N_per_cm2 > region.transient_pressure_N_per_cm2())
    failures.push_back("peak pressure " + number(c.peak_pressure_N_per_cm2) + " N/cm2 > " +
                       number(region.transient_pressure_N_per_cm2()) + " N/cm2");
  // The standard's own model, on every contact: a simulated peak a little low
  // (the contact spring is integrated at the physics step) must not pass an
  // impact the energy model fails.
  double worst_predicted = 0.0;
  std::string worst_event;
  for (std::size_t e = 0; e < judged.size(); ++e)
    if (judged[e].predicted_force_N > worst_predicted) {
      worst_predicted = judged[e].predicted_force_N;
      worst_event = e == 0 ? "the first impact" : "re-contact " + std::to_string(e);
    }
  if (worst_predicted > c.transient_limit_N)
    failures.push_back("ISO/TS 15066 energy model predicts " + number(worst_predicted) + " N > " +
                       number(c.transient_limit_N) + " N for " + worst_event);
  else if (worst_predicted / in.contact_area_cm2 > region.transient_pressure_N_per_cm2())
    failures.push_back("ISO/TS 15066 energy model predicts " + number(worst_predicted / in.contact_area_cm2) +
                       " N/cm2 > " + number(region.transient_pressure_N_per_cm2()) + " N/cm2 for " +
                       worst_event);
  if (in.clamped && c.quasi_static_force_N > c.quasi_static_limit_N)
    failures.push_back("quasi-static force " + number(c.quasi_static_force_N) + " N > " +
                       number(c.quasi_static_limit_N) + " N");
  if (in.clamped && c.quasi_static_pressure_N_per_cm2 > region.quasi_static_pressure_N_per_cm2)
    failures.push_back("quasi-static pressure " + number(c.quasi_static_pressure_N_per_cm2) +
                       " N/cm2 > " + number(region.quasi_static_pressure_N_per_cm2) + " N/cm2");
  // Where a peak failed, say which contact it was.
  if (c.peak_force_N > c.transient_limit_N && !c.recontacts.empty()) {
    const bool first_failed = c.first_impact.peak_force_N > c.transient_limit_N;
    const std::size_t failed = static_cast<std::size_t>(
        std::count_if(c.recontacts.begin(), c.recontacts.end(),
                      [&](const ContactEvent& r) { return r.peak_force_N > c.transient_limit_N; }));
    failures.front() += std::string(" (") + (first_failed ? "the first impact" : "not the first impact") +
                        (failed ? " and " + std::to_string(failed) + " of " +
                                      std::to_string(c.recontacts.size()) + " re-contacts"
                                : ", no re-contact") +
                        ")";
  }
  c.pass = failures.empty();
  if (c.pass) {
    c.verdict = "within the limits";
  } else {
    for (std::size_t i = 0; i < failures.size(); ++i) c.verdict += (i ? "; " : "") + failures[i];
  }
  if (c.contact && !c.transient_contact_permitted)
    c.verdict += "; judged against the quasi-static limits: ISO/TS 15066 permits no transient "
                 "contact with the " + region.name + " (avoid it by design)";
  return c;
}

}  // namespace seabed
