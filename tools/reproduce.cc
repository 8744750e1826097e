// Regenerates docs/paper-reproduction.md: runs the paper's experiments
// (section V, docs/paper-reproduction.md) on the shipped scenarios, writes a table of
// every claim with the figure measured and pass/fail, and plots like the
// paper's Figs. 5 and 6 (SVG beside the document).
//
//   build/tools/seabed_reproduce [DOCS_DIR]     (default: <source>/docs)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/text_format.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "reproduce.h"
#include "robustness.h"
#include "svg_plot.h"

namespace seabed {
namespace {

using reproduction::Claim;
using reproduction::StopGate;

struct Result {
  Metrics metrics;
  std::vector<Sample> samples;
  std::vector<Waypoint> waypoints;    // as the scenario has them
  std::vector<double> events_fired_s; // world.events in order; -1: never
};

Result run(const std::string& scenario, const std::vector<std::string>& overrides) {
  const std::filesystem::path file =
      std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios" / (scenario + ".json");
  Session session(load_scenario(file, overrides));
  Result r;
  r.metrics = session.run();
  r.samples = session.samples();
  r.waypoints = session.scenario().trajectory.waypoints;
  r.events_fired_s = session.event_fired_s();
  std::fprintf(stderr, ".");
  return r;
}

std::vector<std::string> with(const std::string& controller, bool contact_mode,
                              std::vector<std::string> more = {}) {
  more.push_back("control.controller=\"" + controller + "\"");
  more.push_back(std::string("control.contact_mode=") + (contact_mode ? "true" : "false"));
  return more;
}

double rms_norm(const Metrics& m) { return joint_norm(m.joint_error_rms_rad); }

PlotSeries joint_error(const Result& r, int joint, const std::string& label, const std::string& color) {
  PlotSeries s{label, color, {}, {}};
  for (const Sample& x : r.samples) {
    s.x.push_back(x.t_s);
    s.y.push_back(1e3 * (x.q_d_rad(joint) - x.q_rad(joint)));
  }
  return s;
}

}  // namespace

int reproduce(const std::filesystem::path& docs) {
  std::vector<Claim> claims;
  const char* colors[] = {"#222", "#1f77b4", "#2ca02c", "#d62728", "#9467bd"};
  const std::vector<std::pair<std::string, std::string>> errors = {
      {"nominal", ""},
      {"offset 2 deg", "model_errors.motor_offset_deg=2.0"},
      {"gravity +20 %", "model_errors.gravity_scale=1.2"},
      {"stiffness +20 %", "model_errors.stiffness_scale=1.2"},
      {"n_t +20 %", "model_errors.transmission_scale=1.2"}};

  // Claim 1: the pick with each model error, both controllers (Fig. 5).
  std::vector<Result> basic, extended;
  for (const auto& [name, override] : errors) {
    std::vector<std::string> extra;
    if (!override.empty()) extra.push_back(override);
    basic.push_back(run("pick", with("basic", false, extra)));
    extended.push_back(run("pick", with("extended", false, extra)));
  }
  {
    std::ostringstream figures;
    bool all = true;
    for (std::size_t k = 1; k < errors.size(); ++k) {
      const double ratio = rms_norm(basic[k].metrics) / rms_norm(basic[0].metrics);
      figures << errors[k].first << " " << printf_string("%.1fx", ratio) << "; ";
      all = all && ratio > 1.5;
    }
    claims.push_back({"Pick, basic controller: every model error raises the RMS joint error "
                      "(here: above 1.5x nominal " +
                          printf_string("%.4f rad", rms_norm(basic[0].metrics)) + ")",
                      figures.str(), all});
  }
  {
    std::ostringstream figures;
    bool all = true;
    for (std::size_t k = 1; k <= 3; ++k) {
      const double ratio = rms_norm(extended[k].metrics) / rms_norm(extended[0].metrics);
      const double final_mm = 1e3 * extended[k].metrics.cartesian_error_final_m;
      figures << errors[k].first << " " << printf_string("%+.1f %%, final %.2f mm", 100 * (ratio - 1), final_mm)
              << "; ";
      all = all && ratio < 1.10 && final_mm < 2.0;
    }
    claims.push_back({"Pick, extended controller: offset, gravity and stiffness errors raise the "
                      "RMS error by < 10 % and leave no static error (< 2 mm)",
                      figures.str(), all});
  }
  {
    const Metrics& b = basic[4].metrics;
    const Metrics& e = extended[4].metrics;
    claims.push_back({"Pick, n_t +20 %: the extended controller's error peak decays faster",
                      printf_string("peak %.1f vs %.1f mm; final %.2f mm (extended) vs ", 1e3 * e.cartesian_error_max_m,
                          1e3 * b.cartesian_error_max_m, 1e3 * e.cartesian_error_final_m) +
                          printf_string("%.1f mm (basic)", 1e3 * b.cartesian_error_final_m),
                      e.cartesian_error_final_m < 0.005 &&
                          b.cartesian_error_final_m > 10 * e.cartesian_error_final_m});
  }
  {
    double lo = 1e9, hi = 0.0, worst_final = 0.0;
    for (const char* o :
         {"model_errors.motor_offset_deg=-20", "model_errors.motor_offset_deg=-10",
          "model_errors.motor_offset_deg=10", "model_errors.motor_offset_deg=20",
          "model_errors.gravity_scale=0.5", "model_errors.gravity_scale=2.0",
          "model_errors.stiffness_scale=0.5", "model_errors.stiffness_scale=2.0"}) {
      const Metrics m = run("pick", with("extended", false, {o})).metrics;
      const double ratio = rms_norm(m) / rms_norm(extended[0].metrics);
      lo = std::min(lo, ratio);
      hi = std::max(hi, ratio);
      worst_final = std::max(worst_final, m.cartesian_error_final_m);
    }
    claims.push_back({"Pick, extended: offset [-20, 20] deg, gravity and stiffness x[0.5, 2] leave "
                      "the performance unchanged (here: RMS within 0.8x..1.5x nominal, final < 5 mm)",
                      printf_string("RMS %.2fx .. %.2fx nominal, worst final %.2f mm", lo, hi, 1e3 * worst_final),
                      lo > 0.8 && hi < 1.5 && worst_final < 0.005});
  }

  // Claim 3: table contact (Fig. 6).
  const Result table_basic = run("table_contact", with("basic", false));
  const Result table_extended = run("table_contact", with("extended", true));
  const Result table_free = run("table_contact", with("extended", false));
  {
    const ContactMetrics& c = table_basic.metrics.contact;
    claims.push_back({"Table contact, basic: the control torque keeps rising in contact (here: "
                      "the contact force it produces rises by > 5 %/s)",
                      printf_string("contact force %+.1f %%/s; norm of tau_c %+.2f %%/s (pressing down relieves the "
                          "shoulder of gravity load, so the norm falls)",
                          100 * c.contact_force_drift_per_s, 100 * c.control_torque_drift_per_s),
                      c.contact_force_drift_per_s > 0.05});
    const ContactMetrics& e = table_extended.metrics.contact;
    claims.push_back(
        {"Table contact, extended: contact mode within 20 ms of the first contact, then control "
         "torque, joint torque and contact force drift < 2 %/s",
         printf_string("mode after %.0f ms; drift: control torque %+.2f %%/s, joint torque %+.2f %%/s, ",
             1e3 * (e.mode_entered_s - e.first_true_contact_s), 100 * e.control_torque_drift_per_s,
             100 * e.joint_torque_drift_per_s) +
             printf_string("force %+.2f %%/s (without contact mode: %+.1f %%/s)", 100 * e.contact_force_drift_per_s,
                 100 * table_free.metrics.contact.contact_force_drift_per_s),
         e.mode_entered_s >= 0.0 && e.mode_entered_s - e.first_true_contact_s < 0.02 &&
             std::abs(e.control_torque_drift_per_s) < 0.02 &&
             std::abs(e.joint_torque_drift_per_s) < 0.02 &&
             std::abs(e.contact_force_drift_per_s) < 0.02});
  }

  // Claims 7 and 8: payload lift and inch-foot-inch (Figs. 7 and 8).
  // The lift's events wait for the gates of the stop points "grasp" and
  // "release" (world.events at_stop), so a late grasp delays the whole lift:
  // each stop point is due its segment's duration after the gate before it
  // opened (and its dwell), not at its planned time with no waiting.
  const Result lift_basic = run("payload_lift", with("basic", false));
  const Result lift_extended = run("payload_lift", with("extended", false));
  {
    const auto gate = [](const Result& r, const std::string& name) {
      return reproduction::stop_gate(r.waypoints, r.metrics.stop_points, name);
    };
    const auto lift = [&](const Result& r) {
      std::string text;
      for (const char* name : {"grasp", "top", "release"}) text += reproduction::stop_gate_text(name, gate(r, name));
      return text;
    };
    const StopGate top = gate(lift_extended, "top");
    const StopGate release = gate(lift_extended, "release");
    const StopGate basic_top = gate(lift_basic, "top");
    claims.push_back({"Payload lift (500 g, unknown to the model; grasp and release when the gates of their "
                      "stop points open): extended reaches the top within 1 mm by its due time + 0.5 s (due: "
                      "its 2 s after the grasp point's gate and dwell) and the release point within 3 mm; "
                      "basic takes longer",
                      "extended: " + lift(lift_extended) + "basic: " + lift(lift_basic),
                      reproduction::lift_claim_holds(top, release, basic_top)});
  }
  const Metrics ifi_basic = run("inch_foot_inch", with("basic", false)).metrics;
  const Metrics ifi_extended = run("inch_foot_inch", with("extended", false)).metrics;
  {
    const double planned = ifi_extended.planned_time_s;
    const auto late = [&](const Metrics& m) {
      return m.execution_time_s < 0 ? 1e9 : m.execution_time_s - planned;
    };
    claims.push_back({"Inch-foot-inch through P1-P6 at 1 mm: the extended controller's total time "
                      "is closer to the planned time than the basic one's",
                      printf_string("planned %.2f s; extended %.2f s, basic %.2f s", planned,
                          ifi_extended.execution_time_s, ifi_basic.execution_time_s),
                      late(ifi_extended) < late(ifi_basic)});
  }

  // What the momentum observer makes of model errors in free motion.
  std::vector<std::pair<std::string, double>> false_forces = {
      {"nominal", extended[0].metrics.contact.max_estimated_force_N},
      {"n_t +20 %", extended[4].metrics.contact.max_estimated_force_N}};
  for (const auto& [name, o] : std::vector<std::pair<std::string, std::string>>{
           {"gravity x2", "model_errors.gravity_scale=2.0"},
           {"stiffness x2", "model_errors.stiffness_scale=2.0"},
           {"offset 20 deg", "model_errors.motor_offset_deg=20"}})
    false_forces.push_back({name, run("pick", with("extended", false, {o})).metrics.contact.max_estimated_force_N});

  // Plots.
  std::filesystem::create_directories(docs / "figures");
  for (const auto& [results, name] : {std::pair{&basic, std::string("basic")}, std::pair{&extended, std::string("extended")}}) {
    Plot plot;
    plot.title = "Pick, " + name + " controller: shoulder (joint 2) error with each model error";
    plot.x_label = "t [s]";
    plot.y_label = "q_d - q, joint 2 [mrad]";
    for (std::size_t k = 0; k < errors.size(); ++k)
      plot.series.push_back(joint_error((*results)[k], 1, errors[k].first, colors[k]));
    std::ofstream(docs / "figures" / ("fig5_pick_" + name + ".svg")) << plot.svg();
  }
  for (const auto& [result, name] : {std::pair{&table_basic, std::string("basic")}, std::pair{&table_extended, std::string("extended")}}) {
    Plot plot;
    plot.title = "Table contact, " + name + ": joint 2 torques (contact mode shaded)";
    plot.x_label = "t [s]";
    plot.y_label = "torque [Nm]";
    PlotSeries ext{"tau_ext_hat", "#d62728", {}, {}}, el{"tau_el_hat", "#1f77b4", {}, {}},
        force{"|F| true / 10 [N]", "#2ca02c", {}, {}};
    double band_start = -1.0;
    for (const Sample& s : result->samples) {
      ext.x.push_back(s.t_s);
      ext.y.push_back(s.tau_ext_hat_Nm(1));
      el.x.push_back(s.t_s);
      el.y.push_back(s.tau_el_hat_Nm(1));
      force.x.push_back(s.t_s);
      force.y.push_back(0.1 * s.f_contact_true_N.norm());
      if (s.contact_mode && band_start < 0) band_start = s.t_s;
      if (!s.contact_mode && band_start >= 0) {
        plot.bands.push_back({band_start, s.t_s});
        band_start = -1.0;
      }
    }
    if (band_start >= 0) plot.bands.push_back({band_start, result->samples.back().t_s});
    plot.series = {ext, el, force};
    std::ofstream(docs / "figures" / ("fig6_table_" + name + ".svg")) << plot.svg();
  }

  std::ofstream doc(docs / "paper-reproduction.md");
  doc << "# Reproducing the paper's simulation results\n\n"
         "Generated by `build/tools/seabed_reproduce` (do not edit by hand): the experiments of "
         "paper section V on the shipped scenarios (`assets/scenarios/`), both controllers, "
         "default gains (`docs/controllers.md`). Contact mode is off except where the claim is "
         "about it. The same criteria are asserted in `tests/scenarios/` where the claim "
         "reproduces.\n\n"
         "| # | claim | measured | reproduced |\n|---|---|---|---|\n";
  doc << reproduction::claim_rows(claims);
  doc << "\n"
      << robustness_study(std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/sweeps/robustness.json",
                          docs / "figures" / "robustness_pick.svg");
  doc << "## The momentum observer in free motion\n\n"
         "The observer works from the model (gravity) and the elastic torque estimate (stiffness, "
         "offset, n_t): a model error looks like an external force although nothing touches the "
         "arm. Largest |F_ext_hat| during the free pick, extended controller:\n\n"
         "| model error | largest force estimate [N] |\n|---|---|\n";
  doc << reproduction::false_force_rows(false_forces);
  doc << "\nA threshold must lie above these for the errors a setup may have: the 10 N default "
         "copes with the nominal model; gravity x2, stiffness x2 and a 20 % transmission error "
         "need about 30 N; offsets of 20 deg about 70 N, which is no longer a safety threshold. "
         "The table-contact scenario uses 4 N because its true contact force is only about 5 N "
         "(the arm is soft: 1 cm into the table at the joint-side stiffness).\n"
         "\n";
  doc << R"(## Claim 6 and the held friction compensation

Contact mode holds tau_c, the state feedback and gravity parts. If the friction
compensation goes on under it, the friction observer fed back integrates the
held torque minus the spring torques (with tau_el_hat it "acts like an
integrational term", paper section VI). The motors then move until the springs
carry the held torque, and the arm drifts where the table does not hold it:
joint errors grow to 0.6 rad in 3.5 s, and the contact force drifts by -3.6 %/s
(joint torque +2.9 %/s). The supervisor therefore holds the friction
compensation at its entry value too (`control.contact_hold_friction`, default
true; `docs/controllers.md`). The drifts in the table above are with it held.
`tests/scenarios/table_contact_test.cc` asserts both: under 2 %/s held, and
more than 5 times that with the compensation going on.

## Analysis of what does not reproduce

Claims 7 and 8 fail for one reason: the extended controller closes the last
millimetre at the rate of its elastic-torque filters (1 s), not its gains.

- **Quasi-static error.** In one joint, with the friction observer forcing
  tau_c = tau_el_hat (eq. 11), the joint error is
  e = [(x - f) + (K_theta/k)(x - s)] / (K_theta + K_q). Here x is the raw
  tau_el_hat, f its gravity filter and s its equilibrium filter. The filter
  states are the extended controller's only integral, and e decays as
  exp(-t/T), whatever K, D or L are.
- **Why the gates open late.** On joint 2 the weight is
  (1 + 100/40)/160 = 0.022 rad/Nm, and a 1 mm gate needs the filter residual
  under about 0.08 Nm. The 500 g payload (2.2 Nm) starts about 29 mm off:
  ln 29 = 3.4 s at T = 1 s. With the grasp bound to its gate (3.61 s), the
  tool is 18 mm off the top when it is due (6.11 s); it then rings at about
  2 Hz between 2 and 15 mm, and the 1 mm gate opens at 7.73 s as a swing
  passes through it. The gate logic of `control/trajectory.cc` is not the
  cause.
- **Why T is 1 s.** A linearised single-joint model (rotor, spring, link, both
  filters, velocity and theta_d_dot filters, friction observer) puts the
  link-on-spring mode at 1.75 Hz with damping ratio 0.06 at T = 1 s. K_theta
  (100) is stiffer than the spring (40 Nm/rad), so D_q hardly reaches the
  link. The slowest pole's real part is -0.63 /s at T = 1 s; +0.22 with the
  equilibrium filter at 0.3 s; +1.75 at 0.1 s; +0.26 with the gravity filter
  at 0.02 s; +2.8 with both at 0.1 s. Both paths destabilise, the theta_d path
  more. On the plant, the equilibrium filter at 0.3 s passes P1-P3 of the
  inch-foot-inch run and then oscillates at 2 Hz with a growing amplitude.
- **Faster filters need about five times D_q on joints 1-2.** The closest
  tuning found is D_q 15/15/4/0.6, both filters 0.1 s, L = 30. Its pick RMS is
  0.0051 rad nominal (against 0.0235), its lift top 5.74 s (planned 5.30), and
  its inch-foot-inch 6.66 s (planned 6.30). It breaks three things:
  - claim 4: an offset of +-20 deg gives 2.3x the nominal RMS in the first
    0.5 s, while the friction observer catches up with the offset in
    tau_el_hat;
  - claim 6: drifts of 7-8 %/s;
  - claim 8 itself: D_q is a gain of both controllers, and with it the basic
    controller does the inch-foot-inch in 6.38 s, faster than the extended one.
  Claim 8 could pass only with separate gains for the two controllers, which
  would tune the comparison rather than reproduce it. The stable region is
  narrow (D_q on joint 3 between 4 and 6, L between 20 and 30), and n_t +20 %
  goes unstable at 4 Hz outside it. So the defaults stay as they are.
- **Untested idea.** Feed theta_d from a static load estimate (the model
  gravity plus the momentum observer's residual) instead of tau_el_hat. That
  removes the fast theta -> theta_d positive feedback, but it departs further
  from Fig. 4.

The paper's real-robot runs met the planned times. These figures say that
here the same structure cannot, at a stable tuning of this plant.
)";
  doc << "\n## Fig. 5: pick with model errors\n\n"
         "![basic](figures/fig5_pick_basic.svg)\n\n![extended](figures/fig5_pick_extended.svg)\n\n"
         "## Fig. 6: table contact\n\n"
         "![basic](figures/fig6_table_basic.svg)\n\n![extended](figures/fig6_table_extended.svg)\n";
  std::fprintf(stderr, "\nwrote %s\n", (docs / "paper-reproduction.md").c_str());
  for (const Claim& c : claims) std::printf("%s  %s\n    %s\n", c.pass ? "yes" : "NO ", c.claim.c_str(), c.measured.c_str());
  return 0;
}

}  // namespace seabed

int main(int argc, char** argv) {
  std::filesystem::path docs = std::filesystem::path(SEABED_SOURCE_ROOT) / "docs";
  CLI::App app{"Runs the paper's experiments and the robustness study and writes DOCS_DIR/paper-reproduction.md "
               "and DOCS_DIR/figures/",
               "seabed_reproduce"};
  app.add_option("DOCS_DIR", docs, "The folder to write into [default: the source tree's docs/]");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);  // prints the help or what was wrong
    return code == 0 ? 0 : 2;
  }
  try {
    return seabed::reproduce(docs);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seabed_reproduce: %s\n", error.what());
    return 2;
  }
}
