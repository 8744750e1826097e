// Power and force limiting (ISO/TS 15066 Annex A) closed-loop, against the
// standard's own model: the arm's effective mass at each contact (link side,
// m_R = (n^T J M^-1 J^T n)^-1 at the contact point) against the mass the
// measured peak implies, F = v sqrt(mu k) against the measured first impact,
// the speed limit on the head impact, and the chest's re-contacts kept apart
// from its first impact. docs/safety.md explains the figures.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "scenario_support.h"

namespace seabed {
namespace {

using testing::run_scenario;

// Bullet integrates a contact spring implicitly: its peak comes out
// (pi/4) omega dt low, omega = sqrt(k / mu) (1.5-4 % at the default 125 us
// step; measured with an isolated two-body collision, docs/safety.md). The
// mass implied by F/v carries twice that, more for a light body part (dm_R/m_R
// = 2 dF/F m_H / (m_H - mu)). At 32 substeps (31 us) the step costs at most
// 1 % of the force on these regions: the 5 % of the goal then measures the
// model, not the integrator.
const std::string kFineStep = "physics.substeps=32";

struct Case {
  const char* region;
  double sweep_s;  // of the 40 cm sweep: sets the speed at the phantom
};

// Regions across the table's range of body mass and stiffness (1.2-40 kg,
// 25-150 N/mm), speeds across what the arm does (0.3-1.1 m/s); the phantom of
// head_impact with the region swapped.
TEST(PowerForceLimiting, ArmMassAtEachContactMatchesTheMassTheMeasuredPeakImpliesWithinFivePercent) {
  const Case cases[] = {{"neck", 0.8},           {"neck", 1.5},           {"neck", 2.8},
                        {"skull_forehead", 0.8}, {"skull_forehead", 1.5}, {"skull_forehead", 2.8},
                        {"chest", 0.8},          {"chest", 1.5},          {"chest", 2.8}};
  std::vector<double> speeds;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.region) + " " + std::to_string(c.sweep_s));
    const testing::Run run = run_scenario(
        "head_impact", {kFineStep, std::string("world.phantoms.0.region=") + c.region,
                        "trajectory.waypoints.1.duration_s=" + std::to_string(c.sweep_s),
                        "duration_s=" + std::to_string(1.8 + c.sweep_s + 0.2),
                        "control.contact_threshold_N=10"});
    ASSERT_TRUE(run.metrics.diverged.empty()) << run.metrics.diverged;
    const PhantomContact& p = run.metrics.safety.at(0);
    ASSERT_TRUE(p.contact);
    const ContactEvent& f = p.first_impact;
    std::printf("  %-15s sweep %.1f s: v_n %.3f m/s, m_R %.3f kg, implied %.3f kg (%+.1f %%), "
                "predicted %.1f N, measured %.1f N (%+.1f %%)\n",
                c.region, c.sweep_s, f.normal_speed_m_per_s, f.arm_effective_mass_kg,
                f.implied_arm_mass_kg, 100.0 * (f.implied_arm_mass_kg / f.arm_effective_mass_kg - 1.0),
                f.predicted_force_N, f.peak_force_N, 100.0 * f.prediction_error);
    ASSERT_GT(f.arm_effective_mass_kg, 0.0);
    ASSERT_GT(f.implied_arm_mass_kg, 0.0);
    EXPECT_NEAR(f.implied_arm_mass_kg, f.arm_effective_mass_kg, 0.05 * f.arm_effective_mass_kg);
    EXPECT_NEAR(f.peak_force_N, f.predicted_force_N, 0.05 * f.predicted_force_N);
    speeds.push_back(f.normal_speed_m_per_s);
  }
  // The three sweeps are three speeds indeed (each at least 30 % apart).
  std::sort(speeds.begin(), speeds.end());
  EXPECT_GT(speeds.back(), 0.9);
  EXPECT_LT(speeds.front(), 0.45);
}

