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
  // Two excursions (300; 600 to 601), latched for the run.
  EXPECT_EQ(f.phantom_over_excursions[0], 2);
  EXPECT_EQ(f.limit_excursions, 2);
  EXPECT_DOUBLE_EQ(f.limit_exceeded_s, r.samples[300].t_s);
  EXPECT_EQ(f.limit_exceeded_phantom, 0);
  EXPECT_FALSE(f.phantom_over[0]);  // within the limit in the latest period
}

TEST(RunFigures, NameTheFirstPhantomOverItsLimitAndCountEveryPhantomsExcursions) {
  // Two phantoms: a forearm (BodyId 0, free, 160 N) and a hand (BodyId 1,
  // clamped, 140 N); the hand goes over first.
  const std::vector<PhantomInfo> phantoms = {{"forearm", "forearm", "transient", 0, 160.0, 80.0, 160.0},
                                             {"hand", "hand", "quasi_static", 1, 140.0, 140.0, 280.0}};
  RunFigures f;
  f.reset(phantoms.size());
  std::vector<double> by_body(2, 0.0);
  for (int k = 0; k < 100; ++k) {
    by_body[0] = k >= 70 && k < 80 ? 170.0 : 10.0;                 // one excursion of 10 periods
    by_body[1] = k == 40 || k == 42 || k == 43 ? 150.0 : 20.0;     // two: 40, 42 to 43
    f.add(kPeriod * (k + 1), false, false, by_body, phantoms);
  }
  EXPECT_EQ(f.phantom_over_excursions[0], 1);
  EXPECT_EQ(f.phantom_over_excursions[1], 2);
  EXPECT_EQ(f.limit_excursions, 3);
  EXPECT_EQ(f.limit_exceeded_phantom, 1);
  EXPECT_DOUBLE_EQ(f.limit_exceeded_s, kPeriod * 41);
}

// A period of the supervisor: mode, reason and whether the arm touches.
struct SupervisedPeriod {
  SupervisorMode mode;
  DisarmReason reason;
  bool touching;
};

// Runs `n` periods of each stretch in turn.
RunFigures supervised(const std::vector<std::pair<int, SupervisedPeriod>>& stretches, bool on = true) {
  RunFigures f;
  f.reset(0, on);
  int k = 0;
  for (const auto& [n, p] : stretches)
    for (int i = 0; i < n; ++i, ++k) f.supervise(kPeriod * (k + 1), kPeriod, p.touching, p.mode, p.reason);
  return f;
}

constexpr SupervisedPeriod kArmedFree{SupervisorMode::kArmed, DisarmReason::kNone, false};
constexpr SupervisedPeriod kArmedTouching{SupervisorMode::kArmed, DisarmReason::kNone, true};
constexpr SupervisedPeriod kHolding{SupervisorMode::kContact, DisarmReason::kNone, true};
constexpr SupervisedPeriod kLeavingTouching{SupervisorMode::kDisarmed, DisarmReason::kLeavingContact, true};
constexpr SupervisedPeriod kLeavingFree{SupervisorMode::kDisarmed, DisarmReason::kLeavingContact, false};
constexpr SupervisedPeriod kBiasedFree{SupervisorMode::kDisarmed, DisarmReason::kBiasedEstimate, false};
constexpr SupervisedPeriod kBiasedTouching{SupervisorMode::kDisarmed, DisarmReason::kBiasedEstimate, true};
constexpr SupervisedPeriod kOffTouching{SupervisorMode::kDisarmed, DisarmReason::kSwitchedOff, true};

