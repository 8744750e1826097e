#include "app/metrics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "app/session.h"

namespace seabed {
namespace {

// Least-squares slope of y over t.
double slope(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  if (n < 2) return 0.0;
  double mt = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mt += t[i];
    my += y[i];
  }
  mt /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    num += (t[i] - mt) * (y[i] - my);
    den += (t[i] - mt) * (t[i] - mt);
  }
  return den > 0.0 ? num / den : 0.0;
}

double mean(const std::vector<double>& y) {
  double s = 0.0;
  for (double v : y) s += v;
  return y.empty() ? 0.0 : s / static_cast<double>(y.size());
}

// One contact event of a phantom (collision_metrics.h).
nlohmann::json contact_event_json(const ContactEvent& e) {
  return {{"start_s", e.start_s},
          {"end_s", e.end_s},
          {"peak_force_N", e.peak_force_N},
          {"peak_time_s", e.peak_time_s},
          {"peak_pressure_N_per_cm2", e.peak_pressure_N_per_cm2},
          {"energy_J", e.energy_J},
          {"speed_m_per_s", e.speed_m_per_s},
          {"normal_speed_m_per_s", e.normal_speed_m_per_s},
          {"arm_effective_mass_kg", e.arm_effective_mass_kg},
          {"reduced_mass_kg", e.reduced_mass_kg},
          {"predicted_force_N", e.predicted_force_N},
          {"prediction_error", e.prediction_error},
          {"implied_arm_mass_kg", e.implied_arm_mass_kg},
          {"permissible_speed_m_per_s", e.permissible_speed_m_per_s},
          {"step_deficit", e.step_deficit},
          {"pass", e.pass}};
}

}  // namespace

void compute_sample_metrics(const std::vector<Sample>& samples, double period_s, Metrics* m) {
  if (samples.empty()) return;
  const Eigen::Index n = samples.front().q_rad.size();
  m->joint_error_rms_rad.assign(n, 0.0);
  m->joint_error_max_rad.assign(n, 0.0);
  m->joint_error_final_rad.assign(n, 0.0);
  for (const Sample& s : samples) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double e = s.q_d_rad(i) - s.q_rad(i);
      m->joint_error_rms_rad[i] += e * e;
      m->joint_error_max_rad[i] = std::max(m->joint_error_max_rad[i], std::abs(e));
    }
    m->cartesian_error_max_m = std::max(m->cartesian_error_max_m, (s.tool_d_m - s.tool_m).norm());
    m->contact.max_true_force_N = std::max(m->contact.max_true_force_N, s.f_contact_true_N.norm());
    m->contact.max_estimated_force_N = std::max(m->contact.max_estimated_force_N, s.f_ext_hat_N.norm());
    if (s.contact_mode) {
      m->contact.time_in_contact_mode_s += period_s;
      if (m->contact.mode_entered_s < 0.0) m->contact.mode_entered_s = s.t_s;
    }
    if (s.in_contact && m->contact.first_true_contact_s < 0.0) m->contact.first_true_contact_s = s.t_s;
    if (s.time_rate < 1.0 && !s.trajectory_finished) m->speed_limit.time_limited_s += period_s;
    m->speed_limit.min_rate = std::min(m->speed_limit.min_rate, s.time_rate);
    if (s.speed_allowed_m_per_s >= 0.0 &&
        (m->speed_limit.lowest_allowed_m_per_s < 0.0 || s.speed_allowed_m_per_s < m->speed_limit.lowest_allowed_m_per_s))
      m->speed_limit.lowest_allowed_m_per_s = s.speed_allowed_m_per_s;
  }
  const Sample& last = samples.back();
  for (Eigen::Index i = 0; i < n; ++i) {
    m->joint_error_rms_rad[i] = std::sqrt(m->joint_error_rms_rad[i] / static_cast<double>(samples.size()));
    m->joint_error_final_rad[i] = std::abs(last.q_d_rad(i) - last.q_rad(i));
  }
  m->cartesian_error_final_m = (last.tool_d_m - last.tool_m).norm();

  // Drift over the first contact episode, from 0.3 s after it began.
  if (m->contact.first_true_contact_s >= 0.0) {
    std::vector<double> t, torque, joint, force;
    const double from = m->contact.first_true_contact_s + 1.0;
    Eigen::Vector3d held_reference = Eigen::Vector3d::Zero();
    for (const Sample& s : samples) {
      if (s.t_s < from) continue;
      if (!s.in_contact) {
        if (!t.empty()) break;  // the episode ended
        continue;
      }
      // The held contact ends where the reference starts to move away (1 mm).
      if (t.empty()) held_reference = s.tool_d_m;
      if ((s.tool_d_m - held_reference).norm() > 1e-3) break;
      t.push_back(s.t_s);
      torque.push_back(s.tau_c_Nm.norm());
      joint.push_back(s.tau_el_true_Nm.norm());
      force.push_back(s.f_contact_true_N.norm());
    }
    ContactMetrics& c = m->contact;
    c.control_torque_drift_Nm_per_s = slope(t, torque);
    c.contact_force_drift_N_per_s = slope(t, force);
    const double mean_torque = mean(torque), mean_joint = mean(joint);
    c.joint_torque_drift_Nm_per_s = slope(t, joint);
    c.joint_torque_drift_per_s = mean_joint > 0.0 ? c.joint_torque_drift_Nm_per_s / mean_joint : 0.0;
    c.mean_contact_force_N = mean(force);
    c.control_torque_drift_per_s = mean_torque > 0.0 ? c.control_torque_drift_Nm_per_s / mean_torque : 0.0;
    c.contact_force_drift_per_s =
        c.mean_contact_force_N > 0.0 ? c.contact_force_drift_N_per_s / c.mean_contact_force_N : 0.0;
  }
}

