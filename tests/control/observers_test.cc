#include "control/observers.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seabed {
namespace {

TEST(FrictionObserver, FollowsAStepFrictionWithItsTimeConstant) {
  // A simulated rotor (I = 0.05 kg m^2) driven by 1 Nm against a spring torque
  // of 0.2 Nm and a friction torque that steps to 0.3 Nm at t = 0: the estimate
  // must follow 0.3 (1 - exp(-L t)) within 2 % of the step (first-order low-pass).
  const double inertia = 0.05, L = 20.0, dt = 1e-3;
  FrictionObserver observer(JointVector::Constant(1, inertia), L);
  observer.reset(JointVector::Zero(1));
  double v = 0.0;
  for (int k = 1; k <= 300; ++k) {
    v += dt / inertia * (1.0 - 0.2 - 0.3);
    const double estimate = observer
                                .update(dt, JointVector::Constant(1, 1.0), JointVector::Constant(1, 0.2),
                                        JointVector::Constant(1, v))(0);
    const double t = k * dt;
    EXPECT_NEAR(estimate, 0.3 * (1.0 - std::exp(-L * t)), 0.02 * 0.3) << "t = " << t;
  }
}

TEST(FrictionObserver, AnErrorInTheElasticTorqueShiftsTheEstimateByThatError) {
  // Eq. (10): tau_f_hat -> tau_f - eps. Friction 0.3 Nm, tau_el_hat 0.1 Nm high.
  const double inertia = 0.02, dt = 1e-3;
  FrictionObserver observer(JointVector::Constant(1, inertia), 50.0);
  observer.reset(JointVector::Zero(1));
  double v = 0.0;
  for (int k = 0; k < 1000; ++k) {
    v += dt / inertia * (0.8 - 0.4 - 0.3);
    observer.update(dt, JointVector::Constant(1, 0.8), JointVector::Constant(1, 0.5),
                    JointVector::Constant(1, v));
  }
  EXPECT_NEAR(observer.estimate()(0), 0.3 - 0.1, 1e-6);
}

TEST(MomentumObserver, ConvergesToAStepExternalTorqueWithItsTimeConstant) {
  // One joint, M = 0.2 kg m^2, no gravity or Coriolis: a 2 Nm external torque
  // steps in at t = 0 with 0.5 Nm actuation. r follows 2 (1 - exp(-K_O t)).
  const double m = 0.2, gain = 50.0, dt = 1e-4;
  MomentumObserver observer(1, gain);
  observer.reset(JointVector::Zero(1));
  double q_dot = 0.0;
  const JointVector zero = JointVector::Zero(1);
  for (int k = 1; k <= 2000; ++k) {
    q_dot += dt / m * (0.5 + 2.0);
    const double r = observer.update(dt, JointVector::Constant(1, m * q_dot),
                                     JointVector::Constant(1, 0.5), zero)(0);
    // Within 1 % of the step: the rectangle rule lags by about K_O dt / 2.
    EXPECT_NEAR(r, 2.0 * (1.0 - std::exp(-gain * k * dt)), 0.01 * 2.0);
  }
}

}  // namespace
}  // namespace seabed
