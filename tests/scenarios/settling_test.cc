// Settling after pushes and moves (docs/controllers.md, "Settling"): the
// paper's friction compensation leaves the extended controller in a
// stick-slip limit cycle after a push and both controllers ringing after the
// pick; with control.friction_compensation "breakaway" both settle.
//
// The pushes and model errors here are not the ones the breakaway
// compensation's D_q was chosen on (a 4 N push on link4 along y, one error at
// a time and the paper's four errors at +20 %): other links, directions and
// error combinations, each inside the paper's ranges.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "app/sweep.h"
#include "scenario_support.h"

namespace seabed {
namespace {

using testing::run_scenario;

// The largest peak-to-peak joint error over [from, to) of the samples, over
// the joints.
double worst_peak_to_peak(const std::vector<Sample>& samples, double from, double to, int* joint) {
  double worst = 0.0;
  const Eigen::Index n = samples.front().q_rad.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    double lo = 1e9, hi = -1e9;
    for (const Sample& s : samples) {
      if (s.t_s < from || s.t_s >= to) continue;
      const double e = s.q_d_rad(i) - s.q_rad(i);
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
    if (hi - lo > worst) {
      worst = hi - lo;
      *joint = static_cast<int>(i) + 1;
    }
  }
  return worst;
}

constexpr double kPushAt_s = 5.5;  // 1.2 s after the pick ended (4.3 s), the arm at rest
constexpr double kSettled_rad = 1e-3;

struct Push {
  const char* name;
  const char* disturbance;  // the JSON of one disturbance, at kPushAt_s for 50 ms
};

const Push kPushes[] = {
    {"link3_down_6N", R"({"body": "link3", "force_N": [0, 0, -6], "start_s": 5.5, "end_s": 5.55})"},
    {"link4_back_up_7N", R"({"body": "link4", "force_N": [-5, 0, 5], "start_s": 5.5, "end_s": 5.55})"},
    {"link3_sideways_8N", R"({"body": "link3", "force_N": [0, 8, 0], "start_s": 5.5, "end_s": 5.55})"},
};

struct Errors {
  const char* name;
  std::vector<std::string> overrides;
};

const Errors kErrors[] = {
    {"nominal", {}},
    {"nt_low", {"model_errors.transmission_scale=0.85"}},
    {"combined",
     {"model_errors.motor_offset_deg=-3", "model_errors.gravity_scale=0.8", "model_errors.stiffness_scale=1.3",
      "model_errors.transmission_scale=1.1"}},
};

std::vector<std::string> push_overrides(const Push& push, const Errors& errors, bool breakaway) {
  std::vector<std::string> o = {"duration_s=9.6", "control.contact_mode=false",
                                std::string("disturbances=[") + push.disturbance + "]"};
  if (breakaway) {
    o.push_back("control.friction_compensation=breakaway");
    o.push_back("control.bumpless_start=true");
  }
  o.insert(o.end(), errors.overrides.begin(), errors.overrides.end());
  return o;
}

class PushedAtRest : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(PushedAtRest, TheExtendedControllerWithTheBreakawayCompensationSettlesBelowOneMilliradianWithinThreeSeconds) {
  const Push& push = kPushes[std::get<0>(GetParam())];
  const Errors& errors = kErrors[std::get<1>(GetParam())];
  const auto run = run_scenario("pick", push_overrides(push, errors, true));
  int joint = 0;
  const double pp = worst_peak_to_peak(run.session->samples(), kPushAt_s + 3.0, kPushAt_s + 4.0, &joint);
  EXPECT_LT(pp, kSettled_rad) << push.name << ", " << errors.name << ": joint " << joint << " swings " << 1e3 * pp
                              << " mrad peak-to-peak 3-4 s after the push";
  // The push did move the arm: the test is not of a push too small to matter.
  const double during = worst_peak_to_peak(run.session->samples(), kPushAt_s, kPushAt_s + 1.0, &joint);
  EXPECT_GT(during, 10 * kSettled_rad) << push.name << ", " << errors.name;
}

INSTANTIATE_TEST_SUITE_P(Settling, PushedAtRest,
                         ::testing::Combine(::testing::Range(0, 3), ::testing::Range(0, 3)),
                         [](const ::testing::TestParamInfo<std::tuple<int, int>>& p) {
                           return std::string(kPushes[std::get<0>(p.param)].name) + "_" +
                                  kErrors[std::get<1>(p.param)].name;
                         });

TEST(Settling, ThePapersFrictionObserverLocksThePushIntoACycleThatDoesNotDecay) {
  // The same push with the paper's compensation: the cycle of issue 12 (the
  // reason for the option). A second later it is as large as before.
  const auto run = run_scenario("pick", push_overrides(kPushes[0], kErrors[0], false));
  int joint = 0;
  const double late = worst_peak_to_peak(run.session->samples(), kPushAt_s + 3.0, kPushAt_s + 4.0, &joint);
  int joint_before = 0;
  const double before = worst_peak_to_peak(run.session->samples(), kPushAt_s + 2.0, kPushAt_s + 3.0, &joint_before);
  EXPECT_GT(late, 5 * kSettled_rad) << "joint " << joint;
  EXPECT_GT(late, 0.8 * before) << "joint " << joint << ": it decays";
}

class AfterThePick : public ::testing::TestWithParam<const char*> {};

TEST_P(AfterThePick, BothControllersWithTheBreakawayCompensationSettleWithinTwoSecondsOfTheEnd) {
  const std::string controller = GetParam();
  const auto run = run_scenario("pick", {"duration_s=8", "control.controller=" + controller,
                                         "control.friction_compensation=breakaway", "control.bumpless_start=true"});
  const double end = run.metrics.execution_time_s;
  ASSERT_GT(end, 0.0);
  int joint = 0;
  const double pp = worst_peak_to_peak(run.session->samples(), end + 2.0, end + 3.0, &joint);
  EXPECT_LT(pp, kSettled_rad) << controller << ": joint " << joint << " swings " << 1e3 * pp
                              << " mrad peak-to-peak 2-3 s after the pick ended";
  // The metric sees the same over the run's last second.
  ASSERT_GE(run.metrics.steady_state.from_s, end + 2.0);
  const auto& st = run.metrics.steady_state.joint_error_pp_rad;
  EXPECT_LT(*std::max_element(st.begin(), st.end()), kSettled_rad);
}

TEST_P(AfterThePick, WithThePapersCompensationTheLinkStillRingsTwoSecondsAfterTheEnd) {
  const std::string controller = GetParam();
  const auto run = run_scenario("pick", {"duration_s=8", "control.controller=" + controller});
  int joint = 0;
  const double end = run.metrics.execution_time_s;
  const double pp = worst_peak_to_peak(run.session->samples(), end + 2.0, end + 3.0, &joint);
  EXPECT_GT(pp, 3 * kSettled_rad) << controller << ": joint " << joint;
}

INSTANTIATE_TEST_SUITE_P(Settling, AfterThePick, ::testing::Values("extended", "basic"));

// Samples of the Monte Carlo study (assets/sweeps/robustness.json, all four
// model errors at once, docs/paper-reproduction.md) kept as tests: with the
// settling options the extended controller ends the pick within 5 mm and
// swinging under 1 mm over the last second, as every one of the 200 does
// there.
TEST(Settling, TheRobustnessStudysFirstSamplesEndThePickSettledWithTheOptions) {
  const SweepSpec spec = load_sweep(std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/sweeps/robustness.json");
  ASSERT_GE(spec.values.size(), 200u);
  for (std::size_t k = 0; k < 4; ++k) {
    std::vector<std::string> o = sweep_run_overrides(spec, k);
    o.push_back("control.controller=extended");
    o.push_back("control.friction_compensation=breakaway");
    o.push_back("control.bumpless_start=true");
    const auto run = run_scenario("pick", o);
    const Metrics& m = run.metrics;
    std::string sample;
    for (const std::string& x : sweep_run_overrides(spec, k)) sample += x + " ";
    EXPECT_TRUE(m.diverged.empty()) << sample;
    EXPECT_TRUE(m.steady_state.trajectory_finished) << sample;
    EXPECT_LT(m.steady_state.cartesian_error_pp_m, 1e-3) << sample;
    EXPECT_LT(m.cartesian_error_final_m, 5e-3) << sample;
  }
}

TEST(BumplessStart, TheFirstCommandIsTheTorqueThatHeldTheArmDespiteAMotorOffset) {
  // A 3 deg offset puts k delta = 2.4 Nm on joint 1's tau_el_hat; the first
  // command is still the spring torque that held the rotor (the plant's).
  const auto run =
      run_scenario("pick", {"duration_s=0.01", "model_errors.motor_offset_deg=3", "control.bumpless_start=true"});
  const Sample& first = run.session->samples().front();
  for (Eigen::Index i = 0; i < first.tau_m_Nm.size(); ++i)
    EXPECT_NEAR(first.tau_m_Nm(i), first.tau_el_true_Nm(i), 0.05) << "joint " << i + 1;
  // And no joint meets its torque limit on the way.
  const auto lifted = run_scenario("pick", {"duration_s=0.5", "model_errors.motor_offset_deg=3",
                                            "model_errors.transmission_scale=1.2", "control.bumpless_start=true"});
  for (double t : lifted.metrics.limits.time_at_torque_limit_s) EXPECT_EQ(t, 0.0);
  // The paper's start steps the first command by k delta.
  const auto paper = run_scenario("pick", {"duration_s=0.01", "model_errors.motor_offset_deg=3"});
  const Sample& stepped = paper.session->samples().front();
  EXPECT_GT(std::abs(stepped.tau_m_Nm(0) - stepped.tau_el_true_Nm(0)), 1.0);
}

}  // namespace
}  // namespace seabed
