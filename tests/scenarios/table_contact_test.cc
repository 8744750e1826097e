// Paper section V.A, Fig. 6: the pick with its lowest point 1 cm inside the
// table (claim 3 of docs/paper-reproduction.md), and the momentum observer's
// force estimate against Bullet's true contact force.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "engine/world.h"
#include "scenario_support.h"

namespace seabed {
namespace {

using testing::run_scenario;

testing::Run table(const std::string& controller, bool contact_mode) {
  testing::Run run = run_scenario(
      "table_contact", {"control.controller=\"" + controller + "\"",
                        std::string("control.contact_mode=") + (contact_mode ? "true" : "false")});
  const ContactMetrics& c = run.metrics.contact;
  std::printf("%-8s contact mode %-3s: first contact %.3f s, mode %.3f s, mean force %.2f N, "
              "drift: force %+.2f %%/s, tau_c %+.2f %%/s, joint torque %+.2f %%/s\n",
              controller.c_str(), contact_mode ? "on" : "off", c.first_true_contact_s,
              c.mode_entered_s, c.mean_contact_force_N, 100 * c.contact_force_drift_per_s,
              100 * c.control_torque_drift_per_s, 100 * c.joint_torque_drift_per_s);
  return run;
}

TEST(TableContactReproduction, BasicControllerKeepsPressingHarder) {
  // The paper's basic controller has no contact mode; its integral winds up.
  const ContactMetrics c = table("basic", false).metrics.contact;
  ASSERT_GE(c.first_true_contact_s, 0.0) << "the gripper never touched the table";
  // The force grows by over 5 % a second. (|tau_c| itself falls: pressing down
  // relieves the shoulder of part of its gravity load.)
  EXPECT_GT(c.contact_force_drift_per_s, 0.05);
}

TEST(TableContactReproduction, ExtendedControllerWithoutContactModeAlsoPressesHarder) {
  // Equilibrium-controlled stiffness and the friction observer integrate the
  // error too: the reason for contact mode (paper section IV.F).
  const ContactMetrics c = table("extended", false).metrics.contact;
  EXPECT_GT(c.contact_force_drift_per_s, 0.05);
}

TEST(TableContactReproduction, ContactModeHoldsTorqueAndForceNearlyConstant) {
  const testing::Run run = table("extended", true);
  const ContactMetrics& c = run.metrics.contact;
  ASSERT_GE(c.mode_entered_s, 0.0) << "contact mode never entered";
  // Detection within 20 ms of the first true contact (the observer's 1/K_O).
  EXPECT_LT(c.mode_entered_s - c.first_true_contact_s, 0.020);
  EXPECT_GT(c.time_in_contact_mode_s, 2.5);
  // The held torque does not change (the property test in tests/safety says
  // so exactly; here through the whole loop, within 0.1 %/s).
  EXPECT_LT(std::abs(c.control_torque_drift_per_s), 0.001);
  // Joint torque and contact force: under 2 %/s (claim 6 of
  // docs/paper-reproduction.md), against +22 %/s without contact mode.
  // Measured +0.1 and -0.2 %/s; 2.9 and -3.6 %/s when the friction
  // compensation goes on in contact mode (the next test).
  EXPECT_LT(std::abs(c.joint_torque_drift_per_s), 0.02);
  EXPECT_LT(std::abs(c.contact_force_drift_per_s), 0.02);
}

TEST(TableContactReproduction, FrictionCompensationGoingOnInContactModeLetsTheForceDrift) {
  // The friction observer fed back integrates the held torque minus the
  // spring torques: with it going on under a held tau_c the motors move and
  // the arm drifts on the table (docs/controllers.md). This is why the
  // supervisor holds it by default; the figures are the cross-check.
  const testing::Run held = table("extended", true);
  const testing::Run going_on = run_scenario(
      "table_contact", {"control.controller=\"extended\"", "control.contact_hold_friction=false"});
  const ContactMetrics& h = held.metrics.contact;
  const ContactMetrics& g = going_on.metrics.contact;
  std::printf("force drift: held %+.2f %%/s, going on %+.2f %%/s; joint torque %+.2f / %+.2f %%/s\n",
              100 * h.contact_force_drift_per_s, 100 * g.contact_force_drift_per_s,
              100 * h.joint_torque_drift_per_s, 100 * g.joint_torque_drift_per_s);
  ASSERT_GE(g.mode_entered_s, 0.0);
  EXPECT_GT(std::abs(g.contact_force_drift_per_s), 5.0 * std::abs(h.contact_force_drift_per_s));
  EXPECT_GT(std::abs(g.joint_torque_drift_per_s), 5.0 * std::abs(h.joint_torque_drift_per_s));
}

TEST(TableContactReproduction, ObserverForceEstimateFollowsTheTrueContactForce) {
  // Once the impact has passed (1 s after the first contact), the momentum
  // observer's |F_ext_hat|, from the encoders and the model only, against
  // Bullet's summed contact force on the arm: on average within 10 % (the
  // bias), sample by sample within 25 % on average (the estimate carries
  // encoder-difference noise of about 1 N). Measured: bias 3 %, mean
  // deviation 15 % of a 7.3 N force.
  const testing::Run run = table("extended", true);
  const double from = run.metrics.contact.first_true_contact_s + 1.0;
  double deviation = 0.0, estimate = 0.0, force = 0.0;
  int n = 0;
  for (const Sample& s : run.session->samples()) {
    if (s.t_s < from || !s.in_contact) continue;
    deviation += std::abs(s.f_ext_hat_N.norm() - s.f_contact_true_N.norm());
    estimate += s.f_ext_hat_N.norm();
    force += s.f_contact_true_N.norm();
    ++n;
  }
  ASSERT_GT(n, 1000);
  std::printf("observer vs true force: mean %.2f N vs %.2f N, mean |deviation| %.2f N\n",
              estimate / n, force / n, deviation / n);
  EXPECT_LT(std::abs(estimate - force), 0.10 * force);
  EXPECT_LT(deviation, 0.25 * force);
}

// Bullet's early exit (physics.solver_residual_threshold_N2s2, default 1e-18
// (N s)^2; docs/performance.md, "Bullet's solver") against all 50 iterations
// (threshold 0) over the pick, the impact and the held contact, up to just
// before the lift. The bounds are the solver's own scatter over the same
// hold: 50 and 400 iterations run to the end differ by 1.1e-4 rad. A looser
// threshold fails them (1e-6: 1.1e-3 rad and 0.27 N).
TEST(SolverEarlyExit, TheDefaultMovesTheHeldContactLessThanTheIterationCountItselfDoes) {
  ASSERT_GT(WorldConfig{}.solver_residual_threshold_N2s2, 0.0) << "no early exit by default: nothing to compare";
  const testing::Run early = run_scenario("table_contact", {"duration_s=5.9"});
  const testing::Run all =
      run_scenario("table_contact", {"duration_s=5.9", "physics.solver_residual_threshold_N2s2=0"});
  const std::vector<Sample>& a = early.session->samples();
  const std::vector<Sample>& b = all.session->samples();
  ASSERT_EQ(a.size(), b.size());
  double worst_q_rad = 0.0, worst_force_N = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    worst_q_rad = std::max(worst_q_rad, (a[k].q_rad - b[k].q_rad).cwiseAbs().maxCoeff());
    worst_force_N = std::max(worst_force_N, (a[k].f_contact_true_N - b[k].f_contact_true_N).norm());
  }
  std::printf("early exit against all 50 iterations: |dq| <= %.2e rad, |dF| <= %.3f N\n", worst_q_rad, worst_force_N);
  EXPECT_LT(worst_q_rad, 1.1e-4);
  EXPECT_LT(worst_force_N, 0.1);  // the mean held force is 7.8 N
  // The impact peak is the same to rounding, and so is contact mode.
  EXPECT_NEAR(early.metrics.contact.max_true_force_N, all.metrics.contact.max_true_force_N,
              1e-6 * all.metrics.contact.max_true_force_N);
  EXPECT_EQ(early.metrics.contact.mode_entered_s, all.metrics.contact.mode_entered_s);
}

}  // namespace
}  // namespace seabed
