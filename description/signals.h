#pragma once
// Plain data at the plant/controller boundary: what the
// real robot's sensors give the controller once per control period, and what
// the controller sends back. No ground truth crosses this boundary.

#include "description/joint_vector.h"

namespace seabed {

struct SensorReadings {
  double time_s = 0.0;
  // Relative motor encoders, angle of the motor shaft (before gear and tendon)
  // since power-up plus the start-up offset, quantised to the encoder counts [rad].
  JointVector motor_position_rad;
  // Absolute joint encoders, quantised, optionally noisy [rad].
  JointVector joint_position_rad;
  // Torque the motor amplifiers delivered last period (current measurement),
  // at the motor shaft, after saturation [Nm].
  JointVector motor_torque_Nm;
};

struct MotorCommand {
  // Motor shaft torque per drive [Nm]; the drives saturate it at their limit.
  JointVector motor_torque_Nm;
};

}  // namespace seabed