// The speed limit on head_impact: with it the skull passes (every contact, by
// the measured peak and by the energy model) at the cost of a slower sweep;
// without it the failure stays (tests/scenarios/safety_test.cc).
TEST(PowerForceLimiting, HeadImpactPassesWithTheSpeedLimitAndTheSweepTakesLonger) {
  for (const char* controller : {"extended", "basic"}) {
    SCOPED_TRACE(controller);
    std::vector<std::string> overrides = {std::string("control.controller=") + controller,
                                          "duration_s=6"};
    if (std::string(controller) == "basic") overrides.push_back("control.contact_mode=false");
    const testing::Run off = run_scenario("head_impact", overrides);
    overrides.push_back("safety.speed_limit.enabled=true");
    const testing::Run on = run_scenario("head_impact", overrides);
    ASSERT_TRUE(on.metrics.diverged.empty()) << on.metrics.diverged;
    const PhantomContact& a = off.metrics.safety.at(0);
    const PhantomContact& b = on.metrics.safety.at(0);
    std::printf("  %s, limit off: %.3f m/s, %.1f N (%s), done %.3f s\n", controller,
                a.first_impact.normal_speed_m_per_s, a.peak_force_N, a.pass ? "pass" : "fail",
                off.metrics.execution_time_s);
    std::printf("  %s, limit on:  %.3f m/s, %.1f N, predicted %.1f N, v_max %.3f m/s, %zu re-contacts "
                "(%s), done %.3f s (+%.3f s), rate down to %.3f\n",
                controller, b.first_impact.normal_speed_m_per_s, b.peak_force_N,
                b.first_impact.predicted_force_N, b.permissible.v_max_m_per_s, b.recontacts.size(),
                b.verdict.c_str(), on.metrics.execution_time_s,
                on.metrics.execution_time_s - off.metrics.execution_time_s, on.metrics.speed_limit.min_rate);
    EXPECT_FALSE(a.pass);
    ASSERT_TRUE(b.contact);
    EXPECT_TRUE(b.pass) << b.verdict;
    EXPECT_LE(b.peak_force_N, b.limit_N);
    EXPECT_LE(b.first_impact.predicted_force_N, b.limit_N);
    // The measured speed at the contact within v_max (the limit aims at 0.8 of it; the
    // margin is the room for the soft arm's overshoot of its slowed plan).
    EXPECT_LE(b.first_impact.normal_speed_m_per_s, b.permissible.v_max_m_per_s);
    for (const ContactEvent& r : b.recontacts) EXPECT_TRUE(r.pass);
    // The cost: the sweep (0.8 s planned) takes longer.
    ASSERT_GT(on.metrics.execution_time_s, 0.0);
    EXPECT_GT(on.metrics.execution_time_s, off.metrics.execution_time_s + 0.2);
    EXPECT_GT(on.metrics.speed_limit.time_limited_s, 0.2);
    EXPECT_LT(on.metrics.speed_limit.min_rate, 0.6);
  }
}

// The 40 kg chest hardly gives way: the arm bounces off and strikes it
// again. The first impact follows the energy model; the re-contacts are
// listed apart, each with its own figures, and the verdict is judged on all.
TEST(PowerForceLimiting, ChestStrikeReportsTheFirstImpactApartFromItsRecontacts) {
  const testing::Run run = run_scenario("chest_strike", {});
  ASSERT_TRUE(run.metrics.diverged.empty()) << run.metrics.diverged;
  const PhantomContact& c = run.metrics.safety.at(0);
  ASSERT_TRUE(c.contact);
  std::printf("  first impact at %.3f s: %.3f m/s, m_R %.3f kg, predicted %.1f N, measured %.1f N (%+.1f %%)\n",
              c.first_impact.start_s, c.first_impact.normal_speed_m_per_s, c.first_impact.arm_effective_mass_kg,
              c.first_impact.predicted_force_N, c.first_impact.peak_force_N, 100.0 * c.first_impact.prediction_error);
  double worst = 0.0;
  for (const ContactEvent& r : c.recontacts) {
    std::printf("  re-contact at %.3f s: %.3f m/s, peak %.1f N, predicted %.1f N\n", r.start_s,
                r.normal_speed_m_per_s, r.peak_force_N, r.predicted_force_N);
    worst = std::max(worst, r.peak_force_N);
    EXPECT_GT(r.start_s, c.first_impact.end_s);
  }
  ASSERT_GE(c.recontacts.size(), 1u);
  ASSERT_GE(c.worst_recontact, 0);
  EXPECT_EQ(c.recontacts[static_cast<std::size_t>(c.worst_recontact)].peak_force_N, worst);
  // The phantom's peak is the largest of all its contacts, the first impact's its own.
  EXPECT_EQ(c.peak_force_N, std::max(c.first_impact.peak_force_N, worst));
  EXPECT_NEAR(c.first_impact.peak_force_N, c.first_impact.predicted_force_N,
              0.05 * c.first_impact.predicted_force_N);
  EXPECT_EQ(c.pass, c.peak_force_N <= c.limit_N && c.first_impact.pass &&
                        std::all_of(c.recontacts.begin(), c.recontacts.end(),
                                    [](const ContactEvent& r) { return r.pass; }));
}

}  // namespace
}  // namespace seabed