nlohmann::json Metrics::to_json() const {
  using nlohmann::json;
  json stops = json::array();
  for (const StopPointRecord& s : stop_points)
    stops.push_back({{"name", s.name}, {"planned_s", s.planned_s}, {"reached_s", s.reached_s},
                     {"error_m", s.error_m}});
  json safety_json = json::array();
  for (const PhantomContact& c : safety) {
    json recontacts = json::array();
    for (const ContactEvent& e : c.recontacts) recontacts.push_back(contact_event_json(e));
    const ContactEvent* worst =
        c.worst_recontact >= 0 ? &c.recontacts[static_cast<std::size_t>(c.worst_recontact)] : nullptr;
    safety_json.push_back({{"name", c.name},
                           {"body_region", c.body_region},
                           {"kind", c.kind},
                           {"contact", c.contact},
                           {"first_contact_s", c.first_contact_s},
                           {"peak_force_N", c.peak_force_N},
                           {"peak_time_s", c.peak_time_s},
                           {"quasi_static_force_N", c.quasi_static_force_N},
                           {"peak_pressure_N_per_cm2", c.peak_pressure_N_per_cm2},
                           {"quasi_static_pressure_N_per_cm2", c.quasi_static_pressure_N_per_cm2},
                           {"limit_N", c.limit_N},
                           {"transient_limit_N", c.transient_limit_N},
                           {"quasi_static_limit_N", c.quasi_static_limit_N},
                           {"pressure_limit_N_per_cm2", c.pressure_limit_N_per_cm2},
                           {"energy_J", c.energy_J},
                           {"impact_speed_m_per_s", c.impact_speed_m_per_s},
                           {"impact_normal_speed_m_per_s", c.impact_normal_speed_m_per_s},
                           {"hic15", c.hic15},
                           // Power and force limiting (ISO/TS 15066 Annex A), per contact event.
                           {"arm_effective_mass_kg", c.first_impact.arm_effective_mass_kg},
                           {"reduced_mass_kg", c.first_impact.reduced_mass_kg},
                           {"predicted_force_N", c.first_impact.predicted_force_N},
                           {"first_impact_peak_force_N", c.first_impact.peak_force_N},
                           {"prediction_error", c.first_impact.prediction_error},
                           {"recontact_count", c.recontacts.size()},
                           {"worst_recontact_peak_force_N", worst ? worst->peak_force_N : 0.0},
                           {"worst_recontact", c.worst_recontact},
                           {"unrecorded_events", c.unrecorded_events},
                           {"permissible_speed_m_per_s", c.permissible.v_max_m_per_s},
                           {"permissible_speed_force_m_per_s", c.permissible.v_max_force_m_per_s},
                           {"permissible_speed_pressure_m_per_s", c.permissible.v_max_pressure_m_per_s},
                           {"permissible_force_limit_N", c.permissible.force_limit_N},
                           {"pressure_binds", c.permissible.pressure_binds},
                           {"transient_contact_permitted", c.transient_contact_permitted},
                           {"first_impact", contact_event_json(c.first_impact)},
                           {"recontacts", recontacts},
                           {"pass", c.pass},
                           {"verdict", c.verdict}});
  }
  const DetectionMetrics& d = detection;
  json j = {
      {"scenario", scenario},
      {"controller", controller},
      {"complete", complete},
      {"diverged", diverged},
      {"sim_time_s", sim_time_s},
      {"wall_time_s", wall_time_s},
      {"real_time_factor", real_time_factor},
      {"joint_error_rms_rad", joint_error_rms_rad},
      {"joint_error_max_rad", joint_error_max_rad},
      {"joint_error_final_rad", joint_error_final_rad},
      {"cartesian_error_max_m", cartesian_error_max_m},
      {"cartesian_error_final_m", cartesian_error_final_m},
      {"planned_time_s", planned_time_s},
      {"execution_time_s", execution_time_s},
      {"stop_points", stops},
      {"contact",
       {{"mode_entered_s", contact.mode_entered_s},
        {"time_in_contact_mode_s", contact.time_in_contact_mode_s},
        {"first_true_contact_s", contact.first_true_contact_s},
        {"max_true_force_N", contact.max_true_force_N},
        {"max_estimated_force_N", contact.max_estimated_force_N},
        {"control_torque_drift_Nm_per_s", contact.control_torque_drift_Nm_per_s},
        {"control_torque_drift_per_s", contact.control_torque_drift_per_s},
        {"joint_torque_drift_Nm_per_s", contact.joint_torque_drift_Nm_per_s},
        {"joint_torque_drift_per_s", contact.joint_torque_drift_per_s},
        {"contact_force_drift_N_per_s", contact.contact_force_drift_N_per_s},
        {"contact_force_drift_per_s", contact.contact_force_drift_per_s},
        {"mean_contact_force_N", contact.mean_contact_force_N}}},
      {"safety", safety_json},
      {"detection",
       {{"first_true_contact_s", d.first_true_contact_s},
        {"contact_mode_entered_s", d.contact_mode_entered_s},
        {"detection_delay_s", d.detection_delay_s},
        {"peak_force_before_detection_N", d.peak_force_before_detection_N},
        {"peak_force_after_detection_N", d.peak_force_after_detection_N},
        {"contact_mode_entries", d.contact_mode_entries},
        {"false_triggers", d.false_triggers},
        {"first_false_trigger_s", d.first_false_trigger_s},
        {"force_error_rms_N", d.force_error_rms_N},
        {"force_error_max_N", d.force_error_max_N}}},
      {"speed_limit",
       {{"enabled", speed_limit.enabled},
        {"zones", speed_limit.zones},
        {"segment_rates", speed_limit.segment_rates},
        {"time_limited_s", speed_limit.time_limited_s},
        {"min_rate", speed_limit.min_rate},
        {"lowest_allowed_m_per_s", speed_limit.lowest_allowed_m_per_s}}},
      {"verdict", pass ? "pass" : "fail"},
      {"failed_expectations", failed_expectations},
  };
  return j;
}

