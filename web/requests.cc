#include "web/requests.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "description/json_input.h"
#include "web/browser_text.h"
#include "web/params.h"

namespace seabed::web {
namespace {

using Json = nlohmann::json;

Refusal refuse(std::string field, std::string message) { return {std::move(field), std::move(message)}; }

bool finite_vector3(const Json& v, Eigen::Vector3d* out) {
  if (!v.is_array() || v.size() != 3) return false;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!v[i].is_number()) return false;
    const double x = v[i].get<double>();
    if (!std::isfinite(x)) return false;
    (*out)(static_cast<int>(i)) = x;
  }
  return true;
}

constexpr const char* kChangesShape = "expected {\"path\": P, \"value\": V} or {P1: V1, ...}";

std::variant<Refusal, Command> parse_push(const Json& args, const SceneInfo& scene) {
  if (!args.contains("body") || !args["body"].is_string())
    return refuse("body", "push: \"body\": expected the name of a link or a dynamic obstacle");
  const std::string body = args["body"].get<std::string>();
  PushCommand c;
  int id = -1;
  for (std::size_t b = 0; b < scene.body_names.size(); ++b)
    if (scene.body_names[b] == body) id = static_cast<int>(b);
  bool pushable = id >= 0 && scene.body_is_link[static_cast<std::size_t>(id)];
  for (std::size_t k = 0; k < scene.obstacle_ids.size(); ++k)
    if (scene.obstacle_ids[k] == id && scene.scenario.obstacles[k].mass_kg > 0.0) pushable = true;
  if (!pushable) {
    std::string names;
    for (const std::string& l : scene.links) names += (names.empty() ? "" : ", ") + l;
    for (std::size_t k = 0; k < scene.obstacle_ids.size(); ++k)
      if (scene.scenario.obstacles[k].mass_kg > 0.0) names += ", " + scene.scenario.obstacles[k].name;
    return refuse("body", "push: \"body\": " + echo_value(args["body"]) +
                              " is not a link or a dynamic obstacle: expected one of " + names);
  }
  c.body = id;
  if (!args.contains("force") || !finite_vector3(args["force"], &c.force_N))
    return refuse("force", "push: \"force\": expected [x, y, z] in N (world frame), got " +
                               (args.contains("force") ? echo_value(args["force"]) : std::string("nothing")));
  if (c.force_N.norm() > 50.0 * (1.0 + 1e-9))  // 50 N itself, as [30, 40, 0] gives it, is allowed
    return refuse("force", "push: \"force\": at most 50 N, got " + std::to_string(c.force_N.norm()) + " N");
  if (args.contains("point")) {
    if (!finite_vector3(args["point"], &c.point_m) || c.point_m.norm() > 2.0)
      return refuse("point", "push: \"point\": expected [x, y, z] in m in the body frame, within 2 m "
                             "of its origin, got " + echo_value(args["point"]));
  }
  return Command(c);
}

}  // namespace

WsRequest classify_ws_message(const std::string& text) {
  WsRequest r;
  Json m;
  try {
    m = parse_json_input<Json>(text, /*comments=*/false);
  } catch (const JsonInputError& e) {
    r.body = refuse("", "malformed JSON (" + bound_echoes(e.message()) + "): expected one JSON object with a \"type\"");
    return r;
  }
  if (!m.is_object()) {
    r.body = refuse("", "expected a JSON object with a \"type\", got " + echo_value(m));
    return r;
  }
  r.id = m.contains("id") ? m["id"] : Json(nullptr);
  if (!m.contains("type") || !m["type"].is_string()) {
    r.body = refuse("type", "\"type\": expected \"set\" or \"command\"");
    return r;
  }
  const std::string type = m["type"].get<std::string>();
  if (type == "set") {
    if (!m.contains("path") || !m["path"].is_string())
      r.body = refuse("path", "set: \"path\": expected a parameter path, e.g. control.contact_threshold_N");
    else if (!m.contains("value"))
      r.body = refuse("value", "set: \"value\": missing");
    else
      r.body = SetMessage{m["path"].get<std::string>(), m["value"]};
    return r;
  }
  if (type == "command") {
    if (!m.contains("name") || !m["name"].is_string()) {
      r.body = refuse("name", std::string("command: \"name\": expected one of ") + kCommandNames);
      return r;
    }
    Json args = m;
    for (const char* key : {"type", "id", "name"}) args.erase(key);
    r.body = CommandMessage{m["name"].get<std::string>(), std::move(args)};
    return r;
  }
  r.body = refuse("type", "\"type\": unknown message type \"" + clip_echo(type) + "\": expected \"set\" or \"command\"");
  return r;
}

