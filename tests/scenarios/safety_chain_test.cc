// The safety chain under model errors and at singular poses (issue 11's
// cases 1-4, docs/safety.md): the estimate, the detection, the reaction,
// each checked against the ground truth of the Bullet world. Cases 5 and 6
// (the verdict) are in tests/app.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "scenario_support.h"

namespace seabed {
namespace {

using testing::run_scenario;

std::filesystem::path test_scenario(const std::string& name) {
  return std::filesystem::path(SEABED_SOURCE_ROOT) / "tests/data/scenarios" / (name + ".json");
}

testing::Run run_test_scenario(const std::string& name, const std::vector<std::string>& overrides) {
  testing::Run run;
  run.session = std::make_unique<Session>(load_scenario(test_scenario(name), overrides));
  run.metrics = run.session->run();
  return run;
}

// The longest stretch of periods the supervisor was disarmed [s].
double longest_disarmed_s(const std::vector<Sample>& samples, double period_s) {
  double longest = 0.0, current = 0.0;
  for (const Sample& s : samples) {
    current = s.supervisor_mode == SupervisorMode::kDisarmed ? current + period_s : 0.0;
    longest = std::max(longest, current);
  }
  return longest;
}

// The re-arm policy's bound on a disarmed spell: the re-arm timeout and the
// tare after it, one period of slack.
double disarm_bound_s(const SupervisorParams& p) {
  return p.rearm_timeout_s + p.tare_settle_s + 0.002;
}

// Case 1: a biased estimate (motor offset, transmission error) used to enter
// contact mode at start-up, leave it, and never re-arm: the clamp was never
// detected and the run said pass. Now the start-up trigger is a fault that
// is tared, the supervisor never stays disarmed longer than its policy says,
// and the paper's detector at its 10 N finds the clamp within 20 ms of the
// first true contact and holds under 30 % of the region's limit.
struct BiasCase {
  std::string scenario;
  std::string error;
};

class BiasedEstimate : public ::testing::TestWithParam<BiasCase> {};

TEST_P(BiasedEstimate, NeverLeavesTheSupervisorDisarmedThroughAClamp) {
  const BiasCase& c = GetParam();
  const testing::Run run = run_scenario(c.scenario, {c.error});
  const Metrics& m = run.metrics;
  const SupervisorParams& p = run.session->scenario().supervisor;
  ASSERT_EQ(p.detector, DetectorKind::kCartesian);
  EXPECT_LE(longest_disarmed_s(run.session->samples(), run.session->scenario().control_period_s),
            disarm_bound_s(p));
  ASSERT_GE(m.detection.first_true_contact_s, 0.0);
  EXPECT_GE(m.detection.detection_delay_s, 0.0) << "the clamp was never detected";
  EXPECT_LE(m.detection.detection_delay_s, 0.02);
  ASSERT_EQ(m.safety.size(), 1u);
  EXPECT_LT(m.safety[0].quasi_static_force_N, 0.3 * m.safety[0].quasi_static_limit_N);
}

INSTANTIATE_TEST_SUITE_P(
    SafetyChain, BiasedEstimate,
    ::testing::Values(BiasCase{"hand_clamp", "model_errors.motor_offset_deg=3"},
                      BiasCase{"hand_clamp", "model_errors.motor_offset_deg=-5"},
                      BiasCase{"hand_clamp", "model_errors.transmission_scale=0.85"},
                      BiasCase{"hand_clamp", "model_errors.transmission_scale=1.15"},
                      BiasCase{"forearm_clamp", "model_errors.motor_offset_deg=4"},
                      BiasCase{"forearm_clamp", "model_errors.transmission_scale=0.88"}));

// Case 2: near the upright and the stretched pose an almost undamped
// pseudo-inverse read hundreds of newtons from nothing, and the false holds
// flung the arm about. Now the estimate is damped there and flagged invalid,
// detection falls back to joint space, and nothing triggers.
TEST(SafetyChain, SingularPosesGiveNoFalseTriggerAndNoFlailing) {
  const testing::Run run = run_test_scenario("singular_pass", {});
  const Metrics& m = run.metrics;
  EXPECT_TRUE(m.diverged.empty()) << m.diverged;
  EXPECT_LT(m.detection.first_true_contact_s, 0.0);
  EXPECT_EQ(m.detection.contact_mode_entries, 0);
  const std::vector<Sample>& samples = run.session->samples();
  const long invalid = std::count_if(samples.begin(), samples.end(),
                                     [](const Sample& s) { return !s.f_ext_valid; });
  EXPECT_GT(invalid, 0) << "the path never came near a singular pose";
  // Where it is valid, the estimate stays near the threshold's scale: the
  // free-motion residual, not hundreds of newtons.
  double worst_valid_N = 0.0;
  for (const Sample& s : samples)
    if (s.f_ext_valid) worst_valid_N = std::max(worst_valid_N, s.f_ext_hat_N.norm());
  EXPECT_LT(worst_valid_N, run.session->scenario().supervisor.contact_threshold_N);
  // The true joint rates stay within the URDF's limits (finite differences of
  // the true joint angles).
  const RobotDescription robot = load_robot_description(run.session->scenario().robot);
  const double dt = run.session->scenario().control_period_s;
  for (std::size_t k = 1; k < samples.size(); ++k)
    for (int i = 0; i < robot.dof(); ++i) {
      const double rate = std::abs(samples[k].q_rad(i) - samples[k - 1].q_rad(i)) / dt;
      ASSERT_LE(rate, robot.joints[i].velocity_limit_rad_per_s)
          << "joint " << i + 1 << " at t = " << samples[k].t_s;
    }
}

// Case 3: with stiffness or gravity errors, false holds before the touch
// made the table contact harder. The high-pass detector at the hand clamp's
// 10 N gives no false trigger and no harder contact than the nominal run.
TEST(SafetyChain, TheHighpassDetectorKeepsModelErrorsFromMakingTheTableContactWorse) {
  const std::vector<std::string> detector = {"control.detector.kind=\"highpass\"",
                                             "control.contact_threshold_N=10"};
  const testing::Run nominal = run_scenario("table_contact", detector);
  const double nominal_peak_N = nominal.metrics.contact.max_true_force_N;
  ASSERT_GT(nominal_peak_N, 0.0);
  for (const std::string error : {"model_errors.stiffness_scale=0.6", "model_errors.stiffness_scale=1.4",
                                  "model_errors.gravity_scale=0.7", "model_errors.gravity_scale=1.3"}) {
    std::vector<std::string> overrides = detector;
    overrides.push_back(error);
    const testing::Run run = run_scenario("table_contact", overrides);
    EXPECT_EQ(run.metrics.detection.false_triggers, 0) << error;
    // The issue saw 133-182 N against 66-81 N: twice the nominal peak. Half
    // of that margin is allowed here for the errors' own effect on the impact.
    EXPECT_LT(run.metrics.contact.max_true_force_N, 1.5 * nominal_peak_N) << error;
  }
}

// Case 4: under the held torque the gripper slid down the flank of a clamped
// upper arm, lost the contact and struck again. With the give-way check off
// it still does (the scenario shows the defect); the hold now gives way once
// the tool has gone reaction.hold_give_way_m into the contact, and the stop
// and retreat reactions hold the tool where it was detected: nothing strikes
// harder afterwards.
// How far the tool moved across the surface while touching it, after
// contact mode entered (the largest horizontal distance from where it was
// on entry, over the periods in true contact within 2 s).
double slide_after_entry_m(const std::vector<Sample>& samples) {
  const auto entry = std::find_if(samples.begin(), samples.end(),
                                  [](const Sample& s) { return s.contact_mode; });
  if (entry == samples.end()) return -1.0;
  double worst = 0.0;
  for (auto it = entry; it != samples.end() && it->t_s < entry->t_s + 2.0; ++it)
    if (it->in_contact) worst = std::max(worst, (it->tool_m - entry->tool_m).head<2>().norm());
  return worst;
}

TEST(SafetyChain, StopAndRetreatKeepTheGripperFromSlidingOffAndStrikingAgain) {
  // The held torque without the give-way check: it slides off and strikes again.
  const testing::Run unchecked = run_test_scenario("upper_arm_slide", {"control.reaction.hold_give_way_m=1"});
  ASSERT_GE(unchecked.metrics.detection.detection_delay_s, 0.0);
  EXPECT_LT(unchecked.metrics.detection.hold_gave_way_s, 0.0);
  const double unchecked_slide_m = slide_after_entry_m(unchecked.session->samples());
  EXPECT_GT(unchecked_slide_m, 0.03) << "the held torque no longer slides off";
  EXPECT_GT(unchecked.metrics.detection.contact_mode_entries, 2) << "no re-contact to stop";
  for (const std::string reaction : {"hold", "stop", "retreat"}) {
    const testing::Run run = run_test_scenario("upper_arm_slide", {"control.reaction.kind=\"" + reaction + "\""});
    const Metrics& m = run.metrics;
    ASSERT_GE(m.detection.detection_delay_s, 0.0) << reaction;
    EXPECT_LE(m.detection.detection_delay_s, 0.02) << reaction;
    // Stop and retreat: the links still move on their springs through the
    // impact (about a centimetre here), but no further: a fifth of the
    // unchecked hold's slide. The hold slides until it has gone 11 mm into
    // the surface (3.3 cm along it here): under half.
    EXPECT_LT(slide_after_entry_m(run.session->samples()), (reaction == "hold" ? 0.5 : 0.2) * unchecked_slide_m)
        << reaction;
    ASSERT_EQ(m.safety.size(), 1u);
    // Nothing after the detection is harder than the first impact.
    EXPECT_LE(m.safety[0].peak_force_N, m.safety[0].first_impact.peak_force_N + 1e-9) << reaction;
    EXPECT_LE(m.detection.peak_force_after_detection_N, m.detection.peak_force_before_detection_N + 1.0)
        << reaction;
    if (reaction == "hold") {
      // The hold gave way within the contact it held: the first hold's entry
      // and the stop, no later strike (a bounce may enter once more first).
      EXPECT_GE(m.detection.hold_gave_way_s, m.detection.contact_mode_entered_s);
      EXPECT_NEAR(m.detection.hold_gave_way_depth_m, 0.011, 0.002);
      EXPECT_LE(m.detection.contact_mode_entries, 2);
    } else {
      EXPECT_EQ(m.detection.contact_mode_entries, 1) << reaction;
      EXPECT_LT(m.detection.hold_gave_way_s, 0.0) << reaction << ": only a hold gives way";
    }
  }
}

// A false entry in free air (the stiffness error biases the estimate over
// the threshold during table_contact's lift) held a torque that balanced a
// force nobody applied: the arm drifted against the estimate's direction,
// 17-23 cm, and the release whipped it into the table (446 N with the
// bumpless start). The hold gives way 11 mm in, and the stop brings the arm
// to rest: nothing hits the table harder than the approach did.
TEST(SafetyChain, AHoldInFreeAirGivesWayBeforeItsReleaseCanWhipTheArmIntoTheTable) {
  const std::vector<std::string> base = {"control.detector.kind=\"highpass\"", "control.contact_threshold_N=10",
                                         "model_errors.stiffness_scale=1.4"};
  for (const std::string bumpless : {"false", "true"}) {
    std::vector<std::string> overrides = base;
    overrides.push_back("control.bumpless_start=" + bumpless);
    const testing::Run run = run_scenario("table_contact", overrides);
    const Metrics& m = run.metrics;
    ASSERT_GE(m.detection.hold_gave_way_s, 0.0) << bumpless;
    // The hold entered as the tool lifted off the table, and nothing touched
    // the arm in the 50 ms before it gave way (the truth): free air.
    const std::vector<Sample>& samples = run.session->samples();
    auto entry = samples.end();
    int touching = 0;
    for (auto it = samples.begin(); it != samples.end() && it->t_s <= m.detection.hold_gave_way_s + 1e-9; ++it) {
      if (it->contact_mode && (it == samples.begin() || !std::prev(it)->contact_mode)) entry = it;
      if (it->t_s > m.detection.hold_gave_way_s - 0.05 && it->in_contact) ++touching;
    }
    ASSERT_NE(entry, samples.end());
    EXPECT_EQ(touching, 0) << bumpless;
    EXPECT_FALSE(m.warnings.empty());
    // Without the check the same run drifts the hold far and (bumpless)
    // whips into the table on the release. Whether that release strikes is a
    // bifurcation of the numerics, not of the check: with bumpless start it
    // struck at 430-478 N with 50, 100, 400 and 1000 solver iterations run to
    // the end, and at 62-83 N with 200 iterations, 16 substeps or the default
    // early exit (docs/performance.md, "Bullet's solver"). The counterfactual
    // is therefore run with all 50 iterations, where the strike happens; the
    // checked run above stays at the defaults.
    overrides.push_back("control.reaction.hold_give_way_m=1");
    overrides.push_back("physics.solver_residual_threshold_N2s2=0");
    const testing::Run unchecked = run_scenario("table_contact", overrides);
    double worst_drift_m = 0.0;
    for (const Sample& x : unchecked.session->samples())
      if (x.t_s >= entry->t_s && x.contact_mode) worst_drift_m = std::max(worst_drift_m, (x.tool_m - entry->tool_m).norm());
    EXPECT_GT(worst_drift_m, 0.1) << bumpless;
    if (bumpless == "false") {
      EXPECT_LE(m.detection.peak_force_after_detection_N, m.detection.peak_force_before_detection_N + 1.0);
    } else {
      // The stop's pose rings on the springs (the link mode, lightly damped
      // under this stiffness error) and touches the table once: 110 N
      // against the approach's 81 N (96-128 N over the numerics above),
      // where the release struck at 446 N.
      EXPECT_GT(unchecked.metrics.detection.peak_force_after_detection_N,
                3.0 * unchecked.metrics.detection.peak_force_before_detection_N);
      EXPECT_LT(m.detection.peak_force_after_detection_N, 0.5 * unchecked.metrics.detection.peak_force_after_detection_N);
    }
  }
}

}  // namespace
}  // namespace seabed
