// The safety figures' generator (tools/safety_figures.cc): its judging and
// printing (tools/safety_figures.h) on hand-built metrics, and its command
// line, whose bad arguments are refused before anything runs. The tables
// themselves take many minutes of scenarios and go into docs/safety.md.
#include "tools/safety_figures.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/tools/tool_runner.h"

namespace seabed::safety_figures {
namespace {

const std::filesystem::path kSafetyFigures =
    std::filesystem::path(SEABED_BINARY_ROOT) / "tools/seabed_safety_figures";

TEST(SafetyFiguresCells, TimesInMillisecondsOrNever) {
  EXPECT_EQ(ms_or_never(0.0123), "12 ms");
  EXPECT_EQ(ms_or_never(0.0), "0 ms");
  EXPECT_EQ(ms_or_never(-1.0), "never");
}

TEST(SafetyFiguresCells, ModelErrorsAreNamedWithoutTheirSection) {
  EXPECT_EQ(error_label(""), "none");
  EXPECT_EQ(error_label("model_errors.gravity_scale=1.3"), "gravity_scale 1.3");
  EXPECT_EQ(error_label("model_errors.motor_offset_deg=-5"), "motor_offset_deg -5");
}

TEST(SafetyFiguresCells, AContactEventWithoutAnArmMassShowsOnlyItsStartAndPeak) {
  ContactEvent e;
  e.start_s = 1.2344;
  e.peak_force_N = 87.06;
  e.normal_speed_m_per_s = 0.25;
  EXPECT_EQ(event_cells(e), "1.234 s | - | - | - | 87.1 N | - |");
  e.arm_effective_mass_kg = 1.5;
  e.predicted_force_N = 80.0;
  e.prediction_error = 0.0882;
  EXPECT_EQ(event_cells(e), "1.234 s | 0.250 m/s | 1.500 kg | 80.0 N | 87.1 N | +8.8 % |");
  e.prediction_error = -0.1;
  EXPECT_EQ(event_cells(e), "1.234 s | 0.250 m/s | 1.500 kg | 80.0 N | 87.1 N | -10.0 % |");
}

struct ThresholdRun {
  DetectionMetrics lift, hand;
  PhantomContact clamp;
};

ThresholdRun feasible_run() {
  ThresholdRun r;
  r.lift.false_triggers = 0;
  r.hand.detection_delay_s = 0.012;
  r.clamp.pass = true;
  r.clamp.quasi_static_force_N = 40.0;
  return r;
}

TEST(SafetyFiguresThresholds, FeasibleOnlyWithNoFalseTriggerAQuickDetectionAPassAndALowerClamp) {
  constexpr double kUnheld_N = 90.0;
  ThresholdRun r = feasible_run();
  EXPECT_TRUE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));
  r.hand.detection_delay_s = 0.02;  // the bound itself is still in time
  EXPECT_TRUE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));

  r = feasible_run();
  r.lift.false_triggers = 1;
  EXPECT_FALSE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));
  r = feasible_run();
  r.hand.detection_delay_s = 0.021;
  EXPECT_FALSE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));
  r = feasible_run();
  r.hand.detection_delay_s = -1.0;  // never detected
  EXPECT_FALSE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));
  r = feasible_run();
  r.clamp.pass = false;
  EXPECT_FALSE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));
  r = feasible_run();
  r.clamp.quasi_static_force_N = kUnheld_N;  // contact mode holds no less than without it
  EXPECT_FALSE(threshold_feasible(r.lift, r.hand, r.clamp, kUnheld_N));
}

