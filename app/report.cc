#include "app/report.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/text_format.h"
#include "app/report_assets.h"

namespace seabed {
namespace {

using nlohmann::json;

// Plot data: 6 significant digits are finer than a pixel; non-finite values
// (a diverged run) become null, which uPlot draws as a gap.
// Times need more digits: 3600 s in steps of 0.1 ms.
void append_plot_number(std::string* out, double value, bool is_time = false) {
  if (!std::isfinite(value)) {
    *out += "null";
    return;
  }
  // std::to_chars with a precision writes what printf's %.10g and %.6g write.
  char buffer[32];
  const auto [end, error] =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, is_time ? 10 : 6);
  out->append(buffer, error == std::errc() ? end : buffer);
}

template <typename Get>
void append_series(std::string* out, const std::vector<Sample>& samples, std::size_t stride, Get get) {
  *out += '[';
  for (std::size_t k = 0; k < samples.size(); k += stride) {
    if (k > 0) *out += ',';
    append_plot_number(out, get(samples[k]));
  }
  *out += ']';
}

// {"name": [[joint 1...], [joint 2...], ...]}
template <typename Get>
void append_joint_series(std::string* out, const char* name, const std::vector<Sample>& samples,
                         std::size_t stride, int dof, Get get) {
  *out += ",\"";
  *out += name;
  *out += "\":[";
  for (int i = 0; i < dof; ++i) {
    if (i > 0) *out += ',';
    append_series(out, samples, stride, [&](const Sample& s) { return get(s, i); });
  }
  *out += ']';
}

// Per phantom its force with its limit; each plotted point the largest force
// of the periods it stands for, so that a short impact shows at its peak.
void append_phantom_series(std::string* out, const std::vector<Sample>& samples, std::size_t stride,
                           const Scenario& scenario, const SafetyRecorder& tracks) {
  *out += ",\"phantoms\":[";
  for (std::size_t i = 0; i < tracks.phantoms().size() && i < scenario.phantoms.size(); ++i) {
    const PhantomTrack& p = tracks.phantoms()[i];
    const PhantomSpec& spec = scenario.phantoms[i];
    if (i > 0) *out += ',';
    *out += json({{"name", spec.name},
                  {"region", spec.region.name},
                  {"clamped", spec.clamped},
                  {"transient_limit_N", spec.region.transient_force_N()},
                  {"quasi_static_limit_N", spec.region.quasi_static_force_N}})
                .dump();
    out->pop_back();  // the object goes on with the series
    *out += ",\"force_N\":[";
    for (std::size_t k = 0; k < samples.size(); k += stride) {
      if (k > 0) *out += ',';
      double peak = 0.0;
      for (std::size_t j = k; j < std::min(k + stride, p.force_N.size()); ++j) peak = std::max(peak, p.force_N[j]);
      append_plot_number(out, peak);
    }
    *out += "]}";
  }
  *out += ']';
}

std::string series_json(const std::vector<Sample>& samples, std::size_t stride) {
  const int dof = samples.empty() ? 0 : static_cast<int>(samples.front().q_rad.size());
  std::string out;
  // About 9 characters for each of the 8 dof + 3 series' points: grown once or not at all.
  out.reserve((samples.size() / stride + 1) * (8 * static_cast<std::size_t>(dof) + 3) * 9 + 1024);
  out += "{\"t_s\":[";
  for (std::size_t k = 0; k < samples.size(); k += stride) {
    if (k > 0) out += ',';
    append_plot_number(&out, samples[k].t_s, true);
  }
  out += ']';
  append_joint_series(&out, "joint_error_mrad", samples, stride, dof,
                      [](const Sample& s, int i) { return 1e3 * (s.q_d_rad(i) - s.q_rad(i)); });
  out += ",\"cartesian_error_mm\":";
  append_series(&out, samples, stride, [](const Sample& s) { return 1e3 * (s.tool_d_m - s.tool_m).norm(); });
  append_joint_series(&out, "tau_m_Nm", samples, stride, dof,
                      [](const Sample& s, int i) { return s.tau_m_Nm(i); });
  append_joint_series(&out, "tau_c_Nm", samples, stride, dof,
                      [](const Sample& s, int i) { return s.tau_c_Nm(i); });
  append_joint_series(&out, "tau_el_hat_Nm", samples, stride, dof,
                      [](const Sample& s, int i) { return s.tau_el_hat_Nm(i); });
  append_joint_series(&out, "tau_el_true_Nm", samples, stride, dof,
                      [](const Sample& s, int i) { return s.tau_el_true_Nm(i); });
  append_joint_series(&out, "tau_ext_hat_Nm", samples, stride, dof,
                      [](const Sample& s, int i) { return s.tau_ext_hat_Nm(i); });
  out += ",\"f_ext_hat_N\":";
  append_series(&out, samples, stride, [](const Sample& s) { return s.f_ext_hat_N.norm(); });
  out += ",\"f_contact_N\":";
  append_series(&out, samples, stride, [](const Sample& s) { return s.f_contact_true_N.norm(); });
  out += ",\"contact_mode\":";
  append_series(&out, samples, stride, [](const Sample& s) { return s.contact_mode ? 1.0 : 0.0; });
  out += ",\"in_contact\":";
  append_series(&out, samples, stride, [](const Sample& s) { return s.in_contact ? 1.0 : 0.0; });
  out += ",\"time_rate\":";
  append_series(&out, samples, stride, [](const Sample& s) { return s.time_rate; });
  out += '}';
  return out;
}

// A value for a table cell with `decimals` after the point; "–" if not finite.
std::string number(double value, int decimals) {
  if (!std::isfinite(value)) return "–";
  return printf_string("%.*f", decimals, value);
}

// With `digits` significant digits.
std::string significant(double value, int digits) {
  if (!std::isfinite(value)) return "–";
  return printf_string("%.*g", digits, value);
}

// A time that may be "never" (-1).
std::string time_or_never(double t_s) { return t_s < 0.0 ? "never" : number(t_s, 3) + " s"; }

std::string verdict_cell(bool pass) {
  return pass ? "<td class=\"pass\">pass</td>" : "<td class=\"fail\">fail</td>";
}

void expectations_table(const RunRecord& r, std::ostringstream* h) {
  const std::vector<ExpectationResult> results =
      evaluate_expectations(r.scenario->expect, r.metrics->to_json());
  *h << "<table><thead><tr><th>expectation</th><th>measured</th><th>verdict</th></tr></thead><tbody>\n";
  *h << "<tr><td>run completes</td><td>"
     << (r.stop_reason.empty() ? "ran to the end" : escape_markup(r.stop_reason)) << "</td>"
     << verdict_cell(r.stop_reason.empty()) << "</tr>\n";
  // The verdict rules (docs/safety.md), then the scenario's expectations.
  for (const VerdictCheck& c : r.metrics->checks)
    *h << "<tr><td>" << escape_markup(c.name) << "</td><td>" << (c.pass ? "holds" : escape_markup(c.reason))
       << "</td>" << verdict_cell(c.pass) << "</tr>\n";
  for (const ExpectationResult& e : results)
    *h << "<tr><td>" << escape_markup(e.expectation.text) << "</td><td>"
       << (e.found ? significant(e.measured, 6) : "no such metric") << "</td>" << verdict_cell(e.pass)
       << "</tr>\n";
  *h << "</tbody></table>\n";
  const SupervisorMetrics& v = r.metrics->supervisor;
  *h << "<p>Supervisor: armed " << number(v.time_armed_s, 3) << " s, in contact mode "
     << number(v.time_in_contact_mode_s, 3) << " s, disarmed " << number(v.time_disarmed_s, 3) << " s";
  for (const auto& [reason, time_s] : v.time_disarmed_by_reason_s)
    if (time_s > 0.0) *h << "; " << escape_markup(reason) << " " << number(time_s, 3) << " s";
  *h << ".</p>\n";
  if (!r.metrics->warnings.empty()) {
    *h << "<ul class=\"warnings\">\n";
    for (const std::string& w : r.metrics->warnings) *h << "<li>warning: " << escape_markup(w) << "</li>\n";
    *h << "</ul>\n";
  }
}

void metrics_tables(const Metrics& m, std::ostringstream* h) {
  const std::size_t dof = m.joint_error_rms_rad.size();
  *h << "<table><thead><tr><th>joint error [mrad]</th>";
  for (std::size_t i = 0; i < dof; ++i) *h << "<th>q" << i + 1 << "</th>";
  *h << "</tr></thead><tbody>\n";
  const std::pair<std::string, const std::vector<double>*> rows[] = {
      {"RMS", &m.joint_error_rms_rad},
      {"max", &m.joint_error_max_rad},
      {"final", &m.joint_error_final_rad},
      {"peak-to-peak, last " + number(m.steady_state.window_s, 2) + " s", &m.steady_state.joint_error_pp_rad}};
  for (const auto& [name, values] : rows) {
    *h << "<tr><td>" << name << "</td>";
    for (double v : *values) *h << "<td>" << number(1e3 * v, 3) << "</td>";
    *h << "</tr>\n";
  }
  *h << "</tbody></table>\n";

  const ContactMetrics& c = m.contact;
  const std::pair<std::string, std::string> scalars[] = {
      {"Cartesian error, max", number(1e3 * m.cartesian_error_max_m, 3) + " mm"},
      {"Cartesian error, final", number(1e3 * m.cartesian_error_final_m, 3) + " mm"},
      {"Cartesian error, peak-to-peak over the last " + number(m.steady_state.window_s, 2) + " s",
       number(1e3 * m.steady_state.cartesian_error_pp_m, 3) + " mm" +
           (m.steady_state.trajectory_finished ? "" : " (the trajectory still ran then)")},
      {"planned time", number(m.planned_time_s, 3) + " s"},
      {"execution time", time_or_never(m.execution_time_s)},
      {"simulated time", number(m.sim_time_s, 3) + " s"},
      {"wall time", number(m.wall_time_s, 3) + " s (" + number(m.real_time_factor, 1) +
                        "x real time)"},
      {"contact mode entered", time_or_never(c.mode_entered_s)},
      {"time in contact mode", number(c.time_in_contact_mode_s, 3) + " s"},
      {"first true contact", time_or_never(c.first_true_contact_s)},
      {"max true contact force", number(c.max_true_force_N, 2) + " N"},
      {"max estimated contact force", number(c.max_estimated_force_N, 2) + " N"},
      {"control torque drift", number(c.control_torque_drift_Nm_per_s, 4) + " Nm/s (" +
                                   number(100.0 * c.control_torque_drift_per_s, 2) + " %/s)"},
      {"contact force drift", number(c.contact_force_drift_N_per_s, 4) + " N/s"},
      {"mean contact force (held)", number(c.mean_contact_force_N, 2) + " N"},
  };
  *h << "<table><tbody>\n";
  for (const auto& [name, value] : scalars)
    *h << "<tr><th>" << name << "</th><td>" << escape_markup(value) << "</td></tr>\n";
  *h << "</tbody></table>\n";

  if (!m.stop_points.empty()) {
    *h << "<h3>Stop points</h3><table><thead><tr><th>stop point</th><th>planned</th><th>reached</th>"
          "<th>error</th></tr></thead><tbody>\n";
    for (const StopPointRecord& s : m.stop_points)
      *h << "<tr><td>" << escape_markup(s.name) << "</td><td>" << number(s.planned_s, 3)
         << " s</td><td>" << time_or_never(s.reached_s) << "</td><td>" << number(1e3 * s.error_m, 3)
         << " mm</td></tr>\n";
    *h << "</tbody></table>\n";
  }
}

void safety_table(const json& safety, const json& detection, std::ostringstream* h) {
  if (!safety.is_array() || safety.empty()) {
    *h << "<p>No safety verdicts in this run's metrics.</p>\n";
  } else {
    *h << "<table><thead><tr><th>phantom</th><th>body region</th><th>kind</th><th>impact speed</th>"
          "<th>peak force</th><th>quasi-static force</th><th>limit</th><th>energy</th><th>HIC15</th>"
          "<th>verdict</th></tr></thead><tbody>\n";
    for (const json& s : safety) {
      const auto num = [&](const char* key, int digits) {
        return s.contains(key) && s[key].is_number() ? significant(s[key].get<double>(), digits)
                                                     : std::string("–");
      };
      const bool hic = s.contains("hic15") && s["hic15"].is_number() && s["hic15"].get<double>() >= 0.0;
      *h << "<tr><td>" << escape_markup(s.value("name", "")) << "</td><td>"
         << escape_markup(s.value("body_region", "")) << "</td><td>"
         << escape_markup(s.value("kind", "")) << "</td><td>" << num("impact_speed_m_per_s", 3)
         << " m/s</td><td>" << num("peak_force_N", 4) << " N</td><td>"
         << num("quasi_static_force_N", 4) << " N</td><td>" << num("limit_N", 4) << " N</td><td>"
         << num("energy_J", 3) << " J</td><td>" << (hic ? num("hic15", 3) : std::string("–"))
         << "</td>" << verdict_cell(s.value("pass", false)) << "</tr>\n";
    }
    *h << "</tbody></table>\n";
  }
  if (!detection.is_object() || !detection.contains("first_true_contact_s")) return;
  const auto seconds = [&](const char* key) {
    const double t = detection[key].get<double>();
    return t < 0.0 ? std::string("never") : significant(t, 4) + " s";
  };
  *h << "<p>Detection: first true contact " << seconds("first_true_contact_s")
     << ", contact mode " << seconds("contact_mode_entered_s") << ", delay "
     << seconds("detection_delay_s") << "; peak force before detection "
     << significant(detection["peak_force_before_detection_N"].get<double>(), 4)
     << " N; false triggers " << detection["false_triggers"].get<int>() << " of "
     << detection["contact_mode_entries"].get<int>() << " contact-mode entries.</p>\n";
}

// Power and force limiting per phantom: the first impact and the worst
// re-contact side by side against the ISO/TS 15066 energy model, every
// re-contact's peak, and the permissible speeds.
void pfl_tables(const json& safety, const json& speed_limit, std::ostringstream* h) {
  if (!safety.is_array() || safety.empty()) return;
  const auto num = [](const json& o, const char* key, int digits) {
    return o.contains(key) && o[key].is_number() ? significant(o[key].get<double>(), digits) : std::string("–");
  };
  const auto event_cells = [&](const json& e, bool known) {
    if (!known) return std::string("<td colspan=\"9\">–</td>");
    const bool model = e.value("arm_effective_mass_kg", 0.0) > 0.0;
    std::string cells = "<td>" + num(e, "start_s", 4) + " s</td><td>" + num(e, "normal_speed_m_per_s", 3) +
                        " m/s</td><td>" + (model ? num(e, "arm_effective_mass_kg", 3) + " kg" : "–") +
                        "</td><td>" + (model ? num(e, "reduced_mass_kg", 3) + " kg" : "–") + "</td><td>" +
                        (model ? num(e, "predicted_force_N", 4) + " N" : "–") + "</td><td>" +
                        num(e, "peak_force_N", 4) + " N</td><td>" +
                        (model ? number(100.0 * e.value("prediction_error", 0.0), 1) + " %" : "–") +
                        "</td><td>" + (model ? num(e, "permissible_speed_m_per_s", 3) + " m/s" : "–") + "</td>";
    return cells + verdict_cell(e.value("pass", true));
  };
  *h << "<h3>Power and force limiting <small>ISO/TS 15066 Annex A: F = v &radic;(&mu; k), "
        "&mu; = (1/m<sub>H</sub> + 1/m<sub>R</sub>)<sup>-1</sup>, v<sub>max</sub> = F<sub>limit</sub> / "
        "&radic;(&mu; k); m<sub>R</sub> the arm's effective mass along the contact normal (link side, "
        "true model), v the normal approach speed just before the contact</small></h3>\n";
  *h << "<table><thead><tr><th>phantom</th><th>contact</th><th>at</th><th>normal speed</th><th>m<sub>R</sub></th>"
        "<th>&mu;</th><th>predicted</th><th>measured peak</th><th>error</th><th>v<sub>max</sub></th>"
        "<th>verdict</th></tr></thead><tbody>\n";
  for (const json& s : safety) {
    if (!s.value("contact", false)) {
      *h << "<tr><td>" << escape_markup(s.value("name", "")) << "</td><td>no contact</td>"
         << "<td colspan=\"9\">–</td></tr>\n";
      continue;
    }
    const json recontacts = s.value("recontacts", json::array());
    const int worst = s.value("worst_recontact", -1);
    *h << "<tr><td rowspan=\"2\">" << escape_markup(s.value("name", "")) << "<br><small>"
       << escape_markup(s.value("body_region", "")) << ", " << escape_markup(s.value("kind", ""))
       << "</small></td><td>first impact</td>" << event_cells(s.value("first_impact", json::object()), true)
       << "</tr>\n<tr><td>worst re-contact"
       << (recontacts.empty() ? std::string(" (none)")
                              : " (" + std::to_string(worst + 1) + " of " + std::to_string(recontacts.size()) + ")")
       << "</td>"
       << event_cells(worst >= 0 ? recontacts.at(static_cast<std::size_t>(worst)) : json::object(), worst >= 0)
       << "</tr>\n";
  }
  *h << "</tbody></table>\n";
  for (const json& s : safety) {
    const json recontacts = s.value("recontacts", json::array());
    if (recontacts.empty()) continue;
    *h << "<p>" << escape_markup(s.value("name", "")) << ": " << recontacts.size()
       << " re-contact" << (recontacts.size() == 1 ? "" : "s") << " after the first impact, peaks ";
    for (std::size_t i = 0; i < recontacts.size(); ++i)
      *h << (i ? ", " : "") << num(recontacts[i], "peak_force_N", 4) << " N at " << num(recontacts[i], "start_s", 4)
         << " s";
    *h << ".</p>\n";
  }
  *h << "<table><thead><tr><th>phantom</th><th>body region</th><th>m<sub>R</sub> at the first impact</th>"
        "<th>v<sub>max</sub>, force</th><th>v<sub>max</sub>, pressure &times; area</th><th>binds</th>"
        "<th>first impact</th></tr></thead><tbody>\n";
  for (const json& s : safety) {
    const bool known = s.value("arm_effective_mass_kg", 0.0) > 0.0;
    const double pressure = s.value("permissible_speed_pressure_m_per_s", -1.0);
    *h << "<tr><td>" << escape_markup(s.value("name", "")) << "</td><td>" << escape_markup(s.value("body_region", ""))
       << "</td><td>" << (known ? num(s, "arm_effective_mass_kg", 3) + " kg" : "–") << "</td><td>"
       << (known ? num(s, "permissible_speed_force_m_per_s", 3) + " m/s" : "–") << "</td><td>"
       << (known && pressure >= 0.0 ? significant(pressure, 3) + " m/s" : "–") << "</td><td>"
       << (known ? (s.value("pressure_binds", false) ? "pressure" : "force") : "–") << "</td><td>"
       << num(s, "impact_normal_speed_m_per_s", 3) << " m/s</td></tr>\n";
  }
  *h << "</tbody></table>\n";
  for (const json& s : safety)
    if (s.value("contact", false) && !s.value("transient_contact_permitted", true))
      *h << "<p class=\"note\">ISO/TS 15066 permits no transient contact with the "
         << escape_markup(s.value("body_region", "")) << " (" << escape_markup(s.value("name", ""))
         << "): this run judged it against the quasi-static limits; avoid such contact by design.</p>\n";
  if (speed_limit.is_object() && speed_limit.value("enabled", false))
    *h << "<p>Speed limit on (zones: " << escape_markup(speed_limit["zones"].dump()) << "): the trajectory ran "
       << "slower than planned for " << num(speed_limit, "time_limited_s", 4) << " s, at a rate down to "
       << num(speed_limit, "min_rate", 3) << "; the lowest normal speed it allowed toward a zone "
       << num(speed_limit, "lowest_allowed_m_per_s", 3) << " m/s.</p>\n";
}

// Planned ends of the waypoints' segments, with no waiting at stop points.
json planned_marks(const Scenario& scenario) {
  json marks = json::array();
  double t = 0.0;
  int k = 1;
  for (const Waypoint& w : scenario.trajectory.waypoints) {
    t += w.duration_s;
    marks.push_back({{"name", w.name.empty() ? "wp" + std::to_string(k) : w.name}, {"t_s", t}});
    t += w.dwell_s;
    ++k;
  }
  return marks;
}

}  // namespace

