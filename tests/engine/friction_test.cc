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

TEST(Friction, DryFrictionFollowsTheStribeckCurve) {
  EXPECT_DOUBLE_EQ(dry_friction_Nm(kFriction, 0.0, 0.0), 0.5);
  EXPECT_NEAR(dry_friction_Nm(kFriction, 0.05, 0.0), 0.4 + 0.1 * std::exp(-1.0), 1e-15);
  EXPECT_NEAR(dry_friction_Nm(kFriction, 1.0, 0.0), 0.4, 1e-12);
  EXPECT_NEAR(dry_friction_Nm(kFriction, 1.0, 5.0), 0.5, 1e-12);
}

TEST(Friction, ReportedTorqueIsWhatRemovedTheMomentum) {
  const FrictionStep step = step_friction(kFriction, kInertia, kDt, 2.0, 2.001, 0.0);
  EXPECT_NEAR(step.torque_Nm, (2.001 - step.velocity_rad_per_s) * kInertia / kDt, 1e-12);
  EXPECT_GT(step.torque_Nm, 0.4);  // opposes the positive motion
}

}  // namespace
}  // namespace seabed