Json message_id(const std::string& text) {
  try {
    const Json m = parse_json_input<Json>(text, /*comments=*/false);
    if (m.is_object() && m.contains("id")) return m["id"];
  } catch (const JsonInputError&) {
  }
  return nullptr;
}

std::string echo_value(const Json& value) {
  return clip_echo(value.dump(-1, ' ', false, Json::error_handler_t::replace));
}

std::variant<Refusal, Json> parse_request_body(const std::string& body) {
  if (body.empty()) return Json::object();
  Json parsed;
  try {
    parsed = parse_json_input<Json>(body, /*comments=*/false);
  } catch (const JsonInputError& e) {
    return refuse("", "malformed JSON body (" + bound_echoes(e.message()) + "): expected a JSON object");
  }
  if (!parsed.is_object()) return refuse("", "expected a JSON object as the body, got " + echo_value(parsed));
  return parsed;
}

std::variant<Refusal, Json> params_changes(const Json& body) {
  if (!body.contains("path")) return body;
  if (!body["path"].is_string() || !body.contains("value") || body.size() != 2) return refuse("path", kChangesShape);
  return Json{{body["path"].get<std::string>(), body["value"]}};
}

bool changes_state(const std::string& method) { return method != "GET" && method != "HEAD" && method != "OPTIONS"; }

std::string media_type(const std::string& header) {
  std::string type = header.substr(0, header.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
  const auto start = type.find_first_not_of(" \t");
  type = start == std::string::npos ? "" : type.substr(start);
  std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return type;
}

std::variant<Refusal, ParamChanges> classify_params(const Json& changes) {
  if (!changes.is_object() || changes.empty()) return refuse("", kChangesShape);
  ParamChanges out;
  for (const auto& [path, value] : changes.items()) {
    if (path.empty() || path.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") !=
                            std::string::npos)
      return refuse(path, "\"" + clip_echo(path) + "\": expected a dotted parameter path, e.g. control.contact_threshold_N");
    const ParamKind kind = param_kind(path);
    if (kind == ParamKind::kServer) {
      const bool scale = path == "server.time_scale";
      if (!scale && path != "server.stream_hz")
        return refuse(path, clip_echo(path) + ": unknown server parameter: expected server.time_scale or server.stream_hz");
      const double lo = scale ? kMinTimeScale : kMinStreamHz, hi = scale ? kMaxTimeScale : kMaxStreamHz;
      if (!value.is_number() || !(value.get<double>() >= lo && value.get<double>() <= hi)) {
        std::ostringstream why;
        why << path << ": expected a number from " << lo << " to " << hi << ", got " << echo_value(value);
        return refuse(path, why.str());
      }
      (scale ? out.time_scale : out.stream_hz) = value.get<double>();
      continue;
    }
    out.scenario_paths.push_back(path);
    if (kind == ParamKind::kReset) out.reset = true;
  }
  return out;
}

std::variant<Refusal, Command> parse_command(const std::string& name, const Json& args, const SceneInfo& scene,
                                             const std::set<std::string>& scenario_files) {
  if (!args.is_object()) return refuse("", name + ": expected an object of arguments");
  if (name == "pause") return PauseCommand{};
  if (name == "resume") return ResumeCommand{};
  if (name == "step") {
    StepCommand c;
    if (args.contains("periods")) {
      const Json& p = args["periods"];
      if (!p.is_number_integer() || p.get<long long>() < 1 || p.get<long long>() > 10000)
        return refuse("periods", "step: \"periods\": expected an integer from 1 to 10000, got " + echo_value(p));
      c.periods = static_cast<int>(p.get<long long>());
    }
    return c;
  }
  if (name == "reset") return ResetCommand{};
  if (name == "load_scenario") {
    if (!args.contains("file") || !args["file"].is_string())
      return refuse("file", "load_scenario: \"file\": expected one of /api/scenarios' files, e.g. "
                            "\"assets/scenarios/pick.json\"");
    const std::string wanted = args["file"].get<std::string>();
    if (!scenario_files.contains(wanted))
      return refuse("file", "load_scenario: \"file\": " + echo_value(args["file"]) + " is not one of /api/scenarios' files");
    return LoadScenarioCommand{wanted};
  }
  if (name == "compare") {
    if (!args.contains("on") || !args["on"].is_boolean())
      return refuse("on", "compare: \"on\": expected true or false, got " +
                              (args.contains("on") ? echo_value(args["on"]) : std::string("nothing")));
    return CompareCommand{args["on"].get<bool>()};
  }
  if (name == "push") return parse_push(args, scene);
  if (name == "push_end") return PushEndCommand{};
  if (name == "record_start") return RecordStartCommand{};
  if (name == "record_stop") return RecordStopCommand{};
  return refuse("name", "unknown command \"" + clip_echo(name) + "\": expected one of " + kCommandNames);
}

}  // namespace seabed::web
