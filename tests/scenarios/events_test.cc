// World events tied to the motion (world.events, docs/scenarios.md): a grasp
// bound to a stop point fires when the stop point's gate opens, and a timed
// grasp that fires before its stop point's gate opened is a warning.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "app/scenario_loader.h"
#include "app/session.h"
#include "scenario_support.h"

namespace seabed {
namespace {

const std::filesystem::path kTestScenarios = std::filesystem::path(SEABED_SOURCE_ROOT) / "tests/data/scenarios";

testing::Run run_test_scenario(const std::string& name, const std::vector<std::string>& overrides) {
  testing::Run run;
  run.session = std::make_unique<Session>(load_scenario(kTestScenarios / (name + ".json"), overrides));
  run.metrics = run.session->run();
  return run;
}

const StopPointRecord& stop_point(const Metrics& m, const std::string& name) {
  const auto it = std::find_if(m.stop_points.begin(), m.stop_points.end(),
                               [&](const StopPointRecord& s) { return s.name == name; });
  EXPECT_NE(it, m.stop_points.end()) << name;
  return *it;
}

long count_containing(const std::vector<std::string>& texts, const std::string& part) {
  return std::count_if(texts.begin(), texts.end(),
                       [&](const std::string& t) { return t.find(part) != std::string::npos; });
}

// When the world first holds `body`, as the safety recorder saw it after
// each period: the event fired in the period before (its start time).
double first_held_s(const Session& session, const std::string& body) {
  const std::vector<ObjectTrack>& objects = session.safety_record().objects();
  const auto it = std::find_if(objects.begin(), objects.end(), [&](const ObjectTrack& o) { return o.name == body; });
  EXPECT_NE(it, objects.end()) << body;
  const auto held = std::find(it->grasped.begin(), it->grasped.end(), 1);
  if (held == it->grasped.end()) return -1.0;
  const std::size_t period = static_cast<std::size_t>(held - it->grasped.begin());
  return session.samples()[period].t_s - session.scenario().control_period_s;
}

TEST(WorldEvents, ATimedGraspBeforeTheArmReachesItsStopPointIsAWarning) {
  const testing::Run run = run_test_scenario("timed_grasp_early", {});
  const Metrics& m = run.metrics;
  const StopPointRecord& grasp = stop_point(m, "grasp");
  const double fired_s = run.session->event_fired_s().at(0);
  ASSERT_NEAR(fired_s, 2.8, 1e-9) << "a timed event fires at its time";
  // The case itself: the arm is not at the grasp point when the grasp fires.
  ASSERT_TRUE(grasp.reached_s < 0.0 || grasp.reached_s > fired_s)
      << "the grasp point is reached in time now: pick another case";
  EXPECT_EQ(count_containing(m.warnings, "a timed event before its stop point: the grasp of 'object' at t = 2.800 s "
                                         "fired before the gate of stop point 'grasp'"),
            1)
      << ::testing::PrintToString(m.warnings);
  // The same grasp bound to the stop point waits for it: no warning.
  const testing::Run bound = run_test_scenario("timed_grasp_early", {R"(world.events.0={"at_stop": "grasp", "grasp": "object"})"});
  EXPECT_EQ(count_containing(bound.metrics.warnings, "a timed event before its stop point"), 0)
      << ::testing::PrintToString(bound.metrics.warnings);
}

TEST(WorldEvents, ATimedGraspAfterItsStopPointsGateOpenedIsNoWarning) {
  // Bound, the grasp shows when the gate opens on this approach; timed 0.2 s
  // later, the run is the same up to then.
  const testing::Run bound =
      run_test_scenario("timed_grasp_early", {R"(world.events.0={"at_stop": "grasp", "grasp": "object"})"});
  const double reached_s = stop_point(bound.metrics, "grasp").reached_s;
  ASSERT_GT(reached_s, 0.0) << "the gate never opened";
  ASSERT_LT(reached_s + 0.2, 5.0) << "the gate opens too late for this case";
  const testing::Run late = run_test_scenario(
      "timed_grasp_early", {"world.events.0.time_s=" + std::to_string(reached_s + 0.2)});
  EXPECT_NEAR(stop_point(late.metrics, "grasp").reached_s, reached_s, 1e-9);
  EXPECT_EQ(count_containing(late.metrics.warnings, "a timed event before its stop point"), 0)
      << ::testing::PrintToString(late.metrics.warnings);
}

// payload_lift binds its grasp and release to the stop points "grasp" and
// "release". Three accounts of when the grasp happened must agree: the
// session's fire time, the trajectory's gate-open time of the stop point, and
// the first period the world holds the object (the safety recorder, from
// Bullet's constraint) less one period.
TEST(WorldEvents, ABoundGraspFiresWhenItsStopPointsGateOpens) {
  const testing::Run run = testing::run_scenario("payload_lift", {});
  const Metrics& m = run.metrics;
  const Session& session = *run.session;
  const double period_s = session.scenario().control_period_s;
  ASSERT_EQ(session.scenario().grasps.size(), 2u);
  ASSERT_EQ(session.scenario().grasps[0].at_stop, "grasp");
  const StopPointRecord& grasp = stop_point(m, "grasp");
  ASSERT_GT(grasp.reached_s, 0.0) << "the gate never opened";
  const double fired_s = session.event_fired_s()[0];
  // Fired in the period the gate opened, before the plant stepped: the same
  // time; one control period is the resolution of either.
  EXPECT_NEAR(fired_s, grasp.reached_s, period_s);
  EXPECT_NEAR(first_held_s(session, "object"), grasp.reached_s, period_s);
  // The release, bound to "release", when that gate opened (if it did).
  const StopPointRecord& release = stop_point(m, "release");
  if (release.reached_s >= 0.0)
    EXPECT_NEAR(session.event_fired_s()[1], release.reached_s, period_s);
  else
    EXPECT_LT(session.event_fired_s()[1], 0.0);
  EXPECT_EQ(count_containing(m.warnings, "a timed event before its stop point"), 0)
      << ::testing::PrintToString(m.warnings);
}

}  // namespace
}  // namespace seabed
