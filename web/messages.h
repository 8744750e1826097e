#pragma once
// The JSON of the WebSocket messages the server sends (docs/protocol.md),
// built on the stream and I/O threads from plain data (a Frame, a SceneInfo),
// never on the simulation thread.

#include <string>

#include <nlohmann/json.hpp>

#include "web/sim_runner.h"

namespace seabed::web {

// The "state" message of a frame (with "compare" when it has one).
nlohmann::json state_message(const Frame& frame, const SceneInfo& scene);

// {"type": "event", "name", "t"}
nlohmann::json event_message(const std::string& name, double t_s);

// {"type": "error", "id", "message"}; id null when there was none.
nlohmann::json error_message(const nlohmann::json& id, const std::string& message);

}  // namespace seabed::web
