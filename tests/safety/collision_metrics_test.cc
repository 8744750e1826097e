#include "safety/collision_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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


// Contact events: a re-contact needs a whole control period without force.
TEST(ContactEvents, StartAtTheFirstForceAndAfterEveryPeriodWithout) {
  const std::vector<double> f = {0, 0, 5, 9, 0, 7, 0, 0, 3, 3, 0};
  EXPECT_EQ(contact_event_starts(f, 1e-3), (std::vector<std::size_t>{2, 5, 8}));
  EXPECT_EQ(contact_event_starts({4, 4, 0, 1}, 1e-3), (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(contact_event_starts(std::vector<double>(5, 0.0), 1e-3).empty());
  // At 0.5 ms periods the gap is two periods.
  EXPECT_EQ(contact_event_starts({1, 0, 1, 0, 0, 1}, 5e-4), (std::vector<std::size_t>{0, 5}));
}

// ISO/TS 15066 Annex A's energy model by hand: a 1.2 kg arm on the skull
// (4.4 kg, 150 N/mm): mu = 1.2 * 4.4 / 5.6 = 0.942857 kg; at 0.3 m/s the
// peak is 0.3 sqrt(0.942857 * 150e3) = 112.82 N; the permissible speed for
// 130 N is 130 / sqrt(mu k) = 0.34568 m/s.
TEST(EnergyModel, MatchesTheStandardsFormulasForTheSkull) {
  const double mu = reduced_mass_kg(1.2, 4.4);
  EXPECT_NEAR(mu, 1.2 * 4.4 / 5.6, 1e-12);
  EXPECT_NEAR(energy_model_force_N(0.3, mu, 150e3), 0.3 * std::sqrt(mu * 150e3), 1e-9);
  EXPECT_NEAR(energy_model_force_N(0.3, mu, 150e3), 112.82, 0.01);
  EXPECT_NEAR(permissible_speed_m_per_s(130.0, mu, 150e3), 0.34568, 1e-5);
  // The inverse: the arm mass a peak implies is the one that made it.
  EXPECT_NEAR(implied_arm_mass_kg(energy_model_force_N(0.3, mu, 150e3), 0.3, 4.4, 150e3), 1.2, 1e-9);
  // Backed (clamped): the body part cannot move away, mu is the arm's mass.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(reduced_mass_kg(1.2, inf), 1.2);
  EXPECT_NEAR(implied_arm_mass_kg(0.3 * std::sqrt(1.2 * 150e3), 0.3, inf, 150e3), 1.2, 1e-9);
  // A peak above what an infinite arm could give implies no arm at all.
  EXPECT_EQ(implied_arm_mass_kg(0.3 * std::sqrt(4.5 * 150e3), 0.3, 4.4, 150e3), -1.0);
  EXPECT_EQ(implied_arm_mass_kg(100.0, 0.0, 4.4, 150e3), -1.0);
}

TEST(EnergyModel, PermissibleSpeedTakesThePressureLimitTimesTheAreaWhenLower) {
  BodyRegion region = hand();            // 280 N transient
  region.quasi_static_pressure_N_per_cm2 = 50.0;  // 100 N/cm2 transient
  const double mu = reduced_mass_kg(1.0, 0.6);
  PermissibleSpeed p = permissible_speed(region, false, 1.0, 2.0);  // 200 N from the pressure
  EXPECT_TRUE(p.pressure_binds);
  EXPECT_DOUBLE_EQ(p.force_limit_N, 200.0);
  EXPECT_NEAR(p.v_max_m_per_s, 200.0 / std::sqrt(mu * 75e3), 1e-12);
  EXPECT_NEAR(p.v_max_force_m_per_s, 280.0 / std::sqrt(mu * 75e3), 1e-12);
  EXPECT_NEAR(p.v_max_pressure_m_per_s, p.v_max_m_per_s, 1e-12);
  p = permissible_speed(region, false, 1.0, 4.0);  // 400 N: the force binds
  EXPECT_FALSE(p.pressure_binds);
  EXPECT_DOUBLE_EQ(p.force_limit_N, 280.0);
  p = permissible_speed(region, false, 1.0, 0.0);  // no area: force only
  EXPECT_EQ(p.v_max_pressure_m_per_s, -1.0);
  // Clamped: m_H -> infinity, a lower v_max.
  EXPECT_LT(permissible_speed(region, true, 1.0, 0.0).v_max_m_per_s, p.v_max_m_per_s);
}

// A free hand struck three times: a first impact that passes and a re-contact
// above the transient limit. The phantom fails on the re-contact, and each
// event carries its own peak and energy-model figures.
TEST(PhantomContact, JudgesEveryContactAndKeepsTheFirstImpactApartFromTheRecontacts) {
  const BodyRegion region = hand();
  PhantomContactInput in = press(region, false, 0.0, 0.0);
  const auto pulse = [&](int from, double peak) {
    for (int k = 0; k < 7; ++k) in.force_N[from + k] = peak * std::sin(3.14159 * (k + 0.5) / 7.0);
  };
  pulse(300, 150.0);
  pulse(400, 290.0);  // over 280 N
  pulse(500, 100.0);
  const double mu = reduced_mass_kg(1.0, 0.6);
  in.events = {{300, 0.9, 0.8, 1.0}, {400, 1.1, 1.0, 1.0}, {500, 0.5, 0.4, 1.0}};
  in.physics_step_s = 1.25e-4;
  const PhantomContact c = evaluate_phantom_contact(in);
  // Bullet's implicit contact spring: (pi/4) sqrt(k / mu) dt of the peak.
  EXPECT_NEAR(c.first_impact.step_deficit, 0.25 * std::numbers::pi * std::sqrt(75e3 / mu) * 1.25e-4, 1e-12);
  EXPECT_DOUBLE_EQ(c.first_impact.start_s, in.t_s[300]);
  EXPECT_DOUBLE_EQ(c.first_impact.end_s, in.t_s[306]);
  EXPECT_NEAR(c.first_impact.peak_force_N, 150.0 * std::sin(3.14159 * 3.5 / 7.0), 1e-9);
  EXPECT_DOUBLE_EQ(c.first_impact.normal_speed_m_per_s, 0.8);
  EXPECT_NEAR(c.first_impact.predicted_force_N, 0.8 * std::sqrt(mu * 75e3), 1e-9);
  EXPECT_NEAR(c.first_impact.prediction_error,
              c.first_impact.peak_force_N / c.first_impact.predicted_force_N - 1.0, 1e-12);
  EXPECT_TRUE(c.first_impact.pass);
  ASSERT_EQ(c.recontacts.size(), 2u);
  EXPECT_EQ(c.worst_recontact, 0);
  EXPECT_FALSE(c.recontacts[0].pass);
  EXPECT_TRUE(c.recontacts[1].pass);
  EXPECT_DOUBLE_EQ(c.peak_force_N, c.recontacts[0].peak_force_N);
  EXPECT_FALSE(c.pass);
  EXPECT_NE(c.verdict.find("not the first impact"), std::string::npos) << c.verdict;
  EXPECT_NEAR(c.permissible.v_max_m_per_s, 280.0 / std::sqrt(mu * 75e3), 1e-9);
}

// The standard's model fails an impact whose simulated peak came out a little
// low: F = v sqrt(mu k) above the limit fails the verdict too.
TEST(PhantomContact, FailsWhenTheEnergyModelPredictsMoreThanTheLimit) {
  const BodyRegion region = hand();
  PhantomContactInput in = press(region, false, 0.0, 0.0);
  in.force_N[300] = 270.0;  // measured within 280 N
  const double mu = reduced_mass_kg(1.0, 0.6);
  const double v = 285.0 / std::sqrt(mu * 75e3);  // the model says 285 N
  in.events = {{300, v, v, 1.0}};
  const PhantomContact c = evaluate_phantom_contact(in);
  EXPECT_FALSE(c.pass);
  EXPECT_FALSE(c.first_impact.pass);
  EXPECT_NE(c.verdict.find("energy model predicts 285"), std::string::npos) << c.verdict;
  in.events = {{300, 0.99 * 280.0 / std::sqrt(mu * 75e3), 0.99 * 280.0 / std::sqrt(mu * 75e3), 1.0}};
  EXPECT_TRUE(evaluate_phantom_contact(in).pass);
}

// ISO/TS 15066 permits no transient contact with the skull/forehead and the
// face: seabed judges it against the quasi-static limits and says so.
TEST(PhantomContact, SaysWhenTheStandardPermitsNoTransientContactWithTheRegion) {
  BodyRegion region = hand();
  region.transient_allowed = false;
  const PhantomContact c = evaluate_phantom_contact(press(region, false, 100.0, 0.0));
  EXPECT_TRUE(c.pass);
  EXPECT_FALSE(c.transient_contact_permitted);
  EXPECT_NE(c.verdict.find("permits no transient contact"), std::string::npos) << c.verdict;
  // A clamp of the same region is quasi-static contact: nothing to say.
  EXPECT_TRUE(evaluate_phantom_contact(press(region, true, 100.0, 50.0)).transient_contact_permitted);
}

}  // namespace
}  // namespace seabed
