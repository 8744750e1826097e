#include "app/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "app/session.h"

namespace seabed {
namespace {

Expectation expect(const std::string& metric, const std::string& op, double value) {
  return {metric, op, value, metric + " " + comparison_symbol(op) + " " + std::to_string(value)};
}

TEST(Expectations, CompareABooleanMetricAsOneOrZero) {
  Metrics m;
  PhantomContact hand;
  hand.body_region = "hand";
  hand.pass = true;
  PhantomContact head;
  head.body_region = "skull_forehead";
  head.pass = false;
  m.safety = {hand, head};
  const auto results = evaluate_expectations(
      {expect("safety.0.pass", "ge", 1), expect("safety.1.pass", "ge", 1)}, m.to_json());
  ASSERT_EQ(results.size(), 2u);
  EXPECT_TRUE(results[0].found);
  EXPECT_EQ(results[0].measured, 1.0);
  EXPECT_TRUE(results[0].pass);
  EXPECT_TRUE(results[1].found);
  EXPECT_EQ(results[1].measured, 0.0);
  EXPECT_FALSE(results[1].pass);
}

TEST(Expectations, ReachSafetyAndDetectionFiguresByTheirPaths) {
  Metrics m;
  PhantomContact c;
  c.peak_force_N = 47.0;
  m.safety = {c};
  m.detection.detection_delay_s = 0.007;
  check_expectations({expect("safety.0.peak_force_N", "lt", 140),
                      expect("detection.detection_delay_s", "le", 0.005)},
                     &m);
  EXPECT_FALSE(m.pass);
  ASSERT_EQ(m.failed_expectations.size(), 1u);
  EXPECT_NE(m.failed_expectations[0].find("detection.detection_delay_s"), std::string::npos);
}

// A 2 Hz oscillation of amplitude A on joint 2 (and on the tool's y) after
// the trajectory ended at 3 s, sampled at 1 kHz for 5 s and ending at a zero
// crossing: the final error is near zero; the steady state's peak-to-peak is
// 2 A, and the run gets the warning once 2 A passes 1 mm.
std::vector<Sample> ringing_run(double amplitude) {
  std::vector<Sample> samples;
  for (int k = 0; k <= 5000; ++k) {
    Sample s;
    s.t_s = 1e-3 * k;
    s.q_rad = JointVector::Zero(4);
    s.q_d_rad = JointVector::Zero(4);
    const double e = amplitude * std::sin(2.0 * std::numbers::pi * 2.0 * s.t_s);
    s.q_d_rad(1) = e;
    s.tool_d_m = Eigen::Vector3d(0.4, e, 0.1);
    s.tool_m = Eigen::Vector3d(0.4, 0.0, 0.1);
    s.trajectory_finished = s.t_s >= 3.0;
    samples.push_back(s);
  }
  return samples;
}

TEST(SteadyState, GivesThePeakToPeakOverTheLastSecondWhereTheFinalErrorSamplesAZeroCrossing) {
  Metrics m;
  compute_sample_metrics(ringing_run(0.002), 1e-3, &m);
  EXPECT_LT(m.joint_error_final_rad[1], 1e-12);
  EXPECT_DOUBLE_EQ(m.steady_state.window_s, 1.0);
  EXPECT_DOUBLE_EQ(m.steady_state.from_s, 4.0);
  EXPECT_TRUE(m.steady_state.trajectory_finished);
  ASSERT_EQ(m.steady_state.joint_error_pp_rad.size(), 4u);
  EXPECT_NEAR(m.steady_state.joint_error_pp_rad[1], 0.004, 1e-9);  // two full periods in the window
  EXPECT_EQ(m.steady_state.joint_error_pp_rad[0], 0.0);
  EXPECT_NEAR(m.steady_state.cartesian_error_pp_m, 0.004, 1e-9);
  apply_verdict_rules(&m);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("still oscillating"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("joint 2"), std::string::npos) << m.warnings[0];
  EXPECT_TRUE(m.pass);  // a warning, not a failed rule
}

TEST(SteadyState, WarnsNeitherUnderTheMillimetreNorWhileTheTrajectoryRuns) {
  Metrics quiet;
  compute_sample_metrics(ringing_run(0.0004), 1e-3, &quiet);
  apply_verdict_rules(&quiet);
  EXPECT_NEAR(quiet.steady_state.cartesian_error_pp_m, 0.0008, 1e-9);
  EXPECT_TRUE(quiet.warnings.empty());

  std::vector<Sample> moving = ringing_run(0.002);
  for (Sample& s : moving) s.trajectory_finished = false;
  Metrics m;
  compute_sample_metrics(moving, 1e-3, &m);
  apply_verdict_rules(&m);
  EXPECT_FALSE(m.steady_state.trajectory_finished);
  EXPECT_NEAR(m.steady_state.cartesian_error_pp_m, 0.004, 1e-9);
  EXPECT_TRUE(m.warnings.empty());
}

}  // namespace
}  // namespace seabed
