// The session's live-run support (seabed serve): open-ended runs, the user
// push on top of the scripted disturbances, live parameters.
#include "app/session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "app/live_params.h"
#include "app/scenario_loader.h"
#include "support/allocation_counter.h"

namespace seabed {
namespace {

Scenario pick(std::vector<std::string> overrides = {}) {
  return load_scenario(std::string(SEABED_SOURCE_ROOT) + "/assets/scenarios/pick.json", overrides);
}

// The base yaw after `periods` control periods.
double q1_after(Session* session, int periods) {
  for (int k = 0; k < periods; ++k) session->step();
  return session->last_sample().q_rad(0);
}

TEST(Session, OpenEndedGoesOnPastItsDurationWithoutKeepingSamples) {
  const Scenario s = pick({"duration_s=0.05"});
  Session bounded(s);
  int steps = 0;
  while (bounded.step()) ++steps;
  EXPECT_EQ(steps + 1, 50);
  EXPECT_EQ(bounded.samples().size(), 50u);
  EXPECT_FALSE(bounded.step());

  Session live(s);
  live.set_open_ended(true);
  for (int k = 0; k < 120; ++k) ASSERT_TRUE(live.step()) << "period " << k;
  EXPECT_FALSE(live.over());
  EXPECT_TRUE(live.samples().empty());
  EXPECT_NEAR(live.last_sample().t_s, 0.12, 1e-12);
  EXPECT_EQ(live.periods_done(), 120);
}

// Heap allocations of 200 control periods after 10 to warm up.
long allocations_per_200_steps(bool open_ended, bool push) {
  Session live(pick());
  live.set_open_ended(open_ended);
  if (push)
    live.set_user_push(live.plant().world().link_body(3), Eigen::Vector3d(0, 5, 0), Eigen::Vector3d::Zero());
  for (int k = 0; k < 10; ++k) live.step();
  testing::AllocationCounter counter;
  for (int k = 0; k < 200; ++k) live.step();
  return counter.stop();
}

// The session's step itself allocates today (8 times a period in pick, the
// same in both modes: in the plant's step, not in what the live mode adds),
// so this compares: open-ended mode and a held user push add no allocation.
TEST(Session, OpenEndedModeAndTheUserPushAddNoAllocationToAStep) {
  if (!testing::AllocationCounter::available()) GTEST_SKIP() << "allocation counting needs glibc and no sanitizer";
  const long bounded = allocations_per_200_steps(false, false);
  EXPECT_EQ(allocations_per_200_steps(true, false), bounded);
  EXPECT_EQ(allocations_per_200_steps(true, true), bounded);
}

TEST(Session, TheUserPushAddsToTheScriptedDisturbances) {
  // A scripted +y push on the tool link for the whole run, and the same user
  // push: each turns the base yaw positive; together they turn it further
  // than either alone (a replacing push would give the one-push value).
  const std::string scripted =
      "disturbances=[{\"body\": \"link4\", \"force_N\": [0, 15, 0], \"start_s\": 0, \"end_s\": 6}]";
  Session none(pick());
  Session script_only(pick({scripted}));
  Session user_only(pick());
  Session both(pick({scripted}));
  const BodyId tool = user_only.plant().world().link_body(3);
  user_only.set_user_push(tool, Eigen::Vector3d(0, 15, 0), Eigen::Vector3d::Zero());
  both.set_user_push(tool, Eigen::Vector3d(0, 15, 0), Eigen::Vector3d::Zero());
  const double q_none = q1_after(&none, 200);
  const double q_script = q1_after(&script_only, 200);
  const double q_user = q1_after(&user_only, 200);
  const double q_both = q1_after(&both, 200);
  // Same force, same body: the scripted and the user push move it alike
  // (to 1e-9 rad: the same forces in the same order).
  EXPECT_NEAR(q_script, q_user, 1e-9);
  EXPECT_GT(q_script - q_none, 1e-3);
  // Two pushes move it further than one: a push that replaced the other would
  // give a ratio of 1. (Measured 2.57, not 2: the response is not linear in
  // the force over these 200 ms, the controller's integral and the friction
  // see to that.)
  EXPECT_GT((q_both - q_none) / (q_script - q_none), 1.5);
  both.clear_user_push();
  EXPECT_FALSE(both.set_user_push(9999, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
}

TEST(Session, AppliesLiveParametersAndRefusesInvalidOnes) {
  Session live(pick());
  SupervisorParams p = live.supervisor().params();
  ControllerGains g = live.controller().gains();
  p.contact_threshold_N = 25.0;
  g.k_q_Nm_per_rad.setConstant(7.0);
  g.integral_zone_m = 0.03;
  EXPECT_EQ(live.apply_live_params(p, g), "");
  EXPECT_DOUBLE_EQ(live.supervisor().params().contact_threshold_N, 25.0);
  EXPECT_DOUBLE_EQ(live.controller().gains().k_q_Nm_per_rad(2), 7.0);
  EXPECT_DOUBLE_EQ(live.controller().gains().integral_zone_m, 0.03);
  SupervisorParams bad = p;
  bad.hysteresis_N = 30.0;  // above the threshold
  g.k_q_Nm_per_rad.setConstant(1.0);
  EXPECT_NE(live.apply_live_params(bad, g), "");
  EXPECT_DOUBLE_EQ(live.supervisor().params().hysteresis_N, p.hysteresis_N);
  EXPECT_DOUBLE_EQ(live.controller().gains().k_q_Nm_per_rad(0), 7.0);
}

// --- the arm against its limits (metrics.json `limits`, the verdict rules) ----

struct LimitFigures {
  std::vector<double> at_torque_limit_s, longest_at_torque_limit_s, max_velocity_ratio;
  std::vector<int> velocity_entries, position_entries;
};

// The limit figures recomputed from the samples alone, written apart from
// compute_limit_metrics: a period is at the torque limit when the command the
// supervisor passed on is the clamp's value, |tau_m| = limit (to the stated
// rounding share); a stretch is a run of such periods; an entry is a period
// over the bound whose predecessor was not.
LimitFigures recompute(const std::vector<Sample>& samples, const RobotDescription& robot, double period_s) {
  LimitFigures f;
  const JointVector torque = robot.torque_limits();
  for (int i = 0; i < robot.dof(); ++i) {
    const JointDescription& joint = robot.joints[static_cast<std::size_t>(i)];
    std::vector<char> at, fast, edge;
    double ratio = 0.0;
    for (const Sample& s : samples) {
      at.push_back(std::abs(std::abs(s.tau_m_Nm(i)) - torque(i)) <= kTorqueLimitTolerance * torque(i));
      ratio = std::max(ratio, std::abs(s.q_dot_rad_per_s(i)) / joint.velocity_limit_rad_per_s);
      fast.push_back(std::abs(s.q_dot_rad_per_s(i)) > kVelocityLimitMargin * joint.velocity_limit_rad_per_s);
      edge.push_back(std::min(s.q_rad(i) - joint.lower_rad, joint.upper_rad - s.q_rad(i)) <= kJointLimitTolerance_rad);
    }
    const auto entries = [](const std::vector<char>& on) {
      int n = 0;
      for (std::size_t k = 0; k < on.size(); ++k) n += on[k] && (k == 0 || !on[k - 1]);
      return n;
    };
    std::size_t longest = 0, count = 0, run = 0;
    for (char a : at) {
      run = a ? run + 1 : 0;
      count += a ? 1 : 0;
      longest = std::max(longest, run);
    }
    f.at_torque_limit_s.push_back(static_cast<double>(count) * period_s);
    f.longest_at_torque_limit_s.push_back(static_cast<double>(longest) * period_s);
    f.max_velocity_ratio.push_back(ratio);
    f.velocity_entries.push_back(entries(fast));
    f.position_entries.push_back(entries(edge));
  }
  return f;
}

const VerdictCheck* find_check(const Metrics& m, const std::string& name) {
  for (const VerdictCheck& c : m.checks)
    if (c.name == name) return &c;
  return nullptr;
}

// A 35 N push sideways on the gripper (0.5 s, as a viewer's mouse push) throws
// the wrist far over its 3 rad/s and joint 3 into its position limit: the run
// goes on (no divergence: that is 30x the limit), the metrics agree with the
// samples, and the velocity rule fails the run.
TEST(Session, APushOverTheVelocityLimitFailsTheVerdictAndTheLimitMetricsAgreeWithTheSamples) {
  Session session(pick({"duration_s=2.5", "expect={}",
                        R"(disturbances=[{"body": "link4", "force_N": [-35, 0, 0], "point_m": [0, 0.1, 0],
                                          "start_s": 1.0, "end_s": 1.5}])"}));
  const Metrics& m = session.run();
  EXPECT_EQ(m.diverged, "");
  const RobotDescription robot = load_robot_description(session.scenario().robot);
  const LimitFigures f = recompute(session.samples(), robot, session.scenario().control_period_s);
  const LimitMetrics& l = m.limits;
  for (int i = 0; i < robot.dof(); ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    EXPECT_NEAR(l.time_at_torque_limit_s[i], f.at_torque_limit_s[i], 1e-9);
    EXPECT_NEAR(l.longest_at_torque_limit_s[i], f.longest_at_torque_limit_s[i], 1e-9);
    EXPECT_EQ(l.max_velocity_ratio[i], f.max_velocity_ratio[i]);
    EXPECT_EQ(l.velocity_limit_exceedances[i], f.velocity_entries[i]);
    EXPECT_EQ(l.joint_limit_hits[i], f.position_entries[i]);
  }
  // What the push does, so that the figures above are not all zeros.
  EXPECT_GT(f.max_velocity_ratio[3], 5.0);
  EXPECT_GT(f.velocity_entries[3], 0);
  EXPECT_GT(f.position_entries[2], 0);
  const VerdictCheck* fast = find_check(m, "joint velocities within the URDF limits");
  ASSERT_NE(fast, nullptr);
  EXPECT_FALSE(fast->pass);
  EXPECT_NE(fast->reason.find("joint 4 at "), std::string::npos) << fast->reason;
  EXPECT_FALSE(m.pass);
  // Without the push the arm stays within every limit and the run passes.
  Session calm(pick({"duration_s=2.5", "expect={}"}));
  const Metrics& c = calm.run();
  EXPECT_TRUE(find_check(c, "joint velocities within the URDF limits")->pass);
  EXPECT_LT(*std::max_element(c.limits.max_velocity_ratio.begin(), c.limits.max_velocity_ratio.end()), 1.0);
  EXPECT_TRUE(c.pass) << (c.failed_expectations.empty() ? "" : c.failed_expectations.front());
}

// The extended controller without contact mode presses on against the
// clamped hand until the wrist's 3 Nm limit stops it (docs/safety.md) and
// holds it there for seconds: over the 0.5 s margin, the run fails; the
// stretch is the samples' longest run at the limit.
TEST(Session, ATorqueLimitHeldPastTheMarginFailsTheVerdict) {
  Session session(load_scenario(std::string(SEABED_SOURCE_ROOT) + "/assets/scenarios/hand_clamp.json",
                                {"duration_s=4", "expect={}", "control.contact_mode=false"}));
  const Metrics& m = session.run();
  const RobotDescription robot = load_robot_description(session.scenario().robot);
  const LimitFigures f = recompute(session.samples(), robot, session.scenario().control_period_s);
  for (int i = 0; i < robot.dof(); ++i) {
    EXPECT_NEAR(m.limits.time_at_torque_limit_s[i], f.at_torque_limit_s[i], 1e-9) << "joint " << i + 1;
    EXPECT_NEAR(m.limits.longest_at_torque_limit_s[i], f.longest_at_torque_limit_s[i], 1e-9) << "joint " << i + 1;
  }
  EXPECT_GT(f.longest_at_torque_limit_s[3], kTorqueLimitTimeMargin_s);
  const VerdictCheck* held = find_check(m, "no joint held at its torque limit");
  ASSERT_NE(held, nullptr);
  EXPECT_FALSE(held->pass);
  EXPECT_NE(held->reason.find("joint 4 held at its 3.00 Nm limit"), std::string::npos) << held->reason;
  EXPECT_FALSE(m.pass);
}

// Issue 17: Session::apply_live_params copies every gain of kLiveGains
// (app/live_params.h, the list web/params.cc calls live) and no other.
TEST(Session, ApplyLiveParamsCopiesEveryLiveGainAndNoOther) {
  Session session(pick());
  ControllerGains gains = session.controller().gains();
  for (const LiveGain& gain : kLiveGains) {
    if (gain.per_joint != nullptr)
      gains.*gain.per_joint *= 1.5;
    else
      gains.*gain.scalar *= 2.0;
  }
  const double filter_s = gains.velocity_filter_s;
  gains.velocity_filter_s = 2.0 * filter_s;  // not a live gain
  EXPECT_EQ(session.apply_live_params(session.scenario().supervisor, gains), "");
  const ControllerGains& applied = session.controller().gains();
  for (const LiveGain& gain : kLiveGains) {
    if (gain.per_joint != nullptr)
      EXPECT_EQ(applied.*gain.per_joint, gains.*gain.per_joint) << gain.path;
    else
      EXPECT_EQ(applied.*gain.scalar, gains.*gain.scalar) << gain.path;
  }
  EXPECT_EQ(applied.velocity_filter_s, filter_s);
}

}  // namespace
}  // namespace seabed
