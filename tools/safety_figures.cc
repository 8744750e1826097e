// Regenerates the figures of docs/safety.md: runs the ISO/TS 15066 scenarios
// with both controllers, the threshold-window sweeps and the elasticity sweep,
// prints their tables (Markdown) and writes docs/figures/threshold_window.svg.
//
//   build/tools/seabed_safety_figures [--docs DIR] [--only chain|iso]
//
// chain: the safety chain's tables (detector x model error, reactions);
// iso: the others.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "app/text_format.h"
#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/sweep.h"
#include "control/robot_model.h"
#include "description/input_error.h"
#include "safety/body_regions.h"
#include "safety/collision_metrics.h"
#include "safety_figures.h"
#include "svg_plot.h"

namespace seabed {
namespace {

namespace fs = std::filesystem;
using safety_figures::clamp_cells;
using safety_figures::error_label;
using safety_figures::event_cells;
using safety_figures::ms_or_never;

const fs::path kRoot = SEABED_SOURCE_ROOT;

struct Result {
  std::vector<std::string> overrides;
  std::unique_ptr<Session> session;
  Metrics metrics;
};

Result run(const fs::path& scenario, const std::vector<std::string>& overrides) {
  Result r;
  r.overrides = overrides;
  r.session = std::make_unique<Session>(load_scenario(scenario, overrides));
  r.metrics = r.session->run();
  return r;
}

// Every run of a sweep file, two at a time (the machine has two cores).
std::vector<Result> run_sweep(const fs::path& file) {
  const SweepSpec spec = load_sweep(file);
  std::vector<Result> results(spec.values.size());
  for (std::size_t k = 0; k < results.size(); k += 2) {
    std::vector<std::future<Result>> jobs;
    for (std::size_t j = k; j < std::min(k + 2, results.size()); ++j)
      jobs.push_back(std::async(std::launch::async, [&spec, j] {
        return run(spec.scenario, sweep_run_overrides(spec, j));
      }));
    for (std::size_t j = 0; j < jobs.size(); ++j) results[k + j] = jobs[j].get();
  }
  return results;
}

std::vector<std::string> controller(const std::string& kind) {
  if (kind == "basic") return {"control.controller=basic", "control.contact_mode=false"};
  return {"control.controller=extended"};
}

void scenarios_table() {
  std::printf("| scenario | controller | region, kind | impact speed | peak force | quasi-static "
              "force | limit | energy | HIC15 | contact mode after | peak before detection | "
              "false triggers | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const char* name : {"hand_clamp", "forearm_strike", "head_impact", "chest_strike"}) {
    for (const char* kind : {"basic", "extended"}) {
      const Result r = run(kRoot / "assets/scenarios" / (std::string(name) + ".json"), controller(kind));
      const PhantomContact& c = r.metrics.safety.at(0);
      const DetectionMetrics& d = r.metrics.detection;
      std::printf("| %s | %s | %s, %s | %.2f m/s | %.1f N | %.1f N | %.0f N | %.3f J | %s | %s | "
                  "%.1f N | %d | %s |\n",
                  name, kind == std::string("basic") ? "basic, no contact mode" : "extended",
                  c.body_region.c_str(), c.kind.c_str(), c.impact_speed_m_per_s, c.peak_force_N,
                  c.quasi_static_force_N, c.limit_N, c.energy_J,
                  c.hic15 < 0.0 ? "-" : printf_string("%.2f", c.hic15).c_str(),
                  ms_or_never(d.detection_delay_s).c_str(), d.peak_force_before_detection_N,
                  d.false_triggers, c.pass ? "pass" : ("**fail**: " + c.verdict).c_str());
    }
  }
}

void threshold_window(const fs::path& docs) {
  const std::vector<Result> payload = run_sweep(kRoot / "assets/sweeps/threshold_window_payload.json");
  const std::vector<Result> hand = run_sweep(kRoot / "assets/sweeps/threshold_window_hand.json");
  const Result unheld = run(kRoot / "assets/scenarios/hand_clamp.json",
                            {"control.controller=extended", "control.contact_mode=false"});
  const double unheld_clamp_N = unheld.metrics.safety.at(0).quasi_static_force_N;
  std::printf("\nWithout contact mode the extended controller clamps the hand with %.1f N "
              "(quasi-static), peak %.1f N.\n\n",
              unheld_clamp_N, unheld.metrics.safety.at(0).peak_force_N);
  std::printf("| threshold | payload lift: false triggers | hand: contact mode after | hand: peak "
              "before detection | hand: quasi-static clamp | hand: peak force | hand verdict | "
              "feasible |\n|---|---|---|---|---|---|---|---|\n");
  Plot plot;
  plot.title = "Contact threshold window: payload lift (no contact) and hand clamp";
  plot.x_label = "contact threshold [N]";
  plot.y_label = "count, ms, N (see legend)";
  plot.width = 760;
  PlotSeries triggers{"payload lift: false triggers [count]", "#d62728", {}, {}},
      delay{"hand: detection delay [ms]", "#1f77b4", {}, {}},
      held{"hand: quasi-static clamp [N]", "#2ca02c", {}, {}},
      peak{"hand: peak force / 10 [N]", "#9467bd", {}, {}};
  std::vector<double> feasible;
  for (std::size_t k = 0; k < payload.size() && k < hand.size(); ++k) {
    const double threshold = payload[k].session->scenario().supervisor.contact_threshold_N;
    const DetectionMetrics& p = payload[k].metrics.detection;
    const DetectionMetrics& h = hand[k].metrics.detection;
    const PhantomContact& c = hand[k].metrics.safety.at(0);
    const bool ok = safety_figures::threshold_feasible(p, h, c, unheld_clamp_N);
    if (ok) feasible.push_back(threshold);
    std::printf("| %.0f N | %d | %s | %.1f N | %.1f N | %.1f N | %s | %s |\n", threshold,
                p.false_triggers, ms_or_never(h.detection_delay_s).c_str(),
                h.peak_force_before_detection_N, c.quasi_static_force_N, c.peak_force_N,
                c.pass ? "pass" : "fail", ok ? "**yes**" : "no");
    triggers.x.push_back(threshold);
    triggers.y.push_back(std::min(p.false_triggers, 50));
    delay.x.push_back(threshold);
    delay.y.push_back(h.detection_delay_s < 0.0 ? 0.0 : std::min(1e3 * h.detection_delay_s, 100.0));
    held.x.push_back(threshold);
    held.y.push_back(c.quasi_static_force_N);
    peak.x.push_back(threshold);
    peak.y.push_back(0.1 * c.peak_force_N);
  }
  plot.series = {triggers, delay, held, peak};
  plot.bands = safety_figures::feasible_bands(triggers.x, feasible);
  fs::create_directories(docs / "figures");
  std::ofstream(docs / "figures" / "threshold_window.svg") << plot.svg();
  std::printf("\n(false triggers capped at 50 and delays at 100 ms in the plot.)\n");
}

// The arm's effective mass at the contact point along its normal, from the
// link inertia M and, for `rigid`, with the rotors as if the springs were
// rigid: M + J_t^T B J_t (B the reflected rotor inertias).
double effective_mass_kg(const Session& session, bool rigid) {
  const RobotDescription robot = load_robot_description(session.scenario().robot);
  const RobotModel model(robot);
  const PhantomTrack& track = session.safety_record().phantoms().at(0);
  double first = -1.0;
  for (std::size_t k = 0; k < track.force_N.size(); ++k)
    if (track.force_N[k] > 0.0) {
      first = session.samples()[k].t_s;
      break;
    }
  JointVector q;
  for (const Sample& s : session.samples())
    if (s.t_s < first) q = s.q_rad;
  JointMatrix M;
  model.mass_matrix(q, &M);
  if (rigid) {
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(robot.dof(), robot.dof());
    for (int i = 0; i < robot.dof(); ++i) B(i, i) = robot.drives[i].rotor_inertia_reflected_kgm2;
    M += robot.tendon_coupling.transpose() * B * robot.tendon_coupling;
  }
  ToolJacobian J;
  model.tool_jacobian(q, &J);
  const Eigen::Vector3d lever = track.impact_point_m - model.tool_pose(q).translation();
  Eigen::Matrix3d skew;
  skew << 0, -lever.z(), lever.y(), lever.z(), 0, -lever.x(), -lever.y(), lever.x(), 0;
  const Eigen::MatrixXd Jp = J.topRows(3) - skew * J.bottomRows(3);
  const Eigen::Vector3d& n = track.impact_normal;
  return 1.0 / n.dot(Jp * M.inverse() * Jp.transpose() * n);
}

void elasticity() {
  const std::vector<Result> runs = run_sweep(kRoot / "assets/sweeps/elasticity_forearm.json");
  std::printf("\n| springs | controller | joint 1 k_e | impact normal speed | peak force | energy | "
              "peak / speed | arm mass implied | links only | rotors rigidly coupled | verdict |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Result& r : runs) {
    const Scenario& s = r.session->scenario();
    const PhantomContact& c = r.metrics.safety.at(0);
    const double k = s.phantoms.at(0).stiffness_N_per_m, m_ph = s.phantoms.at(0).region.effective_mass_kg;
    const double v = c.impact_normal_speed_m_per_s;
    if (!c.contact || v <= 0.0) {
      std::printf("| x%.0f | %s | no contact (%s) |\n", s.spring_stiffness_scale,
                  r.metrics.controller.c_str(), r.metrics.diverged.c_str());
      continue;
    }
    const double mu = std::pow(c.peak_force_N / v, 2) / k;
    const double implied = mu * m_ph / (m_ph - mu);
    const double k_e = 45.0 * s.spring_stiffness_scale;
    std::printf("| x%.0f | %s | %.0f Nm/rad | %.3f m/s | %.1f N | %.3f J | %.1f N s/m | %.2f kg | "
                "%.2f kg | %.2f kg | %s |\n",
                s.spring_stiffness_scale, r.metrics.controller.c_str(), k_e, v, c.peak_force_N,
                c.energy_J, c.peak_force_N / v, implied, effective_mass_kg(*r.session, false),
                effective_mass_kg(*r.session, true), c.pass ? "pass" : "fail");
  }
}


// Runs, two at a time (the machine has two cores).
std::vector<Result> run_all(const std::vector<std::pair<fs::path, std::vector<std::string>>>& runs) {
  std::vector<Result> results(runs.size());
  for (std::size_t k = 0; k < runs.size(); k += 2) {
    std::vector<std::future<Result>> jobs;
    for (std::size_t j = k; j < std::min(k + 2, runs.size()); ++j)
      jobs.push_back(std::async(std::launch::async, [&runs, j] { return run(runs[j].first, runs[j].second); }));
    for (std::size_t j = 0; j < jobs.size(); ++j) results[k + j] = jobs[j].get();
  }
  return results;
}

fs::path scenario_file(const std::string& name) { return kRoot / "assets/scenarios" / (name + ".json"); }

// Power and force limiting (ISO/TS 15066 Annex A): each contact against the
// energy model, the arm's effective mass against what the peaks imply, the
// permissible speeds, and the speed limit.

// The safety chain under model errors (docs/safety.md, "The window under
// model errors" and "Reactions"): metrics only, two runs at a time.
std::vector<Metrics> run_metrics(const std::vector<std::pair<fs::path, std::vector<std::string>>>& runs) {
  std::vector<Metrics> results(runs.size());
  for (std::size_t k = 0; k < runs.size(); k += 2) {
    std::vector<std::future<Metrics>> jobs;
    for (std::size_t j = k; j < std::min(k + 2, runs.size()); ++j)
      jobs.push_back(std::async(std::launch::async, [&runs, j] {
        Session session(load_scenario(runs[j].first, runs[j].second));
        return session.run();
      }));
    for (std::size_t j = 0; j < jobs.size(); ++j) results[k + j] = jobs[j].get();
  }
  return results;
}

struct ChainDetector {
  const char* label;
  std::vector<std::string> overrides;
};

const std::vector<ChainDetector>& chain_detectors() {
  static const std::vector<ChainDetector> detectors = {
      {"cartesian 10 N (the paper's)", {"control.detector.kind=\"cartesian\""}},
      {"joint 4/4/2/1 Nm", {"control.detector.kind=\"joint\""}},
      {"highpass 10 N, 0.5 s", {"control.detector.kind=\"highpass\""}},
      {"adaptive 10 N + 20 N s/m", {"control.detector.kind=\"adaptive\""}},
  };
  return detectors;
}

const std::vector<std::string>& chain_errors() {
  static const std::vector<std::string> errors = {
      "",
      "model_errors.motor_offset_deg=5",     "model_errors.motor_offset_deg=-5",
      "model_errors.gravity_scale=1.3",      "model_errors.gravity_scale=0.7",
      "model_errors.stiffness_scale=1.4",    "model_errors.stiffness_scale=0.6",
      "model_errors.transmission_scale=1.15", "model_errors.transmission_scale=0.85",
  };
  return errors;
}

// The common settings of every chain run: the extended controller with its
// supervisor on, the clamps' threshold and hysteresis.
std::vector<std::string> chain_overrides(const std::vector<std::string>& extra, const std::string& error) {
  std::vector<std::string> o = {"control.controller=extended", "control.contact_mode=true",
                                "control.contact_threshold_N=10", "control.contact_hysteresis_N=1.5"};
  o.insert(o.end(), extra.begin(), extra.end());
  if (!error.empty()) o.push_back(error);
  return o;
}

void chain_window() {
  const char* free_motion[] = {"pick", "payload_lift", "inch_foot_inch"};
  const char* clamps[] = {"hand_clamp", "forearm_clamp"};
  std::vector<std::pair<fs::path, std::vector<std::string>>> runs;
  for (const std::string& error : chain_errors())
    for (const ChainDetector& detector : chain_detectors()) {
      for (const char* name : free_motion) runs.push_back({scenario_file(name), chain_overrides(detector.overrides, error)});
      for (const char* name : clamps) runs.push_back({scenario_file(name), chain_overrides(detector.overrides, error)});
    }
  const std::vector<Metrics> results = run_metrics(runs);
  std::printf("| model error | detector | false triggers: pick / payload_lift / inch_foot_inch | "
              "hand: detected after | hand: peak before | hand: held (of 140 N) | forearm: detected "
              "after | forearm: peak before | forearm: held (of 160 N) | meets the goal |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  std::size_t k = 0;
  for (const std::string& error : chain_errors()) {
    bool any = false;
    for (const ChainDetector& detector : chain_detectors()) {
      bool ok = true;
      int false_triggers[3];
      for (int f = 0; f < 3; ++f) {
        false_triggers[f] = results[k + f].detection.false_triggers;
        ok = ok && false_triggers[f] == 0;
      }
      const std::string hand = clamp_cells(results[k + 3], &ok);
      const std::string forearm = clamp_cells(results[k + 4], &ok);
      any = any || ok;
      std::printf("| %s | %s | %d / %d / %d | %s | %s | %s |\n", error_label(error).c_str(), detector.label,
                  false_triggers[0], false_triggers[1], false_triggers[2], hand.c_str(), forearm.c_str(),
                  ok ? "**yes**" : "no");
      k += 5;
    }
    if (!any) std::printf("| %s | **no detector meets the goal** | | | | | | | | |\n", error_label(error).c_str());
  }
}

void chain_reactions() {
  const std::vector<std::pair<std::string, fs::path>> scenarios = {
      {"hand_clamp", scenario_file("hand_clamp")},
      {"forearm_clamp", scenario_file("forearm_clamp")},
      {"upper_arm_slide", kRoot / "tests/data/scenarios/upper_arm_slide.json"}};
  const std::vector<std::string> errors = {"", "model_errors.transmission_scale=1.15",
                                           "model_errors.stiffness_scale=0.6"};
  const char* reactions[] = {"hold", "stop", "retreat"};
  std::vector<std::pair<fs::path, std::vector<std::string>>> runs;
  for (const auto& scenario : scenarios)
    for (const std::string& error : errors)
      for (const char* reaction : reactions)
        runs.push_back({scenario.second,
                        chain_overrides({"control.detector.kind=\"highpass\"",
                                         std::string("control.reaction.kind=\"") + reaction + "\""},
                                        error)});
  const std::vector<Metrics> results = run_metrics(runs);
  std::printf("\n| scenario | model error | reaction | detected after | peak before detection | "
              "largest force after detection | held (quasi-static) | re-contacts | contact-mode "
              "entries | verdict |\n|---|---|---|---|---|---|---|---|---|---|\n");
  std::size_t k = 0;
  for (const auto& scenario : scenarios)
    for (const std::string& error : errors)
      for (const char* reaction : reactions) {
        const Metrics& m = results[k++];
        const PhantomContact& c = m.safety.at(0);
        std::printf("| %s | %s | %s | %s | %.1f N | %.1f N | %.1f N | %zu | %d | %s |\n", scenario.first.c_str(),
                    error_label(error).c_str(), reaction, ms_or_never(m.detection.detection_delay_s).c_str(),
                    m.detection.peak_force_before_detection_N, m.detection.peak_force_after_detection_N,
                    c.quasi_static_force_N, c.recontacts.size(), m.detection.contact_mode_entries,
                    m.pass ? "pass" : "fail");
      }
}

void power_force_limiting() {
  // 1. The shipped phantom scenarios, first impact and worst re-contact.
  const char* phantom_scenarios[] = {"hand_clamp", "forearm_strike", "head_impact", "chest_strike"};
  std::vector<std::pair<fs::path, std::vector<std::string>>> shipped;
  for (const char* name : phantom_scenarios)
    for (const char* kind : {"basic", "extended"}) shipped.push_back({scenario_file(name), controller(kind)});
  const std::vector<Result> shipped_runs = run_all(shipped);
  std::printf("\n| scenario | controller | region, kind | contact | at | normal speed | m_R | predicted | "
              "measured | error | re-contacts | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 0; i < shipped_runs.size(); ++i) {
    const Result& r = shipped_runs[i];
    const PhantomContact& c = r.metrics.safety.at(0);
    const char* kind = i % 2 == 0 ? "basic, no contact mode" : "extended";
    std::printf("| %s | %s | %s, %s | first impact | %s %zu | %s |\n", r.metrics.scenario.c_str(), kind,
                c.body_region.c_str(), c.kind.c_str(), event_cells(c.first_impact).c_str(), c.recontacts.size(),
                c.pass ? "pass" : "**fail**");
    if (c.worst_recontact >= 0)
      std::printf("| | | | worst re-contact (%d of %zu) | %s | |\n", c.worst_recontact + 1, c.recontacts.size(),
                  event_cells(c.recontacts[static_cast<std::size_t>(c.worst_recontact)]).c_str());
  }

  // 2. m_R against the mass the measured peak implies, over regions and
  // speeds, at the default physics step and at a quarter of it.
  struct Case { const char* region; double sweep_s; };
  const Case cases[] = {{"neck", 0.8}, {"neck", 1.5}, {"neck", 2.8}, {"skull_forehead", 0.8},
                        {"skull_forehead", 1.5}, {"skull_forehead", 2.8}, {"chest", 0.8}, {"chest", 1.5},
                        {"chest", 2.8}};
  std::vector<std::pair<fs::path, std::vector<std::string>>> grid;
  for (const int substeps : {8, 32})
    for (const Case& c : cases)
      grid.push_back({scenario_file("head_impact"),
                      {"physics.substeps=" + std::to_string(substeps), std::string("world.phantoms.0.region=") + c.region,
                       "trajectory.waypoints.1.duration_s=" + printf_string("%.1f", c.sweep_s),
                       "duration_s=" + printf_string("%.1f", 1.8 + c.sweep_s + 0.2)}});
  const std::vector<Result> grid_runs = run_all(grid);
  std::printf("\n| physics step | region | sweep | normal speed | m_R (model) | m_R implied by F/v | error | "
              "predicted v sqrt(mu k) | measured | error | (pi/4) omega dt |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 0; i < grid_runs.size(); ++i) {
    const Case& c = cases[i % std::size(cases)];
    const Scenario& s = grid_runs[i].session->scenario();
    const ContactEvent& e = grid_runs[i].metrics.safety.at(0).first_impact;
    const double dt = s.control_period_s / s.substeps;
    const double omega = std::sqrt(s.phantoms.at(0).stiffness_N_per_m / e.reduced_mass_kg);
    std::printf("| %.1f us | %s | %.1f s | %.3f m/s | %.3f kg | %.3f kg | %+.1f %% | %.1f N | %.1f N | %+.1f %% | %.1f %% |\n",
                1e6 * dt, c.region, c.sweep_s, e.normal_speed_m_per_s, e.arm_effective_mass_kg, e.implied_arm_mass_kg,
                100.0 * (e.implied_arm_mass_kg / e.arm_effective_mass_kg - 1.0), e.predicted_force_N, e.peak_force_N,
                100.0 * e.prediction_error, 100.0 * 0.25 * 3.14159265358979 * omega * dt);
  }

  // 3. Permissible speeds: each shipped phantom for the arm's m_R at its first
  // impact; every region for the m_R of the sweep's contact pose.
  std::printf("\n| scenario | phantom | region, kind | m_R at the first impact | v_max (force) | v_max (pressure x area) | "
              "binds | first impact speed |\n|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 1; i < shipped_runs.size(); i += 2) {
    const Result& r = shipped_runs[i];
    const PhantomContact& c = r.metrics.safety.at(0);
    const PhantomSpec& spec = r.session->scenario().phantoms.at(0);
    std::printf("| %s | %s | %s, %s | %.3f kg | %.3f m/s | %.3f m/s (%.0f cm2) | %s | %.3f m/s |\n",
                r.metrics.scenario.c_str(), c.name.c_str(), c.body_region.c_str(), c.kind.c_str(),
                c.first_impact.arm_effective_mass_kg, c.permissible.v_max_force_m_per_s,
                c.permissible.v_max_pressure_m_per_s, spec.contact_area_cm2,
                c.permissible.pressure_binds ? "pressure" : "force", c.first_impact.normal_speed_m_per_s);
  }
  const double m_R = shipped_runs[5].metrics.safety.at(0).first_impact.arm_effective_mass_kg;  // head_impact, extended
  std::printf("\nFor the arm's %.2f kg at the gripper in the sweep of head_impact (force limits only):\n\n"
              "| region | transient limit | m_H | k | v_max, free | v_max, clamped (m_H -> infinity) |\n"
              "|---|---|---|---|---|---|\n",
              m_R);
  for (const BodyRegion& region : iso_ts_15066().regions) {
    const PermissibleSpeed free_part = permissible_speed(region, false, m_R, 0.0);
    const PermissibleSpeed clamped = permissible_speed(region, true, m_R, 0.0);
    std::printf("| %s | %.0f N%s | %.1f kg | %.0f N/mm | %.3f m/s | %.3f m/s |\n", region.name.c_str(),
                region.transient_force_N(), region.transient_allowed ? "" : " (no 2x)", region.effective_mass_kg,
                region.spring_constant_N_per_m / 1e3, free_part.v_max_m_per_s, clamped.v_max_m_per_s);
  }

  // 4. The speed limit.
  std::vector<std::pair<fs::path, std::vector<std::string>>> limited;
  for (const char* name : {"head_impact", "forearm_strike", "chest_strike"})
    for (const char* kind : {"basic", "extended"})
      for (const bool on : {false, true}) {
        std::vector<std::string> o = controller(kind);
        o.push_back("duration_s=6");
        if (on) o.push_back("safety.speed_limit.enabled=true");
        limited.push_back({scenario_file(name), o});
      }
  const std::vector<Result> limited_runs = run_all(limited);
  std::printf("\n| scenario | controller | speed limit | sweep rate | first impact speed | v_max | first impact peak "
              "(predicted) | worst re-contact | verdict | execution time |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 0; i < limited_runs.size(); ++i) {
    const Result& r = limited_runs[i];
    const PhantomContact& c = r.metrics.safety.at(0);
    const bool on = i % 2 == 1;
    const double base = limited_runs[i - (on ? 1 : 0)].metrics.execution_time_s;
    const std::vector<double>& rates = r.metrics.speed_limit.segment_rates;
    std::printf("| %s | %s | %s | %s | %.3f m/s | %.3f m/s | %.1f N (%.1f N) | %s | %s | %.3f s%s |\n",
                r.metrics.scenario.c_str(), (i / 2) % 2 == 0 ? "basic" : "extended", on ? "on" : "off",
                on && !rates.empty() ? printf_string("%.2f", rates.back()).c_str() : "1",
                c.first_impact.normal_speed_m_per_s, c.permissible.v_max_m_per_s, c.first_impact.peak_force_N,
                c.first_impact.predicted_force_N,
                c.worst_recontact >= 0
                    ? printf_string("%.1f N (%zu)", c.recontacts[static_cast<std::size_t>(c.worst_recontact)].peak_force_N,
                                    c.recontacts.size()).c_str()
                    : "none",
                c.pass ? "pass" : "**fail**", r.metrics.execution_time_s,
                on ? printf_string(" (+%.3f s)", r.metrics.execution_time_s - base).c_str() : "");
  }
}

}  // namespace
}  // namespace seabed

int main(int argc, char** argv) {
  std::filesystem::path docs = seabed::kRoot / "docs";
  // --only chain: the safety chain's tables alone; --only iso: all the others.
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--docs" && i + 1 < argc) {
      docs = argv[++i];
    } else if (arg == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "seabed_safety_figures: unknown argument '%s'; expected --docs DIR or --only chain|iso\n",
                   arg.c_str());
      return 2;
    }
  }
  if (!only.empty() && only != "chain" && only != "iso") {
    std::fprintf(stderr, "seabed_safety_figures: --only takes chain or iso, got '%s'\n", only.c_str());
    return 2;
  }
  try {
    if (only != "chain") {
      seabed::scenarios_table();
      seabed::threshold_window(docs);
      seabed::elasticity();
      seabed::power_force_limiting();
    }
    if (only != "iso") {
      seabed::chain_window();
      seabed::chain_reactions();
    }
  } catch (const seabed::InputError& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
  return 0;
}
