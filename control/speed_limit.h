#pragma once
// A speed limit for power and force limiting (ISO/TS 15066 Annex A). While the
// tool point moves toward a zone where a body part may be, the trajectory's
// timing is scaled (the rate at which trajectory time runs, in [0, 1]) so that
// the tool's normal speed toward the zone stays below
//   v_allowed(d) = sqrt((margin v_max)^2 + 2 a d),  v_max = F_limit / sqrt(mu k),
//   mu = (1/m_H + 1/m_R)^-1,
// with d the gap between the sphere of tool_radius_m about the tool point and
// the zone (v_allowed = margin v_max at contact; farther out the arm may go
// faster, as much as it can still shed braking at a), m_H, k and F_limit the
// zone's body region (transient force limit, or the pressure limit times the
// contact area when that is lower), and m_R the arm's effective mass at the
// tool point along the direction of motion, (u^T J M^-1 J^T u)^-1, or along the
// line to the zone's centre when that is larger (the normal of a round body
// part; the larger mass is the safer one).
//
// Three rates, the lowest wins:
// - planned ahead, per segment of the trajectory: the segment is sampled at
//   full rate in the controller's model when the limiter is built, and runs
//   at the one rate that keeps its planned normal speed within v_allowed
//   wherever it is near a zone. One rate for the whole segment, because this
//   arm is series elastic: a segment that accelerates at full rate and is
//   slowed only near the zone winds its springs up, and the links whip on
//   past the slowed reference (the head impact at a planned 0.66 m/s struck
//   at 1.06 m/s that way). Uniformly slowed, the quintic's acceleration drops
//   with the square of the rate, and so does the whip;
// - the plan now: the previous reference's normal speed at full rate;
// - measured: when the tool's estimated normal speed (joint encoders) is
//   above v_allowed, the rate drops in proportion. The soft arm overshoots
//   its plan, so the plan alone would not do.
// Online, the rate changes by at most a / |planned speed| per second, so
// that the rescaling itself adds no more than `a` to the reference's
// acceleration.
//
// Boundary: this is the controller's. It sees its own model (link inertias,
// no payload it was not told about), its estimates and the declared zones
// (where a body part may be, not where one is); never the plant.
// update() does not allocate and does not throw.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/robot_model.h"
#include "control/trajectory.h"

namespace seabed {

// Where a body part may be: a sphere, with its region's body model.
struct SpeedLimitZone {
  std::string name;                    // the phantom's or the declared zone's
  std::string region;                  // ISO/TS 15066 body region (for reports)
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // base frame
  double radius_m = 0.0;
  double human_mass_kg = 1.0;          // m_H; infinity: backed by a fixed surface (clamping)
  double stiffness_N_per_m = 1.0;      // k
  double force_limit_N = 0.0;          // F_limit (see above)
};

struct SpeedLimitParams {
  bool enabled = false;
  double margin = 0.8;                 // of v_max, in (0, 1]
  double distance_m = 0.3;             // zones whose gap d is larger are not considered
  double deceleration_m_per_s2 = 2.0;  // a: the braking envelope and the rate's slew
  double tool_radius_m = 0.06;         // encloses the part of the arm that may strike
  std::vector<SpeedLimitZone> zones;

  // Why these parameters cannot be used, or "" (the loader checks each field;
  // this is the last word for code that builds them by hand).
  std::string validate() const;
};

// What the limit did in the last period.
struct SpeedLimitState {
  double rate = 1.0;                   // trajectory time per control time
  double rate_dot_per_s = 0.0;
  int zone = -1;                       // the zone that binds (lowest target rate); -1: none near
  double gap_m = -1.0;                 // d of that zone
  double allowed_m_per_s = -1.0;       // v_allowed(d) toward it; -1: none
  double permissible_m_per_s = -1.0;   // its v_max for the arm's m_R now
  double arm_mass_kg = 0.0;            // that m_R
  double planned_normal_m_per_s = 0.0; // the plan's speed toward it at full rate
  double measured_normal_m_per_s = 0.0;  // the estimated speed toward it
};

class SpeedLimiter {
 public:
  // `model` (the controller's) must outlive the limiter. Without a plan (the
  // constructor without a trajectory), only the online rates act.
  SpeedLimiter(const SpeedLimitParams& params, const RobotModel& model);
  // With the trajectory to plan ahead (played at full rate through its own
  // copy; throws InputError like Trajectory for a spec it cannot play).
  SpeedLimiter(const SpeedLimitParams& params, const RobotModel& model, const TrajectorySpec& trajectory,
               const RobotDescription& description);

  // The rate planned for each segment (waypoint) of the trajectory; empty
  // without a plan.
  const std::vector<double>& segment_rates() const { return segment_rates_; }

  // Once per control period, before the trajectory's update: this period's
  // estimates (q_hat, q_dot_hat, tool point) and the reference of the period
  // before (its rate in time_rate). Returns the rate for this period.
  const SpeedLimitState& update(const ControlOutput& estimates, const Reference& previous,
                                double period_s);

  const SpeedLimitState& state() const { return state_; }
  const SpeedLimitParams& params() const { return params_; }

 private:
  // The zone that binds for the tool at `tool` (base frame) moving at
  // `planned` (at full rate) and `measured`, the arm at q; fills `out` (zone
  // -1 when none is near and closing in) and returns the rate that keeps
  // both speeds within v_allowed (the measured one relative to `rate_now`).
  double binding_rate(const JointVector& q, const Eigen::Vector3d& tool, const Eigen::Vector3d& planned,
                      const Eigen::Vector3d& measured, double rate_now, SpeedLimitState* out);

  SpeedLimitParams params_;
  const RobotModel& model_;
  SpeedLimitState state_;
  std::vector<double> segment_rates_;
  // Scratch.
  JointMatrix mass_;
  PointJacobian jacobian_, reference_jacobian_;
};

}  // namespace seabed
