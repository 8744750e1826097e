// Covers: web/server.cc web/hello.cc web/replay.cc web/control_worker.cc web/ws_sessions.cc web/stream.cc web/http_routes.cc
// The server of `seabed serve` on loopback with real clients: the protocol of
// docs/protocol.md message by message, its refusals, its limits and the
// simulation behind it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "app/scenario_loader.h"
#include "app/session.h"
#include "description/input_error.h"
#include "description/robot_description.h"
#include "tests/web/web_test_support.h"

namespace seabed::testing {
namespace {

web::ServeOptions paused_options() {
  web::ServeOptions o = loopback_options();
  o.start_paused = true;
  return o;
}

Json get_json(httplib::Client& http, const std::string& path, int* status = nullptr) {
  auto res = http.Get(path.c_str());
  if (!res) return nullptr;
  if (status) *status = res->status;
  return Json::parse(res->body);
}

Json post_json(httplib::Client& http, const std::string& path, const Json& body, int* status = nullptr) {
  auto res = http.Post(path.c_str(), body.dump(), "application/json");
  if (!res) return nullptr;
  if (status) *status = res->status;
  return Json::parse(res->body);
}

TEST(Server, GreetsEachClientWithTheSceneTheParametersAndItsState) {
  LiveServer live;
  Json hello;
  auto client = connect(live, &hello);
  ASSERT_TRUE(client);
  EXPECT_EQ(hello["protocol"], 1);
  EXPECT_EQ(hello["mode"], "live");
  EXPECT_EQ(hello["robot_url"], "/robots/biorob_x5/biorob_x5.urdf");
  EXPECT_EQ(hello["joints"].size(), 4u);
  EXPECT_EQ(hello["links"].size(), 4u);
  EXPECT_EQ(hello["scenario"]["name"], "table_contact");
  EXPECT_EQ(hello["scenario"]["file"], "assets/scenarios/table_contact.json");
  EXPECT_DOUBLE_EQ(hello["scenario"]["duration_s"].get<double>(), 7.5);
  ASSERT_EQ(hello["objects"].size(), 1u);
  EXPECT_EQ(hello["objects"][0]["name"], "table");
  EXPECT_EQ(hello["objects"][0]["shape"], "box");
  EXPECT_EQ(hello["objects"][0]["size"], Json({0.6, 1.0, 0.05}));
  EXPECT_FALSE(hello["objects"][0]["dynamic"].get<bool>());
  // table_contact: 5.8 s of waypoints and dwells, a point every 20 ms.
  EXPECT_GE(hello["path"]["points"].size(), 290u);
  EXPECT_DOUBLE_EQ(hello["params"]["control.contact_threshold_N"].get<double>(), 4.0);
  EXPECT_EQ(hello["params"]["control.controller"], "extended");
  EXPECT_FALSE(hello["paused"].get<bool>());
  EXPECT_DOUBLE_EQ(hello["time_scale"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(hello["stream_hz"].get<double>(), 60.0);
  EXPECT_TRUE(hello["compare"].is_null());
  EXPECT_TRUE(hello["client_id"].is_number_integer());
}

TEST(Server, StreamsStateFramesWithEveryFieldAtMostAtTheStreamRate) {
  web::ServeOptions o = loopback_options();
  o.stream_hz = 30.0;
  LiveServer live(o);
  auto client = connect(live);
  ASSERT_TRUE(client);
  const Json first = next_of_type(*client, "state");
  ASSERT_FALSE(first.is_null());
  for (const char* key : {"seq", "t", "q", "theta", "q_d", "tau_m", "tau_el_hat", "tau_ext_hat", "f_ext_hat",
                          "f_ext_hat_norm", "f_contact_true", "f_contact_true_norm", "contact_mode",
                          "in_contact", "threshold_N", "release_N", "contacts", "objects", "ee",
                          "joint_error", "paused", "time_scale", "real_time_factor", "push", "supervisor",
                          "f_ext_valid", "alarms"})
    EXPECT_TRUE(first.contains(key)) << key;
  EXPECT_EQ(first["q"].size(), 4u);
  EXPECT_EQ(first["f_ext_hat"].size(), 3u);
  EXPECT_EQ(first["ee"]["p"].size(), 3u);
  EXPECT_EQ(first["objects"][0]["name"], "table");
  EXPECT_EQ(first["objects"][0]["q"].size(), 4u);
  EXPECT_TRUE(first["push"].is_null());
  // The server never sends more than stream_hz: the frames it serialised
  // between two readings taken inside a measured wall interval. Counted on
  // the server's side: frames that queued up at this client while the test
  // thread waited for the CPU (the sanitizer build on a loaded machine) would
  // otherwise arrive in a burst and count as a faster stream. Ticks are at
  // least a period apart and a late one is not made up: at most 30 W + 2.
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t serialised_before = live.server->stream_stats().frames_serialised;
  int frames = 0;
  double last_t = first["t"].get<double>();
  long last_seq = first["seq"].get<long>();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(1)) {
    const Json s = next_of_type(*client, "state", 5000);
    ASSERT_FALSE(s.is_null());
    EXPECT_GT(s["seq"].get<long>(), last_seq);
    EXPECT_GE(s["t"].get<double>(), last_t);
    last_seq = s["seq"].get<long>();
    last_t = s["t"].get<double>();
    ++frames;
  }
  const std::uint64_t serialised = live.server->stream_stats().frames_serialised - serialised_before;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LE(static_cast<double>(serialised), 30.0 * wall_s + 2.0);
  EXPECT_GE(frames, 3);
}

TEST(Server, StreamsEachPhantomsForceAgainstItsIsoLimit) {
  web::ServeOptions o = loopback_options();
  o.scenario = std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios/hand_clamp.json";
  o.time_scale = 4.0;
  LiveServer live(o);
  auto client = connect(live);
  ASSERT_TRUE(client);
  // The force on the hand phantom through the contact list, which holds the
  // period's last substep only.
  const auto last_step_N = [](const Json& m) {
    double sum = 0.0;
    const Json& name = m["phantoms"][0]["name"];
    for (const Json& c : m["contacts"])
      if (c["other"] == name || c["body"] == name) sum += c["f"].get<double>();
    return sum;
  };
  // The phantom's force is the largest over the period's substeps, so it is
  // never below its last substep's: checked on every frame up to the first
  // that shows the hand pressed in its last substep too (the gripper reaches
  // the hand about 1.5 s into the run; a first touch may bounce off within a
  // period, leaving the last substep without contact).
  int frames = 0;
  int below_last_step = 0;
  const Json pressing = next_of_type(*client, "state", 60000, [&](const Json& m) {
    if (m["phantoms"].size() != 1) return false;
    ++frames;
    const double force_N = m["phantoms"][0]["force_N"].get<double>();
    const double last_N = last_step_N(m);
    if (force_N < last_N - 1e-9) ++below_last_step;
    return force_N > 1.0 && last_N > 0.0;
  });
  ASSERT_FALSE(pressing.is_null()) << "no frame with the hand phantom pressed";
  EXPECT_EQ(below_last_step, 0) << "of " << frames << " frames";
  const Json& hand = pressing["phantoms"][0];
  EXPECT_EQ(hand["region"], "hand");
  EXPECT_EQ(hand["kind"], "quasi_static");
  EXPECT_DOUBLE_EQ(hand["limit_N"].get<double>(), 140.0);
  EXPECT_EQ(hand["over_limit"].get<bool>(), hand["force_N"].get<double>() > 140.0);
  EXPECT_GE(hand["force_N"].get<double>(), last_step_N(pressing) - 1e-9);
}

// The state after `periods` more control periods of a paused run.
Json state_after_steps(web::WsClient& client, httplib::Client& http, int periods) {
  const Json step = request(client, {{"type", "command"}, {"name", "step"}, {"periods", periods}}, 60000);
  EXPECT_EQ(step["type"], "ack") << step.dump();
  if (step["type"] != "ack") return nullptr;
  Json state;
  EXPECT_TRUE(eventually([&] {
    state = get_json(http, "/api/state");
    return state["periods"] == step["periods"];
  }));
  return state;
}

web::ServeOptions paused_scenario(const std::string& name, std::vector<std::string> overrides = {}) {
  web::ServeOptions o = loopback_options();
  o.start_paused = true;
  o.scenario = std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios" / name;
  o.overrides = std::move(overrides);
  return o;
}

// The stream's supervisor against a headless session of the same scenario,
// stepped alongside (the simulation is deterministic): the same mode and
// reason, the Cartesian estimate's validity, the time the mode began and
// the time disarmed, every 100 periods over table_contact's approach and
// touch. Armed in free motion, in contact mode from the touch on.
TEST(Server, StreamsTheSupervisorsModeAsTheSessionHasIt) {
  LiveServer live(paused_scenario("table_contact.json"));
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  auto http = live.http();
  Session session(load_scenario(std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios/table_contact.json"));
  session.set_open_ended(true);
  SupervisorMode mode = SupervisorMode::kArmed;
  double since_s = 0.0, disarmed_s = 0.0;
  std::vector<std::string> modes;  // as the stream showed them, in turn
  Json first_contact;              // the first state in contact mode
  // The session's first change of mode: when, and to what.
  double first_change_s = -1.0;
  SupervisorMode first_change = SupervisorMode::kArmed;
  for (int chunk = 0; chunk < 30; ++chunk) {
    for (int k = 0; k < 100; ++k) {
      ASSERT_TRUE(session.step());
      const Sample& x = session.last_sample();
      if (x.supervisor_mode != mode && first_change_s < 0.0) {
        first_change_s = x.t_s;
        first_change = x.supervisor_mode;
      }
      if (x.supervisor_mode != mode) since_s = x.t_s;
      mode = x.supervisor_mode;
      if (mode == SupervisorMode::kDisarmed) disarmed_s += 1e-3;
    }
    const Json state = state_after_steps(*client, http, 100);
    ASSERT_FALSE(state.is_null());
    const Sample& x = session.last_sample();
    SCOPED_TRACE("t = " + std::to_string(x.t_s));
    ASSERT_NEAR(state["t"].get<double>(), x.t_s, 1e-12);
    const Json& sup = state["supervisor"];
    EXPECT_EQ(sup["mode"], to_string(x.supervisor_mode));
    EXPECT_EQ(sup["reason"], to_string(x.disarm_reason));
    EXPECT_NEAR(sup["since_s"].get<double>(), since_s, 1e-9);
    EXPECT_NEAR(sup["disarmed_total_s"].get<double>(), disarmed_s, 1e-9);
    EXPECT_EQ(state["f_ext_valid"].get<bool>(), x.f_ext_valid);
    EXPECT_EQ(state["contact_mode"].get<bool>(), sup["mode"] == "contact");  // the old field stays
    if (modes.empty() || modes.back() != sup["mode"]) modes.push_back(sup["mode"].get<std::string>());
    if (first_contact.is_null() && sup["mode"] == "contact") first_contact = state;
  }
  ASSERT_GE(modes.size(), 2u) << "modes seen: " << Json(modes).dump();
  EXPECT_EQ(modes[0], "armed");
  EXPECT_EQ(modes[1], "contact");
  ASSERT_FALSE(first_contact.is_null());
  // Armed until the touch: the first change of mode is the detection's
  // entry into contact mode, after the first true contact, with no false
  // entry before it. (table_contact bounces off the table once: contact
  // mode is left and entered again 0.1 s later.)
  const Json& d = first_contact["detection"];
  ASSERT_FALSE(d["first_true_contact_s"].is_null());
  EXPECT_EQ(d["false_entries"], 0);
  EXPECT_EQ(first_change, SupervisorMode::kContact);
  EXPECT_NEAR(first_change_s, d["contact_mode_entered_s"].get<double>(), 1e-9);
  EXPECT_GE(first_change_s, d["first_true_contact_s"].get<double>());
  EXPECT_TRUE(first_contact["alarms"]["contact_while_disarmed_s"].is_null());
}

// control.contact_mode false (the paper's basic controller runs so): the
// supervisor is disarmed, switched off, from the start; the time disarmed
// runs with the run. Its contacts are no contact while disarmed (the
// supervisor is off on purpose). Switched on live, it leaves the disarmed
// mode at the next period.
TEST(Server, StreamsASwitchedOffSupervisorAsDisarmedWithItsReasonAndTime) {
  LiveServer live(paused_scenario("hand_clamp.json", {"control.contact_mode=false"}));
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  auto http = live.http();
  // The first frame: /api/state answers 503 until the stream has one.
  int status = 0;
  Json start;
  ASSERT_TRUE(eventually([&] {
    start = get_json(http, "/api/state", &status);
    return status == 200;
  }));
  EXPECT_EQ(start["supervisor"]["mode"], "disarmed") << start["supervisor"].dump();
  EXPECT_EQ(start["supervisor"]["reason"], "switched_off");
  // hand_clamp presses the hand from about 1.6 s on.
  const Json pressed = state_after_steps(*client, http, 2500);
  ASSERT_FALSE(pressed.is_null());
  const Json& sup = pressed["supervisor"];
  EXPECT_EQ(sup["mode"], "disarmed");
  EXPECT_EQ(sup["reason"], "switched_off");
  EXPECT_DOUBLE_EQ(sup["since_s"].get<double>(), 0.0);
  EXPECT_NEAR(sup["disarmed_total_s"].get<double>(), 2.5, 1e-9);
  EXPECT_FALSE(pressed["contact_mode"].get<bool>());
  ASSERT_FALSE(pressed["detection"]["first_true_contact_s"].is_null()) << "the arm never touched the hand";
  EXPECT_GT(pressed["phantoms"][0]["force_N"].get<double>(), 10.0);
  EXPECT_TRUE(pressed["alarms"]["contact_while_disarmed_s"].is_null());
  EXPECT_EQ(pressed["alarms"]["contacts_while_disarmed"], 0);
  const Json on = set(*client, "control.contact_mode", true);
  ASSERT_EQ(on["type"], "ack") << on.dump();
  const Json armed = state_after_steps(*client, http, 10);
  ASSERT_FALSE(armed.is_null());
  // On the pressed hand the estimate is over the threshold: armed and at
  // once in contact mode.
  EXPECT_NE(armed["supervisor"]["mode"], "disarmed") << armed["supervisor"].dump();
  EXPECT_EQ(armed["supervisor"]["reason"], "");
  EXPECT_NEAR(armed["supervisor"]["since_s"].get<double>(), 2.501, 1e-9);
  EXPECT_NEAR(armed["supervisor"]["disarmed_total_s"].get<double>(), 2.5, 1e-9);
  // A restart starts the figures again, with the sets made so far (switched
  // on): armed from the start, never disarmed.
  ASSERT_EQ(command(*client, "reset")["type"], "ack");
  const Json again = state_after_steps(*client, http, 1);
  ASSERT_FALSE(again.is_null());
  EXPECT_EQ(again["supervisor"]["mode"], "armed");
  EXPECT_DOUBLE_EQ(again["supervisor"]["since_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(again["supervisor"]["disarmed_total_s"].get<double>(), 0.0);
  // Switched off live: disarmed at the next period, since then.
  ASSERT_EQ(set(*client, "control.contact_mode", false)["type"], "ack");
  const Json off = state_after_steps(*client, http, 5);
  ASSERT_FALSE(off.is_null());
  EXPECT_EQ(off["supervisor"]["mode"], "disarmed");
  EXPECT_EQ(off["supervisor"]["reason"], "switched_off");
  EXPECT_NEAR(off["supervisor"]["since_s"].get<double>(), 0.002, 1e-9);
  EXPECT_NEAR(off["supervisor"]["disarmed_total_s"].get<double>(), 0.005, 1e-9);
}

// A true contact while disarmed as the stream tells it: hand_clamp with a 5
// degree motor offset error, whose biased estimate is a start-up fault the
// re-arm policy tares tare_settle_s later; here that is 60 s, so the
// supervisor is still disarmed (started_in_contact) when the hand is clamped.
// The headless session of the same run is the oracle: its mode and reason
// in the first period in which the arm touches something are what the
// stream's alarm must name.
TEST(Server, StreamsATrueContactWhileDisarmedAsTheSessionHadIt) {
  const std::vector<std::string> overrides = {"model_errors.motor_offset_deg=5",
                                             "control.detector.tare_settle_s=60"};
  Session session(load_scenario(std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios/hand_clamp.json", overrides));
  session.set_open_ended(true);
  double touch_s = -1.0;
  SupervisorMode mode = SupervisorMode::kArmed;
  DisarmReason reason = DisarmReason::kNone;
  long periods = 0;
  while (touch_s < 0.0 && periods < 4000) {
    ASSERT_TRUE(session.step());
    ++periods;
    if (arm_touches(session.plant().world(), session.plant().truth())) {
      touch_s = session.time_s();
      mode = session.last_sample().supervisor_mode;
      reason = session.last_sample().disarm_reason;
    }
  }
  ASSERT_GE(touch_s, 0.0) << "the arm never touched the hand";
  LiveServer live(paused_scenario("hand_clamp.json", overrides));
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  auto http = live.http();
  const Json state = state_after_steps(*client, http, static_cast<int>(periods));
  ASSERT_FALSE(state.is_null());
  EXPECT_NEAR(state["detection"]["first_true_contact_s"].get<double>(), touch_s, 1e-9);
  EXPECT_EQ(state["supervisor"]["mode"], to_string(mode));
  const Json& alarm = state["alarms"]["contact_while_disarmed_s"];
  const bool disarmed = mode == SupervisorMode::kDisarmed && reason != DisarmReason::kSwitchedOff;
  ASSERT_TRUE(disarmed) << "the session was " << to_string(mode) << " (" << to_string(reason)
                        << ") at the first touch: the case no longer disarms";
  std::printf("hand_clamp, 5 deg offset: first touch at %.3f s, supervisor %s (%s)\n", touch_s, to_string(mode),
              to_string(reason));
  if (disarmed) {
    ASSERT_FALSE(alarm.is_null()) << state["supervisor"].dump();
    EXPECT_NEAR(alarm.get<double>(), touch_s, 1e-9);
    EXPECT_EQ(state["alarms"]["contacts_while_disarmed"], 1);
    EXPECT_GT(state["supervisor"]["disarmed_total_s"].get<double>(), 0.0);
  } else {
    EXPECT_TRUE(alarm.is_null()) << alarm.dump();
    EXPECT_EQ(state["alarms"]["contacts_while_disarmed"], 0);
  }
}

// A push through the clamped hand (issue 11 case 5): 150 N down on the
// forearm for 30 ms while the hand is pressed, some 240 N on the hand
// (seabed run: 237 N at 2.611 s). The frames after the spike no longer show
// the hand over its limit, but the alarms and the phantom's figures keep it
// until the run restarts.
TEST(Server, LatchesAPhantomsExcursionOverItsLimitUntilTheRunRestarts) {
  LiveServer live(paused_scenario(
      "hand_clamp.json", {R"(disturbances=[{"body": "link4", "force_N": [0, 0, -150], "start_s": 2.6, "end_s": 2.63}])"}));
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  auto http = live.http();
  const Json before = state_after_steps(*client, http, 2599);
  ASSERT_FALSE(before.is_null());
  EXPECT_TRUE(before["alarms"]["limit_exceeded_s"].is_null());
  EXPECT_FALSE(before["phantoms"][0]["over_limit"].get<bool>());
  const Json after = state_after_steps(*client, http, 900);  // to 3.499 s
  ASSERT_FALSE(after.is_null());
  const Json& hand = after["phantoms"][0];
  EXPECT_FALSE(hand["over_limit"].get<bool>()) << hand.dump();
  EXPECT_LT(hand["force_N"].get<double>(), hand["limit_N"].get<double>());
  ASSERT_FALSE(hand["first_over_limit_s"].is_null()) << "the push did not drive the hand over its limit: " << hand.dump();
  EXPECT_GT(hand["peak_force_N"].get<double>(), hand["limit_N"].get<double>());
  EXPECT_GE(hand["first_over_limit_s"].get<double>(), 2.6);
  EXPECT_LE(hand["last_over_limit_s"].get<double>(), 3.0);
  EXPECT_GE(hand["over_limit_excursions"].get<int>(), 1);
  const Json& alarms = after["alarms"];
  EXPECT_DOUBLE_EQ(alarms["limit_exceeded_s"].get<double>(), hand["first_over_limit_s"].get<double>());
  EXPECT_EQ(alarms["limit_exceeded_phantom"], "hand");
  EXPECT_EQ(alarms["limit_excursions"], hand["over_limit_excursions"]);
  // The supervisor held the hand (contact mode): no contact while disarmed.
  EXPECT_TRUE(alarms["contact_while_disarmed_s"].is_null());
  ASSERT_EQ(command(*client, "reset")["type"], "ack");
  const Json restarted = state_after_steps(*client, http, 1);
  ASSERT_FALSE(restarted.is_null());
  EXPECT_TRUE(restarted["alarms"]["limit_exceeded_s"].is_null());
  EXPECT_EQ(restarted["alarms"]["limit_excursions"], 0);
  EXPECT_EQ(restarted["phantoms"][0]["over_limit_excursions"], 0);
}

TEST(Server, SetAcksTheAppliedValueShowsItInParamsAndTellsTheOtherClients) {
  LiveServer live;
  auto a = connect(live);
  auto b = connect(live);
  ASSERT_TRUE(a && b);
  const Json ack = set(*a, "control.contact_threshold_N", 7);
  ASSERT_EQ(ack["type"], "ack") << ack.dump();
  EXPECT_EQ(ack["path"], "control.contact_threshold_N");
  EXPECT_DOUBLE_EQ(ack["value"].get<double>(), 7.0);
  EXPECT_FALSE(ack["reset"].get<bool>());
  const Json params = next_of_type(*b, "params");
  ASSERT_FALSE(params.is_null());
  EXPECT_DOUBLE_EQ(params["changed"]["control.contact_threshold_N"].get<double>(), 7.0);
  EXPECT_DOUBLE_EQ(params["params"]["control.contact_threshold_N"].get<double>(), 7.0);
  auto http = live.http();
  const Json doc = get_json(http, "/api/params");
  EXPECT_DOUBLE_EQ(doc["params"]["control.contact_threshold_N"].get<double>(), 7.0);
  // The supervisor runs with it: the state carries the threshold it used.
  const Json state = next_of_type(*b, "state", 20000,
                                  [](const Json& s) { return s["threshold_N"].get<double>() == 7.0; });
  EXPECT_FALSE(state.is_null());
  // A single gain goes to every joint: the ack says so.
  const Json gain = set(*a, "control.gains.k_q_Nm_per_rad", 12);
  ASSERT_EQ(gain["type"], "ack") << gain.dump();
  EXPECT_EQ(gain["value"], Json({12.0, 12.0, 12.0, 12.0}));
}

TEST(Server, RefusesOutOfRangeWrongTypeAndUnknownPathsNamingTheFieldAndChangingNothing) {
  LiveServer live;
  auto client = connect(live);
  ASSERT_TRUE(client);
  const Json range = set(*client, "control.contact_threshold_N", -3);
  ASSERT_EQ(range["type"], "error");
  EXPECT_NE(range["message"].get<std::string>().find("/control/contact_threshold_N"), std::string::npos)
      << range.dump();
  const Json type = set(*client, "control.contact_threshold_N", "strong");
  ASSERT_EQ(type["type"], "error");
  EXPECT_NE(type["message"].get<std::string>().find("contact_threshold_N"), std::string::npos) << type.dump();
  const Json unknown = set(*client, "control.treshold_N", 5);
  ASSERT_EQ(unknown["type"], "error");
  EXPECT_NE(unknown["message"].get<std::string>().find("treshold_N"), std::string::npos) << unknown.dump();
  const Json scale = set(*client, "server.time_scale", 50);
  ASSERT_EQ(scale["type"], "error");
  EXPECT_NE(scale["message"].get<std::string>().find("server.time_scale"), std::string::npos) << scale.dump();
  const Json hysteresis = set(*client, "control.contact_hysteresis_N", 9);  // above the 4 N threshold
  ASSERT_EQ(hysteresis["type"], "error");
  EXPECT_NE(hysteresis["message"].get<std::string>().find("hysteresis"), std::string::npos)
      << hysteresis.dump();
  auto http = live.http();
  const Json doc = get_json(http, "/api/params");
  EXPECT_DOUBLE_EQ(doc["params"]["control.contact_threshold_N"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(doc["params"]["control.contact_hysteresis_N"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(doc["params"]["server.time_scale"].get<double>(), 1.0);
  int status = 0;
  const Json refused = post_json(http, "/api/params", {{"path", "control.contact_threshold_N"}, {"value", -1}}, &status);
  EXPECT_EQ(status, 400);
  EXPECT_NE(refused["error"].get<std::string>().find("contact_threshold_N"), std::string::npos);
}

// Error texts go to any browser: the loader names the scenario file by its
// path, which a client must not learn. The file's name stays.
TEST(Server, SendsClientsErrorTextsWithoutFileSystemPaths) {
  LiveServer live;
  auto client = connect(live);
  ASSERT_TRUE(client);
  const std::string root = std::filesystem::weakly_canonical(SEABED_SOURCE_ROOT).string();
  const Json refused = set(*client, "control.contact_hysteresis_N", 9);  // above the 4 N threshold
  ASSERT_EQ(refused["type"], "error");
  const std::string ws_text = refused["message"].get<std::string>();
  EXPECT_EQ(ws_text.find(root), std::string::npos) << ws_text;
  EXPECT_EQ(ws_text.find("assets/scenarios"), std::string::npos) << ws_text;
  EXPECT_NE(ws_text.find("table_contact.json: /control/contact_hysteresis_N: "), std::string::npos) << ws_text;
  auto http = live.http();
  int status = 0;
  const Json answer = post_json(http, "/api/params", {{"path", "control.contact_threshold_N"}, {"value", -1}}, &status);
  EXPECT_EQ(status, 400);
  const std::string http_text = answer["error"].get<std::string>();
  EXPECT_EQ(http_text.find(root), std::string::npos) << http_text;
  EXPECT_NE(http_text.find("table_contact.json: /control/contact_threshold_N: "), std::string::npos) << http_text;
}

// A visitor's browser sees the run from its start: the first client to
// connect restarts it; a second client does not.
TEST(Server, TheFirstClientToConnectRestartsTheRun) {
  web::ServeOptions o = loopback_options();
  o.restart_on_connect = true;  // seabed serve's default
  LiveServer live(o);
  auto http = live.http();
  // The run goes on with nobody watching.
  eventually([&] { return get_json(http, "/healthz")["sim_time_s"].get<double>() >= 0.5; }, 4000);
  ASSERT_GE(get_json(http, "/healthz")["sim_time_s"].get<double>(), 0.5);
  auto first = connect(live);
  ASSERT_TRUE(first);
  const Json reset = next_of_type(*first, "event", 10000, [](const Json& e) { return e["name"] == "reset"; });
  ASSERT_FALSE(reset.is_null()) << "no reset for the first client";
  const Json early =
      next_of_type(*first, "state", 10000, [](const Json& st) { return st["t"].get<double>() < 0.3; });
  EXPECT_FALSE(early.is_null()) << "no state from near the start after the reset";
  // A second client joins the run as it is. The state frame it gets first is
  // the latest published one, up to a stream period older than /healthz's
  // time: hence the margin between 1 s and 0.5 s.
  eventually([&] { return get_json(http, "/healthz")["sim_time_s"].get<double>() >= 1.0; }, 8000);
  auto second = connect(live);
  ASSERT_TRUE(second);
  const Json joined = next_of_type(*second, "state", 10000);
  ASSERT_FALSE(joined.is_null());
  EXPECT_GE(joined["t"].get<double>(), 0.5);
  EXPECT_TRUE(next_of_type(*second, "event", 500, [](const Json& e) { return e["name"] == "reset"; }).is_null());
}

TEST(Server, KeepsTheRunGoingForTheFirstClientWhenAskedTo) {
  web::ServeOptions o = loopback_options();
  o.restart_on_connect = false;
  LiveServer live(o);
  auto http = live.http();
  // 1 s, then at least 0.5 s in the first frame: that frame may be up to a
  // stream period older than /healthz's time; a restart would give t < 0.3.
  eventually([&] { return get_json(http, "/healthz")["sim_time_s"].get<double>() >= 1.0; }, 8000);
  auto client = connect(live);
  ASSERT_TRUE(client);
  const Json state = next_of_type(*client, "state", 10000);
  ASSERT_FALSE(state.is_null());
  EXPECT_GE(state["t"].get<double>(), 0.5);
}

TEST(Server, ScenarioPathsRestartTheRunAndGreetEveryoneAgain) {
  LiveServer live;
  auto a = connect(live);
  auto b = connect(live);
  ASSERT_TRUE(a && b);
  const Json ack = set(*a, "model_errors.gravity_scale", 1.2);
  ASSERT_EQ(ack["type"], "ack") << ack.dump();
  EXPECT_TRUE(ack["reset"].get<bool>());
  const Json hello = next_of_type(*b, "hello");
  ASSERT_FALSE(hello.is_null());
  EXPECT_DOUBLE_EQ(hello["params"]["model_errors.gravity_scale"].get<double>(), 1.2);
  const Json controller = set(*a, "control.controller", "basic");
  ASSERT_EQ(controller["type"], "ack") << controller.dump();
  EXPECT_EQ(controller["value"], "basic");
  auto http = live.http();
  const Json info = get_json(http, "/api/info");
  EXPECT_EQ(info["scenario"]["controller"], "basic");
}

TEST(Server, AnswersMalformedJsonUnknownTypesAndUnknownCommandsWithAnError) {
  LiveServer live;
  auto client = connect(live);
  ASSERT_TRUE(client);
  client->send("{\"type\": \"set\", ");
  const Json malformed = next_of_type(*client, "error");
  ASSERT_FALSE(malformed.is_null());
  EXPECT_TRUE(malformed["id"].is_null());
  EXPECT_NE(malformed["message"].get<std::string>().find("malformed JSON"), std::string::npos);
  const Json unknown_type = request(*client, {{"type", "jump"}});
  ASSERT_EQ(unknown_type["type"], "error");
  EXPECT_NE(unknown_type["message"].get<std::string>().find("jump"), std::string::npos);
  const Json unknown = command(*client, "fly");
  ASSERT_EQ(unknown["type"], "error");
  EXPECT_NE(unknown["message"].get<std::string>().find("unknown command \"fly\""), std::string::npos);
  const Json bad_step = command(*client, "step", {{"periods", 0}});
  ASSERT_EQ(bad_step["type"], "error");
  EXPECT_NE(bad_step["message"].get<std::string>().find("periods"), std::string::npos);
  const Json big_push = command(*client, "push", {{"body", "link4"}, {"force", {0, 80, 0}}});
  ASSERT_EQ(big_push["type"], "error");
  EXPECT_NE(big_push["message"].get<std::string>().find("50 N"), std::string::npos);
  const Json table_push = command(*client, "push", {{"body", "table"}, {"force", {0, 1, 0}}});
  ASSERT_EQ(table_push["type"], "error");
  EXPECT_NE(table_push["message"].get<std::string>().find("link4"), std::string::npos);
  // The connection is still good.
  EXPECT_EQ(command(*client, "pause")["type"], "ack");
}

TEST(Server, ClosesAConnectionThatSendsAMessageOver64KiBWith1009) {
  LiveServer live;
  auto client = connect(live);
  ASSERT_TRUE(client);
  client->send(std::string(70 * 1024, ' '));
  EXPECT_EQ(client->wait_closed(10000), 1009);
  // Others can still connect.
  EXPECT_TRUE(connect(live));
}

// The rate limiter's clock, moved only by the test: the limiter's counts
// are then exact, whatever the machine's load.
class ManualClock {
 public:
  std::function<std::chrono::steady_clock::time_point()> function() const {
    return [ns = ns_] { return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns->load())); };
  }
  void advance(std::chrono::nanoseconds d) { *ns_ += d.count(); }

 private:
  std::shared_ptr<std::atomic<std::int64_t>> ns_ = std::make_shared<std::atomic<std::int64_t>>(1'000'000'000);
};

// 20.5 tokens at 200 per second: 20 messages, clear of any rounding at 20.
constexpr std::chrono::microseconds kTwentyTokens{102'500};

TEST(Server, RateLimitsEachClientByItsClockAndAppliesNothingBeyondTheLimit) {
  ManualClock clock;
  web::ServeOptions options = paused_options();
  options.rate_clock = clock.function();
  ASSERT_EQ(options.rate_limit_per_s, 200);
  LiveServer live(options);
  auto client = connect(live);
  ASSERT_TRUE(client);

  // Sends n sets of the contact threshold at one instant of the limiter's
  // clock, each a new value (5 N + 0.01 N per set ever sent); returns
  // {applied, refused by the rate limit}. `last_applied` is the highest
  // value acked.
  int sent = 0;
  double last_applied = 0.0;
  const auto value_of = [](int k) { return 5.0 + 0.01 * k; };
  const auto burst = [&](int n) {
    std::set<int> waiting;
    for (int k = 0; k < n; ++k, ++sent) {
      waiting.insert(100000 + sent);
      client->send(Json({{"type", "set"}, {"path", "control.contact_threshold_N"}, {"value", value_of(sent)},
                         {"id", 100000 + sent}})
                       .dump());
    }
    std::pair<int, int> counts{0, 0};
    while (!waiting.empty()) {
      std::string text;
      if (!client->next(&text, 20000 * kWaitScale)) {
        ADD_FAILURE() << waiting.size() << " of " << n << " not answered";
        break;
      }
      const Json m = Json::parse(text);
      if (!m.contains("id") || !m["id"].is_number_integer() || waiting.erase(m["id"].get<int>()) == 0) continue;
      if (m["type"] == "ack") {
        ++counts.first;
        last_applied = std::max(last_applied, m["value"].get<double>());
      } else if (m["type"] == "error" && m["message"].get<std::string>().rfind("rate limit", 0) == 0) {
        ++counts.second;
      } else {
        ADD_FAILURE() << m.dump();
      }
    }
    return counts;
  };

  // Idle for 10 s the bucket is full, and holds no more than one second's
  // worth. Messages are taken in arrival order: the first 200 pass.
  clock.advance(std::chrono::seconds(10));
  EXPECT_EQ(burst(250), std::make_pair(200, 50));
  EXPECT_DOUBLE_EQ(last_applied, value_of(199));
  // Refill at 200 per second.
  clock.advance(kTwentyTokens);
  EXPECT_EQ(burst(30), std::make_pair(20, 10));
  EXPECT_DOUBLE_EQ(last_applied, value_of(269));
  // No time, no tokens.
  EXPECT_EQ(burst(5), std::make_pair(0, 5));
  // None of the refused values was applied.
  auto http = live.http();
  EXPECT_DOUBLE_EQ(get_json(http, "/api/params")["params"]["control.contact_threshold_N"].get<double>(),
                   value_of(269));
}

TEST(Server, RateLimitsEachHttpAddressByItsClockWith429) {
  ManualClock clock;
  web::ServeOptions options = loopback_options();
  options.rate_clock = clock.function();
  LiveServer live(options);
  auto http = live.http();
  const auto burst = [&](int n) {
    std::pair<int, int> counts{0, 0};
    for (int k = 0; k < n; ++k) {
      auto res = http.Get("/api/params");
      if (!res) {
        ADD_FAILURE() << "no answer to request " << k;
        continue;
      }
      if (res->status == 200) {
        ++counts.first;
      } else if (res->status == 429) {
        ++counts.second;
        EXPECT_NE(res->body.find("rate limit"), std::string::npos) << res->body;
      } else {
        ADD_FAILURE() << res->status << " " << res->body;
      }
    }
    return counts;
  };
  clock.advance(std::chrono::seconds(10));
  EXPECT_EQ(burst(230), std::make_pair(200, 30));
  clock.advance(kTwentyTokens);
  EXPECT_EQ(burst(25), std::make_pair(20, 5));
  EXPECT_EQ(burst(3), std::make_pair(0, 3));
}

TEST(Server, AClientJoiningWhilePausedGetsTheStartPoseNotZeros) {
  LiveServer live(paused_options());
  auto first = connect(live);
  ASSERT_TRUE(first);
  ASSERT_EQ(command(*first, "pause")["type"], "ack");
  auto late = connect(live);
  ASSERT_TRUE(late);
  const Json state = next_of_type(*late, "state", 5000);
  ASSERT_FALSE(state.is_null()) << "no state for a client that joined while paused";
  // table_contact starts at q = (0, 17, 92, 71) deg (its start_q_deg), the tool well off the origin.
  const Json hello_q = state["q"];
  double norm = 0.0;
  for (const Json& v : hello_q) norm += v.get<double>() * v.get<double>();
  EXPECT_GT(std::sqrt(norm), 0.5) << state["q"].dump();
  EXPECT_GT(std::abs(state["ee"]["p"][0].get<double>()), 0.1) << state["ee"].dump();
  EXPECT_EQ(state["ee"]["p"], state["ee"]["p_d"]);
}

TEST(Server, PauseAndStepAdvanceExactlyTheRequestedPeriods) {
  LiveServer live(paused_options());
  auto client = connect(live);
  ASSERT_TRUE(client);
  const Json pause = command(*client, "pause");
  ASSERT_EQ(pause["type"], "ack") << pause.dump();
  const double t0 = pause["t"].get<double>();
  const Json step = command(*client, "step", {{"periods", 37}});
  ASSERT_EQ(step["type"], "ack") << step.dump();
  EXPECT_NEAR(step["t"].get<double>() - t0, 0.037, 1e-12);
  const long periods = step["periods"].get<long>();
  EXPECT_NEAR(static_cast<double>(periods) * 1e-3, step["t"].get<double>(), 1e-12);
  auto http = live.http();
  ASSERT_TRUE(eventually([&] { return get_json(http, "/api/state")["periods"] == periods; }));
  const Json again = command(*client, "step");
  ASSERT_EQ(again["type"], "ack");
  EXPECT_EQ(again["periods"].get<long>(), periods + 1);
  // Stepping is refused while running.
  ASSERT_EQ(command(*client, "resume")["type"], "ack");
  const Json refused = command(*client, "step", {{"periods", 5}});
  ASSERT_EQ(refused["type"], "error");
  EXPECT_NE(refused["message"].get<std::string>().find("only while paused"), std::string::npos);
}

// q after a pause, an optional push of link4 and 150 periods, from the start.
// The push's clock stands still: the push lasts however long the steps take.
std::array<double, 4> q_after_steps(bool push) {
  web::ServeOptions options = paused_options();
  options.push_clock = ManualClock().function();
  LiveServer live(options);
  auto client = connect(live);
  EXPECT_TRUE(client);
  EXPECT_EQ(command(*client, "pause")["type"], "ack");
  if (push) {
    const Json ack = command(*client, "push", {{"body", "link4"}, {"force", {0, 30, 0}}, {"point", {0, 0, 0.17}}});
    EXPECT_EQ(ack["type"], "ack") << ack.dump();
  }
  const Json step = command(*client, "step", {{"periods", 150}});
  EXPECT_EQ(step["type"], "ack") << step.dump();
  auto http = live.http();
  Json state;
  EXPECT_TRUE(eventually([&] {
    state = get_json(http, "/api/state");
    return state["periods"] == step["periods"];
  }));
  if (push) {
    EXPECT_EQ(state["push"]["body"], "link4");
  }
  std::array<double, 4> q{};
  for (std::size_t i = 0; i < 4; ++i) q[i] = state["q"][i].get<double>();
  return q;
}

TEST(Server, APushMovesTheArmTheWayItPushes) {
  // The arm lies in the x-z plane reaching along +x; +y at the tool turns the
  // base yaw (joint 1, about z) positive. The unpushed run from the same
  // start (the simulation is deterministic) is the reference.
  const std::array<double, 4> pushed = q_after_steps(true);
  const std::array<double, 4> unpushed = q_after_steps(false);
  // 30 N at ~0.5 m for 0.15 s against a 45 Nm/rad spring and the controller:
  // several milliradians; 2 mrad is far above the run-to-run difference (0).
  EXPECT_GT(pushed[0] - unpushed[0], 2e-3) << "q1 pushed " << pushed[0] << ", unpushed " << unpushed[0];
}

TEST(Server, APushEndsAfterHalfASecondOfItsClockWithoutARepeat) {
  // A drag whose mouse-up is lost (a closed tab) must not push forever.
  ManualClock clock;
  web::ServeOptions options = paused_options();
  options.push_clock = clock.function();
  LiveServer live(options);
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  auto http = live.http();
  // The push field of the state after one more period.
  const auto push_after_a_step = [&] {
    const Json step = command(*client, "step");
    EXPECT_EQ(step["type"], "ack") << step.dump();
    Json state;
    EXPECT_TRUE(eventually([&] {
      state = get_json(http, "/api/state");
      return state["periods"] == step["periods"];
    }));
    return state["push"];
  };
  const Json push = {{"body", "link4"}, {"force", {0, 30, 0}}, {"point", {0, 0, 0.17}}};
  ASSERT_EQ(command(*client, "push", push)["type"], "ack");
  clock.advance(std::chrono::milliseconds(400));
  EXPECT_EQ(push_after_a_step()["body"], "link4") << "0.4 s after the push";
  // A repeated push starts the 0.5 s again.
  ASSERT_EQ(command(*client, "push", push)["type"], "ack");
  clock.advance(std::chrono::milliseconds(400));
  EXPECT_EQ(push_after_a_step()["body"], "link4") << "0.8 s after the first push, 0.4 s after the second";
  clock.advance(std::chrono::milliseconds(200));
  EXPECT_TRUE(push_after_a_step().is_null()) << "0.6 s after the last push";
}

TEST(Server, ASlowClientLosesFramesWithoutHoldingUpTheOthers) {
  web::ServeOptions o = loopback_options();
  o.stream_hz = 240.0;
  LiveServer live(o);
  auto slow = connect(live);
  auto fast = connect(live);
  ASSERT_TRUE(slow && fast);
  slow->pause_reading();
  // The slow client's socket and then its server-side buffer fill up; the
  // server drops its frames from then on.
  ASSERT_TRUE(eventually([&] { return live.server->stream_stats().drops > 0; }, 120000))
      << "no drops after 120 s";
  // Meanwhile the other client goes on getting fresh frames.
  long last = -1;
  for (int k = 0; k < 20; ++k) {
    const Json s = next_of_type(*fast, "state", 10000);
    ASSERT_FALSE(s.is_null());
    EXPECT_GT(s["seq"].get<long>(), last);
    last = s["seq"].get<long>();
  }
  slow->resume_reading();
}

TEST(Server, RecordsTheLastMinuteAndAnExplicitRecordingAsCsv) {
  LiveServer live(paused_options());
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  ASSERT_EQ(command(*client, "step", {{"periods", 100}})["type"], "ack");
  auto http = live.http();
  auto res = http.Get("/api/recording.csv");
  ASSERT_TRUE(res);
  // Every 10th period: 10 rows after the header.
  EXPECT_EQ(std::count(res->body.begin(), res->body.end(), '\n'), 11);
  EXPECT_EQ(res->body.rfind("t_s,", 0), 0u);
  ASSERT_EQ(command(*client, "record_start")["type"], "ack");
  ASSERT_EQ(command(*client, "step", {{"periods", 50}})["type"], "ack");
  const Json stop = command(*client, "record_stop");
  ASSERT_EQ(stop["type"], "ack");
  EXPECT_EQ(stop["samples"], 5);
  res = http.Get("/api/recording.csv");
  EXPECT_EQ(std::count(res->body.begin(), res->body.end(), '\n'), 6);
}

TEST(Server, CompareRunsTheOtherControllerBesideTheFirst) {
  LiveServer live(paused_options());
  auto client = connect(live);
  ASSERT_TRUE(client);
  // The restarted worlds are announced with a hello before the ack.
  client->send(Json({{"type", "command"}, {"name", "compare"}, {"on", true}, {"id", "c1"}}).dump());
  const Json hello = next_of_type(*client, "hello");
  ASSERT_FALSE(hello.is_null());
  EXPECT_EQ(hello["compare"], "basic");
  const Json ack = next_of_type(*client, "ack");
  ASSERT_FALSE(ack.is_null());
  EXPECT_EQ(ack["id"], "c1");
  EXPECT_EQ(ack["compare"], "basic");
  EXPECT_TRUE(ack["reset"].get<bool>());
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  // Two worlds for 3000 periods: seconds, far more in the sanitizer build.
  ASSERT_EQ(request(*client, {{"type", "command"}, {"name", "step"}, {"periods", 3000}}, 60000)["type"], "ack");
  auto http = live.http();
  Json state;
  ASSERT_TRUE(eventually([&] {
    state = get_json(http, "/api/state");
    return state["periods"] == 3000;
  }));
  ASSERT_TRUE(state.contains("compare"));
  EXPECT_EQ(state["compare"]["controller"], "basic");
  EXPECT_EQ(state["compare"]["q"].size(), 4u);
  // Different controllers, different arms after 3 s.
  double difference = 0.0;
  for (int i = 0; i < 4; ++i)
    difference += std::abs(state["q"][i].get<double>() - state["compare"]["q"][i].get<double>());
  EXPECT_GT(difference, 1e-4);
  EXPECT_EQ(command(*client, "compare", {{"on", false}})["compare"], nullptr);
}

TEST(Server, AnswersTheHttpApi) {
  LiveServer live;
  auto http = live.http();
  int status = 0;
  const Json health = get_json(http, "/healthz", &status);
  EXPECT_EQ(status, 200);
  EXPECT_EQ(health["status"], "ok");
  const Json info = get_json(http, "/api/info");
  EXPECT_EQ(info["mode"], "live");
  EXPECT_EQ(info["websocket_port"], live.server->ws_port());
  EXPECT_EQ(info["websocket_url"], "ws://127.0.0.1:" + std::to_string(live.server->ws_port()) + "/");
  EXPECT_DOUBLE_EQ(info["control_period_s"].get<double>(), 1e-3);
  const Json scenarios = get_json(http, "/api/scenarios");
  ASSERT_GE(scenarios["scenarios"].size(), 4u);
  bool pick = false;
  for (const Json& s : scenarios["scenarios"]) pick = pick || s["file"] == "assets/scenarios/pick.json";
  EXPECT_TRUE(pick);
  ASSERT_TRUE(eventually([&] { return http.Get("/api/state")->status == 200; }));
  const Json ok = post_json(http, "/api/commands/pause", Json::object(), &status);
  EXPECT_EQ(status, 200);
  EXPECT_TRUE(ok["ok"].get<bool>());
  const Json applied = post_json(http, "/api/params", {{"control.contact_threshold_N", 5}, {"server.stream_hz", 30}}, &status);
  EXPECT_EQ(status, 200) << applied.dump();
  EXPECT_DOUBLE_EQ(applied["applied"]["server.stream_hz"].get<double>(), 30.0);
  const Json unknown = post_json(http, "/api/commands/fly", Json::object(), &status);
  EXPECT_EQ(status, 400);
  EXPECT_NE(unknown["error"].get<std::string>().find("fly"), std::string::npos);
  auto malformed = http.Post("/api/params", "{nope", "application/json");
  EXPECT_EQ(malformed->status, 400);
  auto big = http.Post("/api/params", std::string(70 * 1024, ' '), "application/json");
  EXPECT_EQ(big->status, 413);
  const Json loaded = post_json(http, "/api/commands/load_scenario", {{"file", "assets/scenarios/pick.json"}}, &status);
  EXPECT_EQ(status, 200) << loaded.dump();
  EXPECT_EQ(get_json(http, "/api/info")["scenario"]["name"], "pick");
  post_json(http, "/api/commands/load_scenario", {{"file", "/etc/passwd"}}, &status);
  EXPECT_EQ(status, 400);
}

TEST(Server, WantsTheTokenOnEveryHttpRequestAndTheHandshake) {
  web::ServeOptions o = loopback_options();
  o.token = "s3cret";
  LiveServer live(o);
  auto http = live.http();
  int status = 0;
  const Json refused = get_json(http, "/api/info", &status);
  EXPECT_EQ(status, 401);
  EXPECT_NE(refused["error"].get<std::string>().find("token"), std::string::npos);
  EXPECT_EQ(http.Get("/robots/biorob_x5/biorob_x5.urdf")->status, 401);
  EXPECT_EQ(http.Get("/api/info?token=wrong")->status, 401);
  auto by_query = http.Get("/api/info?token=s3cret");
  EXPECT_EQ(by_query->status, 200);
  EXPECT_NE(by_query->get_header_value("Set-Cookie").find("seabed_token=s3cret"), std::string::npos);
  EXPECT_EQ(http.Get("/api/info", {{"Authorization", "Bearer s3cret"}})->status, 200);
  EXPECT_EQ(http.Get("/api/info", {{"Cookie", "seabed_token=s3cret"}})->status, 200);

  web::WsClient anonymous;
  EXPECT_FALSE(anonymous.connect(live.ws_url(), 10000));
  EXPECT_EQ(anonymous.handshake_status(), 401);
  web::WsClient wrong;
  EXPECT_FALSE(wrong.connect(live.ws_url("?token=nope"), 10000));
  EXPECT_EQ(wrong.handshake_status(), 401);
  EXPECT_TRUE(connect(live, nullptr, "?token=s3cret"));
}

// ---- Same origin (web/origin_policy.h, docs/serve.md) ----

// A WebSocket handshake with exactly these headers on a plain socket (the
// websocketpp client writes Host itself): the response's status and body.
struct RawResponse {
  int status = 0;
  std::string text;
};

RawResponse raw_handshake(int port, const std::vector<std::pair<std::string, std::string>>& headers) {
  RawResponse r;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return r;
  timeval timeout{10 * kWaitScale, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return r;
  }
  std::string request =
      "GET / HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n";
  for (const auto& [name, value] : headers) request += name + ": " + value + "\r\n";
  request += "\r\n";
  (void)!::write(fd, request.data(), request.size());
  // The status line and headers; a refusal's body follows them.
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    r.text.append(buffer, static_cast<std::size_t>(n));
    const auto end = r.text.find("\r\n\r\n");
    if (end != std::string::npos && (r.text.find(" 101 ") != std::string::npos || r.text.find('}', end) != std::string::npos))
      break;
  }
  ::close(fd);
  if (r.text.rfind("HTTP/1.1 ", 0) == 0) r.status = std::atoi(r.text.c_str() + 9);
  return r;
}

std::string origin_of(const LiveServer& live, const std::string& name = "127.0.0.1") {
  return "http://" + name + ":" + std::to_string(live.server->http_port());
}

TEST(Server, RefusesAForeignOriginPostWith403AndChangesNothing) {
  LiveServer live(paused_options());
  auto http = live.http();
  const Json before = get_json(http, "/api/params");
  const std::string change = R"({"control.contact_threshold_N": 7.5})";
  // What a page on another site can send without a preflight, and what it can send with one.
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded", "application/json"}) {
    auto res = http.Post("/api/params", {{"Origin", "http://evil.example"}}, change, type);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 403) << type << ": " << res->body;
    const std::string error = Json::parse(res->body)["error"];
    EXPECT_NE(error.find("Origin \"http://evil.example\" is not this server's viewer"), std::string::npos) << error;
  }
  auto command = http.Post("/api/commands/resume", {{"Origin", "http://evil.example"}}, "{}", "application/json");
  EXPECT_EQ(command->status, 403);
  // Not even the same host on another port, nor a sandboxed page's "null".
  for (const std::string& origin : {"http://127.0.0.1:" + std::to_string(live.server->ws_port()), std::string("null"),
                                    std::string("https://127.0.0.1:") + std::to_string(live.server->http_port())}) {
    EXPECT_EQ(http.Post("/api/params", {{"Origin", origin}}, change, "application/json")->status, 403) << origin;
  }
  EXPECT_EQ(get_json(http, "/api/params"), before);
  // GETs only read: a foreign page cannot read their answers (no CORS headers).
  EXPECT_EQ(http.Get("/api/params", {{"Origin", "http://evil.example"}})->status, 200);
}

TEST(Server, WantsJsonOnEveryRequestThatChangesStateWith415) {
  LiveServer live(paused_options());
  auto http = live.http();
  const Json before = get_json(http, "/api/params");
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x"}) {
    auto res = http.Post("/api/params", R"({"control.contact_threshold_N": 7.5})", type);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 415) << type;
    EXPECT_NE(Json::parse(res->body)["error"].get<std::string>().find("expected Content-Type: application/json"),
              std::string::npos);
  }
  EXPECT_EQ(get_json(http, "/api/params"), before);
  // JSON with a charset, and a command without a body (curl -X POST), go through.
  auto charset = http.Post("/api/params", R"({"control.contact_threshold_N": 7.5})", "Application/JSON; charset=utf-8");
  EXPECT_EQ(charset->status, 200) << charset->body;
  httplib::Request bare;
  bare.method = "POST";
  bare.path = "/api/commands/step";
  auto step = http.send(bare);
  ASSERT_TRUE(step);
  EXPECT_EQ(step->status, 200) << step->body;
}

TEST(Server, TakesSameOriginAndNoOriginRequests) {
  LiveServer live(paused_options());
  auto http = live.http();
  int status = 0;
  for (const char* name : {"127.0.0.1", "localhost", "[::1]"}) {
    auto res = http.Post("/api/params", {{"Origin", origin_of(live, name)}},
                         R"({"control.contact_threshold_N": 8})", "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200) << name << ": " << res->body;
  }
  const Json applied = post_json(http, "/api/params", {{"control.contact_threshold_N", 9}}, &status);  // no Origin
  EXPECT_EQ(status, 200) << applied.dump();
  EXPECT_DOUBLE_EQ(applied["applied"]["control.contact_threshold_N"].get<double>(), 9.0);
  EXPECT_EQ(raw_handshake(live.server->ws_port(), {{"Host", "127.0.0.1:" + std::to_string(live.server->ws_port())},
                                                   {"Origin", origin_of(live)}}).status, 101);
  EXPECT_EQ(raw_handshake(live.server->ws_port(), {{"Host", "localhost:" + std::to_string(live.server->ws_port())},
                                                   {"Origin", origin_of(live, "localhost")}}).status, 101);
  EXPECT_TRUE(connect(live));  // the websocketpp client sends no Origin
}

TEST(Server, RefusesAForeignOriginWebSocketHandshakeWith403) {
  LiveServer live(paused_options());
  const std::string host = "127.0.0.1:" + std::to_string(live.server->ws_port());
  for (const std::string& origin : {std::string("http://evil.example"), std::string("http://evil.example:") +
                                        std::to_string(live.server->http_port()), std::string("null")}) {
    const RawResponse r = raw_handshake(live.server->ws_port(), {{"Host", host}, {"Origin", origin}});
    EXPECT_EQ(r.status, 403) << origin << ": " << r.text;
    EXPECT_NE(r.text.find("is not this server's viewer"), std::string::npos) << r.text;
  }
  EXPECT_TRUE(connect(live));  // still serving
}

TEST(Server, RefusesAnotherHostWith403AgainstDnsRebinding) {
  LiveServer live(paused_options());
  auto http = live.http();
  const std::string port = std::to_string(live.server->http_port());
  for (const std::string& host : {"evil.example:" + port, std::string("evil.example"), "127.0.0.1:1" + port}) {
    auto res = http.Get("/api/params", {{"Host", host}});
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 403) << host;
    EXPECT_NE(Json::parse(res->body)["error"].get<std::string>().find("is not this server's"), std::string::npos);
  }
  // A rebound page is same-origin to itself: its POST carries its own name in both.
  auto post = http.Post("/api/params", {{"Host", "evil.example:" + port}, {"Origin", "http://evil.example:" + port}},
                        R"({"control.contact_threshold_N": 7.5})", "application/json");
  EXPECT_EQ(post->status, 403);
  EXPECT_EQ(http.Get("/api/info", {{"Host", "localhost:" + port}})->status, 200);
  const RawResponse ws = raw_handshake(live.server->ws_port(),
                                       {{"Host", "evil.example:" + std::to_string(live.server->ws_port())}});
  EXPECT_EQ(ws.status, 403) << ws.text;
  EXPECT_NE(ws.text.find("Host"), std::string::npos) << ws.text;
}

TEST(Server, TakesAnOriginGivenWithAllowOriginAndRefusesMalformedOnes) {
  web::ServeOptions o = paused_options();
  o.allowed_origins = {"https://Lab.Example/"};
  LiveServer live(o);
  auto http = live.http();
  auto res = http.Post("/api/params", {{"Host", "lab.example"}, {"Origin", "https://lab.example"}},
                       R"({"control.contact_threshold_N": 8})", "application/json");
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(http.Post("/api/params", {{"Origin", "https://other.example"}}, "{}", "application/json")->status, 403);
  for (const char* bad : {"lab.example", "ftp://lab.example", "http://lab.example/path", "http://"}) {
    web::ServeOptions b = loopback_options();
    b.allowed_origins = {bad};
    try {
      web::check_serve_options(b);
      ADD_FAILURE() << bad << " was taken";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "--allow-origin");
    }
  }
}

// Issue 19 item 1 on the server: the one depth limit and duplicate-key check
// of description/json_input.h, answered as an error and the connection kept.
TEST(Server, AnswersMessagesNestedPastTheDepthLimitOrWithARepeatedKeyWithAnError) {
  LiveServer live(paused_options());
  auto client = connect(live);
  ASSERT_TRUE(client);
  const std::string deep = std::string(20000, '[') + std::string(20000, ']');
  client->send(R"({"type": "set", "path": "control.contact_threshold_N", "value": )" + deep + "}");
  const Json too_deep = next_of_type(*client, "error");
  ASSERT_FALSE(too_deep.is_null());
  EXPECT_NE(too_deep["message"].get<std::string>().find("/value/0/0/0/"), std::string::npos) << too_deep;
  EXPECT_NE(too_deep["message"].get<std::string>().find("nested deeper than 64 objects and arrays"),
            std::string::npos);
  client->send(R"({"type": "set", "path": "control.contact_threshold_N", "value": 7, "value": 8})");
  const Json repeated = next_of_type(*client, "error");
  ASSERT_FALSE(repeated.is_null());
  EXPECT_NE(repeated["message"].get<std::string>().find("/value: duplicate key \"value\""), std::string::npos)
      << repeated;
  EXPECT_EQ(set(*client, "control.contact_threshold_N", 8)["type"], "ack");
  auto http = live.http();
  auto body = http.Post("/api/params", R"({"control.contact_threshold_N": )" + deep + "}", "application/json");
  EXPECT_EQ(body->status, 400);
  EXPECT_NE(body->body.find("nested deeper than 64"), std::string::npos) << body->body.substr(0, 300);
  auto twice = http.Post("/api/params", R"({"control.contact_threshold_N": 7, "control.contact_threshold_N": 9})",
                         "application/json");
  EXPECT_EQ(twice->status, 400);
  EXPECT_NE(twice->body.find("duplicate key"), std::string::npos) << twice->body;
  EXPECT_DOUBLE_EQ(get_json(http, "/api/params")["params"]["control.contact_threshold_N"].get<double>(), 8.0);
}

TEST(Server, RefusesHandshakesBeyondTheClientLimitWith503) {
  web::ServeOptions o = loopback_options();
  o.max_clients = 2;
  LiveServer live(o);
  auto a = connect(live);
  auto b = connect(live);
  ASSERT_TRUE(a && b);
  web::WsClient third;
  EXPECT_FALSE(third.connect(live.ws_url(), 10000));
  EXPECT_EQ(third.handshake_status(), 503);
  a->close();
  EXPECT_TRUE(eventually([&] { return connect(live) != nullptr; }));
}

TEST(Server, ServesStaticFilesWithTheirTypesAndNothingOutsideItsFolders) {
  LiveServer live;
  auto http = live.http();
  auto urdf = http.Get("/robots/biorob_x5/biorob_x5.urdf");
  ASSERT_EQ(urdf->status, 200);
  EXPECT_EQ(urdf->get_header_value("Content-Type"), "application/xml");
  EXPECT_NE(urdf->body.find("<robot"), std::string::npos);
  auto module = http.Get("/vendor/uplot/dist/uPlot.esm.js");
  ASSERT_EQ(module->status, 200);
  EXPECT_EQ(module->get_header_value("Content-Type").rfind("text/javascript", 0), 0u);
  for (const char* path : {"/robots/../../etc/passwd", "/robots/..%2f..%2f..%2fetc/passwd",
                           "/robots/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/robots/%252e%252e/etc/passwd",
                           "/vendor/uplot/../../../app/session.cc", "/vendor/notapackage/x.js",
                           "/viewer/../../CMakeLists.txt", "/robots//etc/passwd"}) {
    auto res = http.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_NE(res->status, 200) << path;
    EXPECT_EQ(res->body.find("root:"), std::string::npos) << path;
  }
}

// The options that replay BUILD/tests/web/FOLDER, written afresh: a two-row
// time series and the metrics of a basic pick.
web::ServeOptions pick_replay_options(const std::string& folder) {
  const std::filesystem::path dir = std::filesystem::path(SEABED_BINARY_ROOT) / "tests/web" / folder;
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "timeseries.csv") << "t_s,q1_rad\n0,0\n";
  std::ofstream(dir / "metrics.json") << R"({"scenario": "pick", "controller": "basic", "sim_time_s": 6})";
  web::ServeOptions o = loopback_options();
  o.replay_dir = dir;
  return o;
}

TEST(Server, ReplayModeServesTheRecordedRunAndRefusesCommands) {
  LiveServer live(pick_replay_options("replay_fixture"));
  Json hello;
  auto client = connect(live, &hello);
  ASSERT_TRUE(client);
  EXPECT_EQ(hello["mode"], "replay");
  EXPECT_EQ(hello["scenario"]["name"], "pick");
  const Json refused = command(*client, "pause");
  ASSERT_EQ(refused["type"], "error");
  EXPECT_NE(refused["message"].get<std::string>().find("replaying"), std::string::npos);
  EXPECT_EQ(set(*client, "control.contact_threshold_N", 5)["type"], "error");
  auto http = live.http();
  auto csv = http.Get("/api/replay/timeseries.csv");
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->body, "t_s,q1_rad\n0,0\n");
  EXPECT_EQ(http.Get("/api/replay/metrics.json")->status, 200);
  EXPECT_EQ(get_json(http, "/api/info")["mode"], "replay");
  EXPECT_EQ(http.Post("/api/commands/pause", "{}", "application/json")->status, 400);
}

// A served file that cannot be read when it is asked for (here the replay's
// time series, removed after the start) is not found, with the reason and no
// path; it used to be an empty 200.
TEST(Server, AServedFileGoneSinceTheStartIsNotFoundWithoutItsPath) {
  const web::ServeOptions o = pick_replay_options("replay_gone_fixture");
  LiveServer live(o);
  const std::filesystem::path dir = o.replay_dir;
  std::filesystem::remove(dir / "timeseries.csv");
  auto http = live.http();
  auto csv = http.Get("/api/replay/timeseries.csv");
  ASSERT_TRUE(csv);
  EXPECT_EQ(csv->status, 404);
  EXPECT_EQ(Json::parse(csv->body)["error"], "cannot read the file: no such file");
  EXPECT_EQ(csv->body.find(dir.filename().string()), std::string::npos) << csv->body;
  EXPECT_EQ(http.Get("/api/replay/metrics.json")->status, 200);
}

// A replay draws the scene of the scenario its metrics.json names: the
// objects, the path and the contact levels of that file, read here by the
// loader itself; an unknown name gives none of them, and says so.
TEST(Server, ReplayDrawsTheSceneOfTheScenarioMetricsJsonNames) {
  const std::filesystem::path dir = std::filesystem::path(SEABED_BINARY_ROOT) / "tests/web/replay_scene_fixture";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "timeseries.csv") << "t_s,q1_rad\n0,0\n";
  const Scenario want = load_scenario(std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/scenarios/hand_clamp.json");
  ASSERT_FALSE(want.obstacles.empty());
  {
    std::ofstream(dir / "metrics.json") << R"({"scenario": "hand_clamp", "controller": "extended", "sim_time_s": 2})";
    web::ServeOptions o = loopback_options();
    o.replay_dir = dir;
    LiveServer live(o);
    Json hello;
    auto client = connect(live, &hello);
    ASSERT_TRUE(client);
    std::vector<std::string> names, want_names;
    for (const Json& obj : hello["objects"]) names.push_back(obj["name"].get<std::string>());
    for (const ObstacleSpec& obs : want.obstacles) want_names.push_back(obs.name);
    EXPECT_EQ(names, want_names);
    EXPECT_GT(hello["path"]["points"].size(), 1u);
    EXPECT_EQ(hello["replay"]["scene_file"], "hand_clamp.json");
    EXPECT_DOUBLE_EQ(hello["replay"]["threshold_N"].get<double>(), want.supervisor.contact_threshold_N);
    EXPECT_DOUBLE_EQ(hello["replay"]["release_N"].get<double>(),
                     want.supervisor.contact_threshold_N - want.supervisor.hysteresis_N);
    EXPECT_TRUE(hello["params"].empty());  // nothing to set in a replay
  }
  {
    std::ofstream(dir / "metrics.json") << R"({"scenario": "no_such_scenario", "sim_time_s": 2})";
    web::ServeOptions o = loopback_options();
    o.replay_dir = dir;
    LiveServer live(o);
    Json hello;
    auto client = connect(live, &hello);
    ASSERT_TRUE(client);
    EXPECT_TRUE(hello["objects"].empty());
    EXPECT_TRUE(hello["replay"]["scene_file"].is_null());
    EXPECT_FALSE(hello["replay"].contains("threshold_N"));
    EXPECT_NE(hello["replay"]["scene_missing"].get<std::string>().find("no_such_scenario"), std::string::npos);
  }
}

// A replay draws the robot its metrics.json records (seabed run writes
// "robot"); a metrics.json from before that key draws the default robot and
// says so; a recorded robot that cannot be loaded is bad input at start.
TEST(Server, ReplayDrawsTheRobotMetricsJsonRecords) {
  const std::filesystem::path dir = std::filesystem::path(SEABED_BINARY_ROOT) / "tests/web/replay_robot_fixture";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "timeseries.csv") << "t_s,q1_rad\n0,0\n";
  const auto hello_of = [&](const std::string& metrics) {
    std::ofstream(dir / "metrics.json") << metrics;
    web::ServeOptions o = loopback_options();
    o.replay_dir = dir;
    LiveServer live(o);
    Json hello;
    auto client = connect(live, &hello);
    EXPECT_TRUE(client);
    return hello;
  };
  const RobotDescription two_link =
      load_robot_description(std::filesystem::path(SEABED_SOURCE_ROOT) / "tests/data/two_link/two_link.urdf");
  Json hello = hello_of(R"({"scenario": "x", "robot": "tests/data/two_link/two_link.urdf"})");
  ASSERT_EQ(hello["joints"].size(), two_link.joints.size());
  for (std::size_t j = 0; j < two_link.joints.size(); ++j) EXPECT_EQ(hello["joints"][j], two_link.joints[j].name);
  EXPECT_EQ(hello["robot_url"], "");  // not under assets/robots: the viewer cannot fetch it
  EXPECT_FALSE(hello["replay"].contains("robot_missing"));

  hello = hello_of(R"({"scenario": "x", "robot": "assets/robots/biorob_x5/biorob_x5.urdf"})");
  EXPECT_EQ(hello["robot_url"], "/robots/biorob_x5/biorob_x5.urdf");
  EXPECT_FALSE(hello["replay"].contains("robot_missing"));

  hello = hello_of(R"({"scenario": "x"})");
  EXPECT_EQ(hello["robot_url"], "/robots/biorob_x5/biorob_x5.urdf");
  EXPECT_NE(hello["replay"]["robot_missing"].get<std::string>().find("records no robot"), std::string::npos);
  EXPECT_NE(hello["replay"]["robot_missing"].get<std::string>().find("assets/robots/biorob_x5/biorob_x5.urdf"),
            std::string::npos);

  for (const char* bad : {R"({"robot": "tests/data/no_such.urdf"})", R"({"robot": 3})", R"({"robot": ""})"}) {
    std::ofstream(dir / "metrics.json") << bad;
    web::ServeOptions o = loopback_options();
    o.replay_dir = dir;
    try {
      web::Server server(o);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "/robot") << bad << ": " << e.what();
    }
  }
}

// The detector and the reaction are live parameters: the stream names the
// ones the supervisor runs with from the next period on, a bad kind is an
// error naming the field and changes nothing.
TEST(Server, ChangesTheDetectorAndTheReactionLiveAndStreamsThem) {
  LiveServer live(paused_scenario("table_contact.json"));
  auto client = connect(live);
  ASSERT_TRUE(client);
  ASSERT_EQ(command(*client, "pause")["type"], "ack");
  auto http = live.http();
  const Json before = state_after_steps(*client, http, 5);
  ASSERT_FALSE(before.is_null());
  EXPECT_EQ(before["supervisor"]["detector"], "cartesian");
  EXPECT_EQ(before["supervisor"]["reaction"], "hold");
  EXPECT_EQ(before["supervisor"]["joint_space"], false);
  EXPECT_DOUBLE_EQ(before["supervisor"]["detector_threshold_N"].get<double>(), 4.0);  // the scenario's
  const Json bad = set(*client, "control.detector.kind", "psychic");
  ASSERT_EQ(bad["type"], "error") << bad.dump();
  EXPECT_NE(bad["message"].get<std::string>().find("detector"), std::string::npos) << bad.dump();
  const Json ack = set(*client, "control.detector.kind", "highpass");
  ASSERT_EQ(ack["type"], "ack") << ack.dump();
  EXPECT_FALSE(ack["reset"].get<bool>());
  ASSERT_EQ(set(*client, "control.reaction.kind", "stop")["type"], "ack");
  const Json after = state_after_steps(*client, http, 5);
  ASSERT_FALSE(after.is_null());
  EXPECT_EQ(after["supervisor"]["detector"], "highpass");
  EXPECT_EQ(after["supervisor"]["reaction"], "stop");
  EXPECT_GT(after["t"].get<double>(), before["t"].get<double>());  // the run went on
  const Json doc = get_json(http, "/api/params");
  EXPECT_EQ(doc["params"]["control.detector.kind"], "highpass");
  EXPECT_EQ(doc["params"]["control.reaction.kind"], "stop");
}

}  // namespace
}  // namespace seabed::testing
