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

struct Outcome {
  double rms_ratio = 0.0;
  double final_m = 0.0;
  double pp_m = 0.0;
  bool finished = false;
  bool diverged = false;
  bool pass = false;
};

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

std::string sample_text(const SweepSpec& spec, std::size_t k) {
  std::string s;
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    std::string name = spec.parameters[p];
    if (name.rfind("model_errors.", 0) == 0) name = name.substr(13);
    s += (s.empty() ? "" : ", ") + name + " " + printf_string("%.3g", spec.values[k][p].get<double>());
  }
  return s;
}

}  // namespace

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
  std::vector<Outcome> outcomes(count * kScenes_n * kSetups_n);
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
        const Metrics m = run(kScenes[s], o);
        Outcome& r = outcomes[job];
        r.rms_ratio = joint_norm(m.joint_error_rms_rad) / nominal_rms[s][u];
        r.final_m = m.cartesian_error_final_m;
        r.pp_m = m.steady_state.cartesian_error_pp_m;
        r.finished = m.steady_state.trajectory_finished;
        r.diverged = !m.diverged.empty();
        // Claim 4's criteria (RMS within 0.8x..1.5x nominal, final < 5 mm),
        // no limit cycle (< 1 mm peak-to-peak over the last second), and the
        // trajectory done before that second.
        r.pass = !r.diverged && r.finished && r.rms_ratio > 0.8 && r.rms_ratio < 1.5 && r.final_m < 0.005 &&
                 r.pp_m < 0.001;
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
      int pass = 0, rms = 0, final = 0, swing = 0, unfinished = 0;
      std::size_t worst_swing = 0, worst_rms = 0;
      std::vector<double> swings;
      for (std::size_t k = 0; k < count; ++k) {
        const Outcome& r = outcomes[(k * kScenes_n + s) * kSetups_n + u];
        const Outcome& ws = outcomes[(worst_swing * kScenes_n + s) * kSetups_n + u];
        const Outcome& wr = outcomes[(worst_rms * kScenes_n + s) * kSetups_n + u];
        pass += r.pass;
        rms += !(r.rms_ratio > 0.8 && r.rms_ratio < 1.5);
        final += !(r.final_m < 0.005);
        swing += !(r.pp_m < 0.001);
        unfinished += !r.finished || r.diverged;
        if (r.pp_m > ws.pp_m) worst_swing = k;
        if (std::abs(std::log(r.rms_ratio)) > std::abs(std::log(wr.rms_ratio))) worst_rms = k;
        swings.push_back(1e3 * r.pp_m);
      }
      const Outcome& ws = outcomes[(worst_swing * kScenes_n + s) * kSetups_n + u];
      const Outcome& wr = outcomes[(worst_rms * kScenes_n + s) * kSetups_n + u];
      md << "| " << kScenes[s].name << " | " << kSetups[u].label << " | **"
         << printf_string("%.1f %%", 100.0 * pass / static_cast<double>(count)) << "** | " << rms << " | " << final
         << " | " << swing << " | " << unfinished << " | "
         << printf_string("%.2f mm", 1e3 * ws.pp_m) << " (" << sample_text(spec, worst_swing) << ") | "
         << printf_string("%.2fx", wr.rms_ratio) << " (" << sample_text(spec, worst_rms) << ") |\n";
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
