#include "safety/contact_supervisor.h"

#include <gtest/gtest.h>

#include <random>

#include "control/force_estimate.h"
#include "safety/body_regions.h"

namespace seabed {
namespace {

// A tool Jacobian of a well-conditioned pose (sigma_min 0.3 m): tool x from
// joint 1, y from joint 2, z from joint 3; joint 4 does not move the point.
PointJacobian well_conditioned_jacobian() {
  PointJacobian j = PointJacobian::Zero(3, 4);
  j(0, 0) = 0.3;
  j(1, 1) = 0.4;
  j(2, 2) = 0.5;
  return j;
}

ControlOutput output_with(double force_N, const JointVector& tau_c) {
  ControlOutput out;
  // The residual that this force at the tool gives: tau_ext = J^T F, and the
  // force the controller estimates from it.
  out.tool_jacobian = well_conditioned_jacobian();
  out.f_ext_valid = true;
  out.q_hat_rad = JointVector::Zero(tau_c.size());
  out.q_dot_hat_rad_per_s = JointVector::Zero(tau_c.size());
  out.tau_ext_hat_Nm = out.tool_jacobian.transpose() * Eigen::Vector3d(0, 0, force_N);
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
  SupervisorTest() { params_.startup_window_s = 0.0; }  // these start in contact on purpose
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

// --- Modes, the re-arm policy, the detectors and the reactions ------------

// The residual of a force at the tool plus a constant joint-space bias.
ControlOutput biased_output(double force_N, const JointVector& bias_Nm, const JointVector& tau_c) {
  ControlOutput out = output_with(force_N, tau_c);
  out.tau_ext_hat_Nm += bias_Nm;
  out.f_ext_hat_N = estimate_tool_force(out.tool_jacobian, out.tau_ext_hat_Nm).force_N;
  return out;
}

TEST(ForceEstimate, RecoversTheForceAwayFromSingularPosesAndFlagsItNearOne) {
  const PointJacobian j = well_conditioned_jacobian();
  const Eigen::Vector3d f(3.0, -4.0, 12.0);
  const ForceEstimate good = estimate_tool_force(j, j.transpose() * f);
  EXPECT_TRUE(good.valid);
  EXPECT_NEAR(good.sigma_min_m, 0.3, 1e-12);
  EXPECT_LT((good.force_N - f).norm(), 1e-4 * f.norm());
  // Joint 2's lever shrinks to 1 mm: y is nearly out of reach. A 0.5 Nm
  // residual error on joint 2 reads, undamped, as 500 N; damped, it is bounded
  // by e sigma / (sigma^2 + lambda^2) <= e / (2 lambda) with lambda >= 0.05 m.
  PointJacobian near = j;
  near(1, 1) = 0.001;
  JointVector error = JointVector::Zero(4);
  error(1) = 0.5;
  const ForceEstimate bad = estimate_tool_force(near, error);
  EXPECT_FALSE(bad.valid);
  EXPECT_NEAR(bad.sigma_min_m, 0.001, 1e-12);
  EXPECT_LE(bad.force_N.norm(), 0.5 / (2.0 * 0.049));
}

TEST_F(SupervisorTest, AnEstimateOverTheThresholdAtStartUpIsAFaultThatIsTaredNotAContact) {
  SupervisorParams p;  // start-up window 0.1 s, tare 50 ms after
  ContactSupervisor supervisor(p, limits_);
  const JointVector tau = JointVector::Constant(4, 1.0);
  JointVector bias = JointVector::Zero(4);
  bias(2) = 10.0;  // reads as 20 N at the tool
  const SupervisorState& st = supervisor.apply(0.0, biased_output(0.0, bias, tau), pressing_);
  EXPECT_EQ(st.mode, SupervisorMode::kDisarmed);
  EXPECT_EQ(st.disarm_reason, DisarmReason::kStartedInContact);
  EXPECT_FALSE(st.contact_mode);
  EXPECT_EQ(st.tau_m_Nm, tau);  // nothing held
  double t = 0.0;
  while (t < 0.049) supervisor.apply(t += 0.001, biased_output(0.0, bias, tau), pressing_);
  EXPECT_EQ(supervisor.state().mode, SupervisorMode::kDisarmed);
  supervisor.apply(t += 0.002, biased_output(0.0, bias, tau), pressing_);
  EXPECT_EQ(supervisor.state().mode, SupervisorMode::kArmed);
  EXPECT_EQ(supervisor.state().tares, 1);
  EXPECT_GT(supervisor.state().disarmed_since_s, -2.0);
  // Armed on the change: a real 15 N contact on top of the bias is detected
  // in its first period.
  EXPECT_TRUE(supervisor.apply(t += 0.001, biased_output(15.0, bias, tau), pressing_).contact_mode);
  EXPECT_EQ(supervisor.state().entries, 1);
}

TEST_F(SupervisorTest, ASupervisorStuckLeavingAContactSaysItsEstimateIsBiasedAndRearmsOnTheChange) {
  ContactSupervisor supervisor(params_, limits_);
  const JointVector tau = JointVector::Constant(4, 1.0);
  const Reference lifted = reference_at(Eigen::Vector3d(0.4, 0, 0.12));
  supervisor.apply(0.0, output_with(12.0, tau), pressing_);
  ASSERT_TRUE(supervisor.state().contact_mode);
  // The reference moves away; the estimate stays at 12 N (a bias, nothing touches).
  double t = 0.1;
  supervisor.apply(t, output_with(12.0, tau), lifted);
  EXPECT_EQ(supervisor.state().mode, SupervisorMode::kDisarmed);
  EXPECT_EQ(supervisor.state().disarm_reason, DisarmReason::kLeavingContact);
  while (t < 0.1 + 0.5 - 1e-9) supervisor.apply(t += 0.001, output_with(12.0, tau), lifted);
  EXPECT_EQ(supervisor.state().disarm_reason, DisarmReason::kBiasedEstimate);
  EXPECT_EQ(supervisor.state().mode, SupervisorMode::kDisarmed);
  while (t < 0.6 + 0.051) supervisor.apply(t += 0.001, output_with(12.0, tau), lifted);
  EXPECT_EQ(supervisor.state().mode, SupervisorMode::kArmed);
  EXPECT_EQ(supervisor.state().tares, 1);
  // 12 N + 11 N more: the change passes the threshold.
  EXPECT_TRUE(supervisor.apply(t += 0.001, output_with(23.0, tau), pressing_).contact_mode);
}

TEST_F(SupervisorTest, TheHighpassDetectorIgnoresASlowDriftAndCatchesAFastStepInItsFirstPeriod) {
  SupervisorParams p = params_;
  p.detector = DetectorKind::kHighpass;  // time constant 0.5 s
  ContactSupervisor supervisor(p, limits_);
  const JointVector tau = JointVector::Constant(4, 1.0);
  // A model error that grows 40 N over 10 s (4 N/s, slower than any impact):
  // the high-passed residual stays near 4 N/s x 0.5 s = 2 N.
  double t = 0.0, worst = 0.0;
  for (int k = 0; k <= 10000; ++k) {
    t = 0.001 * k;
    const SupervisorState& st = supervisor.apply(t, output_with(4.0 * t, tau), pressing_);
    ASSERT_FALSE(st.contact_mode) << "t = " << t;
    worst = std::max(worst, st.detector_force_N);
  }
  EXPECT_NEAR(worst, 2.0, 0.1);
  // A 12 N step on top.
  EXPECT_TRUE(supervisor.apply(t + 0.001, output_with(4.0 * t + 12.0, tau), pressing_).contact_mode);
  // Held while it lasts: the slow part is frozen in contact mode.
  for (int k = 2; k < 3000; ++k)
    ASSERT_TRUE(supervisor.apply(t + 0.001 * k, output_with(4.0 * t + 12.0, tau), pressing_).contact_mode);
}

TEST_F(SupervisorTest, TheJointDetectorHoldsAtTheContactLevelAndStopsAtTheCollisionLevel) {
  SupervisorParams p = params_;
  p.detector = DetectorKind::kJoint;  // contact 4, 4, 2, 1 Nm; collision 3 x
  ContactSupervisor supervisor(p, limits_);
  const JointVector tau = JointVector::Constant(4, 1.0);
  JointVector r = JointVector::Zero(4);
  r(2) = 1.9;
  EXPECT_FALSE(supervisor.apply(0.0, biased_output(0.0, r, tau), pressing_).contact_mode);
  EXPECT_TRUE(supervisor.state().joint_space);
  r(2) = 2.1;
  EXPECT_TRUE(supervisor.apply(0.001, biased_output(0.0, r, tau), pressing_).contact_mode);
  EXPECT_EQ(supervisor.state().reaction, ReactionKind::kHold);
  ContactSupervisor other(p, limits_);
  r(2) = 6.1;
  EXPECT_TRUE(other.apply(0.0, biased_output(0.0, r, tau), pressing_).contact_mode);
  EXPECT_TRUE(other.state().collision);
  EXPECT_EQ(other.state().reaction, ReactionKind::kStop);
}

TEST_F(SupervisorTest, AnInvalidCartesianEstimateFallsBackToJointSpaceOrDisarmsSayingSo) {
  const JointVector tau = JointVector::Constant(4, 1.0);
  // Near a singular pose: 190 N read from a 0.5 Nm residual.
  ControlOutput singular = output_with(0.0, tau);
  singular.f_ext_valid = false;
  singular.tau_ext_hat_Nm(1) = 0.5;
  singular.f_ext_hat_N = Eigen::Vector3d(0, 190.0, 0);
  ContactSupervisor supervisor(params_, limits_);
  EXPECT_FALSE(supervisor.apply(0.0, singular, pressing_).contact_mode);
  EXPECT_TRUE(supervisor.state().joint_space);
  EXPECT_EQ(supervisor.state().mode, SupervisorMode::kArmed);
  // A real contact there still shows in joint space.
  singular.tau_ext_hat_Nm(1) = 4.5;
  EXPECT_TRUE(supervisor.apply(0.001, singular, pressing_).contact_mode);

  SupervisorParams no_fallback = params_;
  no_fallback.joint_fallback = false;
  ContactSupervisor blind(no_fallback, limits_);
  singular.tau_ext_hat_Nm(1) = 0.5;
  EXPECT_EQ(blind.apply(0.0, singular, pressing_).mode, SupervisorMode::kDisarmed);
  EXPECT_EQ(blind.state().disarm_reason, DisarmReason::kIllConditioned);
  EXPECT_EQ(blind.apply(0.001, output_with(0.0, tau), pressing_).mode, SupervisorMode::kArmed);
}

TEST_F(SupervisorTest, TheAdaptiveThresholdGrowsWithTheToolsSpeed) {
  SupervisorParams p = params_;
  p.detector = DetectorKind::kAdaptive;
  p.adaptive_speed_gain_Ns_per_m = 20.0;
  const JointVector tau = JointVector::Constant(4, 1.0);
  ControlOutput moving = output_with(25.0, tau);
  moving.q_dot_hat_rad_per_s(2) = 2.0;  // 0.5 m/rad x 2 rad/s = 1 m/s: threshold 30 N
  ContactSupervisor supervisor(p, limits_);
  EXPECT_FALSE(supervisor.apply(0.0, moving, pressing_).contact_mode);
  EXPECT_NEAR(supervisor.state().detector_threshold_N, 30.0, 1e-9);
  ControlOutput harder = output_with(31.0, tau);
  harder.q_dot_hat_rad_per_s = moving.q_dot_hat_rad_per_s;
  EXPECT_TRUE(supervisor.apply(0.001, harder, pressing_).contact_mode);
  // At rest the paper's threshold.
  ContactSupervisor still(p, limits_);
  EXPECT_TRUE(still.apply(0.0, output_with(10.5, tau), pressing_).contact_mode);
}

TEST_F(SupervisorTest, TheStopReactionHoldsThePoseOfTheEntryAndPassesTheControllersTorque) {
  SupervisorParams p = params_;
  p.reaction = ReactionKind::kStop;
  ContactSupervisor supervisor(p, limits_);
  ControlOutput out = output_with(12.0, JointVector::Constant(4, 1.0));
  out.q_hat_rad = JointVector::Constant(4, 0.3);
  supervisor.apply(0.0, out, pressing_);
  ASSERT_TRUE(supervisor.state().contact_mode);
  Reference r = pressing_;
  r.q_d_rad = JointVector::Constant(4, 0.9);
  r.q_dot_d_rad_per_s = JointVector::Constant(4, 1.0);
  r.q_ddot_d_rad_per_s2 = JointVector::Constant(4, 1.0);
  ASSERT_TRUE(supervisor.override_reference(0.5, &r));
  EXPECT_EQ(r.q_d_rad, JointVector::Constant(4, 0.3));
  EXPECT_EQ(r.q_dot_d_rad_per_s, JointVector::Zero(4));
  EXPECT_EQ(r.x_d_m, out.tool_position_m);
  // The controller's torque goes through (it tracks the held pose), and the
  // stop stays latched when the force is gone.
  const JointVector other = JointVector::Constant(4, -2.0);
  const SupervisorState& st = supervisor.apply(1.0, output_with(0.0, other), pressing_);
  EXPECT_TRUE(st.contact_mode);
  EXPECT_EQ(st.tau_m_Nm, other);
}

TEST_F(SupervisorTest, TheRetreatReactionMovesTheToolAlongTheForceByTheSetDistance) {
  SupervisorParams p = params_;
  p.reaction = ReactionKind::kRetreat;
  p.retreat_distance_m = 0.03;
  p.retreat_time_s = 0.3;
  ContactSupervisor supervisor(p, limits_);
  ControlOutput out = output_with(12.0, JointVector::Constant(4, 1.0));  // force along +z
  supervisor.apply(0.0, out, pressing_);
  Reference r = pressing_;
  r.q_d_rad = r.q_dot_d_rad_per_s = r.q_ddot_d_rad_per_s2 = JointVector::Zero(4);
  ASSERT_TRUE(supervisor.override_reference(0.15, &r));
  // Half way in time, half way in distance (smoothstep), still moving.
  EXPECT_NEAR((r.x_d_m - out.tool_position_m).z(), 0.015, 1e-9);
  EXPECT_GT(r.q_dot_d_rad_per_s.norm(), 0.0);
  ASSERT_TRUE(supervisor.override_reference(0.4, &r));
  const Eigen::Vector3d moved = out.tool_jacobian * (r.q_d_rad - out.q_hat_rad);
  EXPECT_NEAR(moved.z(), 0.03, 0.03 * 1e-4);
  EXPECT_NEAR(moved.head<2>().norm(), 0.0, 1e-9);
  EXPECT_EQ(r.q_dot_d_rad_per_s, JointVector::Zero(4));
}

TEST_F(SupervisorTest, ASwitchedOffSupervisorIsDisarmedAndSaysWhy) {
  SupervisorParams p = params_;
  p.enabled = false;
  ContactSupervisor supervisor(p, limits_);
  const SupervisorState& st = supervisor.apply(0.0, output_with(50.0, JointVector::Constant(4, 1.0)), pressing_);
  EXPECT_EQ(st.mode, SupervisorMode::kDisarmed);
  EXPECT_EQ(st.disarm_reason, DisarmReason::kSwitchedOff);
  EXPECT_STREQ(to_string(st.disarm_reason), "switched_off");
  p.enabled = true;
  ASSERT_EQ(supervisor.set_params(p), "");
  EXPECT_EQ(supervisor.apply(0.001, output_with(0.0, JointVector::Constant(4, 1.0)), pressing_).mode,
            SupervisorMode::kArmed);
}

// The table pushes the tool up (F_hat +z): into the contact is -z. A hold
// whose tool keeps going down past hold_give_way_m after the dwell is not
// held by anything; one that moves sideways or away (+z) is.
TEST_F(SupervisorTest, AHoldGivesWayToAStopOnceTheToolHasGoneFurtherIntoTheContactThanItsLimit) {
  // The reference lies deep in the table: it never moves away from the contact.
  const Reference deep = reference_at(Eigen::Vector3d(0.4, 0, -1.0));
  ContactSupervisor supervisor(params_, limits_);
  const JointVector held = JointVector::Constant(4, 1.0), other = JointVector::Constant(4, -2.0);
  ControlOutput out = output_with(12.0, held);
  supervisor.apply(0.0, out, deep);
  ASSERT_TRUE(supervisor.state().contact_mode);
  // During the dwell the tool may bounce anywhere: not measured.
  out.tool_position_m.z() = 0.1 - 0.05;
  supervisor.apply(0.02, out, deep);
  EXPECT_LT(supervisor.state().hold_gave_way_s, 0.0);
  // The dwell ends at 0.05 s with the tool at z = 0.05 (the reference point);
  // sideways and away do not count, and 10.9 mm in does not either.
  double t = 0.05;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.4, 0, 0.05), Eigen::Vector3d(0.5, 0.1, 0.05),
                                   Eigen::Vector3d(0.4, 0, 0.2), Eigen::Vector3d(0.4, 0, 0.05 - 0.0109)}) {
    out.tool_position_m = p;
    out.tau_c_Nm = other;
    const SupervisorState& st = supervisor.apply(t, out, deep);
    EXPECT_TRUE(st.contact_mode);
    EXPECT_EQ(st.reaction, ReactionKind::kHold);
    EXPECT_EQ(st.tau_m_Nm, held) << "the hold holds";
    t += 0.01;
  }
  // 11.1 mm in: a stop, with the arm's pose and velocity as its start.
  out.tool_position_m = Eigen::Vector3d(0.4, 0, 0.05 - 0.0111);
  out.q_hat_rad = JointVector::Constant(4, 0.2);
  out.q_dot_hat_rad_per_s = JointVector::Constant(4, 0.5);
  const SupervisorState& st = supervisor.apply(t, out, deep);
  EXPECT_TRUE(st.contact_mode);
  EXPECT_EQ(st.reaction, ReactionKind::kStop);
  EXPECT_DOUBLE_EQ(st.hold_gave_way_s, t);
  EXPECT_NEAR(st.hold_gave_way_depth_m, 0.0111, 1e-12);
  // The held torque blends out over the release blend (0.2 s) into the
  // controller's, which tracks the stop.
  EXPECT_TRUE(st.tau_m_Nm.isApprox(held, 1e-12));
  EXPECT_TRUE(supervisor.apply(t + 0.1, out, deep).tau_m_Nm.isApprox(0.5 * held + 0.5 * other, 1e-12));
  EXPECT_TRUE(supervisor.apply(t + 0.3, out, deep).tau_m_Nm.isApprox(other, 1e-12));
  // The reference decelerates from the arm's velocity to rest in 0.1 s:
  // half way it moves at half the speed and has gone 3/4 of v T / 2.
  Reference r = deep;
  ASSERT_TRUE(supervisor.override_reference(t + 0.05, &r));
  EXPECT_TRUE(r.q_dot_d_rad_per_s.isApprox(JointVector::Constant(4, 0.25), 1e-12));
  EXPECT_TRUE(r.q_d_rad.isApprox(JointVector::Constant(4, 0.2 + 0.5 * 0.0375), 1e-12));
  ASSERT_TRUE(supervisor.override_reference(t + 1.0, &r));
  EXPECT_TRUE(r.q_dot_d_rad_per_s.isZero(0.0));
  EXPECT_TRUE(r.q_d_rad.isApprox(JointVector::Constant(4, 0.2 + 0.5 * 0.05), 1e-12));
  // Latched: the force gone, the stop stays.
  EXPECT_TRUE(supervisor.apply(t + 2.0, output_with(0.0, other), deep).contact_mode);
}

