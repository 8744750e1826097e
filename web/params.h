#pragma once
// The parameters of a live run (docs/protocol.md, Parameters): which paths
// apply at the next control period ("live"), which restart the scenario
// ("reset"), which the server itself holds ("server"), and the parameter
// document that GET /api/params, hello and params messages carry, read from
// the validated Scenario (so it shows values as applied, e.g. a single gain
// broadcast to every joint).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.h"

namespace seabed::web {

enum class ParamKind { kLive, kServer, kReset };

// Any dotted path; a per-joint element (control.gains.k_q_Nm_per_rad.2)
// counts as its array's path.
ParamKind param_kind(const std::string& path);

struct ServerParams {
  double time_scale = 1.0;   // 0.1 to 10
  double stream_hz = 60.0;   // 1 to 240
};

inline constexpr double kMinTimeScale = 0.1, kMaxTimeScale = 10.0;
inline constexpr double kMinStreamHz = 1.0, kMaxStreamHz = 240.0;

// {path: value} for every path of the protocol's table.
nlohmann::json params_document(const Scenario& scenario, const ServerParams& server);

// The override text the scenario loader takes for a JSON value:
// "path=<value as JSON text>" (the loader parses the value as JSON).
std::string override_text(const std::string& path, const nlohmann::json& value);

// Sets `path` to `value` in an override list: the newest value of a path
// replaces the older override of it, and of its elements when the whole array
// is set (control.gains.k_q_Nm_per_rad replaces control.gains.k_q_Nm_per_rad.2).
void set_override(std::vector<std::string>* overrides, const std::string& path, const nlohmann::json& value);

// The value of `path` in `document` (params_document), following a trailing
// element index into an array; null when the path is not listed there.
nlohmann::json lookup_param(const nlohmann::json& document, const std::string& path);

}  // namespace seabed::web
