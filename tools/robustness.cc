#include "robustness.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "app/scenario_loader.h"
#include "app/session.h"
#include "app/sweep.h"
#include "app/text_format.h"
#include "svg_plot.h"

namespace seabed {
namespace {

struct Scene {
  const char* name;
  const char* duration;  // long enough to settle: the steady window ends >= 2.5 s after the trajectory
};
constexpr Scene kScenes[] = {{"pick", "duration_s=8"}, {"inch_foot_inch", "duration_s=16"}};

struct Setup {
  const char* label;
  const char* controller;
  bool settle;  // friction_compensation breakaway and bumpless_start
};
constexpr Setup kSetups[] = {{"basic, paper", "basic", false},
                             {"extended, paper", "extended", false},
                             {"basic, breakaway", "basic", true},
                             {"extended, breakaway", "extended", true}};

std::vector<std::string> setup_overrides(const Scene& scene, const Setup& setup) {
  std::vector<std::string> o = {scene.duration, std::string("control.controller=\"") + setup.controller + "\"",
                                "control.contact_mode=false"};
  if (setup.settle) {
    o.push_back("control.friction_compensation=\"breakaway\"");
    o.push_back("control.bumpless_start=true");
  }
  return o;
}

Metrics run(const Scene& scene, std::vector<std::string> overrides) {
  const std::filesystem::path file =
      std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios" / (std::string(scene.name) + ".json");
  Session session(load_scenario(file, overrides));
  return session.run();
}

}  // namespace

RobustnessOutcome robustness_outcome(const Metrics& m, double nominal_rms_rad) {
  RobustnessOutcome r;
  r.rms_ratio = joint_norm(m.joint_error_rms_rad) / nominal_rms_rad;
  r.final_m = m.cartesian_error_final_m;
  r.pp_m = m.steady_state.cartesian_error_pp_m;
  r.finished = m.steady_state.trajectory_finished;
  r.diverged = !m.diverged.empty();
  r.pass = robustness_pass(r);
  return r;
}

bool rms_ratio_in_band(double ratio) { return ratio > 0.8 && ratio < 1.5; }

bool robustness_pass(const RobustnessOutcome& r) {
  // Claim 4's criteria (RMS within 0.8x..1.5x nominal, final < 5 mm),
  // no limit cycle (< 1 mm peak-to-peak over the last second), and the
  // trajectory done before that second.
  return !r.diverged && r.finished && rms_ratio_in_band(r.rms_ratio) && r.final_m < 0.005 && r.pp_m < 0.001;
}

RobustnessTally tally_outcomes(const std::vector<RobustnessOutcome>& runs) {
  RobustnessTally t;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const RobustnessOutcome& r = runs[k];
    t.pass += r.pass;
    t.rms += !rms_ratio_in_band(r.rms_ratio);
    t.final += !(r.final_m < 0.005);
    t.swing += !(r.pp_m < 0.001);
    t.unfinished += !r.finished || r.diverged;
    if (r.pp_m > runs[t.worst_swing].pp_m) t.worst_swing = k;
    if (std::abs(std::log(r.rms_ratio)) > std::abs(std::log(runs[t.worst_rms].rms_ratio))) t.worst_rms = k;
  }
  return t;
}

std::string robustness_sample_text(const SweepSpec& spec, std::size_t k) {
  std::string s;
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    std::string name = spec.parameters[p];
    if (name.rfind("model_errors.", 0) == 0) name = name.substr(13);
    s += (s.empty() ? "" : ", ") + name + " " + printf_string("%.3g", spec.values[k][p].get<double>());
  }
  return s;
}

std::string robustness_table_row(const std::string& scene, const std::string& setup,
                                 const std::vector<RobustnessOutcome>& runs, const SweepSpec& spec) {
  const RobustnessTally t = tally_outcomes(runs);
  const RobustnessOutcome& ws = runs.at(t.worst_swing);
  const RobustnessOutcome& wr = runs.at(t.worst_rms);
  std::ostringstream row;
  row << "| " << scene << " | " << setup << " | **"
      << printf_string("%.1f %%", 100.0 * t.pass / static_cast<double>(runs.size())) << "** | " << t.rms << " | "
      << t.final << " | " << t.swing << " | " << t.unfinished << " | " << printf_string("%.2f mm", 1e3 * ws.pp_m)
      << " (" << robustness_sample_text(spec, t.worst_swing) << ") | " << printf_string("%.2fx", wr.rms_ratio)
      << " (" << robustness_sample_text(spec, t.worst_rms) << ") |\n";
  return row.str();
}

