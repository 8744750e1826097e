// The speed limit against its law: v_allowed(d) = sqrt((margin v_max)^2 + 2 a d),
// v_max = F / sqrt(mu k), mu from the arm's effective mass at the tool point
// (the controller's model) and the zone's body mass, the rate bringing the
// planned and the measured normal speed under it, slewing at a / |v|.

#include "control/speed_limit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "description/robot_description.h"

namespace seabed {
namespace {

const RobotDescription& biorob() {
  static const RobotDescription d = load_robot_description(
      std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/biorob_x5.urdf");
  return d;
}

// The arm at q moving with joint rates q_dot, planned and measured alike, and
// a head zone straight ahead of the tool along its velocity.
struct Approach {
  RobotModel model{biorob()};
  JointVector q, q_dot;
  Eigen::Vector3d tool, velocity;
  ControlOutput estimates;
  Reference reference;
  SpeedLimitParams params;

  explicit Approach(double speed_m_per_s, double gap_m) {
    q.resize(4);
    q << 0.2, 0.3, 1.6, 1.2;
    q_dot.resize(4);
    q_dot << 1.0, 0.0, 0.0, 0.0;  // yaw: the tool moves sideways
    tool = model.tool_pose(q).translation();
    PointJacobian J;
    model.point_jacobian(q, 3, tool, &J);
    const Eigen::Vector3d v = J * q_dot;
    q_dot *= speed_m_per_s / v.norm();
    velocity = J * q_dot;
    estimates.q_hat_rad = q;
    estimates.q_dot_hat_rad_per_s = q_dot;
    estimates.tool_position_m = tool;
    reference.q_d_rad = q;
    reference.q_dot_d_rad_per_s = q_dot;
    reference.time_rate = 1.0;
    params.enabled = true;
    params.margin = 0.8;
    params.deceleration_m_per_s2 = 2.0;
    params.tool_radius_m = 0.05;
    params.distance_m = 0.3;
    SpeedLimitZone head;
    head.name = "head";
    head.radius_m = 0.08;
    head.centre_m = tool + velocity.normalized() * (gap_m + head.radius_m + params.tool_radius_m);
    head.human_mass_kg = 4.4;
    head.stiffness_N_per_m = 150e3;
    head.force_limit_N = 130.0;
    params.zones = {head};
  }

  // The arm's effective mass at the tool along its motion (here also the line to the zone).
  double arm_mass() const {
    JointMatrix M;
    model.mass_matrix(q, &M);
    PointJacobian J;
    model.point_jacobian(q, 3, tool, &J);
    return effective_mass_kg(M, J, velocity.normalized());
  }
  double v_max() const {
    const double m = arm_mass(), mu = m * 4.4 / (m + 4.4);
    return 130.0 / std::sqrt(mu * 150e3);
  }
};

TEST(SpeedLimit, AtTheZoneHoldsTheNormalSpeedToTheMarginOfThePermissibleSpeed) {
  Approach s(0.9, 0.0);
  SpeedLimiter limiter(s.params, s.model);
  SpeedLimitState state;
  for (int k = 0; k < 2000; ++k) {  // 2 s: past the slew
    state = limiter.update(s.estimates, s.reference, 1e-3);
    s.reference.time_rate = state.rate;
    // The arm follows the scaled plan.
    s.estimates.q_dot_hat_rad_per_s = state.rate * s.q_dot;
    s.reference.q_dot_d_rad_per_s = state.rate * s.q_dot;
  }
  // Independent: 130 N over sqrt(mu k), mu from m_R (about 1.2 kg) and the head's 4.4 kg.
  std::printf("  m_R %.3f kg, v_max %.3f m/s, allowed %.3f m/s, rate %.3f\n", state.arm_mass_kg,
              state.permissible_m_per_s, state.allowed_m_per_s, state.rate);
  EXPECT_NEAR(state.arm_mass_kg, s.arm_mass(), 1e-9);
  EXPECT_NEAR(state.permissible_m_per_s, s.v_max(), 1e-9);
  EXPECT_NEAR(state.allowed_m_per_s, 0.8 * s.v_max(), 1e-9);
  EXPECT_NEAR(state.rate * 0.9, 0.8 * s.v_max(), 1e-6);
  EXPECT_EQ(state.zone, 0);
}

TEST(SpeedLimit, FartherOutAllowsWhatBrakingAtTheDecelerationStillSheds) {
  for (const double gap : {0.05, 0.1, 0.2}) {
    SCOPED_TRACE(gap);
    Approach s(2.0, gap);
    SpeedLimiter limiter(s.params, s.model);
    const SpeedLimitState& state = limiter.update(s.estimates, s.reference, 1e-3);
    const double v = 0.8 * s.v_max();
    EXPECT_NEAR(state.allowed_m_per_s, std::sqrt(v * v + 2.0 * 2.0 * gap), 1e-9);
    EXPECT_NEAR(state.gap_m, gap, 1e-9);
  }
}

TEST(SpeedLimit, ChangesTheRateByAtMostTheDecelerationOverTheSpeed) {
  Approach s(0.9, 0.0);
  SpeedLimiter limiter(s.params, s.model);
  const SpeedLimitState& state = limiter.update(s.estimates, s.reference, 1e-3);
  // Wants about 0.3, may go 2 m/s^2 / 0.9 m/s x 1 ms below 1 in one period.
  EXPECT_NEAR(state.rate, 1.0 - 2.0 / 0.9 * 1e-3, 1e-9);
  EXPECT_NEAR(state.rate_dot_per_s, -2.0 / 0.9, 1e-6);
}

// The soft arm overshoots its plan: the measured speed, not the planned one,
// decides then.
TEST(SpeedLimit, SlowsThePlanWhenTheMeasuredSpeedIsAboveTheAllowedOne) {
  Approach s(0.9, 0.0);
  SpeedLimiter limiter(s.params, s.model);
  const double allowed = 0.8 * s.v_max();
  // The plan already slow enough (at the allowed speed), the arm 30 % faster.
  s.reference.q_dot_d_rad_per_s = s.q_dot * (allowed / 0.9);
  s.estimates.q_dot_hat_rad_per_s = s.q_dot * (1.3 * allowed / 0.9);
  SpeedLimitState state;
  for (int k = 0; k < 200; ++k) {
    state = limiter.update(s.estimates, s.reference, 1e-3);
    s.reference.time_rate = state.rate;
    s.reference.q_dot_d_rad_per_s = state.rate * s.q_dot * (allowed / 0.9);
  }
  // It keeps lowering the rate while the arm stays too fast (here it does not respond at all).
  EXPECT_LT(state.rate, 0.5);
  EXPECT_NEAR(state.measured_normal_m_per_s, 1.3 * allowed, 1e-9);
}

TEST(SpeedLimit, LeavesTheTimingAloneAwayFromZonesAndWhenMovingAway) {
  {
    Approach s(0.9, 0.5);  // beyond distance_m
    SpeedLimiter limiter(s.params, s.model);
    const SpeedLimitState& state = limiter.update(s.estimates, s.reference, 1e-3);
    EXPECT_EQ(state.rate, 1.0);
    EXPECT_EQ(state.zone, -1);
  }
  {
    Approach s(0.9, 0.0);
    s.estimates.q_dot_hat_rad_per_s = -s.q_dot;  // backing off
    s.reference.q_dot_d_rad_per_s = -s.q_dot;
    SpeedLimiter limiter(s.params, s.model);
    EXPECT_EQ(limiter.update(s.estimates, s.reference, 1e-3).rate, 1.0);
  }
  {
    Approach s(0.9, 0.0);
    s.params.enabled = false;
    SpeedLimiter limiter(s.params, s.model);
    EXPECT_EQ(limiter.update(s.estimates, s.reference, 1e-3).rate, 1.0);
  }
}

// A backed (clamped) body part cannot move away: mu = m_R, a lower v_max.
TEST(SpeedLimit, AClampedZoneTakesTheWholeArmMass) {
  Approach s(0.9, 0.0);
  s.params.zones[0].human_mass_kg = std::numeric_limits<double>::infinity();
  SpeedLimiter limiter(s.params, s.model);
  const SpeedLimitState& state = limiter.update(s.estimates, s.reference, 1e-3);
  EXPECT_NEAR(state.permissible_m_per_s, 130.0 / std::sqrt(s.arm_mass() * 150e3), 1e-9);
  EXPECT_LT(state.permissible_m_per_s, s.v_max());
}

TEST(SpeedLimit, RejectsParametersItCannotUse) {
  SpeedLimitParams p;
  EXPECT_EQ(p.validate(), "");
  p.margin = 0.0;
  EXPECT_NE(p.validate(), "");
  p = SpeedLimitParams{};
  p.deceleration_m_per_s2 = -1.0;
  EXPECT_NE(p.validate(), "");
  p = SpeedLimitParams{};
  p.zones.push_back(SpeedLimitZone{});
  p.zones.back().force_limit_N = 0.0;
  EXPECT_NE(p.validate(), "");
}

}  // namespace
}  // namespace seabed
