// The request classifier of web/requests.h, which the server's WebSocket
// (web/ws_sessions.cc) and HTTP (web/http_routes.cc) handlers call before
// anything else: the input as a WebSocket text message (classify_ws_message,
// then classify_params of a set and parse_command of a command, against the
// scene of assets/scenarios/pick.json and the shipped scenario files), as an
// HTTP body (parse_request_body, params_changes, classify_params, and
// parse_command with the first line as the command's name), and as a header
// and method (media_type, changes_state). Every function returns a refusal
// for bad input; nothing may throw. A refusal must name its text, and its
// echo of the client's input stays bounded.

#include <cstdlib>
#include <set>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "app/scenario_loader.h"
#include "fuzz/fuzz_input.h"
#include "web/requests.h"
#include "web/sim_runner.h"

namespace {

using Json = nlohmann::json;
using seabed::web::Refusal;

// A refusal has a text; the client's echo in it is clipped (80 bytes a
// value), so no refusal grows with the input beyond a few of those.
void check(const Refusal& why) {
  if (why.message.empty()) std::abort();
  if (why.message.size() > 2000) std::abort();
}

template <class T>
void check(const std::variant<Refusal, T>& r) {
  if (const Refusal* why = std::get_if<Refusal>(&r)) check(*why);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::shared_ptr<const seabed::web::SceneInfo> scene = [] {
    const seabed::Scenario s = seabed::load_scenario(seabed::fuzz::source_path("assets/scenarios/pick.json"));
    const std::unique_ptr<seabed::Session> session = seabed::web::make_live_session(s);
    return std::shared_ptr<const seabed::web::SceneInfo>(seabed::web::describe_scene(*session, {}, 0));
  }();
  static const std::set<std::string> files = {"assets/scenarios/pick.json", "assets/scenarios/table_contact.json"};
  const std::string text = seabed::fuzz::as_text(data, size);

  // As a WebSocket message.
  const seabed::web::WsRequest request = seabed::web::classify_ws_message(text);
  (void)seabed::web::message_id(text);
  if (const Refusal* why = std::get_if<Refusal>(&request.body)) check(*why);
  if (const auto* set = std::get_if<seabed::web::SetMessage>(&request.body))
    check(seabed::web::classify_params(Json{{set->path, set->value}}));
  if (const auto* command = std::get_if<seabed::web::CommandMessage>(&request.body))
    check(seabed::web::parse_command(command->name, command->args, *scene, files));

  // As an HTTP body: POST /api/params and POST /api/commands/NAME, NAME the
  // first line (the route admits [A-Za-z_]+; the parser must take anything).
  const auto body = seabed::web::parse_request_body(text);
  check(body);
  if (const Json* object = std::get_if<Json>(&body)) {
    const auto changes = seabed::web::params_changes(*object);
    check(changes);
    if (const Json* c = std::get_if<Json>(&changes)) check(seabed::web::classify_params(*c));
    check(seabed::web::parse_command(text.substr(0, text.find('\n')), *object, *scene, files));
  }

  // As a Content-Type header and a method.
  (void)seabed::web::media_type(text);
  (void)seabed::web::changes_state(text);
  return 0;
}
