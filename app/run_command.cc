#include "app/run_command.h"

#include <cctype>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "app/interrupt.h"
#include "app/scenario_loader.h"
#include "app/text_format.h"
#include "description/input_error.h"

namespace seabed {
namespace fs = std::filesystem;
namespace {

std::string time_or_never(double t_s) { return t_s < 0.0 ? "never" : printf_string("%.3f s", t_s); }

std::string signal_name(int signal_number) {
  if (signal_number == SIGINT) return "SIGINT";
  if (signal_number == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal_number);
}

}  // namespace

std::string folder_name(const std::string& text) {
  std::string name = text;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  if (name.find_first_not_of('.') == std::string::npos) name = "_" + name;
  return name;
}

std::vector<std::string> run_overrides(const RunOptions& options) {
  std::vector<std::string> overrides = options.overrides;
  if (!options.controller.empty()) overrides.push_back("control.controller=" + options.controller);
  return overrides;
}

int run_until_done_or_signal(Session* session) {
  while (InterruptGuard::signal_received() == 0 && session->step()) {
  }
  return InterruptGuard::signal_received();
}

std::string stop_reason(const Metrics& metrics, int signal_number) {
  if (!metrics.diverged.empty()) return metrics.diverged;
  if (signal_number != 0 && !metrics.complete)
    return "interrupted by " + signal_name(signal_number) + printf_string(" at t = %.3f s", metrics.sim_time_s);
  return "";
}

std::string run_summary(const RunRecord& record, const fs::path& out_dir) {
  const Metrics& m = *record.metrics;
  std::ostringstream s;
  s << "seabed run: " << m.scenario << " (" << m.controller << " controller), "
    << printf_string("%.3f s simulated in ", m.sim_time_s) << printf_string("%.2f s wall time", m.wall_time_s)
    << printf_string(" (%.1fx real time)\n", m.real_time_factor);
  s << "  joint error [mrad]  ";
  for (std::size_t i = 0; i < m.joint_error_rms_rad.size(); ++i) s << printf_string("%10s", ("q" + std::to_string(i + 1)).c_str());
  s << "\n";
  const std::pair<const char*, const std::vector<double>*> rows[] = {
      {"rms", &m.joint_error_rms_rad},
      {"max", &m.joint_error_max_rad},
      {"final", &m.joint_error_final_rad},
      {"p-p last window", &m.steady_state.joint_error_pp_rad}};
  for (const auto& [name, values] : rows) {
    s << "    " << name << std::string(18 - std::strlen(name), ' ');
    for (double v : *values) s << printf_string("%10.3f", 1e3 * v);
    s << "\n";
  }
  s << "  Cartesian error     max " << printf_string("%.3f mm", 1e3 * m.cartesian_error_max_m) << ", final "
    << printf_string("%.3f mm", 1e3 * m.cartesian_error_final_m) << ", peak-to-peak "
    << printf_string("%.3f mm over the last %.2f s", 1e3 * m.steady_state.cartesian_error_pp_m,
                     m.steady_state.window_s)
    << (m.steady_state.trajectory_finished ? "" : " (the trajectory still ran then)") << "\n";
  s << "  time                planned " << printf_string("%.3f s", m.planned_time_s) << ", execution "
    << time_or_never(m.execution_time_s) << "\n";
  for (const StopPointRecord& p : m.stop_points)
    s << "  stop point " << p.name << std::string(p.name.size() < 9 ? 9 - p.name.size() : 1, ' ')
      << "planned " << printf_string("%.3f s", p.planned_s) << ", reached " << time_or_never(p.reached_s)
      << ", error " << printf_string("%.3f mm", 1e3 * p.error_m) << "\n";
  const ContactMetrics& c = m.contact;
  s << "  contact mode        entered " << time_or_never(c.mode_entered_s) << ", held "
    << printf_string("%.3f s", c.time_in_contact_mode_s);
  if (record.scenario != nullptr && !record.scenario->supervisor.enabled) s << " (supervisor off)";
  s << "\n";
  s << "  contact force       max true " << printf_string("%.2f N", c.max_true_force_N) << ", max estimated "
    << printf_string("%.2f N", c.max_estimated_force_N) << ", torque drift "
    << printf_string("%.4f Nm/s", c.control_torque_drift_Nm_per_s) << "\n";
  for (const PhantomContact& p : m.safety) {
    s << "  phantom " << p.name << std::string(p.name.size() < 12 ? 12 - p.name.size() : 1, ' ') << p.body_region
      << ", " << p.kind << ": ";
    if (!p.contact) {
      s << "no contact\n";
      continue;
    }
    const ContactEvent& f = p.first_impact;
    s << printf_string("first impact %.3f m/s", f.normal_speed_m_per_s);
    if (f.arm_effective_mass_kg > 0.0)
      s << printf_string(", m_R %.3f kg, predicted %.1f N, measured %.1f N (%+.1f %%)", f.arm_effective_mass_kg,
                         f.predicted_force_N, f.peak_force_N, 100.0 * f.prediction_error);
    else
      s << printf_string(", measured %.1f N", f.peak_force_N);
    s << "; " << p.recontacts.size() << " re-contact" << (p.recontacts.size() == 1 ? "" : "s");
    if (p.worst_recontact >= 0)
      s << printf_string(" (worst %.1f N)", p.recontacts[static_cast<std::size_t>(p.worst_recontact)].peak_force_N);
    if (p.permissible.v_max_m_per_s > 0.0) s << printf_string("; v_max %.3f m/s", p.permissible.v_max_m_per_s);
    s << printf_string("; limit %.0f N: ", p.limit_N) << (p.pass ? "pass" : "FAIL") << "\n";
    if (!p.pass || !p.transient_contact_permitted) s << "    " << p.verdict << "\n";
  }
  const SupervisorMetrics& v = m.supervisor;
  s << "  supervisor          " << printf_string("armed %.3f s, contact mode %.3f s, disarmed %.3f s", v.time_armed_s,
                                                 v.time_in_contact_mode_s, v.time_disarmed_s);
  std::string why;
  for (const auto& [reason, time_s] : v.time_disarmed_by_reason_s)
    if (time_s > 0.0) why += printf_string("%s%s %.3f s", why.empty() ? "" : ", ", reason.c_str(), time_s);
  if (!why.empty()) s << " (" << why << ")";
  if (v.true_contact_while_disarmed)
    s << printf_string("; true contact while disarmed from %.3f s (%s)", v.first_contact_while_disarmed_s,
                       v.disarm_reason_at_first_contact.c_str());
  s << "\n";
  const LimitMetrics& l = m.limits;
  if (!l.max_velocity_ratio.empty()) {
    std::size_t fastest = 0, longest = 0;
    for (std::size_t i = 0; i < l.max_velocity_ratio.size(); ++i) {
      if (l.max_velocity_ratio[i] > l.max_velocity_ratio[fastest]) fastest = i;
      if (l.time_at_torque_limit_s[i] > l.time_at_torque_limit_s[longest]) longest = i;
    }
    s << "  limits              " << printf_string("velocity up to %.2f x the URDF limit (q%zu)", l.max_velocity_ratio[fastest], fastest + 1);
    if (l.time_at_torque_limit_s[longest] > 0.0)
      s << printf_string(", at a torque limit %.3f s (q%zu, %.3f s on end)", l.time_at_torque_limit_s[longest],
                         longest + 1, l.longest_at_torque_limit_s[longest]);
    else
      s << ", no torque limit reached";
    int hits = 0;
    for (int h : l.joint_limit_hits) hits += h;
    s << printf_string(", %d position-limit hit%s", hits, hits == 1 ? "" : "s") << "\n";
  }
  if (m.speed_limit.enabled)
    s << "  speed limit         on: slower than planned for " << printf_string("%.3f s", m.speed_limit.time_limited_s)
      << printf_string(", rate down to %.3f", m.speed_limit.min_rate) << "\n";
  for (const std::string& w : m.warnings) s << "  warning: " << w << "\n";
  s << "  verdict             " << (m.pass ? "PASS" : "FAIL");
  if (record.scenario != nullptr)
    s << " (" << record.scenario->expect.size() << " expectation"
      << (record.scenario->expect.size() == 1 ? "" : "s") << ", " << m.checks.size() << " verdict rules)";
  s << "\n";
  if (!record.stop_reason.empty() && m.diverged.empty()) s << "    " << record.stop_reason << "\n";
  for (const std::string& f : m.failed_expectations) s << "    failed: " << f << "\n";
  s << "  wrote " << (out_dir / "").string() << "{metrics.json,timeseries.csv,junit.xml,report.html}\n";
  return s.str();
}

int run_command(const RunOptions& options) {
  if (options.csv_every < 1) throw InputError("", "--csv-every", "expected an integer >= 1");
  // From the start, so that a signal while loading also ends in a written record.
  const InterruptGuard guard;
  const Scenario scenario = load_scenario(options.scenario, run_overrides(options));
  std::unique_ptr<Session> session;
  try {
    session = std::make_unique<Session>(scenario);
  } catch (const InputError& error) {
    // The session names the field; the file is the scenario's.
    if (!error.file().empty()) throw;
    throw InputError(scenario.file.string(), error.field(), error.problem());
  }
  // Said once the input is good and the handler is in place (a long run
  // prints nothing else until its end; the CLI tests wait for this line).
  std::printf("seabed run: running %s (%s controller) for %.3f s; Ctrl-C stops it and writes what was recorded\n",
              scenario.name.c_str(), to_string(scenario.controller.kind),
              scenario.duration_s);
  std::fflush(stdout);
  const int signal_number = run_until_done_or_signal(session.get());
  const Metrics& metrics = session->finish();
  const fs::path out_dir = options.out_dir.empty()
                               ? fs::path("out") / folder_name(scenario.name + "-" + metrics.controller)
                               : options.out_dir;
  RunRecord record;
  record.scenario = &session->scenario();
  record.metrics = &metrics;
  record.samples = &session->samples();
  record.tracks = &session->safety_record();
  record.stop_reason = stop_reason(metrics, signal_number);
  write_run_files(record, out_dir, options.csv_every);
  std::fputs(run_summary(record, out_dir).c_str(), stdout);
  std::fflush(stdout);
  if (signal_number != 0 || InterruptGuard::signal_received() != 0) return kInterruptedExitCode;
  return metrics.pass ? 0 : 1;
}

}  // namespace seabed
