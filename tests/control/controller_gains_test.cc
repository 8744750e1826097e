// The default gains (control/controller_gains.cc): one value per joint, joint
// 4's repeated on a longer arm, the paper's order of magnitude, and the
// breakaway compensation's larger joint-side D.

#include <gtest/gtest.h>

#include "control/controller.h"

namespace seabed {
namespace {

TEST(ControllerGains, DefaultsHaveOneValuePerJointAndRepeatJointFourOnALongerArm) {
  for (const int dof : {1, 2, 4, 6}) {
    const ControllerGains g = ControllerGains::defaults(dof);
    for (const JointVector* v : {&g.k_theta_Nm_per_rad, &g.d_theta_Nms_per_rad, &g.k_q_Nm_per_rad,
                                 &g.d_q_Nms_per_rad, &g.k_i_Nm_per_rad_s}) {
      ASSERT_EQ(v->size(), dof);
      EXPECT_GT(v->minCoeff(), 0.0);
    }
    if (dof > 4) {
      EXPECT_EQ(g.k_q_Nm_per_rad(dof - 1), g.k_q_Nm_per_rad(3));
    }
  }
}

TEST(ControllerGains, DefaultsAreTheTunedValues) {
  const ControllerGains g = ControllerGains::defaults(4);
  EXPECT_EQ(g.k_theta_Nm_per_rad, (JointVector(4) << 100.0, 100.0, 40.0, 20.0).finished());
  EXPECT_EQ(g.k_q_Nm_per_rad, (JointVector(4) << 60.0, 60.0, 24.0, 12.0).finished());
  EXPECT_EQ(g.d_q_Nms_per_rad, (JointVector(4) << 3.0, 3.0, 1.2, 0.6).finished());
  // The motor side is stiffer than the joint side on every joint (tuned first).
  EXPECT_TRUE((g.k_theta_Nm_per_rad.array() > g.k_q_Nm_per_rad.array()).all());
  // ControllerConfig starts from them.
  EXPECT_EQ(ControllerConfig{}.gains.k_q_Nm_per_rad, g.k_q_Nm_per_rad);
}

TEST(ControllerGains, TheBreakawayJointSideDIsTwoAndAHalfTimesTheDefaultButTwiceOnTheWrist) {
  const ControllerGains g = ControllerGains::defaults(4);
  const JointVector d = ControllerGains::breakaway_d_q(4);
  ASSERT_EQ(d.size(), 4);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(d(i), 2.5 * g.d_q_Nms_per_rad(i)) << i;
  EXPECT_DOUBLE_EQ(d(3), 2.0 * g.d_q_Nms_per_rad(3));
}

}  // namespace
}  // namespace seabed
