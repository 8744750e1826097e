#include "description/sea_transmission.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace seabed {
namespace {

TEST(SpringLaw, MatchesTheSineLawOfEquationTwoWithDamping) {
  // tau_el = -k sin(q - theta_j) - d (q_dot - theta_j_dot); exact to rounding.
  EXPECT_DOUBLE_EQ(elastic_torque(40.0, 0.0, 0.3, 0.0), -40.0 * std::sin(0.3));
  EXPECT_DOUBLE_EQ(elastic_torque(40.0, 0.18, 0.0, 2.0), -0.36);
  EXPECT_DOUBLE_EQ(elastic_torque(25.0, 0.12, -0.1, 0.5), 25.0 * std::sin(0.1) - 0.06);
  // Linear near zero: the small-angle stiffness is k_e (within 0.01 % at 10 mrad).
  EXPECT_NEAR(elastic_torque(45.0, 0.0, 0.01, 0.0) / -0.01, 45.0, 45.0 * 1e-4);
}

TEST(SpringLaw, InverseGivesBackTheDeflectionForAnyHoldableTorque) {
  for (double tau = -39.0; tau <= 39.0; tau += 0.5) {
    const double deflection = deflection_for_torque(40.0, tau);
    EXPECT_NEAR(elastic_torque(40.0, 0.0, deflection, 0.0), tau, 1e-12) << "tau = " << tau;
    EXPECT_LT(std::abs(deflection), std::numbers::pi / 2);
  }
}

TEST(SpringLaw, InverseSaturatesAtTheLargestTorqueTheSpringCanHold) {
  EXPECT_DOUBLE_EQ(deflection_for_torque(15.0, 100.0), -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(deflection_for_torque(15.0, -100.0), std::numbers::pi / 2);
}

TEST(TendonCoupling, MotorToJointSideAndBackIsTheIdentity) {
  JointVector reduction(4);
  reduction << 100.0, 100.0, 80.0, 60.0;
  JointMatrix coupling = JointMatrix::Identity(4, 4);
  coupling(2, 1) = 0.5;
  coupling(3, 1) = 0.5;
  coupling(3, 2) = -0.25;
  JointVector q(4), theta_motor(4);
  q << 0.3, -0.7, 1.1, 0.2;
  theta_motor << 31.0, -65.0, 40.0, 25.0;
  JointVector theta_j, back;
  joint_side_motor_position(reduction, coupling, theta_motor, q, &theta_j);
  motor_position_for(reduction, coupling, theta_j, q, &back);
  EXPECT_LT((back - theta_motor).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TendonCoupling, DeflectionIsTheCouplingTimesQMinusTheReflectedRotor) {
  // delta = q - theta_j must equal J_t q - theta_motor / (n_g n_t).
  JointVector reduction = JointVector::Constant(3, 50.0);
  JointMatrix coupling = JointMatrix::Identity(3, 3);
  coupling(1, 0) = 0.3;
  coupling(2, 0) = -0.2;
  coupling(2, 1) = 0.5;
  JointVector q(3), theta_motor(3), theta_j;
  q << 0.4, 0.2, -0.6;
  theta_motor << 10.0, 20.0, -30.0;
  joint_side_motor_position(reduction, coupling, theta_motor, q, &theta_j);
  const JointVector expected = coupling * q - theta_motor / 50.0;
  EXPECT_LT(((q - theta_j) - expected).cwiseAbs().maxCoeff(), 1e-14);
}

// The controller's form (Controller::run_estimators): an offset added behind
// the reduction, bit for bit what it computed itself before (issue 17).
TEST(SeaTransmission, JointSideMotorPositionWithAnOffsetAddsItBeforeTheCoupling) {
  const JointVector reduction = (JointVector(3) << 100.0, 80.0, 50.0).finished();
  JointMatrix coupling = JointMatrix::Identity(3, 3);
  coupling(1, 0) = 0.5;
  coupling(2, 0) = 0.25;
  coupling(2, 1) = 0.5;
  const JointVector theta_motor = (JointVector(3) << 31.0, -17.3, 8.9).finished();
  const JointVector q = (JointVector(3) << 0.3, -0.2, 0.7).finished();
  const JointVector offset = (JointVector(3) << 0.01, -0.02, 0.035).finished();
  JointVector theta_j, plain;
  joint_side_motor_position(reduction, coupling, theta_motor, q, &theta_j, &offset);
  joint_side_motor_position(reduction, coupling, theta_motor, q, &plain);
  for (int i = 0; i < 3; ++i) {
    double carried = 0.0;
    for (int k = 0; k < i; ++k) carried += coupling(i, k) * q(k);
    EXPECT_EQ(theta_j(i), theta_motor(i) / reduction(i) + offset(i) - carried) << i;  // exactly
    EXPECT_EQ(plain(i), theta_motor(i) / reduction(i) - carried) << i;
  }
  // A zero offset gives the plain form.
  const JointVector zero = JointVector::Zero(3);
  joint_side_motor_position(reduction, coupling, theta_motor, q, &theta_j, &zero);
  EXPECT_EQ(theta_j, plain);
}

}  // namespace
}  // namespace seabed
