// A WebSocket text message. The server classifies one with web/requests.h
// (fuzz_requests drives that); this target drives the pure layers under a
// set, in the server's order: parse_json_input without comments (depth limit, duplicate
// keys, subnormals); the "id" echoed in an error message; for a "set", the
// path's kind (param_kind), its value in the parameter document
// (lookup_param) and, for a scenario path, the override the server validates
// (override_text, then the scenario loader on pick.json, as load_scenario
// would); the error text as clients get it (for_clients). JsonInputError and
// InputError are the normal refusals; anything else is a finding.

#include <string>

#include <nlohmann/json.hpp>

#include "app/scenario_loader.h"
#include "description/input_error.h"
#include "description/json_input.h"
#include "fuzz/fuzz_input.h"
#include "web/browser_text.h"
#include "web/messages.h"
#include "web/params.h"

namespace {

using Json = nlohmann::json;

std::string to_text(const Json& message) { return message.dump(-1, ' ', false, Json::error_handler_t::replace); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = seabed::fuzz::source_path("assets/scenarios/pick.json");
  static const std::string base = seabed::fuzz::source_text("assets/scenarios/pick.json");
  static const Json document =
      seabed::web::params_document(seabed::parse_scenario(base, file), seabed::web::ServerParams{});
  Json m;
  try {
    m = seabed::parse_json_input<Json>(seabed::fuzz::as_text(data, size), /*comments=*/false);
  } catch (const seabed::JsonInputError& e) {
    (void)to_text(seabed::web::error_message(nullptr, "malformed JSON (" + e.message() + ")"));
    return 0;
  }
  if (!m.is_object()) return 0;
  const Json id = m.contains("id") ? m["id"] : Json(nullptr);
  (void)to_text(seabed::web::error_message(id, "checked"));
  if (!m.contains("type") || !m["type"].is_string()) return 0;
  const std::string type = m["type"].get<std::string>();
  (void)seabed::web::clip_echo(type);
  if (type != "set" || !m.contains("path") || !m["path"].is_string() || !m.contains("value")) return 0;
  const std::string path = m["path"].get<std::string>();
  const Json& value = m["value"];
  (void)seabed::web::lookup_param(document, path);
  if (path.empty() || path.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") !=
                          std::string::npos)
    return 0;  // refused by set_params before anything else
  if (seabed::web::param_kind(path) == seabed::web::ParamKind::kServer) return 0;
  try {
    (void)seabed::parse_scenario(base, file, {seabed::web::override_text(path, value)});
  } catch (const seabed::InputError& e) {
    (void)seabed::web::for_clients(e.what());
  }
  return 0;
}
