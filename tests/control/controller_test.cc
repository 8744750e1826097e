#include "control/controller.h"

#include <gtest/gtest.h>

#include <numbers>

#include "description/sea_transmission.h"
#include "engine/plant.h"
#include "support/allocation_counter.h"

namespace seabed {
namespace {

const std::filesystem::path kUrdf =
    std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/biorob_x5.urdf";

class ControllerTest : public ::testing::Test {
 protected:
  // Readings of the arm at rest at q, the springs carrying gravity exactly
  // (what an exact model predicts), unquantised.
  SensorReadings at_rest(const JointVector& q) const {
    RobotModel model(robot_);
    JointVector g;
    model.gravity(q, &g);
    const JointVector tau_el = robot_.tendon_coupling.transpose().triangularView<Eigen::Upper>().solve(g);
    JointVector theta_j(4), theta_motor;
    for (int i = 0; i < 4; ++i)
      theta_j(i) = q(i) - deflection_for_torque(robot_.drives[i].stiffness_Nm_per_rad, tau_el(i));
    motor_position_for(robot_.reduction(), robot_.tendon_coupling, theta_j, q, &theta_motor);
    SensorReadings r;
    r.joint_position_rad = q;
    r.motor_position_rad = theta_motor;
    r.motor_torque_Nm = tau_el.cwiseQuotient(robot_.reduction());
    return r;
  }

  Reference hold(const JointVector& q) const {
    Reference ref;
    ref.q_d_rad = q;
    ref.q_dot_d_rad_per_s.setZero(4);
    ref.q_ddot_d_rad_per_s2.setZero(4);
    ref.x_d_m = RobotModel(robot_).tool_pose(q).translation();
    return ref;
  }

