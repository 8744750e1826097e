#pragma once
// The compare world's controller in web/ (hello's "compare", a frame's
// compare controller): the other one. The names themselves are
// to_string(ControllerKind) and controller_kind_from_string (app/scenario.h).

#include "app/scenario.h"

namespace seabed::web {

inline ControllerKind other_controller(ControllerKind kind) {
  return kind == ControllerKind::kBasic ? ControllerKind::kExtended : ControllerKind::kBasic;
}

}  // namespace seabed::web
