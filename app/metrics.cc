#include "app/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "app/session.h"
#include "app/text_format.h"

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

// The peak-to-peak errors over the last kSteadyWindow_s of the samples.
void compute_steady_state(const std::vector<Sample>& samples, SteadyStateMetrics* out) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Sample& last = samples.back();
  const double from = std::max(samples.front().t_s, last.t_s - kSteadyWindow_s);
  const Eigen::Index n = last.q_rad.size();
  JointVector lo = JointVector::Constant(n, kInf), hi = JointVector::Constant(n, -kInf);
  Eigen::Vector3d xlo = Eigen::Vector3d::Constant(kInf), xhi = Eigen::Vector3d::Constant(-kInf);
  bool finished = true;
  for (auto it = samples.rbegin(); it != samples.rend() && it->t_s >= from; ++it) {
    const JointVector e = it->q_d_rad - it->q_rad;
    lo = lo.cwiseMin(e);
    hi = hi.cwiseMax(e);
    const Eigen::Vector3d x = it->tool_d_m - it->tool_m;
    xlo = xlo.cwiseMin(x);
    xhi = xhi.cwiseMax(x);
    finished = finished && it->trajectory_finished;
  }
  out->window_s = last.t_s - from;
  out->from_s = from;
  out->trajectory_finished = finished;
  out->joint_error_pp_rad.assign(static_cast<std::size_t>(n), 0.0);
  for (Eigen::Index i = 0; i < n; ++i) out->joint_error_pp_rad[static_cast<std::size_t>(i)] = hi(i) - lo(i);
  out->cartesian_error_pp_m = (xhi - xlo).maxCoeff();
}

}  // namespace

double joint_norm(const std::vector<double>& per_joint) {
  double s = 0.0;
  for (double x : per_joint) s += x * x;
  return std::sqrt(s);
}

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
  compute_steady_state(samples, &m->steady_state);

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

void compute_supervisor_metrics(const std::vector<Sample>& samples, double period_s, Metrics* m) {
  SupervisorMetrics& v = m->supervisor;
  for (DisarmReason r : {DisarmReason::kSwitchedOff, DisarmReason::kLeavingContact, DisarmReason::kStartedInContact,
                         DisarmReason::kBiasedEstimate, DisarmReason::kIllConditioned}) {
    v.time_disarmed_by_reason_s[to_string(r)] = 0.0;
    v.time_contact_while_disarmed_s[to_string(r)] = 0.0;
  }
  // The contact held in contact mode, still unbroken since (the supervisor
  // leaves it once the reference has moved away; that is not a new contact).
  bool held_contact_goes_on = false;
  SupervisorMode previous = SupervisorMode::kArmed;
  for (const Sample& s : samples) {
    held_contact_goes_on = s.obstacle_contact && (previous == SupervisorMode::kContact || held_contact_goes_on);
    previous = s.supervisor_mode;
    switch (s.supervisor_mode) {
      case SupervisorMode::kArmed: v.time_armed_s += period_s; break;
      case SupervisorMode::kContact: v.time_in_contact_mode_s += period_s; break;
      case SupervisorMode::kDisarmed: {
        v.time_disarmed_s += period_s;
        const std::string reason = to_string(s.disarm_reason);
        v.time_disarmed_by_reason_s[reason] += period_s;
        if (!s.obstacle_contact) break;
        if (s.disarm_reason == DisarmReason::kLeavingContact && held_contact_goes_on) {
          v.time_leaving_held_contact_s += period_s;
          break;
        }
        v.time_contact_while_disarmed_s[reason] += period_s;
        if (!v.true_contact_while_disarmed) {
          v.true_contact_while_disarmed = true;
          v.first_contact_while_disarmed_s = s.t_s;
          v.disarm_reason_at_first_contact = reason;
        }
        break;
      }
    }
  }
}