TEST(RunFigures, KeepTheSupervisorsModeSinceItBeganAndTheTimeDisarmed) {
  const RunFigures f = supervised({{100, kArmedFree}, {50, kHolding}, {30, kLeavingFree}, {20, kArmedFree},
                                   {40, kBiasedFree}});
  EXPECT_EQ(f.supervisor_mode, SupervisorMode::kDisarmed);
  EXPECT_EQ(f.disarm_reason, DisarmReason::kBiasedEstimate);
  // A reason's change within the disarmed mode is no new mode: since the
  // first period of the last stretch, 201.
  EXPECT_DOUBLE_EQ(f.mode_since_s, kPeriod * 201);
  EXPECT_NEAR(f.disarmed_total_s, kPeriod * 70, 1e-12);
  const RunFigures same = supervised({{100, kArmedFree}, {50, kHolding}, {30, kLeavingFree}, {40, kBiasedFree}});
  EXPECT_DOUBLE_EQ(same.mode_since_s, kPeriod * 151);  // disarmed from 151 on, for two reasons
  // Armed from the start: since 0.
  EXPECT_DOUBLE_EQ(supervised({{100, kArmedFree}}).mode_since_s, 0.0);
  // Switched off from the start: disarmed since 0, all the time.
  const RunFigures off = supervised({{100, kOffTouching}}, false);
  EXPECT_EQ(off.supervisor_mode, SupervisorMode::kDisarmed);
  EXPECT_EQ(off.disarm_reason, DisarmReason::kSwitchedOff);
  EXPECT_DOUBLE_EQ(off.mode_since_s, 0.0);
  EXPECT_NEAR(off.disarmed_total_s, kPeriod * 100, 1e-12);
}

TEST(RunFigures, CountATrueContactWhileDisarmedUnlessContactModeHeldItOrTheSupervisorIsSwitchedOff) {
  // Disarmed by a biased estimate, then a clamp (issue 11, case 1): the
  // first touching period counts.
  const RunFigures biased = supervised({{30, kArmedFree}, {500, kBiasedFree}, {200, kBiasedTouching}});
  EXPECT_DOUBLE_EQ(biased.contact_while_disarmed_s, kPeriod * 531);
  EXPECT_EQ(biased.contacts_while_disarmed, 1);
  // Switched off on purpose (the paper's basic controller): not counted.
  const RunFigures off = supervised({{300, kOffTouching}}, false);
  EXPECT_EQ(off.contact_while_disarmed_s, -1.0);
  EXPECT_EQ(off.contacts_while_disarmed, 0);
  // Held by contact mode, then left while the arm still touches
  // (leaving_contact): the contact being left is not a new one.
  const RunFigures held = supervised({{100, kArmedFree}, {5, kArmedTouching}, {300, kHolding},
                                      {40, kLeavingTouching}, {50, kLeavingFree}, {100, kArmedFree}});
  EXPECT_EQ(held.contact_while_disarmed_s, -1.0);
  EXPECT_EQ(held.contacts_while_disarmed, 0);
  // ... but a new strike while still disarmed counts (issue 11, case 4):
  // after 0.15 s without touch, two strikes while leaving the first contact.
  const RunFigures strike = supervised({{100, kArmedFree}, {300, kHolding}, {20, kLeavingTouching},
                                        {150, kLeavingFree}, {30, kLeavingTouching}, {150, kLeavingFree},
                                        {30, kLeavingTouching}});
  EXPECT_DOUBLE_EQ(strike.contact_while_disarmed_s, kPeriod * 571);
  EXPECT_EQ(strike.contacts_while_disarmed, 2);
  // A bounce shorter than the lookback is the same contact, still held.
  const RunFigures bounce = supervised({{100, kArmedFree}, {300, kHolding}, {20, kLeavingTouching},
                                        {50, kLeavingFree}, {30, kLeavingTouching}});
  EXPECT_EQ(bounce.contacts_while_disarmed, 0);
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
  EXPECT_EQ(f.phantom_over_excursions[0], 0);
  EXPECT_EQ(f.limit_exceeded_s, -1.0);
  EXPECT_EQ(f.limit_exceeded_phantom, -1);
  EXPECT_EQ(f.supervisor_mode, SupervisorMode::kArmed);
  EXPECT_EQ(f.disarmed_total_s, 0.0);
  EXPECT_EQ(f.contact_while_disarmed_s, -1.0);
}

}  // namespace
}  // namespace seabed::web
