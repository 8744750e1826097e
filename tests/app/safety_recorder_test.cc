#include "app/safety_recorder.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "app/scenario_loader.h"
#include "app/session.h"

namespace seabed {
namespace {

constexpr double kPeriod = 1e-3;

// A run of 1 s as samples: contact mode and true contact given per period.
struct Timeline {
  std::vector<Sample> samples;
  std::vector<char> touching;
  std::vector<double> phantom_force_N;

  Timeline() {
    for (int k = 0; k < 1000; ++k) {
      Sample s;
      s.t_s = kPeriod * (k + 1);
      samples.push_back(s);
      touching.push_back(0);
      phantom_force_N.push_back(0.0);
    }
  }
  void contact(int from, int to, double force_N) {
    for (int k = from; k < to; ++k) {
      touching[k] = 1;
      samples[k].in_contact = true;
      samples[k].f_contact_true_N = Eigen::Vector3d(0, 0, force_N);
      phantom_force_N[k] = force_N;
    }
  }
  void mode(int from, int to) {
    for (int k = from; k < to; ++k) samples[k].contact_mode = true;
  }
  DetectionMetrics detect() const {
    return detect_contact(samples, touching, {&phantom_force_N}, kPeriod);
  }
};

TEST(DetectContact, MeasuresTheDelayFromFirstContactToContactModeAndThePeakBefore) {
  Timeline t;
  t.contact(200, 600, 30.0);
  t.phantom_force_N[203] = 80.0;  // the impact peak, before detection
  t.phantom_force_N[400] = 90.0;  // later, while held: not "before detection"
  t.mode(207, 700);
  const DetectionMetrics d = t.detect();
  EXPECT_DOUBLE_EQ(d.first_true_contact_s, 0.201);
  EXPECT_DOUBLE_EQ(d.contact_mode_entered_s, 0.208);
  EXPECT_NEAR(d.detection_delay_s, 0.007, 1e-12);
  EXPECT_EQ(d.peak_force_before_detection_N, 80.0);
  EXPECT_EQ(d.contact_mode_entries, 1);
  EXPECT_EQ(d.false_triggers, 0);
}

TEST(DetectContact, CountsAnEntryWithNoContactInTheLookbackAsFalse) {
  Timeline t;
  t.mode(100, 150);  // nothing touches: false
  t.contact(300, 320, 10.0);
  t.mode(380, 400);  // 60 ms after the contact ended: explained by it (0.1 s look-back)
  t.mode(600, 610);  // 280 ms after: false
  const DetectionMetrics d = t.detect();
  EXPECT_EQ(d.contact_mode_entries, 3);
  EXPECT_EQ(d.false_triggers, 2);
  EXPECT_DOUBLE_EQ(d.first_false_trigger_s, 0.101);
  EXPECT_DOUBLE_EQ(d.contact_mode_entered_s, 0.381);  // the first entry after the contact
}

TEST(DetectContact, AContactMetWhileAlreadyHoldingIsDetectedAtOnce) {
  Timeline t;
  t.mode(100, 900);
  t.contact(300, 400, 10.0);
  const DetectionMetrics d = t.detect();
  EXPECT_EQ(d.detection_delay_s, 0.0);
  EXPECT_EQ(d.false_triggers, 1);
}

TEST(DetectContact, WithoutContactNothingIsDetected) {
  const DetectionMetrics d = Timeline().detect();
  EXPECT_EQ(d.first_true_contact_s, -1.0);
  EXPECT_EQ(d.contact_mode_entered_s, -1.0);
  EXPECT_EQ(d.detection_delay_s, -1.0);
  EXPECT_EQ(d.false_triggers, 0);
}

}  // namespace
}  // namespace seabed

namespace seabed {
namespace {

// physics.spring_stiffness_scale changes the robot, plant and controller
// model alike: the plant's springs scale, and the controller (no model error)
// still tracks the pick path of the fixture.
TEST(SpringStiffnessScale, ScalesThePlantsSpringsAndTheArmStillTracksItsPath) {
  const std::filesystem::path file =
      std::filesystem::path(SEABED_SOURCE_ROOT) / "tests/data/scenarios/pick_short.json";
  Session soft(load_scenario(file, {"physics.spring_stiffness_scale=1"}));
  Session stiff(load_scenario(file, {"physics.spring_stiffness_scale=10"}));
  const JointVector k1 = soft.plant().drives().params().stiffness_Nm_per_rad;
  const JointVector k10 = stiff.plant().drives().params().stiffness_Nm_per_rad;
  for (Eigen::Index i = 0; i < k1.size(); ++i) EXPECT_DOUBLE_EQ(k10(i), 10.0 * k1(i));
  const Metrics& m = stiff.run();
  EXPECT_TRUE(m.diverged.empty()) << m.diverged;
  // Tracking is no worse than the soft arm's by more than a factor 2.
  const Metrics& soft_metrics = soft.run();
  std::printf("  max Cartesian error: soft %.2f mm, x10 %.2f mm\n", 1e3 * soft_metrics.cartesian_error_max_m,
              1e3 * m.cartesian_error_max_m);
  EXPECT_LT(m.cartesian_error_max_m, 2.0 * soft_metrics.cartesian_error_max_m + 1e-3);
}

}  // namespace
}  // namespace seabed
