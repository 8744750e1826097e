#include "control/trajectory.h"

#include <algorithm>
#include <cmath>

#include "control/inverse_kinematics.h"
#include "description/input_error.h"

namespace seabed {
namespace {

// Rest-to-rest quintic time scaling s(tau), tau in [0, 1], and its derivatives.
struct Scaling {
  double s, ds, dds;  // per unit tau
};

Scaling quintic(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * tau + t2),
          60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2)};
}

// Points along a Cartesian segment checked at construction.
constexpr int kPathChecks = 50;

}  // namespace

struct Trajectory::Segment {
  Waypoint waypoint;
  JointVector q_start, q_end;                      // joint targets (Cartesian: IK of the ends)
  Eigen::Vector3d x_start = Eigen::Vector3d::Zero(), x_end = Eigen::Vector3d::Zero();
  double pitch_start = 0.0, pitch_end = 0.0;
  double planned_end_s = 0.0;                      // with no waiting
  int stop_index = -1;
};

Trajectory::Trajectory(const TrajectorySpec& spec, const RobotModel& model,
                       const RobotDescription& description)
    : model_(model) {
  for (const Waypoint& w : spec.waypoints)
    if (w.kind == Waypoint::Kind::kCartesian && !ik_)
      ik_ = std::make_unique<ArmInverseKinematics>(model, description);
  const int n = model.dof();
  if (spec.start_q_rad.size() != n)
    throw InputError("", "trajectory/start_q", "expected " + std::to_string(n) + " joint angles");
  if (spec.waypoints.empty()) throw InputError("", "trajectory/waypoints", "expected at least one");
  JointVector q = spec.start_q_rad;
  double planned = 0.0;
  for (std::size_t k = 0; k < spec.waypoints.size(); ++k) {
    const Waypoint& w = spec.waypoints[k];
    const std::string where = "trajectory/waypoints/" + std::to_string(k);
    if (!(w.duration_s > 0.0)) throw InputError("", where + "/duration_s", "must be positive");
    Segment seg;
    seg.waypoint = w;
    seg.q_start = q;
    seg.x_start = model.tool_pose(q).translation();
    if (w.kind == Waypoint::Kind::kJoint) {
      if (w.q_rad.size() != n)
        throw InputError("", where + "/q", "expected " + std::to_string(n) + " joint angles");
      seg.q_end = w.q_rad;
    } else {
      const std::string named = w.name.empty() ? "" : "waypoint '" + w.name + "' ";
      if (!ik_->solve(w.position_m, w.pitch_rad, q, &seg.q_end))
        throw InputError("", where + "/position_m", named + ik_->why_unreachable(w.position_m, w.pitch_rad, q));
      const JointVector qs = q;
      seg.pitch_start = qs(1) + qs(2) + qs(3);
      seg.pitch_end = w.pitch_rad;
      // The straight line there, as update() will follow it (each sample from
      // the one before): a point of it the arm cannot reach within its limits
      // would hold the reference there.
      const Eigen::Vector3d x_start = model.tool_pose(qs).translation();
      JointVector sample = qs;
      for (int check = 1; check < kPathChecks; ++check) {
        const double s = static_cast<double>(check) / kPathChecks;
        const Eigen::Vector3d x = x_start + s * (w.position_m - x_start);
        const double pitch = seg.pitch_start + s * (w.pitch_rad - seg.pitch_start);
        const JointVector hint = sample;
        if (!ik_->solve(x, pitch, hint, &sample))
          throw InputError("", where + "/position_m",
                           named + "the straight line there leaves the reach within the joint limits " +
                               std::to_string(static_cast<int>(100.0 * s)) + " % of the way: " +
                               ik_->why_unreachable(x, pitch, hint));
      }
    }
    seg.x_end = model.tool_pose(seg.q_end).translation();
    planned += w.duration_s;
    seg.planned_end_s = planned;
    planned += w.dwell_s;
    if (w.stop) {
      seg.stop_index = static_cast<int>(stops_.size());
      stops_.push_back({w.name, seg.planned_end_s, -1.0, 0.0});
    }
    q = seg.q_end;
    segments_.push_back(seg);
  }
  reference_.q_d_rad = spec.start_q_rad;
  reference_.q_dot_d_rad_per_s.setZero(n);
  reference_.q_ddot_d_rad_per_s2.setZero(n);
  reference_.x_d_m = model.tool_pose(spec.start_q_rad).translation();
}

Trajectory::~Trajectory() = default;
Trajectory::Trajectory(Trajectory&&) noexcept = default;

double Trajectory::planned_duration_s() const {
  double total = 0.0;
  for (const Segment& s : segments_) total += s.waypoint.duration_s + s.waypoint.dwell_s;
  return total;
}

void Trajectory::set_time_rate(double rate, double rate_dot_per_s) {
  rate_ = std::clamp(rate, 0.0, 1.0);
  rate_dot_ = rate_dot_per_s;
  scaled_ = scaled_ || rate_ != 1.0 || rate_dot_ != 0.0;
}