std::string comparison_symbol(const std::string& op) {
  if (op == "lt") return "<";
  if (op == "le") return "<=";
  if (op == "gt") return ">";
  if (op == "ge") return ">=";
  return op;
}

std::vector<ExpectationResult> evaluate_expectations(const std::vector<Expectation>& expectations,
                                                     const nlohmann::json& j) {
  std::vector<ExpectationResult> results;
  results.reserve(expectations.size());
  for (const Expectation& e : expectations) {
    ExpectationResult r;
    r.expectation = e;
    // Walk the dotted path; numeric segments index arrays.
    const nlohmann::json* node = &j;
    std::istringstream path(e.metric);
    std::string part;
    bool found = true;
    while (found && std::getline(path, part, '.')) {
      if (node->is_object() && node->contains(part)) {
        node = &(*node)[part];
      } else if (node->is_array() && !part.empty() &&
                 part.find_first_not_of("0123456789") == std::string::npos &&
                 std::stoul(part) < node->size()) {
        node = &(*node)[std::stoul(part)];
      } else {
        found = false;
      }
    }
    r.found = found && (node->is_number() || node->is_boolean());
    if (r.found) {
      const double v = node->is_boolean() ? (node->get<bool>() ? 1.0 : 0.0) : node->get<double>();
      r.measured = v;
      r.pass = (e.op == "lt" && v < e.value) || (e.op == "le" && v <= e.value) ||
               (e.op == "gt" && v > e.value) || (e.op == "ge" && v >= e.value);
    }
    results.push_back(std::move(r));
  }
  return results;
}

void check_expectations(const std::vector<Expectation>& expectations, Metrics* m) {
  m->pass = true;
  m->failed_expectations.clear();
  for (const ExpectationResult& r : evaluate_expectations(expectations, m->to_json())) {
    if (r.pass) continue;
    std::ostringstream why;
    if (!r.found)
      why << r.expectation.text << ": no numeric metric '" << r.expectation.metric << "'";
    else
      why << r.expectation.text << ": measured " << r.measured;
    m->pass = false;
    m->failed_expectations.push_back(why.str());
  }
}

}  // namespace seabed