TEST_F(SupervisorTest, OnlyAHoldWithAKnownDirectionGivesWay) {
  const Reference deep = reference_at(Eigen::Vector3d(0.4, 0, -1.0));
  for (const ReactionKind reaction : {ReactionKind::kStop, ReactionKind::kRetreat}) {
    SupervisorParams p = params_;
    p.reaction = reaction;
    ContactSupervisor supervisor(p, limits_);
    ControlOutput out = output_with(12.0, JointVector::Constant(4, 1.0));
    supervisor.apply(0.0, out, deep);
    supervisor.apply(0.06, out, deep);
    out.tool_position_m.z() -= 0.05;
    EXPECT_LT(supervisor.apply(0.1, out, deep).hold_gave_way_s, 0.0) << to_string(reaction);
  }
  // Entered on the joint-space fallback with no valid Cartesian estimate: no
  // direction into the contact, no check.
  SupervisorParams p = params_;
  ContactSupervisor supervisor(p, limits_);
  ControlOutput out = output_with(12.0, JointVector::Constant(4, 1.0));
  out.f_ext_valid = false;
  out.tau_ext_hat_Nm = JointVector::Constant(4, 5.0);
  supervisor.apply(0.0, out, deep);
  ASSERT_TRUE(supervisor.state().contact_mode);
  supervisor.apply(0.06, out, deep);
  out.tool_position_m.z() -= 0.05;
  EXPECT_LT(supervisor.apply(0.1, out, deep).hold_gave_way_s, 0.0);
}

