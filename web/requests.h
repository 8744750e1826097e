#pragma once
// The requests of docs/protocol.md, from a WebSocket message or an HTTP
// request to a typed value or a refusal, as pure functions: no sockets, no
// server state but what is passed in, so that the tests and fuzz_requests
// call them directly. The server (web/ws_sessions.cc, web/http_routes.cc,
// web/control_worker.cc) classifies with these, then acts on the result.
// A refusal's text is the one the client gets (before for_clients).

#include <set>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "web/sim_runner.h"

namespace seabed::web {

// The list of command names in refusals.
inline constexpr const char* kCommandNames =
    "pause, resume, step, reset, load_scenario, push, push_end, record_start, record_stop, compare";

// Why a request is refused: the field it names (a key of the message or
// body, or the parameter path of a set; empty: the message as a whole) and
// the text the client gets.
struct Refusal {
  std::string field;
  std::string message;
};

// A client's value as a refusal repeats it: its JSON text (invalid UTF-8
// replaced), at most 80 bytes cut between UTF-8 characters, and "..."
// (clip_echo, web/browser_text.h).
std::string echo_value(const nlohmann::json& value);

// ---- WebSocket messages ----

// {"type": "set", "path": P, "value": V}
struct SetMessage {
  std::string path;
  nlohmann::json value;
};
// {"type": "command", "name": N, ...arguments}: `args` is the message without
// type, id and name.
struct CommandMessage {
  std::string name;
  nlohmann::json args;
};
struct WsRequest {
  nlohmann::json id;                     // the message's "id"; null when none
  std::variant<Refusal, SetMessage, CommandMessage> body;
};

// One text message: JSON (parse_json_input without comments: its depth
// limit, duplicate keys, subnormals), an object, its "type" and that type's
// fields. The arguments of a command and the value of a set are not checked
// here: classify_params and parse_command do that.
WsRequest classify_ws_message(const std::string& text);

// The "id" of a message (for a refusal that does not read the rest): null
// when it has none, is not an object or not JSON.
nlohmann::json message_id(const std::string& text);

// ---- HTTP requests ----

// A POST body: empty is {}, else one JSON object.
std::variant<Refusal, nlohmann::json> parse_request_body(const std::string& body);
// POST /api/params' body, {"path": P, "value": V} or {P1: V1, ...}, as the
// changes object ({P: V, ...}) that classify_params takes.
std::variant<Refusal, nlohmann::json> params_changes(const nlohmann::json& body);
// POST, PUT, DELETE, ...: not GET, HEAD or OPTIONS.
bool changes_state(const std::string& method);
// "application/json" of "Application/JSON; charset=utf-8".
std::string media_type(const std::string& header);

// ---- sets ----

// A set of one or more paths ({P: V, ...}), sorted by what applies them.
struct ParamChanges {
  std::vector<std::string> scenario_paths;  // for the scenario loader, in the object's order
  bool reset = false;                       // one of them restarts the run (ParamKind::kReset)
  double time_scale = -1.0;                 // server.time_scale; -1: not set
  double stream_hz = -1.0;                  // server.stream_hz [Hz]; -1: not set
};
// Checks the shape, each path's characters and the server parameters' ranges;
// the scenario paths are the loader's to check (override_text, load_scenario).
std::variant<Refusal, ParamChanges> classify_params(const nlohmann::json& changes);

// ---- commands ----

struct PauseCommand {};
struct ResumeCommand {};
struct StepCommand {
  int periods = 1;                       // 1 to 10000
};
struct ResetCommand {};
struct LoadScenarioCommand {
  std::string file;                      // one of /api/scenarios' files
};
struct CompareCommand {
  bool on = false;
};
struct PushCommand {
  int body = -1;                         // BodyId: a link or a dynamic obstacle
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // world frame, at most 50 N
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // body frame, within 2 m of its origin
};
struct PushEndCommand {};
struct RecordStartCommand {};
struct RecordStopCommand {};
using Command = std::variant<PauseCommand, ResumeCommand, StepCommand, ResetCommand, LoadScenarioCommand,
                             CompareCommand, PushCommand, PushEndCommand, RecordStartCommand, RecordStopCommand>;

// A command by name with its arguments (an object), against the running
// scene (push's bodies) and the server's scenario files (load_scenario).
std::variant<Refusal, Command> parse_command(const std::string& name, const nlohmann::json& args,
                                             const SceneInfo& scene, const std::set<std::string>& scenario_files);

}  // namespace seabed::web