void compute_limit_metrics(const std::vector<Sample>& samples, const RobotDescription& robot, double period_s,
                           Metrics* m) {
  LimitMetrics& l = m->limits;
  const int n = robot.dof();
  const JointVector torque = robot.torque_limits();
  l = LimitMetrics{};
  l.time_at_torque_limit_s.assign(n, 0.0);
  l.longest_at_torque_limit_s.assign(n, 0.0);
  l.joint_limit_hits.assign(n, 0);
  l.velocity_limit_exceedances.assign(n, 0);
  l.max_velocity_ratio.assign(n, 0.0);
  l.first_velocity_exceedance_s.assign(n, -1.0);
  for (int i = 0; i < n; ++i) {
    const JointDescription& joint = robot.joints[static_cast<std::size_t>(i)];
    l.torque_limit_Nm.push_back(torque(i));
    l.velocity_limit_rad_per_s.push_back(joint.velocity_limit_rad_per_s);
    double run_s = 0.0;
    bool at_position_limit = false, over_velocity = false;
    for (const Sample& s : samples) {
      if (s.tau_m_Nm.size() != n) continue;
      if (std::abs(s.tau_m_Nm(i)) >= torque(i) * (1.0 - kTorqueLimitTolerance)) {
        l.time_at_torque_limit_s[i] += period_s;
        run_s += period_s;
        l.longest_at_torque_limit_s[i] = std::max(l.longest_at_torque_limit_s[i], run_s);
      } else {
        run_s = 0.0;
      }
      const double q = s.q_rad(i);
      const bool at_limit = q <= joint.lower_rad + kJointLimitTolerance_rad || q >= joint.upper_rad - kJointLimitTolerance_rad;
      if (at_limit && !at_position_limit) ++l.joint_limit_hits[i];
      at_position_limit = at_limit;
      const double ratio = std::abs(s.q_dot_rad_per_s(i)) / joint.velocity_limit_rad_per_s;
      l.max_velocity_ratio[i] = std::max(l.max_velocity_ratio[i], ratio);
      const bool over = ratio > kVelocityLimitMargin;
      if (over && !over_velocity) {
        ++l.velocity_limit_exceedances[i];
        if (l.first_velocity_exceedance_s[i] < 0.0) l.first_velocity_exceedance_s[i] = s.t_s;
      }
      over_velocity = over;
    }
  }
}

