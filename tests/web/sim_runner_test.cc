// Covers: web/live_session.cc
// web/sim_runner.cc driven directly: sessions built as the server builds them
// (load_scenario, make_live_session, describe_scene), commands submitted,
// their acknowledgements and the published frames checked. The runner starts
// paused, so that every period it steps is one a test asked for.

#include "web/sim_runner.h"

#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/scenario_loader.h"

namespace seabed::web {
namespace {

using Json = nlohmann::json;

const std::filesystem::path kPick = std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios/pick.json";

LiveWorlds worlds_of(const std::vector<std::string>& overrides = {}, long generation = 1) {
  const Scenario s = load_scenario(kPick, overrides);
  LiveWorlds w;
  w.main = make_live_session(s);
  w.scene = describe_scene(*w.main, overrides, generation);
  return w;
}

struct Runner {
  explicit Runner(LiveWorlds worlds = worlds_of()) {
    SimRunnerConfig config;
    // A push lives until this clock passes its timeout: held still here.
    config.push_clock = [] { return std::chrono::steady_clock::time_point{}; };
    runner = std::make_unique<SimRunner>(config, std::move(worlds));
    runner->set_event_handler([this](const std::string& name, double) {
      std::lock_guard lock(mutex);
      events.push_back(name);
    });
    runner->submit({SimCommand::Pause{}, nullptr});
    runner->start();
  }
  ~Runner() { runner->stop(); }

  // Submits and waits (10 s at most) for the acknowledgement.
  Json apply(SimCommand::Action action) {
    auto promise = std::make_shared<std::promise<Json>>();
    std::future<Json> answer = promise->get_future();
    runner->submit({std::move(action), [promise](const Json& r) { promise->set_value(r); }});
    if (answer.wait_for(std::chrono::seconds(10)) != std::future_status::ready) return {{"timed_out", true}};
    return answer.get();
  }
  // The first frame taken that satisfies `wanted` (10 s at most). A
  // command's acknowledgement comes before the frame that shows it is
  // published, so a test waits for that frame rather than taking the next.
  template <class P>
  Frame frame_where(P wanted) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      if (const Frame* f = runner->take_frame(); f && wanted(*f)) return *f;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "no such frame within 10 s";
    return Frame{};
  }
  std::vector<std::string> events_seen() {
    std::lock_guard lock(mutex);
    return events;
  }

  std::unique_ptr<SimRunner> runner;
  std::mutex mutex;
  std::vector<std::string> events;
};

TEST(SimRunner, StepsExactlyTheAskedPeriodsWhilePaused) {
  Runner r;
  const Json paused = r.apply(SimCommand::Pause{});
  ASSERT_TRUE(paused.value("ok", false)) << paused.dump();
  EXPECT_TRUE(r.runner->paused());
  const double t0_s = paused["t"].get<double>();
  const double period_s = r.runner->scene()->scenario.control_period_s;
  const Json stepped = r.apply(SimCommand::Step{25});
  ASSERT_TRUE(stepped.value("ok", false)) << stepped.dump();
  EXPECT_NEAR(stepped["t"].get<double>() - t0_s, 25 * period_s, 1e-9);
  EXPECT_NEAR(r.runner->time_s() - t0_s, 25 * period_s, 1e-9);
  const Json again = r.apply(SimCommand::Step{1});
  EXPECT_EQ(again["periods"].get<long>() - stepped["periods"].get<long>(), 1);
}

TEST(SimRunner, StepIsRefusedWhileRunning) {
  Runner r;
  ASSERT_TRUE(r.apply(SimCommand::Resume{}).value("ok", false));
  EXPECT_FALSE(r.runner->paused());
  const Json refused = r.apply(SimCommand::Step{1});
  EXPECT_FALSE(refused.value("ok", true));
  EXPECT_EQ(refused["message"], "step: only while paused (send pause first)");
  ASSERT_TRUE(r.apply(SimCommand::Pause{}).value("ok", false));
  const std::vector<std::string> events = r.events_seen();
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[events.size() - 2], "resumed");
  EXPECT_EQ(events.back(), "paused");
}

TEST(SimRunner, TimeScaleIsTakenAtTheNextPeriod) {
  Runner r;
  ASSERT_TRUE(r.apply(SimCommand::TimeScale{2.5}).value("ok", false));
  EXPECT_DOUBLE_EQ(r.runner->time_scale(), 2.5);
}

