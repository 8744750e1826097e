// web/requests.cc: every request kind to its typed value, and every refusal
// with the field it names and its text, without a server.

#include "web/requests.h"

#include <set>
#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "description/json_input.h"

namespace seabed::web {
namespace {

using Json = nlohmann::json;

// A scene of two links and two obstacles: a fixed table and a 1 kg box.
SceneInfo two_link_scene() {
  SceneInfo s;
  s.body_names = {"base", "link1", "table", "box"};
  s.body_is_link = {false, true, false, false};
  s.obstacle_ids = {2, 3};
  s.links = {"link1"};
  ObstacleSpec table, box;
  table.name = "table";
  box.name = "box";
  box.mass_kg = 1.0;
  s.scenario.obstacles = {table, box};
  return s;
}

const std::set<std::string> kFiles = {"assets/scenarios/pick.json", "assets/scenarios/table_contact.json"};

// The alternative T of `v` (a copy: `v` may be a temporary), or T{} after a failure.
template <class T, class V>
T holds(const V& v) {
  EXPECT_TRUE(std::holds_alternative<T>(v)) << "holds alternative " << v.index();
  return std::holds_alternative<T>(v) ? std::get<T>(v) : T{};
}

Command command_ok(const std::string& name, const Json& args = Json::object()) {
  const auto r = parse_command(name, args, two_link_scene(), kFiles);
  if (const Refusal* why = std::get_if<Refusal>(&r)) ADD_FAILURE() << name << " refused: " << why->message;
  return std::holds_alternative<Command>(r) ? std::get<Command>(r) : Command{};
}

Refusal command_refused(const std::string& name, const Json& args) {
  const auto r = parse_command(name, args, two_link_scene(), kFiles);
  EXPECT_TRUE(std::holds_alternative<Refusal>(r)) << name << " " << args.dump() << " was accepted";
  return std::holds_alternative<Refusal>(r) ? std::get<Refusal>(r) : Refusal{};
}

Refusal ws_refused(const std::string& text) {
  const WsRequest r = classify_ws_message(text);
  EXPECT_TRUE(std::holds_alternative<Refusal>(r.body)) << text << " was accepted";
  return std::holds_alternative<Refusal>(r.body) ? std::get<Refusal>(r.body) : Refusal{};
}

Refusal params_refused(const Json& changes) {
  const auto r = classify_params(changes);
  EXPECT_TRUE(std::holds_alternative<Refusal>(r)) << changes.dump() << " was accepted";
  return std::holds_alternative<Refusal>(r) ? std::get<Refusal>(r) : Refusal{};
}

// ---- WebSocket envelope ----

TEST(Requests, SetMessageGivesPathValueAndId) {
  const WsRequest r = classify_ws_message(R"({"type": "set", "id": 7, "path": "control.contact_threshold_N", "value": 12.5})");
  EXPECT_EQ(r.id, 7);
  const SetMessage set = holds<SetMessage>(r.body);
  EXPECT_EQ(set.path, "control.contact_threshold_N");
  EXPECT_DOUBLE_EQ(set.value.get<double>(), 12.5);
}

TEST(Requests, CommandMessageGivesItsArgumentsWithoutTheEnvelope) {
  const WsRequest r = classify_ws_message(R"({"type": "command", "id": "a", "name": "step", "periods": 3})");
  EXPECT_EQ(r.id, "a");
  const CommandMessage c = holds<CommandMessage>(r.body);
  EXPECT_EQ(c.name, "step");
  EXPECT_EQ(c.args, (Json{{"periods", 3}}));
}

TEST(Requests, MessageWithoutIdHasNullId) {
  EXPECT_TRUE(classify_ws_message(R"({"type": "command", "name": "pause"})").id.is_null());
}

TEST(Requests, MalformedJsonIsRefusedAsAWhole) {
  const WsRequest r = classify_ws_message("{\"type\": ");
  EXPECT_TRUE(r.id.is_null());
  const Refusal why = holds<Refusal>(r.body);
  EXPECT_EQ(why.field, "");
  EXPECT_EQ(why.message.rfind("malformed JSON (", 0), 0u) << why.message;
  EXPECT_NE(why.message.find("expected one JSON object with a \"type\""), std::string::npos);
}

// Found by fuzz_requests in a 10-minute run: the JSON parser's message
// repeats what it last read, here a 2 KB unterminated string, which the
// refusal then carried whole. The parser's text is bounded like any echo.
TEST(Requests, MalformedJsonRepeatsABoundedPartOfWhatTheParserLastRead) {
  const std::string text = "\"" + std::string(2027, 'O');
  const Refusal ws = holds<Refusal>(classify_ws_message(text).body);
  EXPECT_EQ(ws.message.rfind("malformed JSON (", 0), 0u) << ws.message;
  EXPECT_LT(ws.message.size(), 300u) << ws.message;
  EXPECT_NE(ws.message.find("OOOO..."), std::string::npos) << ws.message;
  const Refusal body = holds<Refusal>(parse_request_body(text));
  EXPECT_EQ(body.message.rfind("malformed JSON body (", 0), 0u) << body.message;
  EXPECT_LT(body.message.size(), 300u) << body.message;
}

TEST(Requests, NotAnObjectIsRefusedWithTheValueRepeated) {
  const Refusal why = ws_refused("[1, 2]");
  EXPECT_EQ(why.field, "");
  EXPECT_EQ(why.message, "expected a JSON object with a \"type\", got [1,2]");
}

TEST(Requests, MissingOrWrongTypeNamesType) {
  for (const char* text : {R"({"id": 1})", R"({"type": 5})", R"({"type": null})"}) {
    const WsRequest r = classify_ws_message(text);
    const Refusal why = holds<Refusal>(r.body);
    EXPECT_EQ(why.field, "type") << text;
    EXPECT_EQ(why.message, "\"type\": expected \"set\" or \"command\"");
  }
  EXPECT_EQ(classify_ws_message(R"({"id": 1})").id, 1);  // the id still travels with the refusal
}

TEST(Requests, UnknownTypeNamesTypeAndIsClipped) {
  Refusal why = ws_refused(R"({"type": "get"})");
  EXPECT_EQ(why.field, "type");
  EXPECT_EQ(why.message, "\"type\": unknown message type \"get\": expected \"set\" or \"command\"");
  why = ws_refused(R"({"type": ")" + std::string(500, 'x') + "\"}");
  EXPECT_EQ(why.field, "type");
  EXPECT_LT(why.message.size(), 200u) << "a 500-byte type must be clipped in the echo";
  EXPECT_NE(why.message.find("..."), std::string::npos);
}

TEST(Requests, SetWithoutPathOrValueNamesTheField) {
  Refusal why = ws_refused(R"({"type": "set", "value": 1})");
  EXPECT_EQ(why.field, "path");
  EXPECT_EQ(why.message, "set: \"path\": expected a parameter path, e.g. control.contact_threshold_N");
  why = ws_refused(R"({"type": "set", "path": 3, "value": 1})");
  EXPECT_EQ(why.field, "path");
  why = ws_refused(R"({"type": "set", "path": "control.contact_threshold_N"})");
  EXPECT_EQ(why.field, "value");
  EXPECT_EQ(why.message, "set: \"value\": missing");
}

TEST(Requests, CommandWithoutNameNamesName) {
  for (const char* text : {R"({"type": "command"})", R"({"type": "command", "name": ["pause"]})"}) {
    const Refusal why = ws_refused(text);
    EXPECT_EQ(why.field, "name") << text;
    EXPECT_EQ(why.message, std::string("command: \"name\": expected one of ") + kCommandNames);
  }
}

TEST(Requests, DeepNestingAndDuplicateKeysAreRefusedAsMalformed) {
  const std::string deep = R"({"type": "set", "path": "a", "value": )" + std::string(kMaxJsonDepth + 1, '[') +
                           std::string(kMaxJsonDepth + 1, ']') + "}";
  Refusal why = ws_refused(deep);
  EXPECT_EQ(why.field, "");
  EXPECT_EQ(why.message.rfind("malformed JSON (", 0), 0u) << why.message;
  // Ten million levels cost no more than 65: the parser stops at the limit.
  why = ws_refused(std::string(10'000'000, '['));
  EXPECT_EQ(why.message.rfind("malformed JSON (", 0), 0u);
  why = ws_refused(R"({"type": "set", "type": "command"})");
  EXPECT_NE(why.message.find("/type"), std::string::npos) << why.message;
}

TEST(Requests, MessageIdReadsTheIdOrNull) {
  EXPECT_EQ(message_id(R"({"id": 42, "type": "x"})"), 42);
  EXPECT_TRUE(message_id(R"({"type": "x"})").is_null());
  EXPECT_TRUE(message_id("[1]").is_null());
  EXPECT_TRUE(message_id("not json").is_null());
}

// ---- HTTP ----

TEST(Requests, EmptyBodyIsAnEmptyObject) {
  EXPECT_EQ(holds<Json>(parse_request_body("")), Json::object());
  EXPECT_EQ(holds<Json>(parse_request_body(R"({"on": true})")), (Json{{"on", true}}));
}

TEST(Requests, BadBodiesAreRefused) {
  const auto malformed = parse_request_body("{");
  EXPECT_EQ(holds<Refusal>(malformed).field, "");
  EXPECT_EQ(holds<Refusal>(malformed).message.rfind("malformed JSON body (", 0), 0u);
  const auto array = parse_request_body("[1]");
  EXPECT_EQ(holds<Refusal>(array).message, "expected a JSON object as the body, got [1]");
}

TEST(Requests, ParamsBodyInEitherShape) {
  EXPECT_EQ(holds<Json>(params_changes({{"path", "a.b"}, {"value", 2}})), (Json{{"a.b", 2}}));
  const Json many = {{"a.b", 1}, {"c.d", 2}};
  EXPECT_EQ(holds<Json>(params_changes(many)), many);
  for (const Json& bad : {Json{{"path", 1}, {"value", 2}}, Json{{"path", "a"}}, Json{{"path", "a"}, {"value", 1}, {"x", 2}}}) {
    const auto r = params_changes(bad);
    EXPECT_EQ(holds<Refusal>(r).field, "path") << bad.dump();
    EXPECT_EQ(holds<Refusal>(r).message, "expected {\"path\": P, \"value\": V} or {P1: V1, ...}");
  }
}

TEST(Requests, StateChangingMethodsAndMediaTypes) {
  EXPECT_FALSE(changes_state("GET"));
  EXPECT_FALSE(changes_state("HEAD"));
  EXPECT_FALSE(changes_state("OPTIONS"));
  EXPECT_TRUE(changes_state("POST"));
  EXPECT_TRUE(changes_state("DELETE"));
  EXPECT_EQ(media_type("Application/JSON; charset=utf-8"), "application/json");
  EXPECT_EQ(media_type(" \ttext/plain \t"), "text/plain");
  EXPECT_EQ(media_type(""), "");
  EXPECT_EQ(media_type("; x"), "");
}

// ---- sets ----

TEST(Requests, ParamsSortedByWhatAppliesThem) {
  const ParamChanges c = holds<ParamChanges>(classify_params(
      {{"control.contact_threshold_N", 9}, {"server.time_scale", 2}, {"server.stream_hz", 30}}));
  EXPECT_EQ(c.scenario_paths, std::vector<std::string>{"control.contact_threshold_N"});
  EXPECT_FALSE(c.reset);
  EXPECT_DOUBLE_EQ(c.time_scale, 2.0);
  EXPECT_DOUBLE_EQ(c.stream_hz, 30.0);
  const ParamChanges r = holds<ParamChanges>(classify_params({{"world.obstacles.0.mass_kg", 2}}));
  EXPECT_TRUE(r.reset);
  EXPECT_DOUBLE_EQ(r.time_scale, -1.0);
  EXPECT_DOUBLE_EQ(r.stream_hz, -1.0);
}

TEST(Requests, ParamsOfTheWrongShapeAreRefusedAsAWhole) {
  for (const Json& bad : {Json::object(), Json::array({1}), Json(3)}) {
    const Refusal why = params_refused(bad);
    EXPECT_EQ(why.field, "") << bad.dump();
    EXPECT_EQ(why.message, "expected {\"path\": P, \"value\": V} or {P1: V1, ...}");
  }
}

TEST(Requests, ABadPathNamesThatPath) {
  for (const char* path : {"", "control.contact threshold", "a/b", "ü"}) {
    const Refusal why = params_refused({{path, 1}});
    EXPECT_EQ(why.field, path);
    EXPECT_NE(why.message.find("expected a dotted parameter path"), std::string::npos) << why.message;
  }
  // The first bad path of several is the one named.
  EXPECT_EQ(params_refused({{"control.contact_threshold_N", 1}, {"x y", 2}}).field, "x y");
  // An over-long path is clipped in the text but named whole in the field.
  const std::string long_path(5000, '!');
  const Refusal why = params_refused({{long_path, 1}});
  EXPECT_EQ(why.field, long_path);
  EXPECT_LT(why.message.size(), 200u);
}

TEST(Requests, ServerParametersAreCheckedForNameAndRange) {
  Refusal why = params_refused({{"server.frame_rate", 1}});
  EXPECT_EQ(why.field, "server.frame_rate");
  EXPECT_EQ(why.message, "server.frame_rate: unknown server parameter: expected server.time_scale or server.stream_hz");
  why = params_refused({{"server.time_scale", 11}});
  EXPECT_EQ(why.field, "server.time_scale");
  EXPECT_EQ(why.message, "server.time_scale: expected a number from 0.1 to 10, got 11");
  why = params_refused({{"server.stream_hz", "60"}});
  EXPECT_EQ(why.field, "server.stream_hz");
  EXPECT_EQ(why.message, "server.stream_hz: expected a number from 1 to 240, got \"60\"");
  EXPECT_EQ(params_refused({{"server.stream_hz", 0.5}}).field, "server.stream_hz");
  // The ends of the ranges are allowed.
  EXPECT_DOUBLE_EQ(holds<ParamChanges>(classify_params({{"server.time_scale", 0.1}})).time_scale, 0.1);
  EXPECT_DOUBLE_EQ(holds<ParamChanges>(classify_params({{"server.stream_hz", 240}})).stream_hz, 240.0);
}

// ---- commands ----

TEST(Requests, EveryCommandKind) {
  EXPECT_TRUE(std::holds_alternative<PauseCommand>(command_ok("pause")));
  EXPECT_TRUE(std::holds_alternative<ResumeCommand>(command_ok("resume")));
  EXPECT_EQ(std::get<StepCommand>(command_ok("step")).periods, 1);
  EXPECT_EQ(std::get<StepCommand>(command_ok("step", {{"periods", 10000}})).periods, 10000);
  EXPECT_TRUE(std::holds_alternative<ResetCommand>(command_ok("reset")));
  EXPECT_EQ(std::get<LoadScenarioCommand>(command_ok("load_scenario", {{"file", "assets/scenarios/pick.json"}})).file,
            "assets/scenarios/pick.json");
  EXPECT_TRUE(std::get<CompareCommand>(command_ok("compare", {{"on", true}})).on);
  EXPECT_FALSE(std::get<CompareCommand>(command_ok("compare", {{"on", false}})).on);
  const PushCommand push = std::get<PushCommand>(command_ok("push", {{"body", "link1"}, {"force", {30, 40, 0}}}));
  EXPECT_EQ(push.body, 1);
  EXPECT_NEAR(push.force_N.norm(), 50.0, 1e-12);  // 50 N itself is allowed
  EXPECT_EQ(push.point_m, Eigen::Vector3d::Zero());
  const PushCommand box =
      std::get<PushCommand>(command_ok("push", {{"body", "box"}, {"force", {0, 0, 1}}, {"point", {0.1, 0, 0}}}));
  EXPECT_EQ(box.body, 3);
  EXPECT_DOUBLE_EQ(box.point_m.x(), 0.1);
  EXPECT_TRUE(std::holds_alternative<PushEndCommand>(command_ok("push_end")));
  EXPECT_TRUE(std::holds_alternative<RecordStartCommand>(command_ok("record_start")));
  EXPECT_TRUE(std::holds_alternative<RecordStopCommand>(command_ok("record_stop")));
}

TEST(Requests, UnknownCommandNamesName) {
  Refusal why = command_refused("jump", Json::object());
  EXPECT_EQ(why.field, "name");
  EXPECT_EQ(why.message, std::string("unknown command \"jump\": expected one of ") + kCommandNames);
  why = command_refused(std::string(1000, 'j'), Json::object());
  EXPECT_EQ(why.field, "name");
  EXPECT_LT(why.message.size(), 300u) << "the name is clipped in the echo";
}

TEST(Requests, ArgumentsThatAreNotAnObjectAreRefusedFirst) {
  for (const char* name : {"pause", "jump"}) {
    const Refusal why = command_refused(name, Json::array());
    EXPECT_EQ(why.field, "");
    EXPECT_EQ(why.message, std::string(name) + ": expected an object of arguments");
  }
}

TEST(Requests, StepPeriodsOutOfRangeOrNotIntegers) {
  for (const Json& p : {Json(0), Json(10001), Json(2.5), Json("3"), Json(-1), Json(nullptr)}) {
    const Refusal why = command_refused("step", {{"periods", p}});
    EXPECT_EQ(why.field, "periods") << p.dump();
    EXPECT_EQ(why.message, "step: \"periods\": expected an integer from 1 to 10000, got " + p.dump());
  }
}

TEST(Requests, LoadScenarioOnlyOfTheListedFiles) {
  Refusal why = command_refused("load_scenario", Json::object());
  EXPECT_EQ(why.field, "file");
  EXPECT_EQ(why.message, "load_scenario: \"file\": expected one of /api/scenarios' files, e.g. \"assets/scenarios/pick.json\"");
  EXPECT_EQ(command_refused("load_scenario", {{"file", 1}}).field, "file");
  why = command_refused("load_scenario", {{"file", "../../etc/passwd"}});
  EXPECT_EQ(why.field, "file");
  EXPECT_EQ(why.message, "load_scenario: \"file\": \"../../etc/passwd\" is not one of /api/scenarios' files");
}

TEST(Requests, CompareNeedsABoolean) {
  Refusal why = command_refused("compare", Json::object());
  EXPECT_EQ(why.field, "on");
  EXPECT_EQ(why.message, "compare: \"on\": expected true or false, got nothing");
  why = command_refused("compare", {{"on", 1}});
  EXPECT_EQ(why.field, "on");
  EXPECT_EQ(why.message, "compare: \"on\": expected true or false, got 1");
}

TEST(Requests, PushBodyMustBeALinkOrADynamicObstacle) {
  Refusal why = command_refused("push", {{"force", {1, 0, 0}}});
  EXPECT_EQ(why.field, "body");
  EXPECT_EQ(why.message, "push: \"body\": expected the name of a link or a dynamic obstacle");
  for (const char* body : {"table", "base", "nothing"}) {
    why = command_refused("push", {{"body", body}, {"force", {1, 0, 0}}});
    EXPECT_EQ(why.field, "body") << body;
    EXPECT_EQ(why.message, "push: \"body\": \"" + std::string(body) +
                               "\" is not a link or a dynamic obstacle: expected one of link1, box");
  }
}

TEST(Requests, PushForceMustBeAFiniteVectorOfAtMost50N) {
  Refusal why = command_refused("push", {{"body", "link1"}});
  EXPECT_EQ(why.field, "force");
  EXPECT_EQ(why.message, "push: \"force\": expected [x, y, z] in N (world frame), got nothing");
  for (const Json& f : {Json{1, 2}, Json{1, "2", 3}, Json("up"), Json{1, 2, 3, 4}}) {
    why = command_refused("push", {{"body", "link1"}, {"force", f}});
    EXPECT_EQ(why.field, "force") << f.dump();
    EXPECT_EQ(why.message, "push: \"force\": expected [x, y, z] in N (world frame), got " + f.dump());
  }
  why = command_refused("push", {{"body", "link1"}, {"force", {30, 40, 0.1}}});
  EXPECT_EQ(why.field, "force");
  EXPECT_EQ(why.message, "push: \"force\": at most 50 N, got 50.000100 N");
}

TEST(Requests, PushPointMustBeWithin2m) {
  for (const Json& p : {Json{0, 0, 2.01}, Json{0, 0}, Json(0)}) {
    const Refusal why = command_refused("push", {{"body", "link1"}, {"force", {1, 0, 0}}, {"point", p}});
    EXPECT_EQ(why.field, "point") << p.dump();
    EXPECT_EQ(why.message, "push: \"point\": expected [x, y, z] in m in the body frame, within 2 m of its origin, got " +
                               p.dump());
  }
}

TEST(Requests, OverLongValuesAreClippedInTheEcho) {
  const Json long_file = std::string(10000, 'f');
  const Refusal why = command_refused("load_scenario", {{"file", long_file}});
  EXPECT_EQ(why.field, "file");
  EXPECT_LT(why.message.size(), 200u);
  EXPECT_NE(why.message.find("..."), std::string::npos);
}

}  // namespace
}  // namespace seabed::web