double Trajectory::segment_time(double time_s) {
  if (clock_segment_ != current_) {  // the segment began at segment_start_s_
    clock_segment_ = current_;
    clock_s_ = rate_ * (time_s - segment_start_s_);
  } else {
    clock_s_ += rate_ * (time_s - clock_at_s_);
  }
  clock_at_s_ = time_s;
  // Unscaled: the elapsed time itself, as before the clock existed.
  if (!scaled_) clock_s_ = time_s - segment_start_s_;
  return clock_s_;
}

void Trajectory::cartesian_sample(const Segment& seg, double s, JointVector* q) const {
  const Eigen::Vector3d x = seg.x_start + s * (seg.x_end - seg.x_start);
  const double pitch = seg.pitch_start + s * (seg.pitch_end - seg.pitch_start);
  const JointVector hint = *q;
  if (!ik_->solve(x, pitch, hint, q)) *q = hint;  // the straight line left the workspace: hold
}

const Reference& Trajectory::update(double time_s, const Eigen::Vector3d& tool_position_m) {
  const int n = model_.dof();
  Reference& ref = reference_;
  if (current_ >= static_cast<int>(segments_.size())) {
    ref.finished = true;
    ref.waiting = false;
    ref.q_dot_d_rad_per_s.setZero(n);
    ref.q_ddot_d_rad_per_s2.setZero(n);
    return ref;
  }
  Segment& seg = segments_[current_];
  ref.segment = current_;
  ref.time_rate = rate_;
  const double local = segment_time(time_s);
  const double duration = seg.waypoint.duration_s;
  if (local < duration) {
    ref.waiting = false;
    const double tau = local / duration;
    const Scaling sc = quintic(tau);
    if (seg.waypoint.kind == Waypoint::Kind::kJoint) {
      const JointVector delta = seg.q_end - seg.q_start;
      ref.q_d_rad = seg.q_start + sc.s * delta;
      ref.q_dot_d_rad_per_s = (rate_ * sc.ds / duration) * delta;
      ref.q_ddot_d_rad_per_s2 =
          (rate_ * rate_ * sc.dds / (duration * duration) + rate_dot_ * sc.ds / duration) * delta;
    } else {
      // Along the straight line; derivatives by central differences in the
      // path parameter (the IK is smooth away from singularities).
      constexpr double kH = 1e-4;
      JointVector q_minus = ref.q_d_rad, q_plus = ref.q_d_rad;
      cartesian_sample(seg, sc.s, &ref.q_d_rad);
      q_minus = ref.q_d_rad;
      q_plus = ref.q_d_rad;
      cartesian_sample(seg, sc.s - kH, &q_minus);
      cartesian_sample(seg, sc.s + kH, &q_plus);
      const JointVector dq_ds = (q_plus - q_minus) / (2.0 * kH);
      const JointVector d2q_ds2 = (q_plus - 2.0 * ref.q_d_rad + q_minus) / (kH * kH);
      const double s_dot = rate_ * sc.ds / duration;
      const double s_ddot = rate_ * rate_ * sc.dds / (duration * duration) + rate_dot_ * sc.ds / duration;
      ref.q_dot_d_rad_per_s = s_dot * dq_ds;
      ref.q_ddot_d_rad_per_s2 = s_ddot * dq_ds + s_dot * s_dot * d2q_ds2;
    }
    ref.x_d_m = model_.tool_pose(ref.q_d_rad).translation();
    return ref;
  }
  // At the end of the segment: hold the target, wait for the gate, dwell.
  ref.q_d_rad = seg.q_end;
  ref.q_dot_d_rad_per_s.setZero(n);
  ref.q_ddot_d_rad_per_s2.setZero(n);
  ref.x_d_m = seg.x_end;
  // Scaled, the segment ended when its clock got there (now, the first time).
  if (segment_ended_s_ < 0.0) segment_ended_s_ = scaled_ ? time_s : segment_start_s_ + duration;
  double released_s = scaled_ ? segment_ended_s_ : segment_start_s_ + duration;
  if (seg.stop_index >= 0) {
    StopPointRecord& record = stops_[seg.stop_index];
    if (record.reached_s < 0.0) {
      // Until the gate opens: the error now; afterwards it keeps the value it
      // had when the tool arrived.
      record.error_m = (tool_position_m - seg.x_end).norm();
      if (record.error_m > seg.waypoint.tolerance_m) {
        ref.waiting = true;
        return ref;
      }
      record.reached_s = time_s;
    }
    released_s = record.reached_s;
  }
  ref.waiting = false;
  if (time_s >= released_s + seg.waypoint.dwell_s) {
    ++current_;
    segment_ended_s_ = -1.0;
    segment_start_s_ = released_s + seg.waypoint.dwell_s;
    if (current_ >= static_cast<int>(segments_.size())) {
      finished_at_s_ = released_s;
      ref.finished = true;
    }
  }
  return ref;
}

}  // namespace seabed
