#include "safety/collision_metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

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
  assert(in.region != nullptr);
  assert(in.t_s.size() == in.force_N.size());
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

  std::vector<std::string> failures;
  if (c.peak_force_N > c.transient_limit_N)
    failures.push_back("peak force " + number(c.peak_force_N) + " N > " +
                       number(c.transient_limit_N) + " N");
  if (c.peak_pressure_N_per_cm2 > region.transient_pressure_N_per_cm2())
    failures.push_back("peak pressure " + number(c.peak_pressure_N_per_cm2) + " N/cm2 > " +
                       number(region.transient_pressure_N_per_cm2()) + " N/cm2");
  if (in.clamped && c.quasi_static_force_N > c.quasi_static_limit_N)
    failures.push_back("quasi-static force " + number(c.quasi_static_force_N) + " N > " +
                       number(c.quasi_static_limit_N) + " N");
  if (in.clamped && c.quasi_static_pressure_N_per_cm2 > region.quasi_static_pressure_N_per_cm2)
    failures.push_back("quasi-static pressure " + number(c.quasi_static_pressure_N_per_cm2) +
                       " N/cm2 > " + number(region.quasi_static_pressure_N_per_cm2) + " N/cm2");
  c.pass = failures.empty();
  if (c.pass) {
    c.verdict = "within the limits";
  } else {
    for (std::size_t i = 0; i < failures.size(); ++i) c.verdict += (i ? "; " : "") + failures[i];
  }
  return c;
}

}  // namespace seabed