  RobotDescription robot_ = load_robot_description(kUrdf);
  JointVector q_ = (JointVector(4) << 0.2, 0.9, 1.2, 0.9).finished();
};

TEST_F(ControllerTest, AtRestOnTheReferenceBothControllersCommandWhatHoldsTheBulletArm) {
  // The expected torques come from the plant, not from the controller's
  // model: Bullet's arm at q_, its motors holding it with the spring torques
  // of Bullet's own gravity, settled for 0.3 s. Read by unquantised encoders,
  // at rest on its reference, an exact-model controller needs no feedback: its
  // tau_c is those spring torques. KDL (the controller) and Bullet (the plant)
  // agree on gravity to rounding; 1e-6 Nm is a millionth of the torques and
  // far below the drives' 0.1 Nm friction.
  PlantConfig plant_config;
  plant_config.initial_q_rad = q_;
  plant_config.sensors.quantize = false;
  Plant plant(robot_, plant_config);
  const MotorCommand hold_torques{plant.truth().tau_el_Nm.cwiseQuotient(robot_.reduction())};
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(plant.step(hold_torques));
  ASSERT_LT((plant.truth().q_rad - q_).cwiseAbs().maxCoeff(), 1e-6) << "the plant did not stay at rest";
  ASSERT_LT(plant.truth().q_dot_rad_per_s.cwiseAbs().maxCoeff(), 1e-6);
  const SensorReadings r = plant.readings();
  const JointVector& expected = plant.truth().tau_el_Nm;
  ASSERT_GT(expected.cwiseAbs().maxCoeff(), 1.0) << "a pose where the springs carry gravity";
  for (const ControllerKind kind : {ControllerKind::kBasic, ControllerKind::kExtended}) {
    SCOPED_TRACE(kind == ControllerKind::kBasic ? "basic" : "extended");
    ControllerConfig config;
    config.kind = kind;
    Controller controller(robot_, config);
    controller.reset(r);
    const ControlOutput& out = controller.update(r, hold(r.joint_position_rad));
    EXPECT_LT(out.tau_feedback_Nm.cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((out.tau_c_Nm - expected).cwiseAbs().maxCoeff(), 1e-6)
        << "tau_c " << out.tau_c_Nm.transpose() << ", Bullet's springs " << expected.transpose();
    EXPECT_LT(out.f_ext_hat_N.norm(), 1e-6);  // nothing pushes on the arm
  }
}

TEST_F(ControllerTest, MotorOffsetErrorShiftsTheEstimatedMotorPositionsByThatAngle) {
  ControllerConfig config;
  config.model_errors.motor_offset_deg = JointVector::Constant(1, 2.0);
  Controller controller(robot_, config);
  const SensorReadings r = at_rest(q_);
  controller.reset(r);
  const ControlOutput& out = controller.update(r, hold(q_));
  Controller exact(robot_, ControllerConfig{});
  exact.reset(r);
  const JointVector shift = out.theta_j_hat_rad - exact.update(r, hold(q_)).theta_j_hat_rad;
  EXPECT_LT((shift - JointVector::Constant(4, 2.0 * std::numbers::pi / 180.0)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(ControllerTest, EstimatingBeforeTheUpdateGivesTheSameOutputAsTheUpdateAlone) {
  // The session estimates first (the trajectory needs the tool point), then
  // updates: the same arithmetic as one update, so the outputs are equal, not
  // just close.
  for (const ControllerKind kind : {ControllerKind::kBasic, ControllerKind::kExtended}) {
    ControllerConfig config;
    config.kind = kind;
    Controller one_call(robot_, config), two_calls(robot_, config);
    SensorReadings r = at_rest(q_);
    one_call.reset(r);
    two_calls.reset(r);
    const Reference ref = hold(q_);
    for (int k = 1; k < 50; ++k) {
      r.time_s = k * 1e-3;
      r.joint_position_rad(1) += 1e-4;
      const Eigen::Vector3d tool = two_calls.estimate(r).tool_position_m;
      const ControlOutput& a = one_call.update(r, ref);
      const ControlOutput& b = two_calls.update(r, ref);
      EXPECT_EQ(tool, a.tool_position_m);
      EXPECT_EQ(a.tau_m_Nm, b.tau_m_Nm) << "period " << k;
      EXPECT_EQ(a.tau_ext_hat_Nm, b.tau_ext_hat_Nm) << "period " << k;
      EXPECT_EQ(a.q_dot_hat_rad_per_s, b.q_dot_hat_rad_per_s) << "period " << k;
    }
  }
}

TEST_F(ControllerTest, ControlPeriodDoesNotAllocate) {
  if (!testing::AllocationCounter::available())
    GTEST_SKIP() << "allocation counting needs glibc and no sanitizer";
  for (const ControllerKind kind : {ControllerKind::kBasic, ControllerKind::kExtended}) {
    ControllerConfig config;
    config.kind = kind;
    Controller controller(robot_, config);
    SensorReadings r = at_rest(q_);
    controller.reset(r);
    TrajectorySpec spec;
    spec.start_q_rad = q_;
    Waypoint w;
    w.kind = Waypoint::Kind::kCartesian;
    w.position_m = Eigen::Vector3d(0.4, 0.1, 0.1);
    w.pitch_rad = std::numbers::pi;
    w.duration_s = 0.5;
    spec.waypoints = {w};
    Trajectory trajectory(spec, controller.model(), robot_);
    MotorCommand command;
    command.motor_torque_Nm.setZero(4);
    controller.update(r, trajectory.update(0.0, Eigen::Vector3d::Zero()));  // warm-up
    testing::AllocationCounter counter;
    for (int k = 1; k < 1000; ++k) {
      r.time_s = k * 1e-3;
      r.joint_position_rad(1) += 1e-5;  // something to react to
      // Both ways of running a period: as the session does (estimate, then the
      // trajectory with the estimated tool point, then update) and in one call.
      const Eigen::Vector3d tool =
          k % 2 == 0 ? controller.estimate(r).tool_position_m : Eigen::Vector3d::Zero();
      const Reference& ref = trajectory.update(r.time_s, tool);
      controller.to_motor_command(controller.update(r, ref).tau_m_Nm, &command);
    }
    EXPECT_EQ(counter.stop(), 0) << (kind == ControllerKind::kBasic ? "basic" : "extended");
  }
}

}  // namespace
}  // namespace seabed
