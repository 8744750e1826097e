// The stream's run figures (web/sim_runner.h: RunFigures), kept period by
// period, against the detection metrics that seabed run computes after the
// run from all its samples (app/safety_recorder.h: detect_contact).

#include <gtest/gtest.h>

#include <random>

#include "app/safety_recorder.h"
#include "app/session.h"
#include "web/sim_runner.h"

namespace seabed::web {
namespace {

constexpr double kPeriod = 1e-3;

struct Timeline {
  std::vector<Sample> samples;
  std::vector<char> touching;
  std::vector<double> force_N;  // on the phantom (BodyId 0 of the force vector)
};

// A run of `n` periods with random stretches of contact mode and touching:
// entries with and without a contact in the lookback before them.
Timeline random_run(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> length(1, 250);
  Timeline r;
  bool mode = false, touch = false;
  int mode_left = length(rng), touch_left = length(rng);
  for (int k = 0; k < n; ++k) {
    if (--mode_left <= 0) {
      mode = !mode;
      mode_left = length(rng);
    }
    if (--touch_left <= 0) {
      touch = !touch;
      touch_left = length(rng);
    }
    Sample s;
    s.t_s = kPeriod * (k + 1);
    s.contact_mode = mode;
    s.in_contact = touch;
    r.samples.push_back(s);
    r.touching.push_back(touch ? 1 : 0);
    r.force_N.push_back(touch ? 100.0 + 60.0 * std::sin(0.01 * k) : 0.0);
  }
  return r;
}

RunFigures live(const Timeline& r, const std::vector<PhantomInfo>& phantoms) {
  RunFigures f;
  f.reset(phantoms.size());
  std::vector<double> by_body(1, 0.0);
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    by_body[0] = r.force_N[k];
    f.add(r.samples[k].t_s, r.touching[k] != 0, r.samples[k].contact_mode, by_body, phantoms);
  }
  return f;
}

TEST(RunFigures, CountEntriesFalseEntriesAndTheDelayAsTheDetectionMetricsDo) {
  const std::vector<PhantomInfo> phantoms = {{"hand", "hand", "quasi_static", 0, 140.0, 140.0, 280.0}};
  int runs_with_false = 0, runs_detected = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Timeline r = random_run(seed, 2000);
    const DetectionMetrics d = detect_contact(r.samples, r.touching, {&r.force_N}, kPeriod);
    const RunFigures f = live(r, phantoms);
    SCOPED_TRACE(seed);
    EXPECT_EQ(f.entries, d.contact_mode_entries);
    EXPECT_EQ(f.false_entries, d.false_triggers);
    EXPECT_DOUBLE_EQ(f.first_true_contact_s, d.first_true_contact_s);
    EXPECT_DOUBLE_EQ(f.contact_mode_entered_s, d.contact_mode_entered_s);
    runs_with_false += d.false_triggers > 0;
    runs_detected += d.detection_delay_s >= 0.0;
  }
  // The random runs cover both kinds of entry and detected contacts.
  EXPECT_GT(runs_with_false, 3);
  EXPECT_GT(runs_detected, 3);
}

TEST(RunFigures, KeepThePeakAndTheFirstAndLatestPeriodOverTheLimit) {
  const std::vector<PhantomInfo> phantoms = {{"hand", "hand", "quasi_static", 0, 140.0, 140.0, 280.0}};
  Timeline r = random_run(7, 1000);
  for (double& f : r.force_N) f = 50.0;
  r.force_N[300] = 141.0;  // one period over the limit
  r.force_N[301] = 140.0;  // at the limit: allowed
  r.force_N[600] = 200.0;  // the peak
  r.force_N[601] = 150.0;
  const RunFigures f = live(r, phantoms);
  EXPECT_DOUBLE_EQ(f.phantom_peak_N[0], 200.0);
  EXPECT_DOUBLE_EQ(f.phantom_peak_s[0], r.samples[600].t_s);
  EXPECT_DOUBLE_EQ(f.phantom_first_over_s[0], r.samples[300].t_s);
  EXPECT_DOUBLE_EQ(f.phantom_last_over_s[0], r.samples[601].t_s);
}

TEST(RunFigures, StartOverOnReset) {
  const std::vector<PhantomInfo> phantoms = {{"hand", "hand", "quasi_static", 0, 140.0, 140.0, 280.0}};
  RunFigures f = live(random_run(3, 2000), phantoms);
  ASSERT_GT(f.entries, 0);
  f.reset(1);
  EXPECT_EQ(f.entries, 0);
  EXPECT_EQ(f.false_entries, 0);
  EXPECT_EQ(f.first_true_contact_s, -1.0);
  EXPECT_EQ(f.phantom_peak_N[0], 0.0);
  EXPECT_EQ(f.phantom_first_over_s[0], -1.0);
}

}  // namespace
}  // namespace seabed::web