std::string robustness_study(const std::filesystem::path& sweep_file, const std::filesystem::path& figure) {
  const SweepSpec spec = load_sweep(sweep_file);
  const std::size_t count = spec.values.size();
  constexpr std::size_t kScenes_n = std::size(kScenes), kSetups_n = std::size(kSetups);
  // Nominal runs: the reference of the RMS ratio, per scene and setup.
  double nominal_rms[kScenes_n][kSetups_n];
  for (std::size_t s = 0; s < kScenes_n; ++s)
    for (std::size_t u = 0; u < kSetups_n; ++u) {
      std::vector<std::string> o = spec.overrides;
      const std::vector<std::string> more = setup_overrides(kScenes[s], kSetups[u]);
      o.insert(o.end(), more.begin(), more.end());
      nominal_rms[s][u] = joint_norm(run(kScenes[s], o).joint_error_rms_rad);
    }
  // Every sample on every scene and setup, over the machine's cores.
  std::vector<RobustnessOutcome> outcomes(count * kScenes_n * kSetups_n);
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::string error;
  const auto worker = [&] {
    for (std::size_t job = next++; job < outcomes.size(); job = next++) {
      const std::size_t k = job / (kScenes_n * kSetups_n);
      const std::size_t s = job / kSetups_n % kScenes_n, u = job % kSetups_n;
      try {
        std::vector<std::string> o = sweep_run_overrides(spec, k);
        const std::vector<std::string> more = setup_overrides(kScenes[s], kSetups[u]);
        o.insert(o.end(), more.begin(), more.end());
        outcomes[job] = robustness_outcome(run(kScenes[s], o), nominal_rms[s][u]);
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        error = e.what();
      }
      if (job % 50 == 0) std::fprintf(stderr, "r");
    }
  };
  std::vector<std::thread> workers;
  const unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  for (unsigned j = 0; j < jobs; ++j) workers.emplace_back(worker);
  for (std::thread& w : workers) w.join();
  if (!error.empty()) throw std::runtime_error("robustness study: " + error);

  std::ostringstream md;
  md << "## Robustness: " << count << " random combinations of the four model errors\n\n"
     << "Generated with the rest of this page from `" << sweep_file.filename().string()
     << "` (`assets/sweeps/`, seed and ranges there; `seabed sweep` runs its pick part alone): each sample "
        "draws a motor offset per joint in [-20, 20] deg, gravity and stiffness scales in [0.5, 2] and the "
        "n_t scale in [0.8, 1.2], the paper's ranges, all four at once. Every sample runs on pick (8 s) and "
        "inch_foot_inch (16 s), contact mode off, with both controllers as the paper has them and with the "
        "settling options (`control.friction_compensation` \"breakaway\" and `control.bumpless_start`, "
        "docs/controllers.md). A run passes when it meets claim 4's criteria (RMS joint error within "
        "0.8x..1.5x the nominal run of the same setup, final Cartesian error < 5 mm), its trajectory has "
        "ended before the last second, and the Cartesian error swings < 1 mm peak-to-peak over that "
        "second (`steady_state`, no limit cycle or ringing).\n\n"
     << "| scenario | controller, compensation | pass | RMS outside 0.8x..1.5x | final >= 5 mm | "
        "swing >= 1 mm | not finished | worst swing | worst RMS ratio |\n|---|---|---|---|---|---|---|---|---|\n";
  Plot plot;
  plot.title = "pick: Cartesian swing over the last second, " + std::to_string(count) + " samples sorted";
  plot.x_label = "share of samples";
  plot.y_label = "log10 swing [mm]";
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"};
  for (std::size_t s = 0; s < kScenes_n; ++s)
    for (std::size_t u = 0; u < kSetups_n; ++u) {
      std::vector<RobustnessOutcome> runs;  // of this scene and setup, one per sample
      std::vector<double> swings;
      for (std::size_t k = 0; k < count; ++k) {
        runs.push_back(outcomes[(k * kScenes_n + s) * kSetups_n + u]);
        swings.push_back(1e3 * runs.back().pp_m);
      }
      md << robustness_table_row(kScenes[s].name, kSetups[u].label, runs, spec);
      std::sort(swings.begin(), swings.end());
      PlotSeries series{kSetups[u].label, colors[u], {}, {}};
      for (std::size_t k = 0; k < swings.size(); ++k) {
        series.x.push_back((static_cast<double>(k) + 0.5) / static_cast<double>(swings.size()));
        series.y.push_back(std::log10(std::max(swings[k], 1e-3)));
      }
      if (s == 0) plot.series.push_back(series);
    }
  std::ofstream(figure) << plot.svg();
  md << "\nThe columns after the pass rate count the failing runs by criterion (a run may fail several). "
        "The plot shows pick: the swing of every sample, sorted; 0 on its axis is 1 mm.\n\n"
        "Reading the table. The goal of issue 12, 95 % for the extended controller, is not reached, with "
        "either structure. With the paper's structure most samples fail on the swing: the stick-slip cycle and "
        "the ringing link of docs/controllers.md (\"Settling\"). With the settling options the swing column "
        "shows what the options fix, and the RMS criterion is what remains. Claim 4's band of 0.8x..1.5x was "
        "set for one error at a time. Four errors at once, a motor offset of up to 20 deg on every joint among "
        "them, lengthen the start-up transient while the filters and the observer take the offsets up. The "
        "basic controller fails every sample on its final error: offsets and gravity errors leave static errors "
        "larger than 5 mm, and its integral acts only within 1 cm. On inch_foot_inch, a run whose 1 mm stop "
        "gates have not all opened by 15 s has not finished and fails.\n\n"
     << "![robustness](figures/" << figure.filename().string() << ")\n\n";
  return md.str();
}

}  // namespace seabed
