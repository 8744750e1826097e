#include "engine/sensors.h"

#include <cmath>
#include <numbers>

#include "description/check.h"

namespace seabed {
namespace {

double quantized(double angle_rad, double resolution_rad) {
  return std::round(angle_rad / resolution_rad) * resolution_rad;
}

}  // namespace

Sensors::Sensors(const RobotDescription& description, const SensorConfig& config)
    : config_(config), rng_(config.seed) {
  const int n = description.dof();
  motor_resolution_.resize(n);
  joint_resolution_.resize(n);
  for (int i = 0; i < n; ++i) {
    const DriveDescription& drive = description.drives[i];
    motor_resolution_(i) = 2.0 * std::numbers::pi / drive.motor_encoder_counts_per_rev;
    joint_resolution_(i) = 2.0 * std::numbers::pi / drive.joint_encoder_counts_per_rev;
  }
  motor_offset_ = config.motor_offset_rad.size() == n ? config.motor_offset_rad
                                                      : JointVector(JointVector::Zero(n));
}

void Sensors::read(double time_s, const JointVector& theta_motor_rad, const JointVector& q_rad,
                   const JointVector& motor_torque_Nm, SensorReadings* out) {
  SEABED_CHECK(out != nullptr);
  const Eigen::Index n = q_rad.size();
  out->time_s = time_s;
  out->motor_position_rad.resize(n);
  out->joint_position_rad.resize(n);
  out->motor_torque_Nm = motor_torque_Nm;
  for (Eigen::Index i = 0; i < n; ++i) {
    double motor = theta_motor_rad(i) + motor_offset_(i);
    double joint = q_rad(i);
    if (config_.joint_noise_std_rad > 0.0) joint += config_.joint_noise_std_rad * noise_(rng_);
    if (config_.quantize) {
      motor = quantized(motor, motor_resolution_(i));
      joint = quantized(joint, joint_resolution_(i));
    }
    out->motor_position_rad(i) = motor;
    out->joint_position_rad(i) = joint;
  }
}

}  // namespace seabed
