#include "engine/friction.h"

#include <gtest/gtest.h>

namespace seabed {
namespace {

const FrictionParams kFriction{0.4, 0.5, 0.1, 0.05, 0.02};
constexpr double kInertia = 0.05;
constexpr double kDt = 2.5e-4;

// Drives a rotor from rest with a constant torque; returns its velocity after `time_s`.
double spin_up(double torque_Nm, double time_s, double tau_el_abs = 0.0) {
  double v = 0.0;
  for (int k = 0; k < static_cast<int>(time_s / kDt + 0.5); ++k)
    v = step_friction(kFriction, kInertia, kDt, v, v + kDt * torque_Nm / kInertia, tau_el_abs)
            .velocity_rad_per_s;
  return v;
}

TEST(Friction, RotorStaysStuckBelowTheBreakawayTorque) {
  EXPECT_EQ(spin_up(0.49, 1.0), 0.0);
  EXPECT_EQ(spin_up(-0.49, 1.0), 0.0);
  // The load-dependent part raises the breakaway torque: 0.5 + 0.02 * 10 = 0.7 Nm.
  EXPECT_EQ(spin_up(0.69, 1.0, 10.0), 0.0);
  EXPECT_GT(spin_up(0.72, 1.0, 10.0), 0.0);
}

TEST(Friction, SlidingRotorReachesTheViscousTerminalVelocity) {
  // Terminal velocity (tau - F_c) / F_v once far above the Stribeck velocity:
  // (1.4 - 0.4) / 0.1 = 10 rad/s, reached within 0.1 % after 20 time constants
  // I / F_v = 0.5 s.
  EXPECT_NEAR(spin_up(1.4, 10.0), 10.0, 0.01);
  EXPECT_NEAR(spin_up(-1.4, 10.0), -10.0, 0.01);
}

TEST(Friction, DryFrictionFollowsTheGaussianStribeckCurveAtSeveralSpeeds) {
  // F_c + (F_s - F_c) exp(-(v / v_s)^2) with F_c = 0.4, F_s = 0.5, v_s = 0.05,
  // the exponentials evaluated apart (by hand, to 9 digits). Away from v = v_s
  // the Gaussian parts differ from an exp(-v / v_s) curve by up to 0.013 Nm
  // (at 2 v_s: 0.4018 against 0.4135), far beyond the 1e-9.
  struct Point {
    double v, expected_Nm;
  };
  for (const Point& p : {Point{0.0, 0.5}, Point{0.0125, 0.493941306},   // exp(-1/16)   = 0.939413063
                         Point{0.025, 0.477880078},                     // exp(-1/4)    = 0.778800783
                         Point{0.05, 0.436787944},                      // exp(-1)      = 0.367879441
                         Point{0.075, 0.410539922},                     // exp(-9/4)    = 0.105399225
                         Point{0.1, 0.401831564},                       // exp(-4)      = 0.018315639
                         Point{0.15, 0.400012341},                      // exp(-9)      = 0.000123410
                         Point{1.0, 0.4}}) {
    EXPECT_NEAR(dry_friction_Nm(kFriction, p.v, 0.0), p.expected_Nm, 1e-9) << "at " << p.v << " rad/s";
  }
  // The load-dependent part adds mu |tau_el| at every speed: 0.02 * 5 = 0.1 Nm.
  EXPECT_NEAR(dry_friction_Nm(kFriction, 0.0, 5.0), 0.6, 1e-12);
  EXPECT_NEAR(dry_friction_Nm(kFriction, 0.05, 5.0), 0.536787944, 1e-9);
  EXPECT_NEAR(dry_friction_Nm(kFriction, 1.0, 5.0), 0.5, 1e-12);
}

TEST(Friction, ACoastingRotorStopsAtTheClosedFormTimeAndItsTorqueRemovedAllTheMomentum) {
  // Coulomb and viscous friction only (F_s = F_c: no Stribeck peak), no other
  // torque: I dv/dt = -(F_c + F_v v) stops a rotor from v0 after
  // t = (I / F_v) ln(1 + F_v v0 / F_c) = 0.5 ln 3.5 = 0.62638 s, with
  // v(t) = (v0 + F_c / F_v) exp(-F_v t / I) - F_c / F_v on the way. The
  // torques the steps report, integrated apart (p -= tau dt), account for the
  // whole momentum I v0; the implicit step's velocity lags the exact solution
  // by O(dt / (I / F_v)) = 5e-4 relative.
  const FrictionParams coulomb_viscous{0.4, 0.4, 0.1, 0.05, 0.0};
  const double v0 = 10.0, tau_c = 0.4, f_v = 0.1;
  const double t_stop = kInertia / f_v * std::log(1.0 + f_v * v0 / tau_c);
  double v = v0, momentum = kInertia * v0, t = 0.0, worst_velocity_error = 0.0;
  int steps = 0;
  while (v != 0.0 && steps < 100000) {
    const FrictionStep step = step_friction(coulomb_viscous, kInertia, kDt, v, v, 0.0);
    // While sliding the torque is the friction law at this step's speeds.
    if (step.velocity_rad_per_s != 0.0) {
      EXPECT_GE(step.torque_Nm, tau_c + f_v * std::min(v, step.velocity_rad_per_s) - 1e-12);
      EXPECT_LE(step.torque_Nm, tau_c + f_v * std::max(v, step.velocity_rad_per_s) + 1e-12);
    }
    momentum -= step.torque_Nm * kDt;
    v = step.velocity_rad_per_s;
    t += kDt;
    ++steps;
    const double exact = (v0 + tau_c / f_v) * std::exp(-f_v * t / kInertia) - tau_c / f_v;
    if (exact > 0.0) worst_velocity_error = std::max(worst_velocity_error, std::abs(v - exact));
  }
  EXPECT_NEAR(t, t_stop, 2.0 * kDt + 1e-3 * t_stop);
  EXPECT_LT(worst_velocity_error, 1e-3 * v0);
  EXPECT_NEAR(momentum, 0.0, 1e-9 * kInertia * v0);
  // At rest with nothing pushing, friction is zero (not the breakaway torque).
  const FrictionStep rest = step_friction(kFriction, kInertia, kDt, 0.0, 0.0, 0.0);
  EXPECT_EQ(rest.velocity_rad_per_s, 0.0);
  EXPECT_EQ(rest.torque_Nm, 0.0);
}

TEST(Friction, AStuckRotorsFrictionBalancesTheAppliedTorqueExactly) {
  // At rest below the breakaway torque, Newton: friction = applied torque.
  for (const double applied : {0.3, -0.45, 0.499}) {
    const FrictionStep step = step_friction(kFriction, kInertia, kDt, 0.0, kDt * applied / kInertia, 0.0);
    EXPECT_EQ(step.velocity_rad_per_s, 0.0);
    EXPECT_NEAR(step.torque_Nm, applied, 1e-12) << applied;
  }
}

}  // namespace
}  // namespace seabed
