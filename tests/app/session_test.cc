// The session's live-run support (seabed serve): open-ended runs, the user
// push on top of the scripted disturbances, live parameters.
#include "app/session.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace seabed
