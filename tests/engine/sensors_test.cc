#include "engine/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.h"

namespace seabed {
namespace {

class SensorsTest : public ::testing::Test {
 protected:
  RobotDescription robot_ = load_robot_description(testing::biorob_urdf());
  JointVector theta_ = (JointVector(4) << 12.345, -50.0, 3.21, 0.001).finished();
  JointVector q_ = (JointVector(4) << 0.1234567, -0.5, 1.0, 0.0).finished();
  JointVector torque_ = JointVector::Zero(4);
};

TEST_F(SensorsTest, ReadingsAreQuantisedToTheEncoderCounts) {
  Sensors sensors(robot_, SensorConfig{});
  SensorReadings out;
  sensors.read(0.5, theta_, q_, torque_, &out);
  const double motor_step = 2.0 * std::numbers::pi / 2048;
  const double joint_step = 2.0 * std::numbers::pi / 16384;
  for (int i = 0; i < 4; ++i) {
    // Within half a count of the truth, and an integer number of counts.
    EXPECT_LE(std::abs(out.motor_position_rad(i) - theta_(i)), 0.5 * motor_step + 1e-15);
    EXPECT_LE(std::abs(out.joint_position_rad(i) - q_(i)), 0.5 * joint_step + 1e-15);
    const double counts = out.joint_position_rad(i) / joint_step;
    EXPECT_NEAR(counts, std::round(counts), 1e-9);
  }
  EXPECT_EQ(out.time_s, 0.5);
}

TEST_F(SensorsTest, MotorEncoderCarriesItsStartUpOffset) {
  SensorConfig config;
  config.quantize = false;
  config.motor_offset_rad = JointVector::Constant(4, 0.7);
  Sensors sensors(robot_, config);
  SensorReadings out;
  sensors.read(0.0, theta_, q_, torque_, &out);
  EXPECT_LT((out.motor_position_rad - theta_ - JointVector::Constant(4, 0.7)).cwiseAbs().maxCoeff(),
            1e-12);
  EXPECT_EQ(out.joint_position_rad, q_);
}

TEST_F(SensorsTest, JointNoiseHasTheConfiguredSpreadAndIsSeeded) {
  SensorConfig config;
  config.quantize = false;
  config.joint_noise_std_rad = 1e-3;
  config.seed = 42;
  Sensors a(robot_, config), b(robot_, config);
  SensorReadings ra, rb;
  double sum_sq = 0.0;
  const int samples = 20000;
  for (int k = 0; k < samples; ++k) {
    a.read(0.0, theta_, q_, torque_, &ra);
    b.read(0.0, theta_, q_, torque_, &rb);
    ASSERT_EQ(ra.joint_position_rad, rb.joint_position_rad);  // same seed, same numbers
    sum_sq += (ra.joint_position_rad - q_).squaredNorm();
  }
  // Sample std of 80000 draws: within 2 % of 1e-3 (its standard error is 0.25 %).
  EXPECT_NEAR(std::sqrt(sum_sq / (4.0 * samples)), 1e-3, 2e-5);
}

}  // namespace
}  // namespace seabed