TEST(SafetyFiguresThresholds, NeighbouringFeasibleThresholdsShadeAsOneBand) {
  const std::vector<double> grid = {2, 4, 6, 8, 10, 12, 14};
  const std::vector<PlotBand> bands = feasible_bands(grid, {4, 6, 8, 12});
  ASSERT_EQ(bands.size(), 2u);
  EXPECT_DOUBLE_EQ(bands[0].x0, 3.6);
  EXPECT_DOUBLE_EQ(bands[0].x1, 8.4);
  EXPECT_DOUBLE_EQ(bands[1].x0, 11.6);
  EXPECT_DOUBLE_EQ(bands[1].x1, 12.4);
  EXPECT_EQ(bands[0].color, "rgba(44,160,44,0.25)");
  EXPECT_TRUE(feasible_bands(grid, {}).empty());
  EXPECT_EQ(feasible_bands(grid, grid).size(), 1u);
}

Metrics clamp_metrics(double delay_s, double held_N, double limit_N, bool pass) {
  Metrics m;
  m.detection.detection_delay_s = delay_s;
  m.detection.peak_force_before_detection_N = 12.34;
  PhantomContact c;
  c.quasi_static_force_N = held_N;
  c.quasi_static_limit_N = limit_N;
  c.pass = pass;
  m.safety.push_back(c);
  return m;
}

TEST(SafetyFiguresChain, AClampMeetsTheGoalWhenDetectedInTimeAndHeldUnderThirtyPercent) {
  bool ok = true;
  EXPECT_EQ(clamp_cells(clamp_metrics(0.008, 28.0, 140.0, true), &ok), "8 ms | 12.3 N | 28.0 N (20 %)");
  EXPECT_TRUE(ok);
  // Held at 30 % of the limit: too much; *ok stays cleared for what follows.
  EXPECT_EQ(clamp_cells(clamp_metrics(0.008, 42.0, 140.0, true), &ok), "8 ms | 12.3 N | 42.0 N (30 %)");
  EXPECT_FALSE(ok);
  clamp_cells(clamp_metrics(0.008, 28.0, 140.0, true), &ok);
  EXPECT_FALSE(ok);

  const Metrics late = clamp_metrics(0.03, 28.0, 140.0, true);
  EXPECT_FALSE(clamp_meets_goal(late.detection, late.safety[0]));
  const Metrics never = clamp_metrics(-1.0, 28.0, 140.0, true);
  EXPECT_FALSE(clamp_meets_goal(never.detection, never.safety[0]));
  const Metrics failed = clamp_metrics(0.008, 28.0, 140.0, false);
  EXPECT_FALSE(clamp_meets_goal(failed.detection, failed.safety[0]));
  bool never_ok = true;
  EXPECT_EQ(clamp_cells(never, &never_ok), "never | 12.3 N | 28.0 N (20 %)");
  EXPECT_FALSE(never_ok);
}

// The generator's exit status and what it printed (stdout stays empty: no
// table is begun before the arguments are checked).
testing::ToolExit run_safety_figures(const std::string& args) { return testing::run_tool(kSafetyFigures, args); }

TEST(SafetyFiguresCommandLine, RefusesUnknownArgumentsBeforeRunningAnything) {
  ASSERT_TRUE(std::filesystem::exists(kSafetyFigures)) << kSafetyFigures << " not found: build seabed_safety_figures";
  testing::ToolExit e = run_safety_figures("--colour");
  EXPECT_EQ(e.status, 2);
  EXPECT_EQ(e.out,
            "seabed_safety_figures: unknown argument '--colour'; expected --docs DIR or --only chain|iso\n");
  // --docs without its folder is unknown too.
  e = run_safety_figures("--docs");
  EXPECT_EQ(e.status, 2);
  EXPECT_EQ(e.out, "seabed_safety_figures: unknown argument '--docs'; expected --docs DIR or --only chain|iso\n");
}

TEST(SafetyFiguresCommandLine, OnlyTakesChainOrIso) {
  ASSERT_TRUE(std::filesystem::exists(kSafetyFigures)) << kSafetyFigures << " not found: build seabed_safety_figures";
  const testing::ToolExit e = run_safety_figures("--only tables");
  EXPECT_EQ(e.status, 2);
  EXPECT_EQ(e.out, "seabed_safety_figures: --only takes chain or iso, got 'tables'\n");
}

}  // namespace
}  // namespace seabed::safety_figures
