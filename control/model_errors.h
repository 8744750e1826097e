#pragma once
// The controller's model errors (paper section V.A): how the controller's
// robot model differs from the plant. The controller builds its model from the
// same robot description and then applies these; the difference to the plant
// is the model error. Scenario keys: model_errors.<field name>.

#include "description/joint_vector.h"

namespace seabed {

struct ModelErrors {
  // Error of the motor position initialisation, joint side, per joint or one
  // value for all (size 1) [deg]. The controller's reflected motor positions
  // read this much high.
  JointVector motor_offset_deg = JointVector::Zero(1);
  double gravity_scale = 1.0;       // model gravity torque = scale x true
  double stiffness_scale = 1.0;     // model k_e = scale x true
  double transmission_scale = 1.0;  // model n_t = scale x true
  double friction_scale = 1.0;      // model friction = scale x true
  // An unknown payload is not an error field: the plant grasps it, the model
  // never hears of it.

  // The offset of joint i in radians (broadcasting a single value).
  double motor_offset_rad(int joint) const;
};

}  // namespace seabed