std::string json_for_script(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

std::string report_html(const RunRecord& r) {
  const Scenario& scenario = *r.scenario;
  const Metrics& m = *r.metrics;
  const std::vector<Sample>& samples = *r.samples;
  const std::size_t stride =
      samples.size() <= kReportMaxPoints ? 1 : (samples.size() + kReportMaxPoints - 1) / kReportMaxPoints;
  const json metrics = metrics_document(m);
  const SupervisorParams& sup = scenario.supervisor;
  const json meta = {
      {"scenario", m.scenario},
      {"controller", m.controller},
      {"dof", m.joint_error_rms_rad.size()},
      {"period_s", scenario.control_period_s},
      {"stride", stride},
      {"contact_mode_enabled", sup.enabled},
      {"threshold_N", sup.contact_threshold_N},
      {"release_N", sup.contact_threshold_N - sup.hysteresis_N},
      {"planned_marks", planned_marks(scenario)},
      {"metrics", metrics},
  };

  std::ostringstream h;
  const std::string title = "seabed: " + m.scenario + " (" + m.controller + ")";
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << escape_markup(title) << "</title>\n"
    << "<!-- uPlot, inlined below:\n" << report_assets::uplot_license() << "-->\n"
    << "<style>\n" << report_assets::uplot_css() << "\n</style>\n"
    << "<style>\n" << report_assets::report_css() << "\n</style>\n</head>\n<body>\n";
  h << "<header><h1>" << escape_markup(m.scenario) << " <small>" << escape_markup(m.controller)
    << " controller</small></h1>\n";
  if (!scenario.description.empty()) h << "<p>" << escape_markup(scenario.description) << "</p>\n";
  h << "<p class=\"verdict " << (m.pass ? "pass" : "fail") << "\">" << (m.pass ? "PASS" : "FAIL");
  if (!r.stop_reason.empty()) h << ": " << escape_markup(r.stop_reason);
  h << "</p>\n";
  if (scenario.controller.kind == ControllerKind::kBasic && sup.enabled)
    h << "<p class=\"note\">The paper's basic controller has no contact mode; this run kept the "
         "scenario's supervisor (control.contact_mode is true).</p>\n";
  h << "<p class=\"note\">Simulated " << number(m.sim_time_s, 3) << " s at "
    << significant(1e3 * scenario.control_period_s, 6) << " ms per control period; the plots show "
    << (stride == 1 ? std::string("every period") : "one period in " + std::to_string(stride))
    << ".</p>\n</header>\n";

  h << "<section><h2>Expectations</h2>\n";
  expectations_table(r, &h);
  h << "</section>\n<section><h2>Metrics</h2>\n";
  metrics_tables(m, &h);
  h << "</section>\n<section><h2>Safety</h2>\n";
  safety_table(metrics["safety"], metrics["detection"], &h);
  pfl_tables(metrics["safety"], metrics["speed_limit"], &h);
  h << "</section>\n";
  h << "<section><h2>Joint errors <small>q<sub>d</sub> − q, with the planned ends of the segments "
       "(paper Fig. 5)</small></h2><div id=\"joint-errors\" class=\"plots\"></div></section>\n"
       "<section><h2>Cartesian error <small>|x<sub>d</sub> − x| of the tool point, with the stop points "
       "(Fig. 7)</small></h2><div id=\"cartesian-error\" class=\"plots\"></div></section>\n"
       "<section><h2>Torques <small>applied, control, elastic (estimated and true) and external "
       "(estimated), joint side (Fig. 8)</small></h2><div id=\"torques\" class=\"plots\"></div></section>\n"
       "<section><h2>Contact force <small>estimated |F<sub>ext</sub>| vs true, with the threshold and the "
       "contact-mode band (Fig. 6)</small></h2><div id=\"contact-force\" class=\"plots\"></div></section>\n";
  if (r.tracks != nullptr && !scenario.phantoms.empty())
    h << "<section><h2>Phantom force <small>the normal force on each body-region phantom against its "
         "ISO/TS 15066 limit, with the first impact and the re-contacts (each point the largest force of "
         "the periods it stands for)</small></h2><div id=\"phantom-force\" class=\"plots\"></div></section>\n";
  if (m.speed_limit.enabled)
    h << "<section><h2>Speed limit <small>the trajectory's time rate (1: as planned)</small></h2>"
         "<div id=\"time-rate\" class=\"plots\"></div></section>\n";
  h << "<script type=\"application/json\" id=\"seabed-meta\">" << json_for_script(meta.dump())
    << "</script>\n";
  std::string series = series_json(samples, stride);
  if (r.tracks != nullptr) {
    series.pop_back();
    append_phantom_series(&series, samples, stride, scenario, *r.tracks);
    series += '}';
  }
  h << "<script type=\"application/json\" id=\"seabed-series\">" << series << "</script>\n";
  h << "<script>\n" << report_assets::uplot_js() << "\n</script>\n";
  h << "<script>\n" << report_assets::report_js() << "\n</script>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace seabed
