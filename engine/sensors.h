#pragma once
// The arm's position sensors, with seeded imperfections:
// relative motor encoders on the motor shafts (a start-up offset, counts per
// revolution) and absolute joint encoders (resolution, optional white noise).

#include <cstdint>
#include <random>

#include "description/robot_description.h"
#include "description/signals.h"

namespace seabed {

struct SensorConfig {
  // Motor encoder reading at power-up minus the true motor shaft angle, per
  // motor, at the motor shaft [rad]. Empty: no offset.
  JointVector motor_offset_rad;
  // Standard deviation of the joint encoders' white noise [rad]; 0: none.
  double joint_noise_std_rad = 0.0;
  // Quantise readings to the encoders' counts (off only for analytic tests).
  bool quantize = true;
  std::uint64_t seed = 1;
};

class Sensors {
 public:
  Sensors(const RobotDescription& description, const SensorConfig& config);

  // Fills `out` from the true motor shaft angles and joint positions. No allocation.
  void read(double time_s, const JointVector& theta_motor_rad, const JointVector& q_rad,
            const JointVector& motor_torque_Nm, SensorReadings* out);

  double motor_resolution_rad(int i) const { return motor_resolution_(i); }
  double joint_resolution_rad(int i) const { return joint_resolution_(i); }

 private:
  SensorConfig config_;
  JointVector motor_resolution_;
  JointVector joint_resolution_;
  JointVector motor_offset_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace seabed
