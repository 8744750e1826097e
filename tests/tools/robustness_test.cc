// The Monte Carlo robustness study of docs/paper-reproduction.md
// (tools/robustness.h): its samples lie inside the ranges the page states,
// a run passes or fails against claim 4's criteria, the tally counts each
// criterion and finds the worst samples, and a row of the table reads as the
// page has it; on hand-built metrics, without running the study.
#include "tools/robustness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace seabed {
namespace {

// A run that meets every criterion: RMS at the nominal's, 1 mm final error,
// 0.1 mm swing, finished.
RobustnessOutcome passing() {
  RobustnessOutcome r;
  r.rms_ratio = 1.0;
  r.final_m = 0.001;
  r.pp_m = 0.0001;
  r.finished = true;
  r.diverged = false;
  r.pass = robustness_pass(r);
  return r;
}

TEST(RobustnessSamples, EverySampleOfTheShippedSweepLiesInsideThePaperRanges) {
  const SweepSpec spec =
      load_sweep(std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/sweeps/robustness.json");
  // The page: "a motor offset per joint in [-20, 20] deg, gravity and
  // stiffness scales in [0.5, 2] and the n_t scale in [0.8, 1.2]".
  ASSERT_EQ(spec.parameters.size(), 7u);
  ASSERT_EQ(spec.values.size(), 200u);
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    const std::string& name = spec.parameters[p];
    SCOPED_TRACE(name);
    double lo = 0.0, hi = 0.0;
    if (name.rfind("model_errors.motor_offset_deg.", 0) == 0) {
      lo = -20.0, hi = 20.0;
    } else if (name == "model_errors.gravity_scale" || name == "model_errors.stiffness_scale") {
      lo = 0.5, hi = 2.0;
    } else if (name == "model_errors.transmission_scale") {
      lo = 0.8, hi = 1.2;
    } else {
      ADD_FAILURE() << "a parameter the page does not describe";
      continue;
    }
    double least = std::numeric_limits<double>::infinity(), most = -least;
    for (const auto& sample : spec.values) {
      const double v = sample[p].get<double>();
      EXPECT_GE(v, lo);
      EXPECT_LE(v, hi);
      least = std::min(least, v);
      most = std::max(most, v);
    }
    // 200 uniform samples spread over the range: none of its quarters at
    // either end is empty (a chance of 200 x 0.75^200 against).
    EXPECT_LT(least, lo + 0.25 * (hi - lo));
    EXPECT_GT(most, hi - 0.25 * (hi - lo));
  }
}

TEST(RobustnessCriteria, AnOutcomeIsMeasuredAgainstTheNominalRun) {
  Metrics m;
  m.joint_error_rms_rad = {0.03, 0.04, 0.0, 0.0};  // norm 0.05
  m.cartesian_error_final_m = 0.002;
  m.steady_state.cartesian_error_pp_m = 0.0005;
  m.steady_state.trajectory_finished = true;
  RobustnessOutcome r = robustness_outcome(m, 0.04);
  EXPECT_NEAR(r.rms_ratio, 1.25, 1e-12);
  EXPECT_DOUBLE_EQ(r.final_m, 0.002);
  EXPECT_DOUBLE_EQ(r.pp_m, 0.0005);
  EXPECT_TRUE(r.finished);
  EXPECT_FALSE(r.diverged);
  EXPECT_TRUE(r.pass);
  m.diverged = "joint 2 beyond its limit";
  r = robustness_outcome(m, 0.04);
  EXPECT_TRUE(r.diverged);
  EXPECT_FALSE(r.pass);
}

TEST(RobustnessCriteria, ARunFailsOnEachOfClaimFoursCriteriaAlone) {
  EXPECT_TRUE(passing().pass);
  const auto fails = [](auto change) {
    RobustnessOutcome r = passing();
    change(r);
    return !robustness_pass(r);
  };
  // The RMS band is open at both ends: 0.8x and 1.5x fail.
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.rms_ratio = 0.8; }));
  EXPECT_FALSE(fails([](RobustnessOutcome& r) { r.rms_ratio = 0.81; }));
  EXPECT_FALSE(fails([](RobustnessOutcome& r) { r.rms_ratio = 1.49; }));
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.rms_ratio = 1.5; }));
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.rms_ratio = std::nan(""); }));
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.final_m = 0.005; }));
  EXPECT_FALSE(fails([](RobustnessOutcome& r) { r.final_m = 0.0049; }));
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.pp_m = 0.001; }));
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.finished = false; }));
  EXPECT_TRUE(fails([](RobustnessOutcome& r) { r.diverged = true; }));
}

TEST(RobustnessTallies, CountEachCriterionAndFindTheWorstSamples) {
  std::vector<RobustnessOutcome> runs(5, passing());
  runs[1].rms_ratio = 1.6;  // RMS only
  runs[2].final_m = 0.006;  // final error and swing
  runs[2].pp_m = 0.003;
  runs[3].rms_ratio = 0.5;  // farther from 1 than 1.6 (|ln 0.5| > |ln 1.6|)
  runs[4].finished = false;
  for (RobustnessOutcome& r : runs) r.pass = robustness_pass(r);
  const RobustnessTally t = tally_outcomes(runs);
  EXPECT_EQ(t.pass, 1);
  EXPECT_EQ(t.rms, 2);
  EXPECT_EQ(t.final, 1);
  EXPECT_EQ(t.swing, 1);
  EXPECT_EQ(t.unfinished, 1);
  EXPECT_EQ(t.worst_swing, 2u);
  EXPECT_EQ(t.worst_rms, 3u);
  // Of equals the first; with no run at all, sample 0 and nothing counted.
  const RobustnessTally same = tally_outcomes(std::vector<RobustnessOutcome>(3, passing()));
  EXPECT_EQ(same.pass, 3);
  EXPECT_EQ(same.worst_swing, 0u);
  EXPECT_EQ(same.worst_rms, 0u);
  const RobustnessTally none = tally_outcomes({});
  EXPECT_EQ(none.pass, 0);
  EXPECT_EQ(none.worst_swing, 0u);
}

SweepSpec two_sample_spec() {
  SweepSpec spec;
  spec.parameters = {"model_errors.gravity_scale", "model_errors.motor_offset_deg.1", "duration_s"};
  spec.values = {{1.23456, -12.5, 8}, {0.5, 19.99, 16}};
  return spec;
}

TEST(RobustnessTable, ASampleIsNamedByItsValuesWithoutTheModelErrorsPrefix) {
  const SweepSpec spec = two_sample_spec();
  EXPECT_EQ(robustness_sample_text(spec, 0), "gravity_scale 1.23, motor_offset_deg.1 -12.5, duration_s 8");
  EXPECT_EQ(robustness_sample_text(spec, 1), "gravity_scale 0.5, motor_offset_deg.1 20, duration_s 16");
}

TEST(RobustnessTable, ARowGivesThePassRateTheCountsAndTheWorstSamples) {
  const SweepSpec spec = two_sample_spec();
  std::vector<RobustnessOutcome> runs(2, passing());
  runs[1].pp_m = 0.00234;
  runs[1].rms_ratio = 1.7;
  runs[1].pass = robustness_pass(runs[1]);
  EXPECT_EQ(robustness_table_row("pick", "extended, breakaway", runs, spec),
            "| pick | extended, breakaway | **50.0 %** | 1 | 0 | 1 | 0 | 2.34 mm (gravity_scale 0.5, "
            "motor_offset_deg.1 20, duration_s 16) | 1.70x (gravity_scale 0.5, motor_offset_deg.1 20, "
            "duration_s 16) |\n");
}

}  // namespace
}  // namespace seabed