// The default is the deepest compression of the standard's body model at a
// region's quasi-static force limit (F/k), from the shipped table.
TEST(SupervisorParams, TheHoldGiveWayDefaultIsTheBodyModelsDeepestQuasiStaticCompression) {
  double deepest_m = 0.0;
  std::string region;
  for (const BodyRegion& r : iso_ts_15066().regions)
    if (r.quasi_static_force_N / r.spring_constant_N_per_m > deepest_m) {
      deepest_m = r.quasi_static_force_N / r.spring_constant_N_per_m;
      region = r.name;
    }
  EXPECT_NEAR(SupervisorParams{}.hold_give_way_m, deepest_m, 1e-9) << region;
  SupervisorParams p;
  p.hold_give_way_m = 1e-320;
  EXPECT_NE(p.validate(4).find("reaction.hold_give_way_m"), std::string::npos);
}

TEST(SupervisorParams, NameTheFieldOfEachBadDetectorOrReactionSetting) {
  SupervisorParams p;
  p.joint_contact_threshold_Nm = JointVector::Constant(3, 1.0);
  EXPECT_NE(p.validate(4).find("detector.joint_contact_threshold_Nm"), std::string::npos);
  p = SupervisorParams{};
  p.joint_contact_threshold_Nm = JointVector::Constant(4, 5.0);
  p.joint_collision_threshold_Nm = JointVector::Constant(4, 4.0);
  EXPECT_NE(p.validate(4).find("detector.joint_collision_threshold_Nm"), std::string::npos);
  p = SupervisorParams{};
  p.highpass_time_constant_s = 0.0;
  EXPECT_NE(p.validate(4).find("detector.highpass_time_constant_s"), std::string::npos);
  p = SupervisorParams{};
  p.retreat_distance_m = 1.0;
  EXPECT_NE(p.validate(4).find("reaction.retreat_distance_m"), std::string::npos);
  EXPECT_EQ(SupervisorParams{}.validate(4), "");
  DetectorKind d;
  EXPECT_FALSE(detector_from_string("magic", &d));
  ReactionKind r;
  EXPECT_TRUE(reaction_from_string("retreat", &r));
  EXPECT_EQ(r, ReactionKind::kRetreat);
}

}  // namespace
}  // namespace seabed
