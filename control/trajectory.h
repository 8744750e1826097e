#pragma once
// Reference trajectories through timed waypoints (docs/paper-reproduction.md):
// quintic joint-space segments (rest to rest) and straight Cartesian segments
// (position plus wrist pitch, quintic in path parameter, through the model's
// IK). A waypoint may be a stop point: the reference waits there until the end
// effector is within the stop point's tolerance, records when it got there,
// and only then starts the next segment (paper section V.B, inch-foot-inch).

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "control/robot_model.h"
#include "description/joint_vector.h"

namespace seabed {

struct Waypoint {
  enum class Kind { kJoint, kCartesian };
  std::string name;
  Kind kind = Kind::kJoint;
  double duration_s = 1.0;            // of the segment that ends here
  JointVector q_rad;                  // kJoint: target joint angles
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // kCartesian: tool point, base frame
  double pitch_rad = 0.0;             // kCartesian: tool pitch (q2 + q3 + q4), base yaw from position
  bool stop = false;                  // wait here until within tolerance
  double tolerance_m = 1.0e-3;        // Cartesian accuracy gate of a stop point
  double dwell_s = 0.0;               // rest here after arriving before going on
};

struct TrajectorySpec {
  JointVector start_q_rad;            // the arm starts at rest here
  std::vector<Waypoint> waypoints;
};

struct Reference {
  JointVector q_d_rad;
  JointVector q_dot_d_rad_per_s;
  JointVector q_ddot_d_rad_per_s2;
  Eigen::Vector3d x_d_m = Eigen::Vector3d::Zero();  // desired tool point
  int segment = 0;                    // index of the waypoint being approached
  bool waiting = false;               // held at a stop point
  bool finished = false;              // past the last waypoint
  double time_rate = 1.0;             // trajectory time per control time (set_time_rate)
};

struct StopPointRecord {
  std::string name;
  double planned_s = 0.0;             // when it would be reached with no waiting
  double reached_s = -1.0;            // when the gate opened; -1: never
  double error_m = 0.0;               // Cartesian error when it was reached (or at the end)
};

// Plays a TrajectorySpec in control time. Construction resolves Cartesian
// waypoints through the model's IK within the URDF's joint limits, the
// straight line to each checked at 50 points (throws InputError naming the
// waypoint, the joint and its limit for one out of reach); update() does not
// allocate.
class ArmInverseKinematics;

class Trajectory {
 public:
  // `model` must outlive the trajectory.
  Trajectory(const TrajectorySpec& spec, const RobotModel& model,
             const RobotDescription& description);
  ~Trajectory();
  Trajectory(Trajectory&&) noexcept;

  // The reference at time t. `tool_position_m` is the controller's estimate of
  // the tool point (from the joint encoders), for the stop-point gates.
  const Reference& update(double time_s, const Eigen::Vector3d& tool_position_m);
  // The last reference update() returned.
  const Reference& reference() const { return reference_; }

  // Time scaling (the speed limit, control/speed_limit.h): from the next
  // update() on, a segment's time runs at `rate` (in [0, 1]) per control time,
  // changing at rate_dot; the reference's velocity scales by the rate and its
  // acceleration by rate^2 plus rate_dot times the velocity at full rate.
  // Waiting at a stop point and dwelling run in control time. Never called:
  // the plan as it was, bit for bit.
  void set_time_rate(double rate, double rate_dot_per_s);

  const std::vector<StopPointRecord>& stop_points() const { return stops_; }
  double planned_duration_s() const;  // sum of segment durations and dwells
  // When the last segment ended (its stop gate opened, if any); -1: not yet.
  double finished_at_s() const { return finished_at_s_; }

 private:
  struct Segment;
  void cartesian_sample(const Segment& segment, double s, JointVector* q) const;

  const RobotModel& model_;
  std::unique_ptr<ArmInverseKinematics> ik_;
  std::vector<Segment> segments_;
  std::vector<StopPointRecord> stops_;
  Reference reference_;
  int current_ = 0;
  double segment_start_s_ = 0.0;
  double finished_at_s_ = -1.0;
  // Time scaling (set_time_rate): the segment's own clock.
  double segment_time(double time_s);
  bool scaled_ = false;
  double rate_ = 1.0, rate_dot_ = 0.0;
  int clock_segment_ = -1;
  double clock_s_ = 0.0, clock_at_s_ = 0.0;
  double segment_ended_s_ = -1.0;     // control time its clock reached the duration
};

}  // namespace seabed
