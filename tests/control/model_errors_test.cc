// The model errors' motor offset (control/model_errors.cc): degrees to
// radians, one value broadcast to every joint or one per joint.

#include "control/model_errors.h"

#include <gtest/gtest.h>

#include <numbers>

namespace seabed {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

TEST(ModelErrors, NoneByDefault) {
  const ModelErrors e;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(e.motor_offset_rad(i), 0.0);
  EXPECT_EQ(e.gravity_scale, 1.0);
  EXPECT_EQ(e.stiffness_scale, 1.0);
  EXPECT_EQ(e.transmission_scale, 1.0);
  EXPECT_EQ(e.friction_scale, 1.0);
}

TEST(ModelErrors, OneOffsetIsEveryJointsInRadians) {
  ModelErrors e;
  e.motor_offset_deg = JointVector::Constant(1, 2.0);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(e.motor_offset_rad(i), 2.0 * kRadPerDeg) << i;
}

TEST(ModelErrors, AnOffsetPerJointIsReadPerJoint) {
  ModelErrors e;
  e.motor_offset_deg = (JointVector(4) << 2.0, -2.0, 90.0, 0.0).finished();
  EXPECT_DOUBLE_EQ(e.motor_offset_rad(0), 2.0 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(e.motor_offset_rad(1), -2.0 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(e.motor_offset_rad(2), std::numbers::pi / 2);
  EXPECT_EQ(e.motor_offset_rad(3), 0.0);
}

TEST(ModelErrorsDeathTest, AnEmptyOffsetIsABrokenInvariant) {
  ModelErrors e;
  e.motor_offset_deg.resize(0);
  EXPECT_DEATH(e.motor_offset_rad(0), "motor_offset_deg.size\\(\\) >= 1");
}

}  // namespace
}  // namespace seabed