TEST(SimRunner, RecordStopWithoutStartIsRefusedAndStartReportsItsCap) {
  Runner r;
  const Json stop = r.apply(SimCommand::RecordStop{});
  EXPECT_FALSE(stop.value("ok", true));
  EXPECT_EQ(stop["message"], "record_stop: no recording was started (record_start)");
  const Json start = r.apply(SimCommand::RecordStart{});
  ASSERT_TRUE(start.value("ok", false));
  EXPECT_DOUBLE_EQ(start["cap_s"].get<double>(), 300.0);
  ASSERT_TRUE(r.apply(SimCommand::Step{20}).value("ok", false));  // every 10th period is recorded
  const Json stopped = r.apply(SimCommand::RecordStop{});
  ASSERT_TRUE(stopped.value("ok", false)) << stopped.dump();
  EXPECT_EQ(stopped["samples"], 2);
}

TEST(SimRunner, LiveParamsReachTheFrame) {
  Runner r;
  SupervisorParams supervision = r.runner->scene()->scenario.supervisor;
  supervision.contact_threshold_N = 23.0;
  const ControllerGains gains = r.runner->scene()->scenario.controller.gains;
  const Frame before = r.frame_where([](const Frame&) { return true; });
  ASSERT_NE(before.main.threshold_N, 23.0);
  const Json applied = r.apply(SimCommand::LiveParams{supervision, gains});
  ASSERT_TRUE(applied.value("ok", false)) << applied.dump();
  ASSERT_TRUE(r.apply(SimCommand::Step{1}).value("ok", false));
  // The next period's supervisor uses the new threshold (within the
  // frame's copy of it: exact).
  EXPECT_DOUBLE_EQ(r.frame_where([](const Frame& f) { return f.main.threshold_N == 23.0; }).main.threshold_N, 23.0);
}

TEST(SimRunner, PushShowsInTheFrameUntilPushEnd) {
  Runner r;
  const std::shared_ptr<const SceneInfo> scene = r.runner->scene();
  int link = -1;
  for (std::size_t b = 0; b < scene->body_is_link.size(); ++b)
    if (scene->body_is_link[b]) link = static_cast<int>(b);
  ASSERT_GE(link, 0);
  ASSERT_TRUE(r.apply(SimCommand::Push{link, {0.0, 0.0, -10.0}, {0.0, 0.0, 0.0}}).value("ok", false));
  const Frame pushed = r.frame_where([](const Frame& f) { return f.push_active; });
  EXPECT_TRUE(pushed.push_active);
  EXPECT_EQ(pushed.push_body, link);
  EXPECT_DOUBLE_EQ(pushed.push_force_N.z(), -10.0);
  ASSERT_TRUE(r.apply(SimCommand::PushEnd{}).value("ok", false));
  EXPECT_FALSE(r.frame_where([&](const Frame& f) { return f.seq > pushed.seq && !f.push_active; }).push_active);
}

TEST(SimRunner, ReplaceHandsOverNewSessionsFromTheirStart) {
  Runner r;
  ASSERT_TRUE(r.apply(SimCommand::Step{50}).value("ok", false));
  EXPECT_GT(r.runner->time_s(), 0.0);
  const Json replaced = r.apply(SimCommand::Replace{worlds_of({"control.contact_threshold_N=17"}, 2), "reset"});
  ASSERT_TRUE(replaced.value("ok", false)) << replaced.dump();
  EXPECT_DOUBLE_EQ(replaced["t"].get<double>(), 0.0);
  EXPECT_EQ(r.runner->scene()->generation, 2);
  EXPECT_DOUBLE_EQ(r.runner->scene()->scenario.supervisor.contact_threshold_N, 17.0);
  EXPECT_EQ(r.events_seen().back(), "reset");
  EXPECT_FALSE(r.runner->compare_on());
}

TEST(SimRunner, AStepPendingAtAReplaceIsCancelled) {
  Runner r;
  auto promise = std::make_shared<std::promise<Json>>();
  std::future<Json> step = promise->get_future();
  // Submitted together: the step starts, the replace of the same batch cancels it.
  r.runner->submit({SimCommand::Step{10000}, [promise](const Json& j) { promise->set_value(j); }});
  r.runner->submit({SimCommand::Replace{worlds_of({}, 3), "reset"}, nullptr});
  ASSERT_EQ(step.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  const Json cancelled = step.get();
  EXPECT_FALSE(cancelled.value("ok", true));
  EXPECT_EQ(cancelled["message"], "step cancelled: the scenario was reset");
}

}  // namespace
}  // namespace seabed::web
