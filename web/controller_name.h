#pragma once
// The names of the controllers in web/ (ServeOptions::controller, the
// parameter "control.controller", hello's "compare", a frame's compare
// controller): "basic" and "extended", as the scenario loader reads them.
// control/ has no to_string(ControllerKind) of its own (it has one for the
// friction compensation), so this is web/'s one home for them.

#include <optional>
#include <string>

#include "control/controller.h"

namespace seabed::web {

inline const char* controller_name(ControllerKind kind) {
  return kind == ControllerKind::kBasic ? "basic" : "extended";
}

// The compare world's controller: the other one.
inline ControllerKind other_controller(ControllerKind kind) {
  return kind == ControllerKind::kBasic ? ControllerKind::kExtended : ControllerKind::kBasic;
}

// "basic" or "extended"; nullopt for any other text.
inline std::optional<ControllerKind> controller_from_name(const std::string& name) {
  if (name == "basic") return ControllerKind::kBasic;
  if (name == "extended") return ControllerKind::kExtended;
  return std::nullopt;
}

}  // namespace seabed::web
