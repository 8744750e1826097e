#include "control/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "description/input_error.h"

namespace seabed {
namespace {

const std::filesystem::path kUrdf =
    std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/biorob_x5.urdf";

class TrajectoryTest : public ::testing::Test {
 protected:
  RobotDescription robot_ = load_robot_description(kUrdf);
  RobotModel model_{robot_};
  JointVector start_ = (JointVector(4) << 0.0, 0.3, 1.6, 1.24).finished();
};

TEST_F(TrajectoryTest, QuinticJointSegmentStartsAndEndsAtRestOnItsTargets) {
  TrajectorySpec spec;
  spec.start_q_rad = start_;
  Waypoint w;
  w.q_rad = (JointVector(4) << 0.5, 0.6, 1.2, 1.0).finished();
  w.duration_s = 2.0;
  spec.waypoints = {w};
  Trajectory trajectory(spec, model_, robot_);
  const Eigen::Vector3d far(9, 9, 9);
  Reference r = trajectory.update(0.0, far);
  EXPECT_LT((r.q_d_rad - start_).norm(), 1e-15);
  EXPECT_LT(r.q_dot_d_rad_per_s.norm(), 1e-15);
  r = trajectory.update(1.0, far);  // midway: half the way, at peak speed 15/8 delta/T
  EXPECT_LT((r.q_d_rad - 0.5 * (start_ + w.q_rad)).norm(), 1e-12);
  EXPECT_LT((r.q_dot_d_rad_per_s - (15.0 / 16.0) * (w.q_rad - start_)).norm(), 1e-12);
  r = trajectory.update(2.0, far);
  EXPECT_LT((r.q_d_rad - w.q_rad).norm(), 1e-12);
  trajectory.update(2.001, far);
  EXPECT_DOUBLE_EQ(trajectory.finished_at_s(), 2.0);
}

// Time scaling (the speed limit): at a constant rate r the reference at
// control time t is the plan's at r t, its velocity r times the plan's, its
// acceleration r^2 times; the segment ends at T / r and the next one starts
// from there. Against a second, unscaled trajectory sampled at r t.
TEST_F(TrajectoryTest, AConstantTimeRateSlowsTheSegmentUniformly) {
  TrajectorySpec spec;
  spec.start_q_rad = start_;
  Waypoint w;
  w.q_rad = (JointVector(4) << 0.5, 0.6, 1.2, 1.0).finished();
  w.duration_s = 1.0;
  Waypoint back = w;
  back.q_rad = start_;
  spec.waypoints = {w, back};
  const Eigen::Vector3d far(9, 9, 9);
  for (const double rate : {0.25, 0.6}) {
    SCOPED_TRACE(rate);
    Trajectory scaled(spec, model_, robot_), plan(spec, model_, robot_);
    const double period = 1e-3;
    const int periods = static_cast<int>(std::lround(1.0 / rate / period));
    for (int k = 0; k < periods; ++k) {
      const double t = k * period;
      scaled.set_time_rate(rate, 0.0);
      const Reference& r = scaled.update(t, far);
      const Reference& p = plan.update(rate * t, far);
      ASSERT_EQ(r.segment, 0);
      EXPECT_EQ(r.time_rate, rate);
      EXPECT_LT((r.q_d_rad - p.q_d_rad).norm(), 1e-9) << t;
      EXPECT_LT((r.q_dot_d_rad_per_s - rate * p.q_dot_d_rad_per_s).norm(), 1e-9) << t;
      EXPECT_LT((r.q_ddot_d_rad_per_s2 - rate * rate * p.q_ddot_d_rad_per_s2).norm(), 1e-7) << t;
    }
    // Past T / r the first segment is done and the second begins from its end.
    scaled.set_time_rate(rate, 0.0);
    scaled.update(1.0 / rate + 0.01, far);
    const Reference& next = scaled.update(1.0 / rate + 0.02, far);
    EXPECT_EQ(next.segment, 1);
    EXPECT_LT((next.q_d_rad - w.q_rad).norm(), 1e-3);
  }
}

TEST_F(TrajectoryTest, CartesianSegmentKeepsTheToolOnTheStraightLine) {
  TrajectorySpec spec;
  spec.start_q_rad = start_;
  Waypoint w;
  w.kind = Waypoint::Kind::kCartesian;
  w.position_m = Eigen::Vector3d(0.45, 0.1, 0.1);
  w.pitch_rad = std::numbers::pi;
  w.duration_s = 1.0;
  spec.waypoints = {w};
  Trajectory trajectory(spec, model_, robot_);
  const Eigen::Vector3d a = model_.tool_pose(start_).translation(), b = w.position_m;
  for (double t = 0.0; t <= 1.0; t += 0.05) {
    const Eigen::Vector3d x = trajectory.update(t, Eigen::Vector3d::Zero()).x_d_m;
    const Eigen::Vector3d off = (x - a) - (x - a).dot((b - a).normalized()) * (b - a).normalized();
    EXPECT_LT(off.norm(), 1e-9) << "t = " << t;  // on the line through a and b
  }
  EXPECT_LT((trajectory.update(1.0, b).x_d_m - b).norm(), 1e-9);
}

// Both ends of the second segment are within reach and the joint limits, but
// the straight line between them cuts the corner, where the horizontal tool
// needs a joint beyond its limit or more than the arm's reach. Construction
// refuses it, naming the waypoint; each end alone passes.
TEST_F(TrajectoryTest, AStraightLineThatLeavesTheReachWithinTheJointLimitsIsRefused) {
  TrajectorySpec spec;
  spec.start_q_rad = start_;
  Waypoint a, b;
  a.kind = b.kind = Waypoint::Kind::kCartesian;
  a.pitch_rad = b.pitch_rad = std::numbers::pi / 2;
  a.name = "front";
  a.position_m = Eigen::Vector3d(0.4, 0.0, 0.3);
  b.name = "side";
  b.position_m = Eigen::Vector3d(0.0, 0.4, 0.3);
  spec.waypoints = {a};
  EXPECT_NO_THROW(Trajectory(spec, model_, robot_));
  try {
    spec.waypoints = {a, b};
    Trajectory trajectory(spec, model_, robot_);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "trajectory/waypoints/1/position_m");
    EXPECT_NE(error.problem().find("waypoint 'side' the straight line there leaves the reach within the joint limits"),
              std::string::npos)
        << error.problem();
  }
}

TEST_F(TrajectoryTest, StopPointWaitsForTheToolAndRecordsWhenItArrived) {
  TrajectorySpec spec;
  spec.start_q_rad = start_;
  Waypoint p1;
  p1.name = "P1";
  p1.q_rad = (JointVector(4) << 0.2, 0.5, 1.4, 1.1).finished();
  p1.duration_s = 1.0;
  p1.stop = true;
  p1.tolerance_m = 1e-3;
  Waypoint p2 = p1;
  p2.name = "P2";
  p2.q_rad(0) = 0.4;
  spec.waypoints = {p1, p2};
  Trajectory trajectory(spec, model_, robot_);
  const Eigen::Vector3d target = model_.tool_pose(p1.q_rad).translation();
  const Eigen::Vector3d off = target + Eigen::Vector3d(0.002, 0, 0);  // 2 mm away
  for (double t = 0.0; t < 1.5; t += 0.001) trajectory.update(t, off);
  const Reference& held = trajectory.update(1.5, off);
  EXPECT_TRUE(held.waiting);
  EXPECT_LT((held.q_d_rad - p1.q_rad).norm(), 1e-12);
  EXPECT_LT(trajectory.stop_points()[0].reached_s, 0.0);
  trajectory.update(1.6, target + Eigen::Vector3d(0.0005, 0, 0));  // within 1 mm
  EXPECT_DOUBLE_EQ(trajectory.stop_points()[0].reached_s, 1.6);
  EXPECT_DOUBLE_EQ(trajectory.stop_points()[0].planned_s, 1.0);
  // The next segment starts from there: 1 s later it ends.
  const Eigen::Vector3d p2x = model_.tool_pose(p2.q_rad).translation();
  for (double t = 1.601; t < 2.6; t += 0.001) trajectory.update(t, p2x);
  trajectory.update(2.6, p2x);
  trajectory.update(2.601, p2x);
  EXPECT_NEAR(trajectory.stop_points()[1].reached_s, 2.6, 1e-9);
  EXPECT_DOUBLE_EQ(trajectory.planned_duration_s(), 2.0);
}

}  // namespace
}  // namespace seabed
