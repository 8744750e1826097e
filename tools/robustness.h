#pragma once
// The Monte Carlo robustness study of docs/paper-reproduction.md: the random
// model-error samples of a sweep file, each run on pick and inch_foot_inch
// with both controllers, with the paper's friction compensation and with the
// settling options; the pass rates against claim 4's criteria and a limit
// cycle check. Writes the plot to `figure`; returns the section's Markdown.
// The judging and the table's rows are apart from the runs, for
// tests/tools/robustness_test.cc.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "app/metrics.h"
#include "app/sweep.h"

namespace seabed {

std::string robustness_study(const std::filesystem::path& sweep_file, const std::filesystem::path& figure);

// One run of the study against the nominal run of its scene and setup.
struct RobustnessOutcome {
  double rms_ratio = 0.0;  // RMS joint error over the nominal run's
  double final_m = 0.0;    // final Cartesian error
  double pp_m = 0.0;       // Cartesian error peak-to-peak over the last second
  bool finished = false;   // the trajectory had ended before that second
  bool diverged = false;
  bool pass = false;       // robustness_pass
};

// The outcome of a run with metrics `m` whose nominal run's RMS joint error
// (joint_norm) is `nominal_rms_rad`.
RobustnessOutcome robustness_outcome(const Metrics& m, double nominal_rms_rad);

// Claim 4's RMS criterion: within 0.8x..1.5x the nominal run, both ends
// excluded (a NaN is outside).
bool rms_ratio_in_band(double ratio);

// A run passes when it meets claim 4's criteria (RMS in the band, final
// Cartesian error < 5 mm), has no limit cycle (< 1 mm peak-to-peak over the
// last second) and its trajectory was done before that second, undiverged.
bool robustness_pass(const RobustnessOutcome& r);

// The runs of one scene and setup, one per sample: how many pass, how many
// fail on each criterion (a run may fail several), and the samples with the
// largest swing and with the RMS ratio farthest from 1 (the first of equals;
// 0 when there are none).
struct RobustnessTally {
  int pass = 0, rms = 0, final = 0, swing = 0, unfinished = 0;
  std::size_t worst_swing = 0, worst_rms = 0;
};
RobustnessTally tally_outcomes(const std::vector<RobustnessOutcome>& runs);

// Sample k's values as "gravity_scale 1.23, ..." (3 significant digits,
// without "model_errors.").
std::string robustness_sample_text(const SweepSpec& spec, std::size_t k);

// The table's row of one scene and setup whose runs, one per sample of
// `spec`, are `runs`: the pass rate, the failures by criterion, the worst
// swing and the worst RMS ratio with their samples.
std::string robustness_table_row(const std::string& scene, const std::string& setup,
                                 const std::vector<RobustnessOutcome>& runs, const SweepSpec& spec);

}  // namespace seabed
