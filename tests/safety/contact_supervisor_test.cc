#include "safety/contact_supervisor.h"

#include <gtest/gtest.h>

#include <random>

namespace seabed {
namespace {

ControlOutput output_with(double force_N, const JointVector& tau_c) {
  ControlOutput out;
  out.tau_c_Nm = tau_c;
  out.tau_damping_Nm = JointVector::Zero(tau_c.size());
  out.tau_friction_Nm = JointVector::Zero(tau_c.size());
  out.f_ext_hat_N = Eigen::Vector3d(0, 0, force_N);  // the table pushes the tool up
  out.tool_position_m = Eigen::Vector3d(0.4, 0, 0.1);
  return out;
}

Reference reference_at(const Eigen::Vector3d& x) {
  Reference r;
  r.x_d_m = x;
  return r;
}

class SupervisorTest : public ::testing::Test {
 protected:
  SupervisorParams params_;  // 10 N, hysteresis 3 N, dwell 50 ms
  JointVector limits_ = JointVector::Constant(4, 10.0);
  Reference pressing_ = reference_at(Eigen::Vector3d(0.4, 0, 0.09));  // 1 cm into the table
};

TEST_F(SupervisorTest, EntersAboveTheThresholdAndHoldsTheTorqueOfThatInstant) {
  ContactSupervisor supervisor(params_, limits_);
  const JointVector a = JointVector::Constant(4, 1.0), b = JointVector::Constant(4, 3.0);
  EXPECT_FALSE(supervisor.apply(0.0, output_with(9.9, a), pressing_).contact_mode);
  EXPECT_EQ(supervisor.state().tau_m_Nm, a);
  EXPECT_TRUE(supervisor.apply(0.001, output_with(10.1, a), pressing_).contact_mode);
  // The controller wants more; the supervisor keeps what it held.
  EXPECT_EQ(supervisor.apply(0.002, output_with(15.0, b), pressing_).tau_m_Nm, a);
  EXPECT_DOUBLE_EQ(supervisor.state().entered_s, 0.001);
}

TEST_F(SupervisorTest, LeavesOnlyBelowTheReleaseLevelAndAfterTheDwell) {
  ContactSupervisor supervisor(params_, limits_);
  const JointVector tau = JointVector::Constant(4, 1.0);
  supervisor.apply(0.0, output_with(12.0, tau), pressing_);
  // 8 N is below the threshold but above the release level (7 N): stays.
  EXPECT_TRUE(supervisor.apply(0.1, output_with(8.0, tau), pressing_).contact_mode);
  // Below the release level but within the dwell of a new entry: stays.
  ContactSupervisor fresh(params_, limits_);
  fresh.apply(0.0, output_with(12.0, tau), pressing_);
  EXPECT_TRUE(fresh.apply(0.02, output_with(1.0, tau), pressing_).contact_mode);
  EXPECT_FALSE(fresh.apply(0.06, output_with(1.0, tau), pressing_).contact_mode);
}

TEST_F(SupervisorTest, LeavesWhenTheReferenceMovesAwayFromTheContact) {
  ContactSupervisor supervisor(params_, limits_);
  const JointVector tau = JointVector::Constant(4, 1.0);
  supervisor.apply(0.0, output_with(12.0, tau), pressing_);
  // Still pressing with 12 N, but the reference is lifted 1 cm above the tool.
  EXPECT_FALSE(supervisor.apply(0.1, output_with(12.0, tau),
                                reference_at(Eigen::Vector3d(0.4, 0, 0.11)))
                   .contact_mode);
}

TEST_F(SupervisorTest, DoesNotReenterTheContactItIsPullingOffUntilTheForceHasFallen) {
  ContactSupervisor supervisor(params_, limits_);
  const JointVector held = JointVector::Constant(4, 1.0), pulling = JointVector::Constant(4, -2.0);
  const Reference lifted = reference_at(Eigen::Vector3d(0.4, 0, 0.12));  // 2 cm above the tool
  supervisor.apply(0.0, output_with(12.0, held), pressing_);
  ASSERT_FALSE(supervisor.apply(0.1, output_with(12.0, pulling), lifted).contact_mode);
  // Still pressing while pulling off, reference back over the contact: no new entry.
  EXPECT_FALSE(supervisor.apply(0.101, output_with(14.0, pulling), pressing_).contact_mode);
  EXPECT_FALSE(supervisor.state().armed);
  EXPECT_EQ(supervisor.state().entries, 1);
  // The force falls below the release level (7 N): the next contact counts.
  EXPECT_FALSE(supervisor.apply(0.2, output_with(6.0, pulling), pressing_).contact_mode);
  EXPECT_TRUE(supervisor.state().armed);
  EXPECT_TRUE(supervisor.apply(0.3, output_with(11.0, pulling), pressing_).contact_mode);
  EXPECT_EQ(supervisor.state().entries, 2);
  EXPECT_TRUE(supervisor.state().held_tau_c_Nm.isApprox(pulling, 1e-12));  // the blend is over
}

TEST_F(SupervisorTest, EntersWithinTheReleaseBlendHoldingTheBlendNotTheControllersTorque) {
  // hand_clamp at 15 N: the controller's torque had wound up against the
  // contact while contact mode held; a re-entry 5 ms into the blend held that
  // torque (a jump to the limits) and flung the arm off and back onto the
  // hand at 446 N. The command must be continuous at an entry.
  ContactSupervisor supervisor(params_, limits_);  // blend 0.2 s, release level 7 N
  const JointVector held = JointVector::Constant(4, 1.0), wound = JointVector::Constant(4, 9.0);
  supervisor.apply(0.0, output_with(12.0, held), pressing_);
  ASSERT_FALSE(supervisor.apply(0.1, output_with(5.0, wound), pressing_).contact_mode);
  // 50 ms into the blend: a quarter of the way from 1 to 9 Nm.
  const JointVector before = supervisor.apply(0.15, output_with(6.0, wound), pressing_).tau_m_Nm;
  EXPECT_TRUE(before.isApprox(JointVector::Constant(4, 3.0), 1e-12)) << before.transpose();
  const SupervisorState& s = supervisor.apply(0.151, output_with(11.0, wound), pressing_);
  ASSERT_TRUE(s.contact_mode);
  const JointVector expected = JointVector::Constant(4, 1.0 + 8.0 * 0.051 / 0.2);
  EXPECT_TRUE(s.held_tau_c_Nm.isApprox(expected, 1e-12)) << s.held_tau_c_Nm.transpose();
  EXPECT_LT((s.tau_m_Nm - before).cwiseAbs().maxCoeff(), 0.05);
  // Once the blend is over an entry holds the controller's torque again.
  ContactSupervisor later(params_, limits_);
  later.apply(0.0, output_with(12.0, held), pressing_);
  later.apply(0.1, output_with(5.0, wound), pressing_);
  EXPECT_TRUE(later.apply(0.31, output_with(11.0, wound), pressing_).held_tau_c_Nm.isApprox(wound, 1e-12));
}

TEST_F(SupervisorTest, HoldsTheFrictionCompensationTooUnlessTold) {
  const JointVector tau = JointVector::Constant(4, 1.0);
  ControlOutput entry = output_with(12.0, tau);
  entry.tau_friction_Nm = JointVector::Constant(4, 0.5);
  ControlOutput later = output_with(12.0, tau);
  later.tau_friction_Nm = JointVector::Constant(4, 2.0);  // the observer integrating on
  ContactSupervisor holding(params_, limits_);
  holding.apply(0.0, entry, pressing_);
  EXPECT_EQ(holding.apply(0.1, later, pressing_).tau_m_Nm, JointVector::Constant(4, 1.5));
  SupervisorParams going_on = params_;
  going_on.hold_friction = false;
  ContactSupervisor paper(going_on, limits_);
  paper.apply(0.0, entry, pressing_);
  EXPECT_EQ(paper.apply(0.1, later, pressing_).tau_m_Nm, JointVector::Constant(4, 3.0));
  // Out of contact mode the friction compensation blends back in with the rest.
  const JointVector out = holding.apply(0.2, output_with(1.0, tau), pressing_).tau_m_Nm;
  ASSERT_FALSE(holding.state().contact_mode);
  EXPECT_TRUE(out.isApprox(JointVector::Constant(4, 1.5), 1e-12)) << out.transpose();
  const JointVector half = holding.apply(0.3, later, pressing_).tau_m_Nm;
  EXPECT_TRUE(half.isApprox(JointVector::Constant(4, 1.0 + 0.5 * 0.5 + 0.5 * 2.0), 1e-12))
      << half.transpose();
}

TEST_F(SupervisorTest, TorqueLimitsApplyLastAndAreReported) {
  ContactSupervisor supervisor(params_, limits_);
  const SupervisorState& s = supervisor.apply(0.0, output_with(0.0, JointVector::Constant(4, 25.0)), pressing_);
  EXPECT_EQ(s.tau_m_Nm, JointVector::Constant(4, 10.0));
  EXPECT_TRUE(s.saturated);
}

TEST_F(SupervisorTest, RefusedParametersLeaveTheRunningOnesAsTheyWere) {
  ContactSupervisor supervisor(params_, limits_);
  SupervisorParams bad = params_;
  bad.contact_threshold_N = -1.0;
  EXPECT_NE(supervisor.set_params(bad).find("contact_threshold_N"), std::string::npos);
  bad = params_;
  bad.hysteresis_N = 20.0;
  EXPECT_NE(supervisor.set_params(bad).find("contact_hysteresis_N"), std::string::npos);
  EXPECT_DOUBLE_EQ(supervisor.params().contact_threshold_N, 10.0);
  SupervisorParams good = params_;
  good.contact_threshold_N = 15.0;
  EXPECT_EQ(supervisor.set_params(good), "");
  EXPECT_DOUBLE_EQ(supervisor.params().contact_threshold_N, 15.0);
}

TEST_F(SupervisorTest, HeldTorqueNeverGrowsInContactModeOverRandomisedRuns) {
  // Property: over random force and torque sequences (and random parameter
  // changes while running), whenever the supervisor is in contact mode on two
  // consecutive periods, the held state-feedback torque is the same.
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> force(0.0, 25.0), torque(-8.0, 8.0), coin(0.0, 1.0);
  int held_periods = 0;
  for (int run = 0; run < 200; ++run) {
    ContactSupervisor supervisor(params_, limits_);
    JointVector previous_held;
    bool previous_mode = false;
    for (int k = 0; k < 500; ++k) {
      if (coin(rng) < 0.01) {
        SupervisorParams p = params_;
        p.contact_threshold_N = 5.0 + 10.0 * coin(rng);
        supervisor.set_params(p);
      }
      JointVector tau(4), friction(4);
      for (int i = 0; i < 4; ++i) tau(i) = torque(rng), friction(i) = 0.2 * torque(rng);
      ControlOutput out = output_with(force(rng), tau);
      out.tau_friction_Nm = friction;
      const SupervisorState& s = supervisor.apply(k * 1e-3, out, pressing_);
      if (s.contact_mode && previous_mode) {
        ASSERT_EQ(s.held_tau_c_Nm, previous_held) << "run " << run << " period " << k;
        // What reaches the drives is the held torque and the held friction
        // compensation (no damping here).
        ASSERT_EQ(s.tau_m_Nm, (s.held_tau_c_Nm + s.held_tau_friction_Nm).cwiseMax(-limits_).cwiseMin(limits_));
        ++held_periods;
      }
      previous_mode = s.contact_mode;
      previous_held = s.held_tau_c_Nm;
    }
  }
  EXPECT_GT(held_periods, 1000) << "the property was hardly exercised";
}

}  // namespace
}  // namespace seabed
