#include "control/model_errors.h"

#include <numbers>

#include "description/check.h"

namespace seabed {

double ModelErrors::motor_offset_rad(int joint) const {
  SEABED_CHECK(motor_offset_deg.size() >= 1);
  const double deg = motor_offset_deg.size() == 1 ? motor_offset_deg(0) : motor_offset_deg(joint);
  return deg * std::numbers::pi / 180.0;
}

}  // namespace seabed