void apply_verdict_rules(Metrics* m) {
  std::vector<std::string> reasons;
  const auto check = [&](const std::string& name, const std::string& failure) {
    m->checks.push_back({name, failure.empty(), failure});
    if (!failure.empty()) reasons.push_back(failure);
  };
  m->checks.clear();
  m->warnings.clear();

  std::string over;
  for (const PhantomContact& c : m->safety)
    if (!c.pass)
      over += printf_string("%sphantom %s (%s) peak %.1f N, quasi-static %.1f N, limit %.0f N", over.empty() ? "" : "; ",
                            c.name.c_str(), c.body_region.c_str(), c.peak_force_N, c.quasi_static_force_N, c.limit_N);
  check("no phantom over its ISO/TS 15066 limit", over.empty() ? "" : "ISO/TS 15066 limit exceeded: " + over);

  // A contact while disarmed, per reason; switched_off is the scenario's choice.
  const SupervisorMetrics& v = m->supervisor;
  std::string unseen;
  for (const auto& [reason, time_s] : v.time_contact_while_disarmed_s) {
    if (time_s <= 0.0) continue;
    const double disarmed_s = v.time_disarmed_by_reason_s.at(reason);
    if (reason == to_string(DisarmReason::kSwitchedOff)) {
      m->warnings.push_back(printf_string(
          "the supervisor was switched off (control.contact_mode false): %.3f s of true contact went unsupervised",
          time_s));
      continue;
    }
    unseen += printf_string("%s%.3f s of true contact while disarmed (%s, disarmed %.3f s in all)",
                            unseen.empty() ? "" : "; ", time_s, reason.c_str(), disarmed_s);
  }
  if (!unseen.empty())
    unseen = printf_string("true contact while the supervisor was disarmed, first at t = %.3f s (%s): ",
                           v.first_contact_while_disarmed_s, v.disarm_reason_at_first_contact.c_str()) +
             unseen;
  check("no true contact while the supervisor was disarmed", unseen);
  for (const auto& [reason, time_s] : v.time_disarmed_by_reason_s) {
    if (time_s <= 0.0 || reason == to_string(DisarmReason::kSwitchedOff) ||
        v.time_contact_while_disarmed_s.at(reason) > 0.0)
      continue;
    std::string text = printf_string("the supervisor was disarmed (%s) for %.3f s", reason.c_str(), time_s);
    if (reason == to_string(DisarmReason::kLeavingContact) && v.time_leaving_held_contact_s > 0.0)
      text += printf_string(", %.3f s of it still lifting off the contact it had held", v.time_leaving_held_contact_s);
    m->warnings.push_back(text + ", no other true contact then");
  }

  const LimitMetrics& l = m->limits;
  std::string fast, saturated;
  for (std::size_t i = 0; i < l.max_velocity_ratio.size(); ++i) {
    if (l.velocity_limit_exceedances[i] > 0)
      fast += printf_string("%sjoint %zu at %.2f x its %.2f rad/s from t = %.3f s (%d time%s over %.0f %%)",
                            fast.empty() ? "" : "; ", i + 1, l.max_velocity_ratio[i], l.velocity_limit_rad_per_s[i],
                            l.first_velocity_exceedance_s[i], l.velocity_limit_exceedances[i],
                            l.velocity_limit_exceedances[i] == 1 ? "" : "s", 100.0 * (kVelocityLimitMargin - 1.0));
    if (l.longest_at_torque_limit_s[i] > kTorqueLimitTimeMargin_s)
      saturated += printf_string("%sjoint %zu held at its %.2f Nm limit for %.3f s on end (%.3f s in all)",
                                 saturated.empty() ? "" : "; ", i + 1, l.torque_limit_Nm[i],
                                 l.longest_at_torque_limit_s[i], l.time_at_torque_limit_s[i]);
    else if (l.time_at_torque_limit_s[i] > 0.0)
      m->warnings.push_back(printf_string("joint %zu at its torque limit for %.3f s (at most %.3f s on end)", i + 1,
                                          l.time_at_torque_limit_s[i], l.longest_at_torque_limit_s[i]));
    if (l.joint_limit_hits[i] > 0)
      m->warnings.push_back(printf_string("joint %zu reached its position limit %d time%s", i + 1,
                                          l.joint_limit_hits[i], l.joint_limit_hits[i] == 1 ? "" : "s"));
  }
  const SteadyStateMetrics& st = m->steady_state;
  if (st.trajectory_finished && st.cartesian_error_pp_m > kSteadyOscillationWarning_m) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < st.joint_error_pp_rad.size(); ++i)
      if (st.joint_error_pp_rad[i] > st.joint_error_pp_rad[worst]) worst = i;
    m->warnings.push_back(printf_string(
        "still oscillating after the trajectory ended: the Cartesian error swings %.2f mm peak-to-peak over the "
        "last %.2f s (joint %zu: %.2f mrad); the final error is one sample of that",
        1e3 * st.cartesian_error_pp_m, st.window_s, worst + 1,
        st.joint_error_pp_rad.empty() ? 0.0 : 1e3 * st.joint_error_pp_rad[worst]));
  }
  check("joint velocities within the URDF limits",
        fast.empty() ? "" : "URDF velocity limit exceeded by more than the margin: " + fast);
  check("no joint held at its torque limit",
        saturated.empty() ? ""
                          : printf_string("torque limit held longer than %.1f s: ", kTorqueLimitTimeMargin_s) +
                                saturated);

  if (!reasons.empty()) m->pass = false;
  // The divergence first, then the rules, then the expectations.
  std::vector<std::string> failed;
  if (!m->diverged.empty()) {
    m->pass = false;
    failed.push_back(m->diverged);
  }
  failed.insert(failed.end(), reasons.begin(), reasons.end());
  failed.insert(failed.end(), m->failed_expectations.begin(), m->failed_expectations.end());
  m->failed_expectations = std::move(failed);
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
  json checks_json = json::array();
  for (const VerdictCheck& c : checks) checks_json.push_back({{"name", c.name}, {"pass", c.pass}, {"reason", c.reason}});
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
      {"steady_state",
       {{"window_s", steady_state.window_s},
        {"from_s", steady_state.from_s},
        {"trajectory_finished", steady_state.trajectory_finished},
        {"joint_error_pp_rad", steady_state.joint_error_pp_rad},
        {"cartesian_error_pp_m", steady_state.cartesian_error_pp_m}}},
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
        {"hold_gave_way_s", d.hold_gave_way_s},
        {"hold_gave_way_depth_m", d.hold_gave_way_depth_m},
        {"force_error_rms_N", d.force_error_rms_N},
        {"force_error_max_N", d.force_error_max_N}}},
      {"speed_limit",
       {{"enabled", speed_limit.enabled},
        {"zones", speed_limit.zones},
        {"segment_rates", speed_limit.segment_rates},
        {"time_limited_s", speed_limit.time_limited_s},
        {"min_rate", speed_limit.min_rate},
        {"lowest_allowed_m_per_s", speed_limit.lowest_allowed_m_per_s}}},
      {"supervisor",
       {{"time_armed_s", supervisor.time_armed_s},
        {"time_in_contact_mode_s", supervisor.time_in_contact_mode_s},
        {"time_disarmed_s", supervisor.time_disarmed_s},
        {"time_disarmed_by_reason_s", supervisor.time_disarmed_by_reason_s},
        {"time_contact_while_disarmed_s", supervisor.time_contact_while_disarmed_s},
        {"time_leaving_held_contact_s", supervisor.time_leaving_held_contact_s},
        {"true_contact_while_disarmed", supervisor.true_contact_while_disarmed},
        {"first_contact_while_disarmed_s", supervisor.first_contact_while_disarmed_s},
        {"disarm_reason_at_first_contact", supervisor.disarm_reason_at_first_contact}}},
      {"limits",
       {{"torque_limit_Nm", limits.torque_limit_Nm},
        {"velocity_limit_rad_per_s", limits.velocity_limit_rad_per_s},
        {"time_at_torque_limit_s", limits.time_at_torque_limit_s},
        {"longest_at_torque_limit_s", limits.longest_at_torque_limit_s},
        {"joint_limit_hits", limits.joint_limit_hits},
        {"velocity_limit_exceedances", limits.velocity_limit_exceedances},
        {"max_velocity_ratio", limits.max_velocity_ratio},
        {"first_velocity_exceedance_s", limits.first_velocity_exceedance_s}}},
      {"checks", checks_json},
      {"warnings", warnings},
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
