#include "safety/collision_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace seabed {
namespace {

constexpr double kG = kStandardGravity_m_per_s2;

// A rectangular pulse of A for T <= 15 ms: the best window is the pulse,
// HIC = T (A/g)^2.5 exactly.
TEST(HeadInjuryCriterion, OfARectangularPulseIsItsDurationTimesItsLevelToThe2_5) {
  const double dt = 1e-4, T = 0.008, A = 60.0 * kG;
  std::vector<double> a(1000, 0.0);
  for (int k = 100; k < 100 + static_cast<int>(std::lround(T / dt)); ++k) a[k] = A;
  EXPECT_NEAR(head_injury_criterion(a, dt), T * std::pow(60.0, 2.5), 1e-9 * T * std::pow(60.0, 2.5));
}

// A half-sine a = A sin(pi t / T): over a window of width w centred on the
// pulse the mean is A (2T / (pi w)) sin(pi w / (2T)); HIC is the maximum of
// w (mean / g)^2.5 over w <= min(T, 15 ms), found here by a fine scan of that
// closed form, independent of the sampled brute-force window search.
double half_sine_hic(double A_g, double T, double max_window) {
  double best = 0.0;
  for (int i = 1; i <= 200000; ++i) {
    const double w = std::min(T, max_window) * i / 200000.0;
    const double mean = A_g * (2.0 * T / (std::numbers::pi * w)) * std::sin(std::numbers::pi * w / (2.0 * T));
    best = std::max(best, w * std::pow(mean, 2.5));
  }
  return best;
}

TEST(HeadInjuryCriterion, OfAHalfSinePulseMatchesTheClosedFormWithinHalfAPercent) {
  const double dt = 1e-5;
  for (const double T : {0.006, 0.010, 0.030}) {  // the last one longer than the 15 ms window
    SCOPED_TRACE(T);
    const double A = 80.0 * kG;
    std::vector<double> a;
    for (double t = 0.5 * dt; t < T; t += dt) a.push_back(A * std::sin(std::numbers::pi * t / T));
    const double expected = half_sine_hic(80.0, T, 0.015);
    // Sampling at 10 us and window ends on the grid: well below 0.5 %.
    EXPECT_NEAR(head_injury_criterion(a, dt), expected, 0.005 * expected);
  }
}

TEST(HeadInjuryCriterion, IsZeroWithoutAcceleration) {
  EXPECT_EQ(head_injury_criterion({}, 1e-3), 0.0);
  EXPECT_EQ(head_injury_criterion(std::vector<double>(50, 0.0), 1e-3), 0.0);
}

PhantomContactInput press(const BodyRegion& region, bool clamped, double peak_N, double held_N) {
  PhantomContactInput in;
  in.name = "phantom";
  in.region = &region;
  in.clamped = clamped;
  in.contact_area_cm2 = 1.0;
  in.stiffness_N_per_m = region.spring_constant_N_per_m;
  for (int k = 0; k < 2000; ++k) {
    const double t = 1e-3 * k;
    in.t_s.push_back(t);
    double f = 0.0;
    if (t >= 0.2 && t < 1.8) f = held_N;
    if (k == 210) f = peak_N;
    in.force_N.push_back(f);
  }
  return in;
}

BodyRegion hand() {
  BodyRegion r;
  r.name = "hand";
  r.quasi_static_force_N = 140.0;
  r.quasi_static_pressure_N_per_cm2 = 1000.0;  // force decides in these tests
  r.transient_allowed = true;
  r.effective_mass_kg = 0.6;
  r.spring_constant_N_per_m = 75e3;
  return r;
}

TEST(PhantomContact, QuasiStaticForceIsTheForceHeldAfterTheTransient) {
  const BodyRegion region = hand();
  const PhantomContact c = evaluate_phantom_contact(press(region, true, 90.0, 30.0));
  EXPECT_TRUE(c.contact);
  EXPECT_DOUBLE_EQ(c.first_contact_s, 0.2);
  EXPECT_DOUBLE_EQ(c.peak_force_N, 90.0);
  EXPECT_DOUBLE_EQ(c.peak_time_s, 0.21);
  EXPECT_DOUBLE_EQ(c.quasi_static_force_N, 30.0);
  EXPECT_EQ(c.kind, "quasi_static");
  EXPECT_EQ(c.limit_N, 140.0);
  EXPECT_TRUE(c.pass);
}

TEST(PhantomContact, EnergyIsTheTissueSpringEnergyAtThePeakForce) {
  const BodyRegion region = hand();
  const PhantomContact c = evaluate_phantom_contact(press(region, true, 60.0, 60.0));
  EXPECT_DOUBLE_EQ(c.energy_J, 60.0 * 60.0 / (2.0 * 75e3));  // 24 mJ
}

TEST(PhantomContact, ClampedVerdictFlipsAtTheQuasiStaticLimit) {
  const BodyRegion region = hand();
  EXPECT_TRUE(evaluate_phantom_contact(press(region, true, 140.0, 140.0)).pass);
  const PhantomContact over = evaluate_phantom_contact(press(region, true, 140.01, 140.01));
  EXPECT_FALSE(over.pass);
  EXPECT_NE(over.verdict.find("quasi-static force"), std::string::npos) << over.verdict;
  // The transient peak of a clamp is judged against 2x: 280 N passes, above fails.
  EXPECT_TRUE(evaluate_phantom_contact(press(region, true, 280.0, 100.0)).pass);
  EXPECT_FALSE(evaluate_phantom_contact(press(region, true, 280.01, 100.0)).pass);
}

TEST(PhantomContact, FreeVerdictFlipsAtTheTransientLimit) {
  BodyRegion region = hand();
  const PhantomContact at = evaluate_phantom_contact(press(region, false, 280.0, 0.0));
  EXPECT_EQ(at.kind, "transient");
  EXPECT_EQ(at.limit_N, 280.0);
  EXPECT_TRUE(at.pass);
  EXPECT_FALSE(evaluate_phantom_contact(press(region, false, 280.01, 0.0)).pass);
  region.transient_allowed = false;  // head, face, neck: no 2x allowance
  EXPECT_EQ(evaluate_phantom_contact(press(region, false, 140.0, 0.0)).limit_N, 140.0);
  EXPECT_FALSE(evaluate_phantom_contact(press(region, false, 140.01, 0.0)).pass);
}

TEST(PhantomContact, PressureIsForceOverTheContactAreaAndHasItsOwnLimit) {
  BodyRegion region = hand();
  region.quasi_static_pressure_N_per_cm2 = 25.0;
  PhantomContactInput in = press(region, true, 50.0, 50.0);
  in.contact_area_cm2 = 2.0;
  EXPECT_DOUBLE_EQ(evaluate_phantom_contact(in).peak_pressure_N_per_cm2, 25.0);
  EXPECT_TRUE(evaluate_phantom_contact(in).pass);
  in.contact_area_cm2 = 1.99;
  const PhantomContact over = evaluate_phantom_contact(in);
  EXPECT_FALSE(over.pass);
  EXPECT_NE(over.verdict.find("pressure"), std::string::npos) << over.verdict;
}

TEST(PhantomContact, WithoutContactEverythingIsZeroAndPasses) {
  const BodyRegion region = hand();
  const PhantomContact c = evaluate_phantom_contact(press(region, true, 0.0, 0.0));
  EXPECT_FALSE(c.contact);
  EXPECT_EQ(c.first_contact_s, -1.0);
  EXPECT_EQ(c.peak_force_N, 0.0);
  EXPECT_TRUE(c.pass);
}

}  // namespace
}  // namespace seabed
